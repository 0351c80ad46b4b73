//! PHIA: the greedy persistence planner. At each step, the smallest radius of R_ν,h, the
//! cluster closest to the gripper, and one sweep: both directions are simulated and the
//! one that leaves fewer obstacles in Π is kept (the original always swept +y by a type
//! mistake). Fails when neither direction is feasible, or after `max_actions` sweeps.

use super::{Method, Rollout};
use crate::mcts::PlanError;
use crate::plan::{Plan, Stop};
use world::config::Config;
use world::Scene;

pub fn plan(scene: &Scene, config: &Config, seed: u64) -> Result<Plan, PlanError> {
    let mut r = Rollout::new(scene, config)?;
    if r.clear() {
        return Ok(r.finish(Method::Phia, seed, Stop::AlreadyClear));
    }
    while !r.clear() && r.actions.len() < config.planner.max_actions {
        if let Some(stop) = r.spent() {
            return Ok(r.finish(Method::Phia, seed, stop));
        }
        let smallest = r.view.smallest_radius();
        let candidates: Vec<_> =
            r.view.actions(scene, r.tip, config).into_iter().filter(|a| a.radius == smallest).collect();
        let mut best = None;
        for action in candidates {
            let trial = r.try_action(&action)?;
            if !trial.feasible() {
                continue;
            }
            let left = trial.after.in_region.len();
            if best.as_ref().is_none_or(|(_, b): &(_, super::Trial)| left < b.after.in_region.len()) {
                best = Some((action, trial));
            }
        }
        match best {
            Some((action, trial)) => r.commit(action, trial),
            None => break,
        }
    }
    Ok(r.finish(Method::Phia, seed, Stop::Finished))
}
