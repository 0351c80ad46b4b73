//! `phim baxter`: the bridge between the pipeline (iceoryx2) and a Baxter (ROS 1). The
//! executor's `JointCommand`s go out as `baxter_core_msgs/JointCommand` on
//! `/robot/limb/<side>/joint_command`; the robot's `/robot/joint_states` (every joint, in
//! its own order) come back as the arm's `JointState`, with the robot's state
//! (`/robot/state`) in it so that the executor holds when the robot is disabled,
//! e-stopped or in error. At start the bridge enables the robot and calibrates the
//! gripper; while running it keeps the command stream whole ([`crate::stream`]); when
//! stopped (a signal, `--max-seconds`, `rosnode kill`) it brakes to rest, then stops
//! publishing.

use crate::gripper::Gripper;
use crate::joints::{describe, robot_state_of, ArmJoints};
use crate::stream::{Fill, Streamer};
use otg::{Limits, State};
use robot::baxter::{self, Side};
use ros1::msgs::{AssemblyState, Bool, EndEffectorCommand, EndEffectorState, JointCommand, JointState};
use ros1::{Node, Publisher, Subscriber};
use shm_types::process::{self, ipc_error};
use shm_types::services::Services;
use shm_types::{arm, robot_state};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use world::config::ArmSide;
use world::Config;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Service name prefix (one pipeline per prefix).
    #[arg(long, default_value = "phim")]
    pub prefix: String,
    /// A config file (see `phim --config`): the joint limits the bridge brakes within.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// The ROS master; default: $ROS_MASTER_URI, else http://localhost:11311.
    #[arg(long, value_name = "URI")]
    pub ros_master: Option<String>,
    /// The arm the executor drives; default: the config's `pusher.side` (right). Given,
    /// it must agree with the config, which the executor and the planner follow too.
    #[arg(long, value_parser = ["left", "right"])]
    pub side: Option<String>,
    /// Commands per second (the executor's rate): the bridge fills in when one is late.
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// RAW_POSITION_MODE instead of POSITION_MODE: positions straight to the joint
    /// controllers, bypassing the robot's safety layer (smoothing, collision avoidance).
    /// Only for a trajectory already known to be safe.
    #[arg(long)]
    pub raw_position: bool,
    /// Send commands without Nagle's delay (TCP_NODELAY): Rethink's own client does, as
    /// buffered commands reach the robot unevenly. `--tcp-nodelay false` to measure.
    #[arg(long, default_value_t = true, action = clap::ArgAction::Set)]
    pub tcp_nodelay: bool,
    /// Give up enabling the robot (or calibrating the gripper) after this long (s).
    #[arg(long, default_value_t = 5.0)]
    pub enable_timeout: f64,
    /// Stop after this long (s); default: until signalled.
    #[arg(long)]
    pub max_seconds: Option<f64>,
}

/// No command from the executor for this long ends the stream (s).
const SILENT_AFTER: f64 = 1.0;
/// Joint states older than this are reported (s): the executor holds on them.
const JOINTS_STALE: f64 = 0.1;

/// The config's arm, and its wire code.
fn side_of(side: ArmSide) -> (Side, u32) {
    match side {
        ArmSide::Left => (Side::Left, arm::LEFT),
        ArmSide::Right => (Side::Right, arm::RIGHT),
    }
}

/// The joint limits the executor streams within (the config's, from the URDF's
/// velocities), for the bridge's own braking.
fn limits(config: &Config, side: Side) -> Result<[Limits; 7], String> {
    let chain = baxter::arm(side, baxter::ELECTRIC_GRIPPER).map_err(|e| e.to_string())?;
    let urdf: [f64; 7] = std::array::from_fn(|k| chain.joints[k].velocity);
    Ok(config.executor.joint_limits(&urdf).map(|[v, a, j]| Limits::symmetric(v, a, j)))
}

/// The robot's topics.
struct Robot {
    state: Subscriber<AssemblyState>,
    joints: Subscriber<JointState>,
    gripper_state: Subscriber<EndEffectorState>,
    enable: Publisher<Bool>,
    command: Publisher<JointCommand>,
    gripper: Publisher<EndEffectorCommand>,
}

impl Robot {
    fn open(node: &Node, side: Side, nodelay: bool) -> Result<Robot, String> {
        let s = side.name();
        let e = |e: ros1::RosError| e.to_string();
        Ok(Robot {
            state: node.subscribe("/robot/state", 8).map_err(e)?,
            joints: node.subscribe("/robot/joint_states", 16).map_err(e)?,
            gripper_state: node.subscribe(&format!("/robot/end_effector/{s}_gripper/state"), 4).map_err(e)?,
            enable: node.advertise("/robot/set_super_enable", true, true).map_err(e)?,
            command: node.advertise(&format!("/robot/limb/{s}/joint_command"), false, nodelay).map_err(e)?,
            gripper: node.advertise(&format!("/robot/end_effector/{s}_gripper/command"), false, true).map_err(e)?,
        })
    }

    /// The newest robot state within `timeout`.
    fn wait_state(&self, timeout: Duration) -> Option<AssemblyState> {
        let first = self.state.recv_timeout(timeout)?;
        Some(std::iter::from_fn(|| self.state.try_recv()).last().unwrap_or(first))
    }

    /// Enables the robot (refusing an e-stopped one), as baxter_interface does: `true` on
    /// set_super_enable until the robot says it is enabled.
    fn enable(&self, timeout: Duration) -> Result<(), String> {
        let Some(mut state) = self.wait_state(Duration::from_secs(3)) else {
            return Err(format!(
                "no /robot/state from the robot within 3 s ({}): is the robot on this ROS master?",
                self.state.last_error().unwrap_or_else(|| "no publisher".into())
            ));
        };
        if state.stopped {
            return Err(format!(
                "the robot is e-stopped ({}): release the e-stop and reset it (rosrun baxter_tools enable_robot.py -r)",
                describe(&state)
            ));
        }
        let started = Instant::now();
        while !state.enabled {
            if started.elapsed() > timeout {
                return Err(format!(
                    "the robot did not enable within {} s: it reports {}",
                    timeout.as_secs_f64(),
                    describe(&state)
                ));
            }
            self.enable.publish(&Bool { data: true });
            if let Some(s) = self.wait_state(Duration::from_millis(100)) {
                state = s;
            }
            if state.stopped || state.error {
                return Err(format!("the robot cannot be enabled: it reports {}", describe(&state)));
            }
        }
        Ok(())
    }

    /// The gripper, calibrated.
    fn gripper(&self, timeout: Duration, side: Side) -> Result<Gripper, String> {
        let topic = self.gripper_state.topic().to_string();
        let Some(mut state) = self.gripper_state.recv_timeout(Duration::from_secs(3)) else {
            return Err(format!("no {topic} within 3 s: is the {} electric gripper attached?", side.name()));
        };
        let mut gripper = Gripper::new(state.id);
        if state.calibrated != EndEffectorState::STATE_TRUE {
            eprintln!("phim-baxter: calibrating the {} gripper (id {})", side.name(), state.id);
            let started = Instant::now();
            let mut asked = None;
            while state.calibrated != EndEffectorState::STATE_TRUE {
                if started.elapsed() > timeout {
                    return Err(format!(
                        "the {} gripper did not calibrate within {} s",
                        side.name(),
                        timeout.as_secs_f64()
                    ));
                }
                if asked.is_none_or(|t: Instant| t.elapsed() > Duration::from_secs(1)) {
                    self.gripper.publish(&gripper.calibrate());
                    asked = Some(Instant::now());
                }
                if let Some(s) = self.gripper_state.recv_timeout(Duration::from_millis(100)) {
                    state = s;
                }
            }
        }
        Ok(gripper)
    }
}

/// Says a thing once until it changes: the bridge's log lines for conditions that last.
#[derive(Default)]
struct Once(Option<String>);

impl Once {
    fn say(&mut self, line: String) {
        if self.0.as_deref() != Some(line.as_str()) {
            eprintln!("phim-baxter: {line}");
            self.0 = Some(line);
        }
    }
    fn clear(&mut self) {
        self.0 = None;
    }
}

pub fn run(args: &Args) -> Result<(), String> {
    let config = Config::load_or_default(args.config.as_deref()).map_err(|e| e.to_string())?;
    let configured = config.pusher.side.name();
    if let Some(side) = args.side.as_deref().filter(|s| *s != configured) {
        return Err(format!(
            "--side {side}, but the config's pusher.side is {configured}: the executor drives the {configured} arm \
             (set pusher.side, or `phim run --side {side}`)"
        ));
    }
    let (side, arm_code) = side_of(config.pusher.side);
    let mut streamer = Streamer::new(args.rate, limits(&config, side)?, SILENT_AFTER)?;
    if !(args.enable_timeout.is_finite() && args.enable_timeout > 0.0) {
        return Err("--enable-timeout must be a positive time (s)".into());
    }
    let master = args
        .ros_master
        .clone()
        .or_else(|| std::env::var("ROS_MASTER_URI").ok().filter(|u| !u.is_empty()))
        .unwrap_or_else(|| "http://localhost:11311".into());

    let services = Services::with_prefix(&args.prefix);
    let ipc = process::node()?;
    let commands = process::control_subscriber::<shm_types::JointCommand>(&ipc, &services.joint_command)?;
    let states = process::publisher::<shm_types::JointState>(&ipc, &services.joint_state)?;

    let ros = Node::new(&master, &format!("phim_baxter_{}", side.name())).map_err(|e| e.to_string())?;
    let robot = Robot::open(&ros, side, args.tcp_nodelay)?;
    let mode = if args.raw_position { JointCommand::RAW_POSITION_MODE } else { JointCommand::POSITION_MODE };
    eprintln!(
        "phim-baxter: {} arm on {master}, {} at {} Hz{}",
        side.name(),
        if args.raw_position { "RAW_POSITION_MODE (no safety layer)" } else { "POSITION_MODE" },
        args.rate,
        if args.tcp_nodelay { "" } else { ", TCP_NODELAY off" }
    );
    let timeout = Duration::from_secs_f64(args.enable_timeout);
    robot.enable(timeout)?;
    eprintln!("phim-baxter: robot enabled");
    let mut gripper = robot.gripper(timeout, side)?;

    let names = ArmJoints::of(side);
    // Reused every cycle: the command's names are set once, its positions overwritten.
    let mut out = JointCommand { mode, command: vec![0.0; 7], names: names.names.to_vec() };
    let mut robot_code = robot_state::READY;
    let mut joints_at: Option<f64> = None;
    let (mut joint_log, mut robot_log, mut stream_log, mut command_log) =
        (Once::default(), Once::default(), Once::default(), Once::default());
    let mut seq = 0u64;
    let mut sent = 0u64;
    let started = Instant::now();
    let mut send = |positions: [f64; 7], sent: &mut u64| {
        out.command.copy_from_slice(&positions);
        robot.command.publish(&out);
        *sent += 1;
    };
    let mut late_reported = 0;
    let mut held_reported = 0;
    loop {
        if ipc.wait(Duration::from_micros(500)).is_err() || ros.shutdown_requested() {
            break;
        }
        let now = started.elapsed().as_secs_f64();
        if args.max_seconds.is_some_and(|m| now >= m) {
            break;
        }
        while let Some(s) = robot.state.try_recv() {
            let code = robot_state_of(&s);
            if code != robot_code {
                robot_code = code;
                robot_log.say(format!("the robot is {} ({})", robot_state::name(code), describe(&s)));
            }
        }
        while let Some(js) = robot.joints.try_recv() {
            match names.read(&js) {
                Ok(a) => {
                    seq += 1;
                    let state = shm_types::JointState {
                        seq,
                        stamp_ns: (now * 1e9) as u64,
                        arm: arm_code,
                        robot_state: robot_code,
                        positions: a.positions,
                        velocities: a.velocities,
                    };
                    process::send(&states, state)?;
                    if joints_at.is_some_and(|t| now - t > JOINTS_STALE) {
                        joint_log.say("joint states from the robot again".into());
                    }
                    joints_at = Some(now);
                }
                Err(e) => joint_log.say(format!("a joint state not used: {e}")),
            }
        }
        if joints_at.is_some_and(|t| now - t > JOINTS_STALE) {
            joint_log.say(format!("no joint states from the robot for {JOINTS_STALE} s: the executor holds"));
        }
        let mut newest = None;
        while let Some(c) = commands.receive().map_err(ipc_error)? {
            match c.validate() {
                Ok(()) if c.arm == arm_code => newest = Some(*c),
                Ok(()) => {}
                Err(e) => command_log.say(format!("a command rejected: {e}")),
            }
        }
        match newest {
            Some(c) => {
                let state = std::array::from_fn(|k| State::new(c.positions[k], c.velocities[k], c.accelerations[k]));
                send(streamer.command(now, state), &mut sent);
                if let Some(g) = gripper.follow(c.gripper) {
                    robot.gripper.publish(&g);
                }
                stream_log.clear();
            }
            None => match streamer.fill(now) {
                Fill::Send(p) => {
                    send(p, &mut sent);
                    stream_log.say("the executor's commands are late: braking along the last one".into());
                }
                Fill::Silent => stream_log.say(format!(
                    "no command from the executor for {SILENT_AFTER} s: streaming stopped (the robot leaves command mode and holds)"
                )),
                Fill::Wait => {}
            },
        }
        if streamer.held > held_reported {
            held_reported = streamer.held;
            if held_reported == 1 || held_reported.is_multiple_of(100) {
                eprintln!(
                    "phim-baxter: the executor's stream jumped (a stall caught up): {held_reported} commands held to the velocity limits"
                );
            }
        }
        if streamer.gaps.late > late_reported {
            late_reported = streamer.gaps.late;
            eprintln!(
                "phim-baxter: cannot keep {} Hz: {:.0} ms between two commands ({} late so far)",
                args.rate,
                streamer.gaps.longest * 1e3,
                streamer.gaps.late
            );
        }
    }
    // Stopped: brake to rest from the last command, at the stream's rate, then stop.
    let brake = streamer.brake_to_rest();
    let period = Duration::from_secs_f64(streamer.period());
    let braking = Instant::now();
    for (k, p) in brake.iter().enumerate() {
        send(*p, &mut sent);
        let due = period * (k as u32 + 1);
        std::thread::sleep(due.saturating_sub(braking.elapsed()));
    }
    eprintln!(
        "phim-baxter: stopped{}: {sent} commands sent, longest gap {:.0} ms, {} late",
        if brake.is_empty() {
            String::new()
        } else {
            format!(" after braking {:.2} s", brake.len() as f64 * streamer.period())
        },
        streamer.gaps.longest * 1e3,
        streamer.gaps.late
    );
    Ok(())
}
