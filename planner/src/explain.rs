//! Why a scene is not planned: the first pushes the search would try, each simulated from
//! the scene as it is, with what it did — the obstacles it left in Π, or why it was
//! infeasible (a wall moved, a can dropped or toppled, the arm out of reach). What a user
//! reads when `phim plan` finds no plan.

use crate::actions::{self, Action};
use crate::mcts::PlanError;
use crate::pusher::{planning_scene, SimWorld};
use world::config::Config;
use world::Scene;

/// One first push and what it did.
#[derive(Clone, Debug, PartialEq)]
pub struct FirstPush {
    pub action: Action,
    /// Why the push is infeasible; None when it is feasible.
    pub infeasible: Option<String>,
    /// Obstacles in Π after it (when feasible).
    pub in_region: usize,
}

/// The root's actions — R(X) × {up, down} and the closest obstacle's own sweeps — each
/// simulated from the scene's start in the planning world (the arm's or the stick's).
pub fn first_pushes(scene: &Scene, config: &Config) -> Result<Vec<FirstPush>, PlanError> {
    let scene = planning_scene(scene, config).into_owned();
    let mut world = SimWorld::new(&scene, config)?;
    let start = world.snapshot();
    let tip = scene.pusher.tip;
    let view = actions::view(&scene, &actions::scene_poses(&scene), tip, config);
    let mut candidates = view.actions(&scene, tip, config);
    candidates.extend(view.fallback_actions(&candidates, &scene, tip, config));
    let mut out = Vec::with_capacity(candidates.len());
    for action in candidates {
        // Each is the plan's first action.
        let (outcome, _) = world
            .try_action(&start, &action, config.pusher.speed)
            .map_err(|source| PlanError::Search { step: 0, source })?;
        let in_region = if outcome.feasible {
            actions::view(&scene, &actions::outcome_poses(&outcome), tip, config).in_region.len()
        } else {
            0
        };
        let infeasible = (!outcome.feasible)
            .then(|| outcome.infeasibility.map_or_else(|| "infeasible".to_string(), |why| why.to_string()));
        out.push(FirstPush { action, infeasible, in_region });
    }
    Ok(out)
}
