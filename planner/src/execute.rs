//! Executing a plan where the world is not as planned: the objects displaced by noise (the
//! paper's real-world test moved every object about 3 cm), optionally the pusher's path
//! too, the plan's pushes run open-loop in a separate physics world.

use crate::actions::{self, Poses};
use crate::mcts::PlanError;
use crate::plan::PlannedAction;
use crate::pusher::SimWorld;
use serde::Serialize;
use std::borrow::Cow;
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

/// Which of the two scenes a trial's noise moves: the world, or what perception reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoiseModel {
    /// The planner is given the scene as it is; the world's objects lie displaced from it
    /// (every object, the target too). One plan serves every trial.
    #[default]
    Displaced,
    /// The paper's case: the world is the scene, and the planner is given tag positions
    /// offset from it, a tag stuck off its object's centre. Every trial plans on its own
    /// offsets.
    TagOffset,
}

/// The uncertainty a plan is executed under.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Noise {
    /// Object displacement (m).
    pub magnitude: f64,
    pub distribution: Distribution,
    /// Standard deviation of the pusher's waypoints, per axis (m); 0 for none.
    pub path_sigma: f64,
    pub model: NoiseModel,
}

impl Default for Noise {
    fn default() -> Self {
        Noise { magnitude: 0.03, distribution: Distribution::Ring, path_sigma: 0.0, model: NoiseModel::Displaced }
    }
}

/// One trial's two scenes: what the planner is given, and where the objects really are.
#[derive(Clone, Debug, PartialEq)]
pub struct Draw {
    pub perceived: Scene,
    pub actual: Scene,
}

/// The trial of seed `seed`: the noise applied to the world or to perception, as the
/// noise model says.
pub fn draw(scene: &Scene, config: &Config, noise: &Noise, seed: u64) -> Draw {
    let moved = displace(scene, config, noise, seed);
    match noise.model {
        NoiseModel::Displaced => Draw { perceived: scene.clone(), actual: moved },
        NoiseModel::TagOffset => Draw { perceived: moved, actual: scene.clone() },
    }
}

/// One execution of a plan (with its replans, closed loop).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Execution {
    /// Π clear at the end and every push feasible.
    pub success: bool,
    /// The first infeasible push's reason.
    pub infeasibility: Option<Infeasibility>,
    /// Obstacles still in Π at the end.
    pub left_in_region: usize,
    /// Pushes executed, every plan's.
    pub pushes: usize,
    /// Plans made after the first one (closed loop only).
    pub replans: usize,
    /// Why closed loop stopped before a plan of it said Π was clear.
    pub gave_up: Option<GaveUp>,
}

/// Why a closed-loop execution stopped early.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
#[serde(rename_all = "snake_case")]
pub enum GaveUp {
    #[error("still drifting or blocked after {0} replans")]
    Replans(usize),
    #[error("replan {0} found no plan")]
    NoPlan(usize),
    #[error("the world as observed could not be planned on: {0}")]
    Unobservable(String),
}

/// A standard normal draw (Box–Muller).
fn gaussian(rng: &mut Rng) -> f64 {
    let u = 1.0 - rng.unit(); // (0, 1]
    let v = rng.unit();
    (-2.0 * libm::log(u)).sqrt() * libm::cos(2.0 * std::f64::consts::PI * v)
}

/// One object's displacement drawn from `noise`.
pub(crate) fn offset(noise: &Noise, rng: &mut Rng) -> [f64; 2] {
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

/// A trial's world, the plan's pushes run in it one by one with the pusher's waypoints
/// perturbed by `noise.path_sigma` (seeded): the part open and closed loop share.
pub(crate) struct Executing<'a> {
    /// The world as it really is, as a planning scene (the arm waits outside the shelf).
    pub actual: Cow<'a, Scene>,
    world: SimWorld,
    rng: Rng,
    path_sigma: f64,
    /// The objects' true poses now, the target first.
    pub poses: Poses,
    pub pushes: usize,
}

impl<'a> Executing<'a> {
    pub fn new(actual: &'a Scene, config: &Config, noise: &Noise, seed: u64) -> Result<Executing<'a>, PlanError> {
        let actual = crate::pusher::planning_scene(actual, config);
        let world = SimWorld::new(&actual, config)?;
        let poses = actions::scene_poses(&actual);
        Ok(Executing {
            actual,
            world,
            rng: Rng::new(seed ^ 0x7061_7468),
            path_sigma: noise.path_sigma,
            poses,
            pushes: 0,
        })
    }

    /// Runs one push; the trial's end when it was infeasible.
    pub fn push(&mut self, a: &PlannedAction, config: &Config) -> Result<Option<Execution>, PlanError> {
        let mut waypoints = a.action.waypoints.clone();
        if self.path_sigma > 0.0 {
            for w in &mut waypoints {
                let rng = &mut self.rng;
                *w = add(*w, [self.path_sigma * gaussian(rng), self.path_sigma * gaussian(rng)]);
            }
        }
        let outcome = self
            .world
            .push(&waypoints, a.action.yaw, config.pusher.speed)
            .map_err(|source| PlanError::Replay { step: self.pushes, source })?;
        self.pushes += 1;
        self.poses = actions::outcome_poses(&outcome);
        let infeasible = |e: Execution| Execution { success: false, infeasibility: outcome.infeasibility, ..e };
        Ok((!outcome.feasible).then(|| infeasible(self.end(config, 0, None))))
    }

    /// The trial's result as it stands: success when Π around the target where it really
    /// is holds no obstacle, no push was infeasible and the loop did not give up.
    pub fn end(&self, config: &Config, replans: usize, gave_up: Option<GaveUp>) -> Execution {
        let left = actions::in_true_region(&self.actual, &self.poses, config);
        Execution {
            success: left == 0 && gave_up.is_none(),
            infeasibility: None,
            left_in_region: left,
            pushes: self.pushes,
            replans,
            gave_up,
        }
    }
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
    let mut run = Executing::new(actual, config, noise, seed)?;
    for a in plan {
        if let Some(failed) = run.push(a, config)? {
            return Ok(failed);
        }
    }
    Ok(run.end(config, 0, None))
}
