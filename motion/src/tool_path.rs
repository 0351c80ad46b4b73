//! A tool path: the tool's position along straight lines with rounded corners, at one
//! orientation, parametrised by arc length.
//!
//! A corner between two lines is replaced by a circular arc tangent to both, of radius
//! `corner_radius` or less where the lines are short (each line gives at most 45 % of its
//! length to the corners at its ends). The tool can pass such a corner without stopping,
//! its speed along the path unchanged. Corners sharper than [`MAX_BLEND_ANGLE`] are not
//! rounded: the caller splits the path there and comes to rest.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The sharpest turn a path rounds (rad); sharper corners end a path.
pub const MAX_BLEND_ANGLE: f64 = 2.1;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Piece {
    Line {
        from: Vector3<f64>,
        direction: Vector3<f64>,
        length: f64,
    },
    /// Position at angle φ: centre + radius·(−n cos φ + d sin φ), φ from 0 to `angle`.
    Arc {
        centre: Vector3<f64>,
        n: Vector3<f64>,
        d: Vector3<f64>,
        radius: f64,
        angle: f64,
    },
}

impl Piece {
    fn length(&self) -> f64 {
        match *self {
            Piece::Line { length, .. } => length,
            Piece::Arc { radius, angle, .. } => radius * angle,
        }
    }

    fn at(&self, s: f64) -> Vector3<f64> {
        match *self {
            Piece::Line { from, direction, .. } => from + direction * s,
            Piece::Arc { centre, n, d, radius, .. } => {
                let phi = s / radius;
                centre + (-n * phi.cos() + d * phi.sin()) * radius
            }
        }
    }
}

/// Positions along lines and arcs at a fixed orientation.
#[derive(Clone, Debug, PartialEq)]
pub struct ToolPath {
    pub rotation: UnitQuaternion<f64>,
    pieces: Vec<Piece>,
    /// Arc length at the start of each piece.
    starts: Vec<f64>,
    length: f64,
}

impl ToolPath {
    /// The path through `points` (consecutive duplicates dropped), corners rounded.
    /// Callers split at corners sharper than [`MAX_BLEND_ANGLE`] first ([`split_sharp`]).
    pub fn through(points: &[Vector3<f64>], corner_radius: f64, rotation: UnitQuaternion<f64>) -> ToolPath {
        let mut p: Vec<Vector3<f64>> = Vec::with_capacity(points.len());
        for &q in points {
            if p.last().is_none_or(|l: &Vector3<f64>| (q - l).norm() > 1e-9) {
                p.push(q);
            }
        }
        let mut pieces = Vec::new();
        if p.len() >= 2 {
            let n = p.len();
            let lengths: Vec<f64> = (0..n - 1).map(|i| (p[i + 1] - p[i]).norm()).collect();
            let dirs: Vec<Vector3<f64>> = (0..n - 1).map(|i| (p[i + 1] - p[i]) / lengths[i]).collect();
            // The tangent length each corner takes from its lines, and its arc.
            let mut cut = vec![0.0; n];
            let mut arcs = vec![None; n];
            for i in 1..n - 1 {
                let (d1, d2) = (dirs[i - 1], dirs[i]);
                let angle = d1.dot(&d2).clamp(-1.0, 1.0).acos();
                if !(1e-6..=MAX_BLEND_ANGLE).contains(&angle) || corner_radius <= 0.0 {
                    continue;
                }
                let half_tan = (angle / 2.0).tan();
                let room = 0.45 * lengths[i - 1].min(lengths[i]);
                let radius = corner_radius.min(room / half_tan);
                let t = radius * half_tan;
                let start = p[i] - d1 * t;
                let normal = (d2 - d1 * d1.dot(&d2)).normalize();
                cut[i] = t;
                arcs[i] = Some(Piece::Arc { centre: start + normal * radius, n: normal, d: d1, radius, angle });
            }
            for i in 0..n - 1 {
                let length = lengths[i] - cut[i] - cut[i + 1];
                if length > 1e-12 {
                    pieces.push(Piece::Line { from: p[i] + dirs[i] * cut[i], direction: dirs[i], length });
                }
                if let Some(arc) = arcs[i + 1] {
                    pieces.push(arc);
                }
            }
        }
        let mut starts = Vec::with_capacity(pieces.len());
        let mut length = 0.0;
        for piece in &pieces {
            starts.push(length);
            length += piece.length();
        }
        let first = p.first().copied().unwrap_or_else(Vector3::zeros);
        if pieces.is_empty() {
            pieces.push(Piece::Line { from: first, direction: Vector3::x(), length: 0.0 });
            starts.push(0.0);
        }
        ToolPath { rotation, pieces, starts, length }
    }

    /// The path's length (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The tool's position `s` metres along the path (clamped to its ends).
    pub fn position(&self, s: f64) -> Vector3<f64> {
        let s = s.clamp(0.0, self.length);
        let k = self.starts.partition_point(|&start| start <= s).saturating_sub(1);
        self.pieces[k].at(s - self.starts[k])
    }

    /// The tool's pose `s` metres along the path.
    pub fn pose(&self, s: f64) -> Isometry3<f64> {
        Isometry3::from_parts(Translation3::from(self.position(s)), self.rotation)
    }
}

/// `points` cut into runs at every corner sharper than [`MAX_BLEND_ANGLE`] (a corner
/// point ends one run and starts the next).
pub fn split_sharp(points: &[Vector3<f64>]) -> Vec<Vec<Vector3<f64>>> {
    let mut runs = vec![Vec::new()];
    for (i, &p) in points.iter().enumerate() {
        let run = runs.last_mut().expect("one run at least");
        run.push(p);
        if i > 0 && i + 1 < points.len() {
            let (d1, d2) = (p - points[i - 1], points[i + 1] - p);
            if d1.norm() > 1e-9 && d2.norm() > 1e-9 {
                let angle = (d1.dot(&d2) / (d1.norm() * d2.norm())).clamp(-1.0, 1.0).acos();
                if angle > MAX_BLEND_ANGLE {
                    runs.push(vec![p]);
                }
            }
        }
    }
    runs
}
