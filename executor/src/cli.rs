//! `phim-executor`: the executor process. Plans, perception and the arm's joints in over
//! iceoryx2; a `JointCommand` per cycle, its status and replan requests out. The logic is
//! `executor::control`; this file wires it to the services and paces it.

use crate::events::{Event, ReplanReason};
use crate::pacing::Pacer;
use crate::{Executor, ExecutorOptions, Mode};
use robot::baxter::Side;
use shm_types::process::{self, ipc_error};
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

fn describe(e: &Event, executor: &Executor) -> String {
    match *e {
        Event::PlanAccepted { id, actions } => format!("plan {id} accepted: {actions} actions"),
        Event::PlanIgnored { id, replan_seq } => {
            format!("plan {id} (answering request {replan_seq}) not awaited; ignored")
        }
        Event::PlanFailed { id } => format!("plan {id}: the planner found no plan"),
        Event::MotionReady { actions } => format!("motions ready: {actions} actions"),
        Event::ActionDone { index, drift } => format!("action {} done, drift {:.1} cm", index + 1, drift * 100.0),
        Event::ReplanRequested { seq, reason: r, drift } => {
            let why = match r {
                ReplanReason::Drift => "drift",
                ReplanReason::PathNotClear => "path not clear",
                ReplanReason::NoPlan => "no plan",
            };
            format!("replan request {seq} ({why}, drift {:.1} cm)", drift * 100.0)
        }
        Event::GraspStarted => "grasping the target".into(),
        Event::Holding { hold } => format!("holding: {}", hold.name()),
        Event::Resumed => "resumed".into(),
        Event::Done => "done: target grasped and lifted".into(),
        Event::Failed => format!("failed: {}", executor.error.as_deref().unwrap_or("unknown")),
    }
}

pub fn run(args: &Args) -> Result<bool, String> {
    let (config, scene) = world::config_and_scene(args.config.as_deref(), args.scene.as_deref())?;
    eprintln!("phim-executor: {}", world::Config::source_line(args.config.as_deref()));
    let mode = Mode::parse(&args.mode).ok_or_else(|| format!("--mode: `{}`: closed-loop or open-loop", args.mode))?;
    if !(args.drift_threshold.is_finite() && args.drift_threshold > 0.0) {
        return Err("--drift-threshold must be a positive distance (m)".into());
    }
    let options =
        ExecutorOptions { mode, rate: args.rate, drift_threshold: args.drift_threshold, ..ExecutorOptions::default() };
    let policy = motion::Policy::baxter(Side::Right, &scene, &config).map_err(|e| e.to_string())?;
    let mut executor = Executor::new(policy, options, arm::RIGHT, &scene, &config).map_err(|e| e.to_string())?;

    let services = Services::with_prefix(&args.prefix);
    let node = process::node()?;
    let tag_sub = process::service::<TagPoses>(&node, &services.tag_poses)?
        .subscriber_builder()
        .buffer_size(process::BUFFER)
        .create()
        .map_err(ipc_error)?;
    let plan_sub = process::service::<Plan>(&node, &services.plan)?.subscriber_builder().create().map_err(ipc_error)?;
    let state_sub = process::service::<JointState>(&node, &services.joint_state)?
        .subscriber_builder()
        .buffer_size(process::BUFFER)
        .create()
        .map_err(ipc_error)?;
    let command_pub = process::service::<JointCommand>(&node, &services.joint_command)?
        .publisher_builder()
        .create()
        .map_err(ipc_error)?;
    let status_pub = process::service::<ExecutorStatus>(&node, &services.executor_status)?
        .publisher_builder()
        .create()
        .map_err(ipc_error)?;
    let replan_pub = process::service::<ReplanRequest>(&node, &services.replan_request)?
        .publisher_builder()
        .create()
        .map_err(ipc_error)?;

    let log = |text: String| eprintln!("phim-executor: {text}");
    process::check_time_scale(args.time_scale)?;
    let mut pacer = Pacer::new(args.rate * args.time_scale, std::time::Duration::from_micros(args.spin_us));
    // Status goes out at about 100 Hz whatever the control rate.
    let status_every = (args.rate / 100.0).round().max(1.0) as u64;
    let mut cycle = 0u64;
    let mut finished_at = None;
    loop {
        let now = pacer.now() * args.time_scale;
        while let Some(s) = state_sub.receive().map_err(ipc_error)? {
            if let Err(e) = executor.on_joint_state(now, &s) {
                log(format!("rejected: {e}"));
            }
        }
        while let Some(s) = tag_sub.receive().map_err(ipc_error)? {
            if let Err(e) = executor.on_tags(now, &s) {
                log(format!("rejected: {e}"));
            }
        }
        while let Some(s) = plan_sub.receive().map_err(ipc_error)? {
            match executor.on_plan(now, &s) {
                Ok(Some(e)) => log(describe(&e, &executor)),
                Ok(None) => {}
                Err(e) => log(format!("rejected: {e}")),
            }
        }
        let out = executor.cycle(now);
        if let Some(c) = out.command {
            command_pub.loan_uninit().map_err(ipc_error)?.write_payload(c).send().map_err(ipc_error)?;
        }
        if let Some(r) = out.replan {
            replan_pub.loan_uninit().map_err(ipc_error)?.write_payload(r).send().map_err(ipc_error)?;
        }
        if cycle.is_multiple_of(status_every) || !out.events.is_empty() {
            status_pub.loan_uninit().map_err(ipc_error)?.write_payload(out.status).send().map_err(ipc_error)?;
        }
        for e in out.events.iter() {
            log(describe(e, &executor));
        }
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
        if args.max_seconds.is_some_and(|m| now >= m) {
            if out.status.state == state::DONE {
                return Ok(true);
            }
            log(format!(
                "stopping after --max-seconds {}: {}",
                args.max_seconds.unwrap_or(0.0),
                describe_state(&out.status)
            ));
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
