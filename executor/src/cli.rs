//! `phim-executor`: the executor process. Plans, perception and the arm's joints in over
//! iceoryx2; a `JointCommand` per cycle, its status and replan requests out. The logic is
//! `executor::control`; this file wires it to the services and paces it.

use crate::events::{Event, ReplanReason};
use crate::journal::Journal;
use crate::pacing::Pacer;
use crate::{Executor, ExecutorOptions, Mode, Output};
use robot::baxter::Side;
use shm_types::process::{self, ipc_error, Publisher, Subscriber};
use shm_types::services::Services;
use shm_types::{arm, state, ExecutorStatus, JointCommand, JointState, Plan, ReplanRequest, TagPoses};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Service name prefix (one pipeline per prefix).
    #[arg(long, default_value = "phim")]
    pub prefix: String,
    /// The scene whose shelf and object shapes the plans refer to; default: the original shelf.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// A config file (see `phim --config`): joint limits in [executor].
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// closed-loop (replan on drift) or open-loop (execute the plan as planned).
    #[arg(long, default_value = "closed-loop")]
    pub mode: String,
    /// Control cycles per second (10 to 1000).
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Drift that triggers a replan in closed loop (m).
    #[arg(long, default_value_t = 0.02)]
    pub drift_threshold: f64,
    /// Replan on any object's drift, not only on that of the objects the rest of the plan
    /// depends on (the target, those in Π, those the remaining pushes come near).
    #[arg(long)]
    pub drift_anywhere: bool,
    /// Hold the arm when its joint states are older than this (s, pipeline time).
    #[arg(long, default_value_t = 0.1)]
    pub joints_stale_after: f64,
    /// Journal every input the loop takes and every command it sends to this file, for
    /// `phim replay` (`phim run --record` asks for one).
    #[arg(long, value_name = "FILE")]
    pub journal: Option<PathBuf>,
    /// Stop after this long (s); default: until the grasp is done or signalled.
    #[arg(long)]
    pub max_seconds: Option<f64>,
    /// Sleep until this long before each cycle's deadline and spin the rest (µs): a
    /// wake-up on time for that much CPU per cycle (docs/BENCHMARKS.md).
    #[arg(long, default_value_t = 0)]
    pub spin_us: u64,
    /// Run this many times faster than real time (tests): every period and timeout is
    /// divided by it, the pipeline's own clock runs that much faster.
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
}

fn describe(e: &Event, error: Option<&str>) -> String {
    match *e {
        Event::PlanAccepted { id, actions } => format!("plan {id} accepted: {actions} actions"),
        Event::PlanIgnored { id, replan_seq } => {
            format!("plan {id} (answering request {replan_seq}) not awaited; ignored")
        }
        Event::PlanFailed { id } => format!("plan {id}: the planner found no plan"),
        Event::PlanKept { id, next_action } => {
            let next = next_action.map_or("the grasp".to_string(), |k| format!("action {k}"));
            format!("plan {id}: the planner found no plan from here; the plan in hand goes on with {next}")
        }
        Event::MotionReady { actions } => format!("motions ready: {actions} actions"),
        Event::ActionDone { index, drift } => format!("action {} done, drift {:.1} cm", index + 1, drift * 100.0),
        Event::ReplanRequested { seq, reason: r, drift } => {
            let why = match r {
                ReplanReason::Drift => "drift",
                ReplanReason::PathNotClear => "path not clear",
                ReplanReason::NoPlan => "no plan",
                ReplanReason::WorldChanged => "the world changed while the plan was made",
            };
            format!("replan request {seq} ({why}, drift {:.1} cm)", drift * 100.0)
        }
        Event::GraspStarted => "grasping the target".into(),
        Event::Holding { hold } => format!("holding: {}", hold.name()),
        Event::Resumed => "resumed".into(),
        Event::Done => "done: target grasped and lifted".into(),
        Event::Failed => format!("failed: {}", error.unwrap_or("unknown")),
    }
}

/// The options the arguments give.
fn options(args: &Args) -> Result<ExecutorOptions, String> {
    let mode = Mode::parse(&args.mode).ok_or_else(|| format!("--mode: `{}`: closed-loop or open-loop", args.mode))?;
    if !(args.drift_threshold.is_finite() && args.drift_threshold > 0.0) {
        return Err("--drift-threshold must be a positive distance (m)".into());
    }
    if !(args.joints_stale_after.is_finite() && args.joints_stale_after > 0.0) {
        return Err("--joints-stale-after must be a positive time (s)".into());
    }
    process::check_time_scale(args.time_scale)?;
    Ok(ExecutorOptions {
        mode,
        rate: args.rate,
        drift_threshold: args.drift_threshold,
        drift_anywhere: args.drift_anywhere,
        joints_stale_after: args.joints_stale_after,
        ..ExecutorOptions::default()
    })
}

/// The executor's iceoryx2 ports: perception, plans and the arm's joints in; commands, its
/// status and replan requests out.
struct Ports {
    tags: Subscriber<TagPoses>,
    plans: Subscriber<Plan>,
    joints: Subscriber<JointState>,
    commands: Publisher<JointCommand>,
    status: Publisher<ExecutorStatus>,
    replans: Publisher<ReplanRequest>,
}

impl Ports {
    fn open(node: &process::Node, services: &Services) -> Result<Ports, String> {
        Ok(Ports {
            tags: process::control_subscriber(node, &services.tag_poses)?,
            plans: process::control_subscriber(node, &services.plan)?,
            joints: process::control_subscriber(node, &services.joint_state)?,
            commands: process::publisher(node, &services.joint_command)?,
            status: process::publisher(node, &services.executor_status)?,
            replans: process::publisher(node, &services.replan_request)?,
        })
    }

    /// Hands the executor every sample that arrived since the last cycle, the arm's joints
    /// first (and to the journal, in that order); what it rejects or decides goes to the
    /// log.
    fn receive(
        &self,
        executor: &mut Executor,
        now: f64,
        log: &Log,
        journal: &mut Option<Journal>,
    ) -> Result<(), String> {
        while let Some(s) = self.joints.receive().map_err(ipc_error)? {
            if let Some(j) = journal.as_mut() {
                j.message(&*s);
            }
            if let Err(e) = executor.on_joint_state(now, &s) {
                log.send(Line::Rejected(e));
            }
        }
        while let Some(s) = self.tags.receive().map_err(ipc_error)? {
            if let Some(j) = journal.as_mut() {
                j.message(&*s);
            }
            if let Err(e) = executor.on_tags(now, &s) {
                log.send(Line::Rejected(e));
            }
        }
        while let Some(s) = self.plans.receive().map_err(ipc_error)? {
            if let Some(j) = journal.as_mut() {
                j.message(&*s);
            }
            match executor.on_plan(now, &s) {
                Ok(Some(e)) => log.event(e, executor),
                Ok(None) => {}
                Err(e) => log.send(Line::Rejected(e)),
            }
        }
        Ok(())
    }

    /// Sends the cycle's command and replan request, and its status when `status_due` or
    /// when something happened; returns how many samples went out.
    fn send(&self, out: &Output, status_due: bool) -> Result<usize, String> {
        let mut sent = 0;
        if let Some(c) = out.command {
            process::send(&self.commands, c)?;
            sent += 1;
        }
        if let Some(r) = out.replan {
            process::send(&self.replans, r)?;
            sent += 1;
        }
        if status_due || !out.events.is_empty() {
            process::send(&self.status, out.status)?;
            sent += 1;
        }
        Ok(sent)
    }
}

/// What the loop reports. The loop formats nothing: the log thread turns these into text.
enum Line {
    Event(Event, Option<String>),
    Rejected(shm_types::WireError),
    Stopping { max_seconds: f64, status: ExecutorStatus },
}

/// The log: lines handed to a thread of their own through a channel whose buffer is made
/// at start-up, so that sending one neither allocates nor waits. A line that finds the
/// buffer full is counted and dropped.
struct Log {
    lines: std::sync::mpsc::SyncSender<Line>,
    dropped: std::cell::Cell<u64>,
}

impl Log {
    fn start() -> (Log, std::thread::JoinHandle<()>) {
        let (lines, received) = std::sync::mpsc::sync_channel::<Line>(1024);
        let printer = std::thread::spawn(move || {
            for line in received {
                let text = match line {
                    Line::Event(e, error) => describe(&e, error.as_deref()),
                    Line::Rejected(e) => format!("rejected: {e}"),
                    Line::Stopping { max_seconds, status } => {
                        format!("stopping after --max-seconds {max_seconds}: {}", describe_state(&status))
                    }
                };
                eprintln!("phim-executor: {text}");
            }
        });
        (Log { lines, dropped: std::cell::Cell::new(0) }, printer)
    }

    fn send(&self, line: Line) {
        if self.lines.try_send(line).is_err() {
            self.dropped.set(self.dropped.get() + 1);
        }
    }

    /// An event; a failure carries the executor's reason (moved, not copied: nothing reads
    /// it after the process reports it).
    fn event(&self, e: Event, executor: &mut Executor) {
        let error = if e == Event::Failed { executor.error.take() } else { None };
        self.send(Line::Event(e, error));
    }
}

/// Where the loop is, for [`run_observed`]'s observer.
#[derive(Clone, Copy, Debug)]
pub enum Stage<'a> {
    /// A cycle's output, once it is sent and logged, and the samples it sent.
    Cycle { out: &'a Output, sent: usize },
    /// The loop ends: what follows is the process's shutdown.
    Leaving,
}

pub fn run(args: &Args) -> Result<bool, String> {
    run_observed(args, |_| {})
}

/// [`run`], calling `observe` on the loop's thread at each [`Stage`] (how a test counts
/// what the loop allocates).
pub fn run_observed(args: &Args, mut observe: impl FnMut(Stage)) -> Result<bool, String> {
    let (config, scene) = world::config_and_scene(args.config.as_deref(), args.scene.as_deref())?;
    eprintln!("phim-executor: {}", world::Config::source_line(args.config.as_deref()));
    let options = options(args)?;
    let policy = motion::Policy::configured(&scene, &config).map_err(|e| e.to_string())?;
    let side = if motion::policy::side_of(&config) == Side::Left { arm::LEFT } else { arm::RIGHT };
    let mut executor = Executor::new(policy, options, side, &scene, &config).map_err(|e| e.to_string())?;
    let node = process::node()?;
    let ports = Ports::open(&node, &Services::with_prefix(&args.prefix))?;
    let (log, printer) = Log::start();
    let mut journal = match &args.journal {
        Some(path) => Some(
            Journal::create(path, &crate::journal::header(executor.options(), side))
                .map_err(|e| format!("{}: {e}", path.display()))?,
        ),
        None => None,
    };
    let result = control_loop(args, &node, &ports, &mut executor, &log, &mut journal, &mut observe);
    observe(Stage::Leaving);
    if let (Some(j), Some(path)) = (journal, &args.journal) {
        match j.finish() {
            Ok(0) => {}
            Ok(lost) => eprintln!("phim-executor: {lost} journal records lost (its writer fell behind)"),
            Err(e) => eprintln!("phim-executor: the journal {}: {e}", path.display()),
        }
    }
    if log.dropped.get() > 0 {
        eprintln!("phim-executor: {} log lines dropped (the log thread fell behind)", log.dropped.get());
    }
    drop(log);
    let _ = printer.join();
    result
}

/// The paced loop, from the first cycle to the end: receive, one cycle, send, log.
fn control_loop(
    args: &Args,
    node: &process::Node,
    ports: &Ports,
    executor: &mut Executor,
    log: &Log,
    journal: &mut Option<Journal>,
    observe: &mut impl FnMut(Stage),
) -> Result<bool, String> {
    let mut pacer = Pacer::new(args.rate * args.time_scale, std::time::Duration::from_micros(args.spin_us));
    // Status goes out at about 100 Hz whatever the control rate.
    let status_every = (args.rate / 100.0).round().max(1.0) as u64;
    let mut cycle = 0u64;
    let mut finished_at = None;
    loop {
        let now = pacer.now() * args.time_scale;
        if let Some(j) = journal.as_mut() {
            j.cycle(now);
        }
        ports.receive(executor, now, log, journal)?;
        let results = executor.worker_results();
        let out = executor.cycle(now);
        if let Some(j) = journal.as_mut() {
            if executor.worker_results() != results {
                j.worker_result();
            }
            out.command.inspect(|c| j.message(c));
            out.replan.inspect(|r| j.message(r));
        }
        let sent = ports.send(&out, cycle.is_multiple_of(status_every))?;
        for &e in out.events.iter() {
            log.event(e, executor);
        }
        observe(Stage::Cycle { out: &out, sent });
        cycle += 1;
        let over = matches!(out.status.state, state::DONE | state::FAILED);
        if over && finished_at.is_none() {
            finished_at = Some(now);
        }
        // Keep the arm commanded (holding) a little after the end, so that the status
        // reaches every subscriber, then leave.
        if finished_at.is_some_and(|t| now - t > 0.5) {
            return Ok(out.status.state == state::DONE);
        }
        if let Some(max_seconds) = args.max_seconds.filter(|&m| now >= m) {
            if out.status.state == state::DONE {
                return Ok(true);
            }
            log.send(Line::Stopping { max_seconds, status: out.status });
            return Ok(false);
        }
        if pacer.wait(|d| node.wait(d).is_ok()).is_none() {
            return Ok(false);
        }
    }
}

/// The executor's state in a few words: state, hold, plan and action.
fn describe_state(s: &shm_types::ExecutorStatus) -> String {
    let hold = shm_types::hold::name(s.hold);
    let hold = if hold.is_empty() { String::new() } else { format!(" ({hold})") };
    format!("{}{hold}, plan {}, action {} of {}", state::name(s.state), s.plan_id, s.action_index, s.action_count)
}

/// The process's exit: 0 once the grasp is done, 1 when it failed or was stopped, 2 with
/// the message on stderr for bad input or a transport failure.
pub fn exit(result: Result<bool, String>) -> std::process::ExitCode {
    match result {
        Ok(true) => std::process::ExitCode::SUCCESS,
        Ok(false) => std::process::ExitCode::from(1),
        Err(e) => {
            eprintln!("phim-executor: error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}
