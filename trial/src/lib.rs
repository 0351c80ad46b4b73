//! A trial: the executor's loop closed around the twin in one process, on the twin's
//! clock. Plans come from the planner node's logic, perception from the twin's ground
//! truth at 30 Hz; the twin steps its physics at the planner's time step, so that what the
//! planner simulated and what the twin does are the same model. With the motion worker
//! inline (the default here) a scene, a config and a seed give the same run, cycle for
//! cycle, on any machine.
//!
//! With `noise`, the twin's world is the scene with every object moved that far in a
//! seeded random direction (the paper's 3 cm test), while the first plan is made on the
//! scene as given: open loop executes it as planned, closed loop sees the truth after
//! each action.

mod contacts;

pub use contacts::ContactEpisode;
use contacts::ContactLog;
use executor::{Event, Executor, ExecutorOptions, Mode, Output, ReplanReason};
use perception_bridge::tags_of;
use planner::baselines::Method;
use planner::execute::Noise;
use planner_node::PlannerNode;
use robot::baxter::Side;
use serde::Serialize;
use shm_types::{arm, state};
use sim::{Twin, TwinOptions};
use world::{Config, Scene};

/// What to run and what to do to the run.
#[derive(Clone, Copy, Debug)]
pub struct Setup {
    pub mode: Mode,
    /// The executor's rate (cycles per second); None for the physics rate, at which each
    /// command lands on a twin step and the twin moves the arm exactly as the planner's
    /// world did (at another rate the twin carries each command to its steps by the
    /// command's velocity: close, not exact, and on a 0.05-friction table close grows).
    pub rate: Option<f64>,
    /// The executor's `drift_anywhere`: replan on any object's drift.
    pub drift_anywhere: bool,
    /// Twin seconds before the run is given up.
    pub max_seconds: f64,
    pub method: Method,
    /// The planner's seed, and the noise's.
    pub seed: u64,
    /// Object displacement of the twin's world against the planned scene (m); 0 for none.
    pub noise: f64,
    /// At this twin time, move every object by the offset.
    pub disturb: Option<(f64, [f64; 2])>,
    /// Perception frames withheld in this interval of twin time.
    pub blackout: Option<(f64, f64)>,
    /// Called with true before and false after each call into the executor.
    pub around_executor: Option<fn(bool)>,
    /// Prepare motions inline (deterministic) or on the executor's worker thread.
    pub inline_worker: bool,
    /// Log which part of the arm touched which object, when ([`Run::contacts`]).
    pub contacts: bool,
}

impl Default for Setup {
    fn default() -> Self {
        Setup {
            mode: Mode::ClosedLoop,
            rate: None,
            drift_anywhere: false,
            max_seconds: 240.0,
            method: Method::Phim,
            seed: 0,
            noise: 0.0,
            disturb: None,
            blackout: None,
            around_executor: None,
            inline_worker: true,
            contacts: false,
        }
    }
}

/// What happened.
#[derive(Clone, Debug)]
pub struct Run {
    pub events: Vec<Event>,
    /// Twin time of each event.
    pub times: Vec<f64>,
    pub outputs: Vec<Output>,
    /// The twin's target in the hand and lifted more than 3 cm.
    pub retrieved: bool,
    pub seconds: f64,
    /// Why the executor failed, when it did.
    pub error: Option<String>,
    /// With [`Setup::contacts`]: the arm's contacts with the objects, in the order they began.
    pub contacts: Vec<ContactEpisode>,
}

/// One run's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    pub retrieved: bool,
    /// Plans taken, and replans asked for (drift or a blocked path).
    pub plans: usize,
    pub replans: u32,
    /// Why each replan was asked for, in order: `drift`, `path-not-clear`, or
    /// `world-changed` (before a plan's first push).
    pub replan_reasons: Vec<&'static str>,
    /// Per action executed: the largest distance of an object from where the plan
    /// expected it, once the objects settled (m).
    pub drift: Vec<f64>,
    /// Twin time (s).
    pub seconds: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// With `--contacts`: which part of the arm touched which object, when.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub contacts: Vec<ContactEpisode>,
}

impl Run {
    pub fn summary(&self) -> Summary {
        let plans = self.events.iter().filter(|e| matches!(e, Event::PlanAccepted { .. })).count();
        let replan_reasons: Vec<&'static str> = self
            .events
            .iter()
            .filter_map(|e| match *e {
                Event::ReplanRequested { reason, .. } if reason.is_replan() => Some(reason.name()),
                _ => None,
            })
            .collect();
        // An action ends in one of these: done, or a replan asked for after it (for its
        // drift or for Π still blocked at the plan's end), each with the action's drift.
        let drift = self
            .events
            .iter()
            .filter_map(|e| match *e {
                Event::ActionDone { drift, .. } => Some(drift),
                Event::ReplanRequested { drift, reason: ReplanReason::Drift | ReplanReason::PathNotClear, .. } => {
                    Some(drift)
                }
                _ => None,
            })
            .collect();
        Summary {
            retrieved: self.retrieved,
            plans,
            replans: replan_reasons.len() as u32,
            replan_reasons,
            drift,
            seconds: self.seconds,
            error: self.error.clone(),
            contacts: self.contacts.clone(),
        }
    }
}

/// What a run shows as it goes, for a viewer: each message between the twin, the
/// planner and the executor, at the twin's time.
#[derive(Clone, Copy, Debug)]
pub enum Seen<'a> {
    /// The twin's arm, as the executor is told it.
    Joints(&'a shm_types::JointState),
    /// The twin's objects, as perception (here the truth) gives them.
    Objects(&'a shm_types::TagPoses),
    Plan(&'a shm_types::Plan),
    Command(&'a shm_types::JointCommand),
    Status(&'a shm_types::ExecutorStatus),
}

/// Runs the executor around the twin of `scene`. `config` is used as given (the pipeline
/// plans with `pusher.model = "arm"`); its physics time step is the twin's.
pub fn run(scene: &Scene, config: &Config, setup: &Setup) -> Result<Run, String> {
    run_observed(scene, config, setup, &mut |_, _| {})
}

/// [`run`], showing `observe` every message with the twin's time.
pub fn run_observed(
    scene: &Scene,
    config: &Config,
    setup: &Setup,
    observe: &mut dyn FnMut(Seen, f64),
) -> Result<Run, String> {
    let mut closed = ClosedLoop::new(scene, config, setup)?;
    let rate = closed.rate;
    let mut k = 0u64;
    loop {
        let now = k as f64 / rate;
        if now > setup.max_seconds || closed.cycle(k, now, observe) {
            break;
        }
        k += 1;
    }
    let ClosedLoop { executor, mut run, contacts, .. } = closed;
    run.seconds = k as f64 / rate;
    run.error = executor.error.clone();
    run.contacts = contacts.map(|(log, ..)| log.episodes).unwrap_or_default();
    Ok(run)
}

/// The twin, the executor and the planner node, and what they did so far.
struct ClosedLoop<'a> {
    setup: &'a Setup,
    /// The executor's rate.
    rate: f64,
    twin: Twin,
    executor: Executor,
    planner: PlannerNode,
    /// Perception frames go out every this many cycles (30 Hz).
    frame_every: u64,
    disturbed: bool,
    run: Run,
    /// With `Setup::contacts`: the log, the arm's part names, and a buffer for a step's
    /// contacts.
    contacts: Option<(ContactLog, Vec<String>, Vec<sim::ArmContact>)>,
    /// The plan and action under way, from the executor's last status.
    under_way: (u64, u32),
}

impl<'a> ClosedLoop<'a> {
    fn new(scene: &Scene, config: &Config, setup: &'a Setup) -> Result<ClosedLoop<'a>, String> {
        let rate = setup.rate.unwrap_or(1.0 / config.physics.dt);
        let options = ExecutorOptions {
            mode: setup.mode,
            rate,
            drift_anywhere: setup.drift_anywhere,
            inline_worker: setup.inline_worker,
            ..ExecutorOptions::default()
        };
        let policy = motion::Policy::configured(scene, config).map_err(|e| e.to_string())?;
        let side = if motion::policy::side_of(config) == Side::Left { arm::LEFT } else { arm::RIGHT };
        let start = policy.ready(scene.pusher.tip[1]).map_err(|e| e.to_string())?;
        let truth = if setup.noise > 0.0 {
            let noise = Noise { magnitude: setup.noise, ..Noise::default() };
            planner::execute::displace(scene, config, &noise, setup.seed ^ 0x74_7269_616c)
        } else {
            scene.clone()
        };
        let chain = policy.chain.clone();
        let twin = Twin::new(
            &truth,
            config,
            chain,
            side,
            start,
            TwinOptions { command_lead: 1.0 / rate, ..TwinOptions::default() },
        )
        .map_err(|e| e.to_string())?;
        let executor = Executor::new(policy, options, side, scene, config).map_err(|e| e.to_string())?;
        let mut planner = PlannerNode::new(scene.clone(), config.clone(), setup.method, setup.seed);
        // The first plan is made on the scene as given (perception's estimate).
        planner.on_tags(&tags_of(scene, 0, 0)).map_err(|e| e.to_string())?;
        let run = Run {
            events: Vec::new(),
            times: Vec::new(),
            outputs: Vec::new(),
            retrieved: false,
            seconds: 0.0,
            error: None,
            contacts: Vec::new(),
        };
        let names = twin.part_names();
        let contacts = setup.contacts.then(|| (ContactLog::default(), names, Vec::new()));
        Ok(ClosedLoop {
            setup,
            rate,
            twin,
            executor,
            planner,
            frame_every: ((rate / 30.0).round() as u64).max(1),
            disturbed: false,
            run,
            contacts,
            under_way: (0, 0),
        })
    }

    /// Calls into the executor between the setup's guards.
    fn guarded<T>(&mut self, call: impl FnOnce(&mut Executor) -> T) -> T {
        let guard = self.setup.around_executor;
        guard.inspect(|f| f(true));
        let out = call(&mut self.executor);
        guard.inspect(|f| f(false));
        out
    }

    fn record(&mut self, event: Event, now: f64) {
        self.run.events.push(event);
        self.run.times.push(now);
    }

    /// Cycle `k` at `now`: the twin's joints and (every `frame_every`) its objects to the
    /// executor and the planner, a plan to the executor, the executor's cycle, its command
    /// and request out, the twin stepped to the next cycle. True once the run is over.
    fn cycle(&mut self, k: u64, now: f64, observe: &mut dyn FnMut(Seen, f64)) -> bool {
        let js = self.twin.joint_state(k);
        observe(Seen::Joints(&js), now);
        let _ = self.guarded(|e| e.on_joint_state(now, &js));
        let dark = self.setup.blackout.is_some_and(|(a, b)| now >= a && now < b);
        if k.is_multiple_of(self.frame_every) && !dark {
            let tags = self.twin.ground_truth(k + 1);
            observe(Seen::Objects(&tags), now);
            let _ = self.guarded(|e| e.on_tags(now, &tags));
            if k > 0 {
                let _ = self.planner.on_tags(&tags);
            }
        }
        if let Some(Ok(plan)) = self.planner.poll() {
            observe(Seen::Plan(&plan), now);
            if let Ok(Some(e)) = self.guarded(|e| e.on_plan(now, &plan)) {
                self.record(e, now);
            }
        }
        let out = self.guarded(|e| e.cycle(now));
        if let Some(r) = out.replan {
            let _ = self.planner.on_replan(&r);
        }
        if let Some(c) = out.command {
            observe(Seen::Command(&c), now);
            let _ = self.twin.command_at(&c, now);
        }
        observe(Seen::Status(&out.status), now);
        self.under_way = (out.status.plan_id, out.status.action_index);
        for &e in out.events.iter() {
            self.record(e, now);
        }
        if let Some((at, offset)) = self.setup.disturb {
            if !self.disturbed && now >= at {
                self.twin.disturb(offset);
                self.disturbed = true;
            }
        }
        // The twin keeps pace with the executor's clock in its own time steps.
        let rate = self.rate;
        while self.twin.now() + 1e-9 < now + 1.0 / rate {
            self.twin.step();
            if let Some((log, names, step)) = &mut self.contacts {
                self.twin.arm_contacts(step);
                log.record(self.twin.now(), step, names, self.under_way.0, self.under_way.1);
            }
        }
        self.run.outputs.push(out);
        self.run.retrieved |= self.twin.holding() && self.twin.target_lift() > 0.03;
        matches!(out.status.state, state::DONE | state::FAILED)
    }
}

/// `config` with the arm as the planner's pusher: what the pipeline runs.
pub fn with_arm(config: &Config) -> Config {
    let mut c = config.clone();
    c.pusher.model = world::config::PusherModel::Arm;
    c
}
