//! `phim-sim`: the twin process. Follows `JointCommand`s, steps the shelf's physics at the
//! config's time step (the planner's), publishes `JointState` and the objects' ground truth
//! every step; in real
//! time (absolute deadlines) or, with `--fast`, as fast as it can on its own clock.

use crate::{Twin, TwinOptions, RIGHT};
use nalgebra::SVector;
use robot::baxter::{self, Side};
use shm_types::process::{self, ipc_error};
use shm_types::services::Services;
use shm_types::{JointCommand, JointState, TagPoses};
use std::path::PathBuf;

use std::time::{Duration, Instant};
use world::scene::{self, LoadOptions};
use world::Config;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[arg(long, default_value = "phim")]
    pub prefix: String,
    /// The scene to simulate.
    #[arg(long, value_name = "FILE")]
    pub scene: PathBuf,
    /// A config file (see `phim --config`): the shelf, objects and physics, time step
    /// included: the twin steps as the planner's world does.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// The executor's command rate (cycles per second; default: the physics rate). A
    /// command's positions are for one cycle after it arrives. At the physics rate the
    /// twin steps once per command as it arrives (in phase with the executor), on its own
    /// period only while commands are missing.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// The arm's starting joints (rad); default: a pose in front of the shelf.
    #[arg(long, value_name = "Q1,...,Q7", allow_hyphen_values = true)]
    pub joints: Option<String>,
    /// Run on the twin's own clock, as fast as possible (tests).
    #[arg(long)]
    pub fast: bool,
    /// Stop after this much twin time (s).
    #[arg(long)]
    pub max_seconds: Option<f64>,
    /// At this twin time (s), move every object by --disturb-offset: as soon after it as the
    /// whole move fits (the arm may be in the way: it waits up to 5 s), then what fits.
    #[arg(long)]
    pub disturb_at: Option<f64>,
    #[arg(long, default_value = "0.03,0", value_name = "DX,DY", allow_hyphen_values = true)]
    pub disturb_offset: String,
    /// Run this many times faster than real time (tests): every period and timeout is
    /// divided by it, the pipeline's own clock runs that much faster.
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
}

pub fn run(args: &Args) -> Result<(), String> {
    if let Some(rate) = args.rate.filter(|r| !(r.is_finite() && (10.0..=1000.0).contains(r))) {
        return Err(format!("--rate {rate}: 10 to 1000 cycles per second"));
    }
    let config = Config::load_or_default(args.config.as_deref()).map_err(|e| e.to_string())?;
    eprintln!("phim-sim: {}", Config::source_line(args.config.as_deref()));
    let command_rate = args.rate.unwrap_or(1.0 / config.physics.dt);
    let scene = scene::load(&args.scene, &config, LoadOptions::default()).map_err(|e| e.to_string())?.scene;
    let (side, arm_code) = match config.pusher.side {
        world::config::ArmSide::Left => (Side::Left, shm_types::arm::LEFT),
        world::config::ArmSide::Right => (Side::Right, RIGHT),
    };
    let chain = baxter::arm(side, baxter::ELECTRIC_GRIPPER).map_err(|e| e.to_string())?;
    let parse = |text: &str, n: usize, what: &str| -> Result<Vec<f64>, String> {
        let v: Vec<f64> = text
            .split(',')
            .map(|s| s.trim().parse::<f64>().map_err(|_| format!("{what}: `{s}` is not a number")))
            .collect::<Result<_, _>>()?;
        if v.len() != n || v.iter().any(|x| !x.is_finite()) {
            return Err(format!("{what}: {n} finite numbers expected"));
        }
        Ok(v)
    };
    let joints = match &args.joints {
        Some(t) => SVector::from_column_slice(&parse(t, 7, "--joints")?),
        // In front of the shelf, bent; the left arm mirrored.
        None if side == Side::Left => SVector::from([-0.3, -0.5, 0.0, 1.2, 0.0, 0.9, 0.0]),
        None => SVector::from([0.3, -0.5, 0.0, 1.2, 0.0, 0.9, 0.0]),
    };
    let offset = parse(&args.disturb_offset, 2, "--disturb-offset")?;
    let options = TwinOptions { command_lead: 1.0 / command_rate, ..TwinOptions::default() };
    let mut twin = Twin::new(&scene, &config, chain, arm_code, joints, options).map_err(|e| e.to_string())?;

    let services = Services::with_prefix(&args.prefix);
    let node = process::node()?;
    let command_sub = process::control_subscriber::<JointCommand>(&node, &services.joint_command)?;
    let state_pub = process::publisher::<JointState>(&node, &services.joint_state)?;
    let truth_pub = process::publisher::<TagPoses>(&node, &services.ground_truth)?;

    process::check_time_scale(args.time_scale)?;
    let period = Duration::from_secs_f64(config.physics.dt / args.time_scale);
    let started = Instant::now();
    // At the physics rate the twin steps once per command, as it arrives: the executor's
    // cycle is the twin's step, in phase, as in `phim trial` (a command the twin took a
    // step late or early would move the arm a cycle off the planner's time law). Without
    // commands (before the first, or once they stopped for Baxter's command timeout) it
    // steps every period on its own. A command late by a fraction of a period is waited
    // for: a step taken without it would put the twin a step ahead of the executor.
    let lockstep = !args.fast && (command_rate * config.physics.dt - 1.0).abs() < 1e-9;
    let timeout = Duration::from_secs_f64(options.command_timeout / args.time_scale);
    let (mut last_step, mut following) = (Instant::now(), false);
    let mut seq = 0u64;
    let mut disturbed = false;
    loop {
        if args.max_seconds.is_some_and(|m| twin.now() >= m) {
            break;
        }
        if lockstep {
            match command_sub.receive().map_err(ipc_error)? {
                Some(sample) => {
                    following = true;
                    if let Err(e) = twin.command(&sample) {
                        eprintln!("phim-sim: rejected a command: {e}");
                    }
                }
                None if last_step.elapsed() < if following { timeout } else { period } => {
                    if node.wait(Duration::from_micros(200)).is_err() {
                        break;
                    }
                    continue;
                }
                None => following = false,
            }
        } else {
            while let Some(sample) = command_sub.receive().map_err(ipc_error)? {
                if let Err(e) = twin.command(&sample) {
                    eprintln!("phim-sim: rejected a command: {e}");
                }
            }
        }
        // The disturbance a test asks for at a time: the arm may be beside an object then,
        // depending on how long planning took; it waits (up to 5 s) for room for it all.
        let due = args.disturb_at.filter(|&t| !disturbed && twin.now() >= t);
        if due.is_some_and(|t| twin.disturbance_fits([offset[0], offset[1]]) || twin.now() >= t + 5.0) {
            let [x, y] = twin.disturb([offset[0], offset[1]]);
            eprintln!(
                "phim-sim: disturbance at {:.2} s: every object moved ({x:.3}, {y:.3}) m of the ({:.3}, {:.3}) m asked",
                twin.now(),
                offset[0],
                offset[1]
            );
            disturbed = true;
        }
        twin.step();
        last_step = Instant::now();
        seq += 1;
        process::send(&state_pub, twin.joint_state(seq))?;
        process::send(&truth_pub, twin.ground_truth(seq))?;
        let wait = if args.fast || lockstep {
            Duration::ZERO
        } else {
            (period * seq as u32).saturating_sub(started.elapsed())
        };
        if node.wait(wait).is_err() {
            break;
        }
    }
    Ok(())
}
