//! What the rest of a plan comes near: the arm along its remaining pushes, and the objects
//! those pushes move. An object that drifted from where the plan expected it matters to
//! the rest of the plan only when it is within their reach (or is the target, or stands
//! in Π): anywhere else the remaining pushes meet the same objects where the plan expected
//! them, so they run as planned whatever that object did. The executor's closed loop and
//! the experiment's decide with these whether a drift asks for a new plan.

use crate::footprint::Vec2;

/// Half the width of the arm around the tool's path at push height (m): the wrist's
/// 12 cm with the forearm's bend (the planner's sweeps keep the same half width from the
/// walls).
pub const ARM_HALF_WIDTH: f64 = 0.07;
/// Clearance kept beyond the arm's and the objects' reach (m).
pub const MARGIN: f64 = 0.01;
/// An object whose expected position changes by more than this in a push is moved by it (m).
pub const MOVED: f64 = 1e-3;
/// The tool's path is checked at points this far apart (m).
const STEP: f64 = 0.005;

/// Whether the drift of a plan's object `index` (0: the target), seen at `seen` and
/// expected at `expected`, matters to the rest of the plan: the target's always; another
/// object's where it stands in Π at either place (`in_region`) or either place is within
/// reach of the remaining pushes (`near_rest`: [`arm_comes_near`] and
/// [`moved_object_comes_near`] over them).
pub fn matters(index: usize, in_region: bool, seen: Vec2, expected: Vec2, near_rest: impl Fn(Vec2) -> bool) -> bool {
    index == 0 || in_region || near_rest(seen) || near_rest(expected)
}

/// Whether the arm, its tool following `waypoints` heading `yaw` with the hand, wrist and
/// forearm trailing straight back behind it (all the way out of the shelf, as it leaves),
/// comes within [`MARGIN`] of a circle of radius `r` at `p`.
pub fn arm_comes_near(waypoints: &[Vec2], yaw: f64, p: Vec2, r: f64) -> bool {
    waypoints.windows(2).any(|w| arm_segment_comes_near(w[0], w[1], yaw, p, r))
}

fn arm_segment_comes_near(a: Vec2, b: Vec2, yaw: f64, p: Vec2, r: f64) -> bool {
    let (sin, cos) = yaw.sin_cos();
    let reach = ARM_HALF_WIDTH + r + MARGIN;
    let length = (b[0] - a[0]).hypot(b[1] - a[1]);
    let samples = (length / STEP).ceil().max(1.0) as usize;
    (0..=samples).any(|s| {
        let t = s as f64 / samples as f64;
        let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
        // Along the heading (ahead of the tool: positive) and across it.
        let (along, across) = (dx * cos + dy * sin, -dx * sin + dy * cos);
        along < reach && across.abs() < reach
    })
}

/// Whether an object of reach `moved_reach`, moved by a push from `from` to `to`, comes
/// within [`MARGIN`] of a circle of radius `r` at `p` on the way; false for one the push
/// does not move.
pub fn moved_object_comes_near(from: Vec2, to: Vec2, moved_reach: f64, p: Vec2, r: f64) -> bool {
    let moved = (to[0] - from[0]).hypot(to[1] - from[1]) > MOVED;
    moved && distance_point_segment(p, from, to) < r + moved_reach + MARGIN
}

/// The distance from `p` to the segment `a`–`b`.
pub fn distance_point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let length2 = dx * dx + dy * dy;
    let t = if length2 > 0.0 { (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2).clamp(0.0, 1.0) } else { 0.0 };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.039;

    #[test]
    fn the_arm_reaches_beside_and_behind_its_tool_not_ahead_or_far_aside() {
        // A sweep at depth 0.85 toward +y, from the lane at y = −0.02.
        let path = [[0.65, -0.02], [0.85, -0.02], [0.85, 0.2]];
        let reach = ARM_HALF_WIDTH + R + MARGIN;
        // Beside the lane, just inside and just outside the reach.
        assert!(arm_comes_near(&path, 0.0, [0.75, -0.02 - reach + 1e-3], R));
        assert!(!arm_comes_near(&path, 0.0, [0.75, -0.02 - reach - 1e-3], R));
        // Behind the sweep, by the shelf's front: the forearm trails there.
        assert!(arm_comes_near(&path, 0.0, [0.70, 0.15], R));
        // Ahead of the sweep's depth.
        assert!(!arm_comes_near(&path, 0.0, [0.85 + reach + 1e-3, 0.1], R));
        // Beyond its end across.
        assert!(!arm_comes_near(&path, 0.0, [0.80, 0.2 + reach + 1e-3], R));
        // Turned a quarter, the same sweep rotated: ahead and aside swap.
        let turned: Vec<Vec2> = path.iter().map(|p| [-p[1], p[0]]).collect();
        let q = std::f64::consts::FRAC_PI_2;
        assert!(arm_comes_near(&turned, q, [-0.15, 0.70], R));
        assert!(!arm_comes_near(&turned, q, [-0.1, 0.85 + reach + 1e-3], R));
    }

    #[test]
    fn a_moved_object_reaches_along_its_way_and_an_unmoved_one_nowhere() {
        let (a, b) = ([0.85, 0.1], [0.85, 0.25]);
        assert!(moved_object_comes_near(a, b, R, [0.85, 0.25 + 2.0 * R + 0.005], R));
        assert!(!moved_object_comes_near(a, b, R, [0.85, 0.25 + 2.0 * R + 0.015], R));
        assert!(moved_object_comes_near(a, b, R, [0.85 + 2.0 * R + 0.005, 0.17], R));
        assert!(!moved_object_comes_near(a, a, R, a, R), "not moved: nowhere");
        assert!((distance_point_segment([0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!((distance_point_segment([3.0, 4.0], [0.0, 0.0], [0.0, 0.0]) - 5.0).abs() < 1e-12);
    }
}
