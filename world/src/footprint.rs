//! 2-D footprints of upright objects on the table, and the queries between them.
//!
//! Every object stands upright, so overlap and clearance questions are planar: a cylinder
//! is a circle, a box a rotated rectangle. Queries follow parry's naming,
//! `<op>_<shape>_<shape>`; [`Footprint::distance`] dispatches to them. Distances are signed:
//! positive is the gap between two shapes, negative the depth by which they overlap.
//! Trigonometry goes through `libm` so that the same inputs give the same bits on every
//! machine (the scene generator's decisions depend on these queries).

use serde::{Deserialize, Serialize};

/// A point or vector in the table plane (m).
pub type Vec2 = [f64; 2];

/// The outline of an upright object seen from above.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Footprint {
    Circle {
        center: Vec2,
        radius: f64,
    },
    /// A rectangle of half extents `half` along its own axes, turned by `yaw` (rad).
    Rect {
        center: Vec2,
        half: Vec2,
        yaw: f64,
    },
}

impl Footprint {
    pub fn center(&self) -> Vec2 {
        match *self {
            Footprint::Circle { center, .. } | Footprint::Rect { center, .. } => center,
        }
    }

    /// The axis-aligned bounding box, as (min, max).
    pub fn aabb(&self) -> (Vec2, Vec2) {
        match *self {
            Footprint::Circle { center: c, radius: r } => ([c[0] - r, c[1] - r], [c[0] + r, c[1] + r]),
            Footprint::Rect { center: c, half, yaw } => {
                let (s, co) = (libm::sin(yaw).abs(), libm::cos(yaw).abs());
                let ex = co * half[0] + s * half[1];
                let ey = s * half[0] + co * half[1];
                ([c[0] - ex, c[1] - ey], [c[0] + ex, c[1] + ey])
            }
        }
    }

    /// Signed distance: the gap between the two outlines, or minus their overlap depth.
    pub fn distance(&self, other: &Footprint) -> f64 {
        match (*self, *other) {
            (Footprint::Circle { center: a, radius: ra }, Footprint::Circle { center: b, radius: rb }) => {
                distance_circle_circle(a, ra, b, rb)
            }
            (Footprint::Circle { center, radius }, Footprint::Rect { center: rc, half, yaw })
            | (Footprint::Rect { center: rc, half, yaw }, Footprint::Circle { center, radius }) => {
                distance_circle_rect(center, radius, rc, half, yaw)
            }
            (Footprint::Rect { center: a, half: ha, yaw: ya }, Footprint::Rect { center: b, half: hb, yaw: yb }) => {
                distance_rect_rect(a, ha, ya, b, hb, yb)
            }
        }
    }
}

pub fn distance_circle_circle(a: Vec2, ra: f64, b: Vec2, rb: f64) -> f64 {
    norm(sub(a, b)) - ra - rb
}

/// Signed distance from a point to a rectangle (negative inside).
pub fn distance_point_rect(p: Vec2, center: Vec2, half: Vec2, yaw: f64) -> f64 {
    let local = to_local(p, center, yaw);
    let dx = local[0].abs() - half[0];
    let dy = local[1].abs() - half[1];
    if dx > 0.0 || dy > 0.0 {
        norm([dx.max(0.0), dy.max(0.0)])
    } else {
        dx.max(dy)
    }
}

pub fn distance_circle_rect(c: Vec2, r: f64, center: Vec2, half: Vec2, yaw: f64) -> f64 {
    distance_point_rect(c, center, half, yaw) - r
}

/// Separating-axis test for the overlap; the exact vertex-to-outline distance when apart.
pub fn distance_rect_rect(a: Vec2, ha: Vec2, ya: f64, b: Vec2, hb: Vec2, yb: f64) -> f64 {
    let ca = rect_corners(a, ha, ya);
    let cb = rect_corners(b, hb, yb);
    let axes = [axis(ya), perp(axis(ya)), axis(yb), perp(axis(yb))];
    let mut max_gap = f64::NEG_INFINITY;
    for n in axes {
        let (a0, a1) = project(&ca, n);
        let (b0, b1) = project(&cb, n);
        max_gap = max_gap.max((b0 - a1).max(a0 - b1));
    }
    if max_gap < 0.0 {
        // Overlapping: the smallest overlap over the four axes is the depth.
        return max_gap;
    }
    let to_b = cb.iter().map(|&p| distance_point_rect(p, a, ha, ya));
    let to_a = ca.iter().map(|&p| distance_point_rect(p, b, hb, yb));
    to_b.chain(to_a).fold(f64::INFINITY, f64::min)
}

/// The four corners of a rectangle, counter-clockwise.
pub fn rect_corners(center: Vec2, half: Vec2, yaw: f64) -> [Vec2; 4] {
    let u = axis(yaw);
    let v = perp(u);
    let corner = |sx: f64, sy: f64| {
        [center[0] + sx * half[0] * u[0] + sy * half[1] * v[0], center[1] + sx * half[0] * u[1] + sy * half[1] * v[1]]
    };
    [corner(1.0, 1.0), corner(-1.0, 1.0), corner(-1.0, -1.0), corner(1.0, -1.0)]
}

fn axis(yaw: f64) -> Vec2 {
    [libm::cos(yaw), libm::sin(yaw)]
}

fn perp(v: Vec2) -> Vec2 {
    [-v[1], v[0]]
}

fn to_local(p: Vec2, center: Vec2, yaw: f64) -> Vec2 {
    let d = sub(p, center);
    let u = axis(yaw);
    [d[0] * u[0] + d[1] * u[1], -d[0] * u[1] + d[1] * u[0]]
}

fn project(corners: &[Vec2; 4], n: Vec2) -> (f64, f64) {
    corners.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
        let t = p[0] * n[0] + p[1] * n[1];
        (lo.min(t), hi.max(t))
    })
}

fn sub(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] - b[0], a[1] - b[1]]
}

fn norm(v: Vec2) -> f64 {
    (v[0] * v[0] + v[1] * v[1]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-12;

    #[test]
    fn circles_report_gap_and_overlap() {
        assert!((distance_circle_circle([0.0, 0.0], 1.0, [3.0, 0.0], 1.0) - 1.0).abs() < EPS);
        assert!((distance_circle_circle([0.0, 0.0], 1.0, [1.5, 0.0], 1.0) + 0.5).abs() < EPS);
    }

    #[test]
    fn circle_beside_a_turned_rectangle() {
        // A square turned 45°: its corner reaches √2 along x.
        let yaw = std::f64::consts::FRAC_PI_4;
        let d = distance_circle_rect([3.0, 0.0], 0.5, [0.0, 0.0], [1.0, 1.0], yaw);
        assert!((d - (3.0 - 2f64.sqrt() - 0.5)).abs() < 1e-9, "{d}");
        let inside = distance_circle_rect([0.0, 0.0], 0.1, [0.0, 0.0], [1.0, 2.0], 0.0);
        assert!((inside + 1.1).abs() < EPS, "{inside}");
    }

    #[test]
    fn rectangles_apart_touching_and_overlapping() {
        let h = [0.5, 0.5];
        assert!((distance_rect_rect([0.0, 0.0], h, 0.0, [2.0, 0.0], h, 0.0) - 1.0).abs() < EPS);
        assert!(distance_rect_rect([0.0, 0.0], h, 0.0, [1.0, 0.0], h, 0.0).abs() < EPS);
        assert!((distance_rect_rect([0.0, 0.0], h, 0.0, [0.75, 0.0], h, 0.0) + 0.25).abs() < EPS);
        // Diagonal gap between corners: the corners are √2·0.5 from each centre.
        let d = distance_rect_rect([0.0, 0.0], h, 0.0, [2.0, 2.0], h, 0.0);
        assert!((d - 2f64.sqrt()).abs() < 1e-12, "{d}");
    }

    #[test]
    fn aabb_of_a_turned_rectangle_contains_its_corners() {
        let f = Footprint::Rect { center: [0.3, -0.2], half: [0.1, 0.04], yaw: 0.7 };
        let (lo, hi) = f.aabb();
        for c in rect_corners([0.3, -0.2], [0.1, 0.04], 0.7) {
            assert!(c[0] >= lo[0] - EPS && c[0] <= hi[0] + EPS && c[1] >= lo[1] - EPS && c[1] <= hi[1] + EPS);
        }
    }
}
