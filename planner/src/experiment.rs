//! The paper's experiment as a function: every scene × method planned on what perception
//! reports, then executed in `trials` noisy worlds, open loop (the paper's) or closed loop
//! (replanning on what it observes, [`crate::closed_loop`]). With the noise in the world
//! one plan on the nominal scene serves every trial; with the noise on the tags each trial
//! plans on its own. Parallel over scenes, and deterministic whatever the number of jobs:
//! seeds depend only on the experiment's seed, the scene's index and the trial, and rows
//! come back in (scene, method, execution, trial) order. Every method meets the same
//! worlds.

use crate::baselines::{self, Method};
use crate::closed_loop::{self, Loop, Observation, Perception, Replanning};
use crate::execute::{self, Draw, Execution, Noise, NoiseModel};
use crate::mcts::PlanError;
use serde::Serialize;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use world::config::Config;
use world::Scene;

/// How a plan is executed in a trial's world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// The whole plan as planned (the paper's experiment).
    OpenLoop,
    /// Observing before the first push and after each, replanning on drift or a blocked Π.
    ClosedLoop,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::OpenLoop => "open-loop",
            Mode::ClosedLoop => "closed-loop",
        }
    }
}

pub struct Spec {
    pub scenes: Vec<Scene>,
    pub methods: Vec<Method>,
    pub trials: usize,
    pub noise: Noise,
    /// Each plan is executed in every trial once per mode, in this order.
    pub modes: Vec<Mode>,
    pub replanning: Replanning,
    /// What closed loop's perception gets wrong.
    pub observation: Observation,
    pub seed: u64,
    pub jobs: usize,
    pub config: Config,
}

/// One trial of one method on one scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    pub scene: String,
    pub method: String,
    /// `open-loop` or `closed-loop`.
    pub execution: String,
    pub trial: usize,
    pub plan_seed: u64,
    pub trial_seed: u64,
    pub planning_time_s: f64,
    /// Actions of the plan (0 when planning failed).
    pub actions: usize,
    pub planning_success: bool,
    pub execution_success: bool,
    /// Plans made after the first (closed loop; 0 open loop).
    pub replans: usize,
    /// Pushes executed, every plan's.
    pub pushes: usize,
    /// Why the execution failed, in words: the first infeasibility, obstacles left in Π,
    /// or no plan; empty on success.
    pub failure: String,
    /// The same as a name: an infeasibility's kind, `left_in_region` or `no_plan`.
    pub failure_kind: String,
}

/// A scene the experiment could not run.
#[derive(Debug, thiserror::Error)]
#[error("{scene}, {method}: {source}")]
pub struct ExperimentError {
    pub scene: String,
    pub method: String,
    pub source: Box<PlanError>,
}

type SceneRows = Result<Vec<Row>, ExperimentError>;

/// SplitMix64's finaliser over the inputs: independent seeds from small integers.
pub fn mix(parts: &[u64]) -> u64 {
    parts.iter().fold(0x243F_6A88_85A3_08D3u64, |h, &p| {
        let mut z = (h ^ p).wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    })
}

/// Why an execution failed, in words and as a name (empty on success).
fn failure_of(e: &Execution) -> (String, String) {
    match (&e.infeasibility, &e.gave_up, e.left_in_region) {
        (Some(i), _, _) => (i.to_string(), i.kind().to_string()),
        (None, Some(g), _) => {
            let kind = match g {
                execute::GaveUp::Replans(_) => "replans_exhausted",
                execute::GaveUp::NoPlan(_) => "no_replan",
                execute::GaveUp::Unobservable(_) => "unobservable",
            };
            (g.to_string(), kind.to_string())
        }
        (None, None, 0) => (String::new(), String::new()),
        (None, None, n) => (format!("{n} obstacle(s) left in the path region"), "left_in_region".to_string()),
    }
}

/// Runs one scene's methods and trials.
fn run_scene(spec: &Spec, index: usize, config: &Config, progress: &(dyn Fn() + Sync)) -> SceneRows {
    let scene = &spec.scenes[index];
    let plan_seed = mix(&[spec.seed, index as u64]);
    // The trials' worlds, shared by every method.
    let draws: Vec<(u64, Draw)> = (0..spec.trials)
        .map(|trial| {
            let seed = mix(&[spec.seed, index as u64, trial as u64 + 1]);
            (seed, execute::draw(scene, config, &spec.noise, seed))
        })
        .collect();
    let mut rows = Vec::new();
    for &method in &spec.methods {
        let fail = |source| ExperimentError {
            scene: scene.name.clone(),
            method: method.name().into(),
            source: Box::new(source),
        };
        let shared = match spec.noise.model {
            NoiseModel::Displaced => Some(baselines::plan(method, scene, config, plan_seed).map_err(fail)?),
            NoiseModel::TagOffset => None,
        };
        let mut per_trial = Vec::with_capacity(draws.len());
        for (_, draw) in &draws {
            per_trial.push(match &shared {
                Some(plan) => plan.clone(),
                None => baselines::plan(method, &draw.perceived, config, plan_seed).map_err(fail)?,
            });
        }
        for &mode in &spec.modes {
            for (trial, ((trial_seed, draw), plan)) in draws.iter().zip(&per_trial).enumerate() {
                let execution = if !plan.success {
                    None
                } else if mode == Mode::OpenLoop {
                    Some(
                        execute::open_loop(&draw.actual, config, &plan.actions, &spec.noise, *trial_seed)
                            .map_err(fail)?,
                    )
                } else {
                    let perception = Perception::of(draw, spec.observation, &spec.noise, *trial_seed);
                    let l = Loop { method, rules: spec.replanning, perception, noise: spec.noise };
                    Some(closed_loop::closed_loop(draw, config, &plan.actions, &l, *trial_seed).map_err(fail)?)
                };
                let (failure, failure_kind) = match &execution {
                    Some(e) => failure_of(e),
                    None => (format!("no plan ({:?})", plan.stop), "no_plan".to_string()),
                };
                rows.push(Row {
                    scene: scene.name.clone(),
                    method: method.name().into(),
                    execution: mode.name().into(),
                    trial,
                    plan_seed,
                    trial_seed: *trial_seed,
                    planning_time_s: plan.planning_time_s,
                    actions: plan.actions.len(),
                    planning_success: plan.success,
                    execution_success: execution.as_ref().is_some_and(|e| e.success),
                    replans: execution.as_ref().map_or(0, |e| e.replans),
                    pushes: execution.as_ref().map_or(0, |e| e.pushes),
                    failure,
                    failure_kind,
                });
            }
        }
        progress();
    }
    Ok(rows)
}

/// Runs the experiment on `spec.jobs` threads; `progress` is called once per scene ×
/// method finished.
pub fn run(spec: &Spec, progress: &(dyn Fn() + Sync)) -> SceneRows {
    let jobs = spec.jobs.clamp(1, spec.scenes.len().max(1));
    let mut config = spec.config.clone();
    // Jobs already use the cores; each plan then runs on one.
    if jobs > 1 {
        config.planner.threads = 1;
    }
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, SceneRows)>> = Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        for _ in 0..jobs {
            scope.spawn(|| loop {
                let index = next.fetch_add(1, Ordering::Relaxed);
                if index >= spec.scenes.len() {
                    break;
                }
                let rows = run_scene(spec, index, &config, progress);
                let failed = rows.is_err();
                results.lock().unwrap_or_else(|e| e.into_inner()).push((index, rows));
                if failed {
                    next.store(spec.scenes.len(), Ordering::Relaxed);
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    results.sort_by_key(|(index, _)| *index);
    let mut rows = Vec::new();
    for (_, r) in results {
        rows.extend(r?);
    }
    Ok(rows)
}
