//! Which objects' drift the rest of a plan depends on.
//!
//! After each push the executor compares where perception sees every object with where the
//! plan expected it. That drift is reported whole. But an object that drifted asks for a
//! new plan only when what is left of the plan depends on it: the target; an object in Π;
//! or one within reach of what the rest of the plan moves — the arm along its remaining
//! pushes (the tool, and the hand, wrist and forearm behind it all the way back out of
//! the shelf) and the objects those pushes move, along the way the plan expects them to
//! go. Anywhere else the rest of the plan meets the same objects where it expected them,
//! so it runs as planned whatever that object did. After the last push only the target
//! and Π are left: a can pushed clear that slid on is no reason to plan again.

use shm_types::{ObjectPose, Plan, PlanAction};
use world::ahead;
use world::footprint::Vec2;

/// The drift after one push: over every object, and over those the rest of the plan
/// depends on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Drift {
    pub all: f64,
    pub ahead: f64,
}

/// The drift after push `k` of `plan`. `seen(id)` is where perception sees an object
/// (None when it does not: no drift is measured for it), `reach(id)` the radius of the
/// circle around its centre that holds its footprint, `in_region(id, p)` whether it
/// stands in Π at `p`. The plan's first expected object is its target.
pub fn after_push(
    plan: &Plan,
    k: usize,
    seen: impl Fn(u32) -> Option<Vec2>,
    reach: impl Fn(u32) -> f64,
    in_region: impl Fn(u32, Vec2) -> bool,
) -> Drift {
    drift_from(plan, expected(&plan.actions[k]), k + 1, seen, reach, in_region)
}

/// The poses `action` expects after it.
fn expected(action: &PlanAction) -> &[ObjectPose] {
    &action.expected[..(action.object_count as usize).min(action.expected.len())]
}

/// The drift before the first push of `plan`: from the objects as the frame the plan was
/// made from saw them (`Plan::start`), as [`after_push`] measures it. A world that changed
/// while the plan was made is drift before anything was pushed.
pub fn before_plan(
    plan: &Plan,
    seen: impl Fn(u32) -> Option<Vec2>,
    reach: impl Fn(u32) -> f64,
    in_region: impl Fn(u32, Vec2) -> bool,
) -> Drift {
    drift_from(plan, start(plan), 0, seen, reach, in_region)
}

/// The objects as the plan's frame saw them.
fn start(plan: &Plan) -> &[ObjectPose] {
    &plan.start[..(plan.start_count as usize).min(plan.start.len())]
}

/// The drift from `expected`, the objects before push `next` of `plan`.
fn drift_from(
    plan: &Plan,
    expected: &[ObjectPose],
    next: usize,
    seen: impl Fn(u32) -> Option<Vec2>,
    reach: impl Fn(u32) -> f64,
    in_region: impl Fn(u32, Vec2) -> bool,
) -> Drift {
    let mut drift = Drift::default();
    for (i, e) in expected.iter().enumerate() {
        let Some(p) = seen(e.id) else { continue };
        let at = [e.x, e.y];
        let d = (p[0] - e.x).hypot(p[1] - e.y);
        drift.all = drift.all.max(d);
        if d <= drift.ahead {
            continue;
        }
        let r = reach(e.id);
        let near_rest = |q: Vec2| near_pushes_from(plan, next, e.id, q, r, &reach);
        if ahead::matters(i, in_region(e.id, p) || in_region(e.id, at), p, at, near_rest) {
            drift.ahead = d;
        }
    }
    drift
}

/// Whether an object `id` of reach `r` at `p` is within reach of what the pushes from
/// push `first` on move: the arm along them, or another object they move
/// ([`world::ahead`]). Before push 0 the objects stand where the plan's frame saw them.
pub fn near_pushes_from(plan: &Plan, first: usize, id: u32, p: Vec2, r: f64, reach: impl Fn(u32) -> f64) -> bool {
    let count = (plan.count as usize).min(plan.actions.len());
    (first..count).any(|j| {
        let action = &plan.actions[j];
        let n = (action.waypoint_count as usize).min(action.waypoints.len());
        let before = if j == 0 { start(plan) } else { expected(&plan.actions[j - 1]) };
        ahead::arm_comes_near(&action.waypoints[..n], action.yaw, p, r)
            || expected(action).iter().filter(|b| b.id != id).any(|b| {
                before
                    .iter()
                    .find(|a| a.id == b.id)
                    .is_some_and(|a| ahead::moved_object_comes_near([a.x, a.y], [b.x, b.y], reach(a.id), p, r))
            })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(id: u32, p: Vec2) -> ObjectPose {
        ObjectPose { id, _reserved: 0, x: p[0], y: p[1], yaw: 0.0 }
    }

    /// A plan of pushes, each a tool path (heading +x) and the poses expected after it.
    fn plan(pushes: &[(&[Vec2], &[Vec2])]) -> Plan {
        let mut plan = Plan::empty(1, 1);
        plan.count = pushes.len() as u32;
        plan.success = 1;
        for (a, (path, objects)) in plan.actions.iter_mut().zip(pushes) {
            *a = PlanAction { waypoint_count: path.len() as u32, object_count: objects.len() as u32, ..*a };
            for (w, p) in a.waypoints.iter_mut().zip(path.iter()) {
                *w = *p;
            }
            for (i, (e, p)) in a.expected.iter_mut().zip(objects.iter()).enumerate() {
                *e = pose(i as u32, *p);
            }
        }
        plan
    }

    const R: f64 = 0.039;

    /// Target at (1.1, 0), obstacle 1 pushed from y = 0 to −0.2 by push 0, obstacle 2
    /// swept from y = 0.1 to 0.25 by push 1, obstacle 3 far in the corner.
    fn two_pushes() -> Plan {
        let first: &[Vec2] = &[[0.65, 0.1], [0.95, 0.1], [0.95, -0.15]];
        let second: &[Vec2] = &[[0.65, -0.02], [0.85, -0.02], [0.85, 0.2]];
        let after_first: &[Vec2] = &[[1.1, 0.0], [0.95, -0.2], [0.85, 0.1], [1.15, -0.5]];
        let after_second: &[Vec2] = &[[1.1, 0.0], [0.95, -0.2], [0.85, 0.25], [1.15, -0.5]];
        plan(&[(first, after_first), (second, after_second)])
    }

    fn drift_with(plan: &Plan, k: usize, moved: u32, offset: Vec2) -> Drift {
        let expected = plan.actions[k].expected;
        let seen = |id: u32| {
            let e = expected[id as usize];
            Some(if id == moved { [e.x + offset[0], e.y + offset[1]] } else { [e.x, e.y] })
        };
        after_push(plan, k, seen, |_| R, |_, p| p[1].abs() < 0.095 && p[0] > 0.68 && p[0] < 1.06)
    }

    /// `two_pushes` with the frame it was made from: every object where push 0 finds it.
    fn two_pushes_from_their_frame() -> Plan {
        let mut plan = two_pushes();
        let start: &[Vec2] = &[[1.1, 0.0], [0.95, 0.0], [0.85, 0.1], [1.15, -0.5]];
        plan.start_count = start.len() as u32;
        for (i, (e, p)) in plan.start.iter_mut().zip(start).enumerate() {
            *e = pose(i as u32, *p);
        }
        plan
    }

    #[test]
    fn before_the_first_push_drift_is_measured_from_the_plans_frame() {
        let plan = two_pushes_from_their_frame();
        let drift = |moved: u32, offset: Vec2| {
            let seen = |id: u32| {
                let e = plan.start[id as usize];
                Some(if id == moved { [e.x + offset[0], e.y + offset[1]] } else { [e.x, e.y] })
            };
            before_plan(&plan, seen, |_| R, |_, p| p[1].abs() < 0.095 && p[0] > 0.68 && p[0] < 1.06)
        };
        assert_eq!(drift(9, [0.0, 0.0]), Drift::default(), "the world as the plan saw it");
        // Obstacle 1, which push 0 sweeps, moved 3 cm while the plan was made.
        assert!((drift(1, [0.03, 0.0]).ahead - 0.03).abs() < 1e-12);
        // The far corner can is nothing to the plan, before it as after its first push.
        let d = drift(3, [0.03, 0.0]);
        assert!((d.all - 0.03).abs() < 1e-12 && d.ahead == 0.0, "{d:?}");
        // A plan without its frame's poses (an older planner) measures nothing.
        let mut blind = plan;
        blind.start_count = 0;
        assert_eq!(before_plan(&blind, |_| Some([0.0, 0.0]), |_| R, |_, _| true), Drift::default());
    }

    #[test]
    fn a_can_pushed_clear_that_slid_on_asks_for_no_new_plan() {
        let plan = two_pushes();
        // Obstacle 1 slid 3 cm further out along −y after push 0: the second push runs
        // at x ≤ 0.85 + reach and toward +y, nowhere near it.
        let d = drift_with(&plan, 0, 1, [0.0, -0.03]);
        assert!((d.all - 0.03).abs() < 1e-12, "{d:?}");
        assert_eq!(d.ahead, 0.0, "{d:?}");
        // The far corner can is nothing to the rest of the plan either.
        assert_eq!(drift_with(&plan, 0, 3, [0.03, 0.0]).ahead, 0.0);
    }

    #[test]
    fn drift_the_rest_of_the_plan_meets_asks_for_one() {
        let plan = two_pushes();
        // Obstacle 2, which push 1 sweeps, is off by 3 cm.
        assert!((drift_with(&plan, 0, 2, [0.03, 0.0]).ahead - 0.03).abs() < 1e-12);
        // Obstacle 1 slid back toward the lane of push 1 (y = −0.02): its forearm trails
        // out of the shelf along it.
        assert!(drift_with(&plan, 0, 1, [-0.2, 0.08]).ahead > 0.0);
        // The target always matters, even after the last push.
        assert!((drift_with(&plan, 1, 0, [0.0, 0.025]).ahead - 0.025).abs() < 1e-12);
        // A can that slid into Π after the last push matters; one that slid away does not.
        assert!(drift_with(&plan, 1, 2, [0.0, -0.2]).ahead > 0.0);
        assert_eq!(drift_with(&plan, 1, 2, [0.0, 0.05]).ahead, 0.0);
    }

    #[test]
    fn an_object_near_where_a_later_push_moves_another_matters() {
        let plan = two_pushes();
        // Obstacle 3 drifted to just beyond where push 1 takes obstacle 2 (0.85, 0.25),
        // clear of the arm's band, which ends at y = 0.2.
        let at = [0.85, 0.25 + 2.0 * R + 0.005];
        assert!(!ahead::arm_comes_near(&[[0.85, -0.02], [0.85, 0.2]], 0.0, at, R));
        let d = drift_with(&plan, 0, 3, [at[0] - 1.15, at[1] + 0.5]);
        assert!(d.ahead > 0.0, "{d:?}");
        // A little further along it is clear of both.
        assert_eq!(drift_with(&plan, 0, 3, [at[0] - 1.15, at[1] + 0.5 + 0.02]).ahead, 0.0);
    }
}
