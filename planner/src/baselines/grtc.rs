//! GRTC-H, the heuristic of Papallas et al. (2020): clear Π one obstacle at a time,
//! closest to the gripper first, each with a straight-line push to a goal sampled at random
//! outside Π (beside it, or past its far end) where the obstacle fits without overlapping
//! anything; an infeasible push,
//! or one that leaves the obstacle in Π, is retried with a new goal.
//!
//! A push whose heading is within ±60° of straight into the shelf is made with the stick's
//! tip, the stick turned to the heading: the tip starts 1.5 cm behind the obstacle. A
//! steeper one (sideways, as most are) is made with the finger's side, the stick pointing
//! into the shelf as the arm reaches in from the open front: the finger starts beside the
//! obstacle, 1 cm off it. Either way the push stops where the obstacle's centre reaches the
//! goal, and a start where the stick would overlap an object or a wall is not used.

use super::{Method, Rollout};
use crate::actions::{self, Action};
use crate::cluster::Rect;
use crate::mcts::PlanError;
use crate::plan::{Plan, Stop};
use crate::sweep::Direction;
use world::config::Config;
use world::footprint::Vec2;
use world::rng::Rng;
use world::scene::Object;
use world::Scene;

/// Goals tried per obstacle before the method gives up.
const RETRIES: usize = 10;
/// Samples drawn per goal before a push is tried with the best one found.
const GOAL_SAMPLES: usize = 200;
const MAX_HEADING: f64 = std::f64::consts::FRAC_PI_3;
const GAP: f64 = 0.005;

pub fn plan(scene: &Scene, config: &Config, seed: u64) -> Result<Plan, PlanError> {
    let mut r = Rollout::new(scene, config)?;
    let mut rng = Rng::new(seed ^ 0x6772_7463);
    if r.clear() {
        return Ok(r.finish(Method::GrtcH, seed, Stop::AlreadyClear));
    }
    'obstacles: while !r.clear() && r.actions.len() < config.planner.max_actions {
        let v = &r.view;
        let k = v.closest_to_tip();
        let index = v.in_region[k];
        for _ in 0..RETRIES {
            if let Some(stop) = r.spent() {
                return Ok(r.finish(Method::GrtcH, seed, stop));
            }
            let Some(action) = sample_push(&r, index, &mut rng) else { continue };
            let trial = r.try_action(&action)?;
            let moved_out = !trial.after.in_region.contains(&index);
            if trial.feasible() && moved_out {
                r.commit(action, trial);
                continue 'obstacles;
            }
        }
        break;
    }
    Ok(r.finish(Method::GrtcH, seed, Stop::Finished))
}

/// A straight-line push of obstacle `index` to a random free goal outside Π, or None
/// when no goal or no clear start for the stick was found.
fn sample_push(r: &Rollout, index: usize, rng: &mut Rng) -> Option<Action> {
    let (scene, config, v) = (r.scene, r.config, &r.view);
    let obstacle = &scene.obstacles[index];
    let at = r.poses[index + 1].0;
    let radius = config.objects.radius;
    let [x0, x1] = scene.shelf.interior_x;
    let [y0, y1] = scene.shelf.interior_y;
    for _ in 0..GOAL_SAMPLES {
        // A goal outside Π: beside it on either side, a little ahead of or behind the
        // obstacle, or past Π's far end (deeper into the shelf, beside the target).
        let local = v.region.to_local(at);
        let beyond = radius + GAP + rng.range(0.0, 0.15);
        let goal = v.region.to_world(match rng.below(3) {
            0 => [local[0] + rng.range(-0.05, 0.15), v.region.y[1] + beyond],
            1 => [local[0] + rng.range(-0.05, 0.15), v.region.y[0] - beyond],
            _ => [v.region.x[1] + beyond, local[1] + rng.range(-0.05, 0.05)],
        });
        let d = [goal[0] - at[0], goal[1] - at[1]];
        let length = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let heading = libm::atan2(d[1], d[0]);
        if length < 0.01 {
            continue;
        }
        let there = Object { position: goal, ..obstacle.clone() }.footprint();
        let (lo, hi) = there.aabb();
        if lo[0] < x0 || hi[0] > x1 || lo[1] < y0 || hi[1] > y1 {
            continue;
        }
        let free =
            scene.objects().zip(&r.poses).enumerate().filter(|&(i, _)| i != index + 1).all(|(_, (o, &(p, yaw)))| {
                Object { position: p, yaw, ..o.clone() }.footprint().distance(&there) >= GAP
            });
        if !free {
            continue;
        }
        let u = [d[0] / length, d[1] / length];
        let (yaw, behind) = if heading.abs() <= MAX_HEADING {
            (heading, radius + 0.015)
        } else {
            (0.0, radius + config.pusher.finger_width / 2.0 + 0.01)
        };
        let mut start: Vec2 = [at[0] - u[0] * behind, at[1] - u[1] * behind];
        let mut end: Vec2 = [goal[0] - u[0] * (behind - 0.01), goal[1] - u[1] * (behind - 0.01)];
        if yaw == 0.0 {
            // The finger's middle beside the obstacle's centre.
            let half_finger = (config.pusher.tip_offset - config.pusher.middle_extent[1]) / 2.0;
            start[0] += half_finger;
            end[0] += half_finger;
        }
        if !actions::stick_clear(scene, &r.poses, start, yaw, 0.002, config) {
            continue;
        }
        return Some(Action {
            radius: 0.0,
            direction: Direction::Line,
            rectangle: {
                let q = v.region.to_local(at);
                Rect { min: q, max: q }
            },
            cluster: vec![obstacle.id],
            waypoints: vec![start, end],
            yaw,
        });
    }
    None
}
