//! The executor's loop closed around the twin in one process, on the twin's clock: plans
//! from the planner's node logic, perception from the twin's ground truth at 30 Hz.

#![allow(dead_code)]

use executor::{Event, Executor, ExecutorOptions, Mode, Output};
use planner::baselines::Method;
use planner::node::PlannerNode;
use robot::baxter::Side;
use shm_types::{arm, state};
use sim::{Twin, TwinOptions};
use world::scene::{self, LoadOptions};
use world::Config;

pub struct Run {
    pub events: Vec<Event>,
    /// Twin time of each event.
    pub times: Vec<f64>,
    pub outputs: Vec<Output>,
    pub retrieved: bool,
    pub seconds: f64,
}

/// What to do to a run.
#[derive(Clone, Copy, Default)]
pub struct Setup<'a> {
    /// At this twin time, move every object by the offset.
    pub disturb: Option<(f64, [f64; 2])>,
    /// Perception frames withheld in this interval of twin time.
    pub blackout: Option<(f64, f64)>,
    /// Called with true before and false after each call into the executor.
    pub around_executor: Option<fn(bool)>,
    /// The scene (default: the paper's S2).
    pub scene: Option<&'a str>,
}

pub fn run(mode: Mode, rate: f64, disturb: Option<(f64, [f64; 2])>, max_seconds: f64) -> Run {
    run_with(mode, rate, max_seconds, Setup { disturb, ..Setup::default() })
}

pub fn run_with(mode: Mode, rate: f64, max_seconds: f64, setup: Setup) -> Run {
    let disturb = setup.disturb;
    let guard = |on: bool| {
        if let Some(f) = setup.around_executor {
            f(on)
        }
    };
    // One model: the twin steps the planner's physics at the planner's time step, the
    // planner pushes with the arm's body moved as the executor moves it.
    let mut config = Config::default();
    config.pusher.model = world::config::PusherModel::Arm;
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../");
    let path = format!("{root}{}", setup.scene.unwrap_or("scenes/paper/S2.txt"));
    let scene = scene::load(std::path::Path::new(&path), &config, LoadOptions::default()).unwrap().scene;
    let options = ExecutorOptions { mode, rate, ..ExecutorOptions::default() };
    let policy = motion::Policy::baxter(Side::Right, &scene, &config).unwrap();
    let start = policy.ready(scene.pusher.tip[1]).unwrap();
    let chain = policy.chain.clone();
    let mut twin = Twin::new(&scene, &config, chain, arm::RIGHT, start, TwinOptions::default()).unwrap();
    let mut executor = Executor::new(policy, options, arm::RIGHT, &scene, &config).unwrap();
    let mut planner = PlannerNode::new(scene.clone(), config.clone(), Method::Phim, 0);
    let mut events = Vec::new();
    let mut times = Vec::new();
    let mut outputs = Vec::new();
    let mut disturbed = false;
    let mut retrieved = false;
    let mut k = 0u64;
    loop {
        let now = k as f64 / rate;
        if now > max_seconds {
            break;
        }
        let js = twin.joint_state(k);
        guard(true);
        executor.on_joint_state(now, &js).unwrap();
        guard(false);
        let dark = setup.blackout.is_some_and(|(a, b)| now >= a && now < b);
        if k % (rate as u64 / 30).max(1) == 0 && !dark {
            let tags = twin.ground_truth(k);
            guard(true);
            executor.on_tags(now, &tags).unwrap();
            guard(false);
            planner.on_tags(&tags).unwrap();
        }
        if let Some(Ok(plan)) = planner.poll() {
            guard(true);
            let event = executor.on_plan(now, &plan).unwrap();
            guard(false);
            if let Some(e) = event {
                events.push(e);
                times.push(now);
            }
        }
        guard(true);
        let out = executor.cycle(now);
        guard(false);
        if let Some(r) = out.replan {
            planner.on_replan(&r).unwrap();
        }
        if let Some(c) = out.command {
            twin.command(&c).unwrap();
        }
        if let Some(e) = out.event {
            if std::env::var("PHIM_QUIET").is_err() {
                eprintln!("{now:.2}: {e:?}");
            }
            events.push(e);
            times.push(now);
        }
        if let Some((at, offset)) = disturb {
            // After the first plan arrived and the arm started.
            if !disturbed && now >= at {
                twin.disturb(offset);
                disturbed = true;
            }
        }
        // The twin keeps pace with the executor's clock in its own time steps.
        while twin.now() + 1e-9 < now + 1.0 / rate {
            twin.step();
        }
        outputs.push(out);
        retrieved |= twin.holding() && twin.target_lift() > 0.03;
        if matches!(out.status.state, state::DONE | state::FAILED) {
            break;
        }
        k += 1;
    }
    if let Some(e) = &executor.error {
        eprintln!("{path}: executor error: {e}");
    }
    Run { events, times, outputs, retrieved, seconds: k as f64 / rate }
}
