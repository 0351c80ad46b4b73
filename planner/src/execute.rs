//! Executing a plan where the world is not as planned: the objects displaced by noise (the
//! paper's real-world test moved every object about 3 cm), optionally the pusher's path
//! too, the plan's pushes run open-loop in a separate physics world.

use crate::actions;
use crate::mcts::PlanError;
use crate::plan::PlannedAction;
use serde::Serialize;
use world::config::Config;
use world::physics::Infeasibility;
use world::rng::Rng;
use world::scene::{reconcile, validate};
use world::Scene;

/// How the objects' displacements are drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Distribution {
    /// Exactly the magnitude, in a uniformly random direction (the paper's test).
    #[default]
    Ring,
    /// Uniform in the disk of that radius.
    Disk,
    /// Normal, with the magnitude as the standard deviation per axis.
    Gaussian,
}

impl Distribution {
    pub fn parse(name: &str) -> Option<Distribution> {
        match name {
            "ring" => Some(Distribution::Ring),
            "disk" => Some(Distribution::Disk),
            "gaussian" => Some(Distribution::Gaussian),
            _ => None,
        }
    }
}

/// The uncertainty a plan is executed under.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Noise {
    /// Object displacement (m).
    pub magnitude: f64,
    pub distribution: Distribution,
    /// Standard deviation of the pusher's waypoints, per axis (m); 0 for none.
    pub path_sigma: f64,
}

impl Default for Noise {
    fn default() -> Self {
        Noise { magnitude: 0.03, distribution: Distribution::Ring, path_sigma: 0.0 }
    }
}

/// One open-loop execution.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Execution {
    /// Π clear at the end and every push feasible.
    pub success: bool,
    /// The first infeasible push's reason.
    pub infeasibility: Option<Infeasibility>,
    /// Obstacles still in Π at the end.
    pub left_in_region: usize,
}

/// A standard normal draw (Box–Muller).
fn gaussian(rng: &mut Rng) -> f64 {
    let u = 1.0 - rng.unit(); // (0, 1]
    let v = rng.unit();
    (-2.0 * libm::log(u)).sqrt() * libm::cos(2.0 * std::f64::consts::PI * v)
}

fn offset(noise: &Noise, rng: &mut Rng) -> [f64; 2] {
    match noise.distribution {
        Distribution::Ring | Distribution::Disk => {
            let angle = rng.range(0.0, 2.0 * std::f64::consts::PI);
            let r = if noise.distribution == Distribution::Ring {
                noise.magnitude
            } else {
                noise.magnitude * rng.unit().sqrt()
            };
            [r * libm::cos(angle), r * libm::sin(angle)]
        }
        Distribution::Gaussian => [noise.magnitude * gaussian(rng), noise.magnitude * gaussian(rng)],
    }
}

/// The scene with every object displaced by noise, then made consistent again (overlaps
/// separated the least distance, as physics would; see `world::scene::reconcile`). A draw
/// that cannot be made consistent is drawn again; after 20 draws the magnitude halves.
pub fn displace(scene: &Scene, config: &Config, noise: &Noise, seed: u64) -> Scene {
    let mut rng = Rng::new(seed);
    let mut noise = *noise;
    for attempt in 0..100 {
        if attempt > 0 && attempt % 20 == 0 {
            noise.magnitude /= 2.0;
        }
        let mut s = scene.clone();
        s.target.position = add(s.target.position, offset(&noise, &mut rng));
        for o in &mut s.obstacles {
            o.position = add(o.position, offset(&noise, &mut rng));
        }
        if reconcile::separate(&mut s).is_ok() && validate(&s, config, &s.name).is_ok() {
            return s;
        }
    }
    scene.clone()
}

fn add(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] + b[0], a[1] + b[1]]
}

/// Runs the plan's pushes open-loop in `actual`, the world as it really is, with the
/// pusher's waypoints perturbed by `noise.path_sigma` (seeded).
pub fn open_loop(
    actual: &Scene,
    config: &Config,
    plan: &[PlannedAction],
    noise: &Noise,
    seed: u64,
) -> Result<Execution, PlanError> {
    let actual = &*crate::pusher::planning_scene(actual, config);
    let mut world = crate::pusher::SimWorld::new(actual, config)?;
    let mut rng = Rng::new(seed ^ 0x7061_7468);
    let mut poses = actions::scene_poses(actual);
    for (k, a) in plan.iter().enumerate() {
        let mut waypoints = a.action.waypoints.clone();
        if noise.path_sigma > 0.0 {
            for w in &mut waypoints {
                *w = add(*w, [noise.path_sigma * gaussian(&mut rng), noise.path_sigma * gaussian(&mut rng)]);
            }
        }
        let outcome = world
            .push(&waypoints, a.action.yaw, config.pusher.speed)
            .map_err(|source| PlanError::Replay { step: k, source })?;
        poses = actions::outcome_poses(&outcome);
        if !outcome.feasible {
            let left = actions::in_true_region(actual, &poses, config);
            return Ok(Execution { success: false, infeasibility: outcome.infeasibility, left_in_region: left });
        }
    }
    let left = actions::in_true_region(actual, &poses, config);
    Ok(Execution { success: left == 0, infeasibility: None, left_in_region: left })
}
