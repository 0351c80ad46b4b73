//! OOA: one obstacle at a time. The obstacle in Π closest to the gripper is swept out of
//! Π on its own (its rectangle is its centre), toward the nearer edge of Π first and the
//! other if that is infeasible; repeat until Π is clear. No clustering.

use super::{Method, Rollout};
use crate::actions::Action;
use crate::cluster::Rect;
use crate::mcts::PlanError;
use crate::plan::{Plan, Stop};
use crate::sweep::{sweep, Direction, SweepOf};
use world::config::Config;
use world::Scene;

pub fn plan(scene: &Scene, config: &Config, seed: u64) -> Result<Plan, PlanError> {
    let mut r = Rollout::new(scene, config)?;
    if r.clear() {
        return Ok(r.finish(Method::Ooa, seed, Stop::AlreadyClear));
    }
    while !r.clear() && r.actions.len() < config.planner.max_actions {
        if let Some(stop) = r.spent() {
            return Ok(r.finish(Method::Ooa, seed, stop));
        }
        let v = &r.view;
        let k = v.closest_to_tip();
        let point = v.points[k];
        let id = scene.obstacles[v.in_region[k]].id;
        let rect = Rect { min: point, max: point };
        let middle = (v.region.y[0] + v.region.y[1]) / 2.0;
        let order =
            if point[1] >= middle { [Direction::Up, Direction::Down] } else { [Direction::Down, Direction::Up] };
        let mut done = false;
        for direction in order {
            let of = SweepOf { region: &r.view.region, rect, direction, tip: r.tip, target: r.view.target, slant: 0.0 };
            let Some(swept) = sweep(&of, &scene.shelf, config) else { continue };
            let action = Action {
                radius: 0.0,
                direction,
                rectangle: rect,
                cluster: vec![id],
                waypoints: swept.waypoints,
                yaw: swept.yaw,
            };
            let trial = r.try_action(&action)?;
            if trial.feasible() {
                r.commit(action, trial);
                done = true;
                break;
            }
        }
        if !done {
            break;
        }
    }
    Ok(r.finish(Method::Ooa, seed, Stop::Finished))
}
