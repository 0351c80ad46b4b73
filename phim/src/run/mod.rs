//! `phim run`: the whole pipeline as child processes — the twin (`phim sim`), the
//! perception bridge (`phim perception`), the planner (`phim planner`) and the executor
//! (`phim executor`) — on one service prefix of their own, watched over iceoryx2. With
//! `--robot baxter` a real Baxter takes the twin's place, through the ROS 1 bridge
//! (`phim baxter`), and perception comes from a scene file or a recording.
//!
//! It shows what happens (plans, action k of n, drift, replans, holds), records the
//! streams when asked, and stops every child at the end, on Ctrl-C, or when one of them
//! dies: SIGTERM first (each child leaves iceoryx2 cleanly on it), SIGKILL after 3 s. The
//! children are also told to die with it (PR_SET_PDEATHSIG), so a killed `phim run`
//! leaves no orphans. On the twin it succeeds only when the twin shows the target grasped
//! and lifted; on a robot, when the executor has executed the plan and the grasp.
//! Every child reads the one config this command was given (`phim --config FILE run`),
//! written whole to a file it passes them as `--config` (with `--record`, `config.toml`
//! of the recording).

mod launch;
mod picture;
mod record;
mod sinks;
mod watch;

use crate::Failure;
use indicatif::{ProgressBar, ProgressStyle};
use launch::{Children, Shared};
use record::Record;
use serde_json::json;
use shm_types::process::{self, ipc_error};
use shm_types::services::Services;
use shm_types::{ExecutorStatus, JointCommand, JointState, Plan, TagPoses};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use watch::{Ending, Watch};
use world::scene::{self, LoadOptions};
use world::Config;

/// The scene `phim run` uses without --scene: the paper's S2, from this repository.
pub const DEFAULT_SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/paper/S2.txt");

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The scene the twin simulates and the planner plans in (default: the paper's S2).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// closed-loop: replan when objects drift from the plan (> 2 cm) or the path is not
    /// clear; open-loop: execute the whole plan as planned.
    #[arg(long, default_value = "closed-loop", value_parser = ["closed-loop", "open-loop"])]
    pub mode: String,
    /// Closed loop replans on any object's drift, not only on that of the objects the
    /// rest of the plan depends on (the target, those in Π, those the remaining pushes
    /// come near): the executor's `--drift-anywhere`.
    #[arg(long)]
    pub drift_anywhere: bool,
    /// Perception: `sim` (the twin's ground truth, with --sigma noise), `scene FILE` (a
    /// static world from a scene file), `replay FILE` (a tag log, e.g. the tags.log of
    /// an earlier --record), `camera` (AprilTags from the V4L2 --device), `frames DIR`
    /// (AprilTags in a directory of camera frames) or `twin-camera` (the twin drawn as the
    /// camera sees it, its tags detected: the camera path without a camera); the last
    /// three need --camera and --tags.
    #[arg(long, num_args = 1..=2, value_names = ["KIND", "FILE"], default_value = "sim")]
    pub perception: Vec<String>,
    /// With --perception camera|frames: the camera model (see configs/camera.toml and
    /// `phim calibrate`).
    #[arg(long, value_name = "CAMERA.toml")]
    pub camera: Option<PathBuf>,
    /// With --perception camera|frames: which tag is what (see configs/tags.toml).
    #[arg(long, value_name = "TAGS.toml")]
    pub tags: Option<PathBuf>,
    /// With --perception camera: the V4L2 device.
    #[arg(long, value_name = "PATH", default_value = "/dev/video0")]
    pub device: PathBuf,
    /// The arm: `twin` (the simulated robot and shelf) or `baxter` (a real Baxter over
    /// ROS 1: no twin is started; give --perception scene FILE or replay FILE).
    #[arg(long, default_value = "twin", value_parser = ["twin", "baxter"])]
    pub robot: String,
    /// With --robot baxter: the ROS master (default: $ROS_MASTER_URI, else
    /// http://localhost:11311).
    #[arg(long, value_name = "URI")]
    pub ros_master: Option<String>,
    /// The arm that pushes and executes, on the twin or the robot (the config's
    /// `pusher.side` for every process).
    #[arg(long, default_value = "right", value_parser = ["left", "right"])]
    pub side: String,
    /// Scale the config's joint velocity limits by this (0 to 1]; default 0.5 on a real
    /// robot (first runs), 1 on the twin. The planner simulates the same slower arm.
    #[arg(long, value_name = "F")]
    pub velocity_scale: Option<f64>,
    /// With --robot baxter: RAW_POSITION_MODE, which bypasses the robot's safety layer.
    #[arg(long)]
    pub raw_position: bool,
    /// Planning method: phim, phis, phia, ooa, grtc-h.
    #[arg(long, default_value = "phim")]
    pub method: String,
    /// The executor's control rate (cycles per second, 10 to 1000); default: on the twin
    /// the physics rate (60: the twin steps as the planner's world and every command lands
    /// on a step), on Baxter 100.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Perception frames per second (of the pipeline's clock).
    #[arg(long, default_value_t = 30.0)]
    pub perception_rate: f64,
    /// Write tags.log, plans.json, joints.csv, status.csv, summary.json, config.toml, the
    /// processes' logs and a picture of the run (run.svg) into this directory.
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// Write the run as an MCAP file a viewer opens (Foxglove: the 3-D panel shows the
    /// shelf, the objects perceived and true, the plans, the arm; a plot the status).
    #[arg(long, value_name = "FILE")]
    pub view_file: Option<PathBuf>,
    /// Serve the run live to Foxglove (its WebSocket protocol) on this port (default
    /// 8765, Foxglove's; 0: any free one, printed).
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "8765")]
    pub view: Option<u16>,
    /// No progress bar: one plain line per event (for logs and CI).
    #[arg(long)]
    pub headless: bool,
    /// Perception noise σ on x and y (m).
    #[arg(long, default_value_t = 0.0)]
    pub sigma: f64,
    /// Run this many times faster than real time (every process's clock scaled).
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
    /// Give up after this much pipeline time (s).
    #[arg(long, default_value_t = 300.0)]
    pub max_seconds: f64,
    /// Service name prefix; default: one of its own per run (phim-run-PID).
    #[arg(long)]
    pub prefix: Option<String>,
    /// At this pipeline time (s), the twin moves every object by --disturb-offset (tests).
    #[arg(long)]
    pub disturb_at: Option<f64>,
    #[arg(long, default_value = "0,-0.06", value_name = "DX,DY", allow_hyphen_values = true)]
    pub disturb_offset: String,
    /// Seed of the planner and of the perception noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Removes a file when dropped.
struct RemoveOnDrop(PathBuf);

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// The streams `phim run` watches (and records).
struct Streams {
    status: process::Subscriber<ExecutorStatus>,
    plan: process::Subscriber<Plan>,
    tags: process::Subscriber<TagPoses>,
    truth: process::Subscriber<TagPoses>,
    command: process::Subscriber<JointCommand>,
    /// The arm's measured joints: only a view draws them.
    joints: Option<process::Subscriber<JointState>>,
}

impl Streams {
    fn open(node: &process::Node, services: &Services, viewed: bool) -> Result<Streams, Failure> {
        Ok(Streams {
            status: process::subscriber(node, &services.executor_status)?,
            plan: process::subscriber(node, &services.plan)?,
            tags: process::subscriber(node, &services.tag_poses)?,
            truth: process::subscriber(node, &services.ground_truth)?,
            command: process::subscriber(node, &services.joint_command)?,
            joints: viewed.then(|| process::subscriber(node, &services.joint_state)).transpose()?,
        })
    }
}

/// Prints a line above the progress bar, or plainly without one.
struct Say {
    bar: ProgressBar,
    plain: bool,
}

impl Say {
    fn line(&self, line: String) {
        if self.plain {
            eprintln!("{line}");
        } else {
            self.bar.println(line);
        }
    }
}

/// The config every child reads: the one given, its velocity limits scaled by
/// `--velocity-scale` (0.5 on a real robot unless given).
fn run_config(args: &RunArgs, config: &Config) -> Result<Config, Failure> {
    let baxter = args.robot == "baxter";
    let scale = args.velocity_scale.unwrap_or(if baxter { 0.5 } else { 1.0 });
    if !(scale.is_finite() && scale > 0.0 && scale <= 1.0) {
        return Err(Failure(format!("--velocity-scale {scale}: must be in (0, 1]")));
    }
    let mut config = config.clone();
    config.pusher.side = match args.side.as_str() {
        "left" => world::config::ArmSide::Left,
        _ => world::config::ArmSide::Right,
    };
    config.executor.velocity_scale *= scale;
    config.executor.velocity_limits.iter_mut().for_each(|v| *v *= scale);
    Ok(config)
}

pub fn run(args: &RunArgs, config: &Config) -> Result<bool, Failure> {
    process::check_time_scale(args.time_scale).map_err(Failure)?;
    let baxter = args.robot == "baxter";
    if baxter && args.time_scale != 1.0 {
        return Err(Failure("--time-scale: a real robot runs in real time (1)".into()));
    }
    if baxter && args.disturb_at.is_some() {
        return Err(Failure("--disturb-at moves the twin's objects: there is no twin with --robot baxter".into()));
    }
    let config = &run_config(args, config)?;
    let rate = args.rate.unwrap_or(if baxter { 100.0 } else { 1.0 / config.physics.dt });
    if !(rate.is_finite() && (10.0..=1000.0).contains(&rate)) {
        return Err(Failure(format!("--rate {rate}: 10 to 1000 cycles per second")));
    }
    if !(args.max_seconds.is_finite() && args.max_seconds > 0.0) {
        return Err(Failure("--max-seconds must be positive".into()));
    }
    let scene_path = args.scene.clone().unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE));
    if !scene_path.exists() {
        return Err(Failure(format!("{}: no such scene file (give one with --scene)", scene_path.display())));
    }
    let scene = scene::load(&scene_path, config, LoadOptions::default())?.scene;
    let prefix = args.prefix.clone().unwrap_or_else(|| format!("phim-run-{}", std::process::id()));
    // The arm starts level in front of the shelf, across from the pusher's start.
    let ready = motion::Policy::configured(&scene, config)?.ready(scene.pusher.tip[1])?;

    let bar = if args.headless { ProgressBar::hidden() } else { ProgressBar::new_spinner() };
    bar.set_style(ProgressStyle::with_template("{spinner} {elapsed:>4} {msg}").expect("a valid template"));
    // Without a terminal the bar is hidden, and so would be what it prints: plain lines then.
    let say = Say { plain: args.headless || bar.is_hidden(), bar: bar.clone() };
    let chain = robot::baxter::arm(motion::policy::side_of(config), robot::baxter::ELECTRIC_GRIPPER)?;
    let picture = picture::RunPicture::new(&scene, chain.clone());
    let record = args.record.as_deref().map(|d| Record::create(d, picture)).transpose()?;
    let logs = args.record.as_ref().map(|d| d.join("logs"));
    if let Some(l) = &logs {
        std::fs::create_dir_all(l)?;
    }
    // One config for every process: the one this command was given, written whole into
    // the recording (or beside the shared memory, removed at the end).
    let config_path = match &args.record {
        Some(dir) => dir.join("config.toml"),
        None => std::env::temp_dir().join(format!("{prefix}.config.toml")),
    };
    std::fs::write(&config_path, config.to_toml())?;
    if let Some(dir) = &args.record {
        // What `phim replay` needs besides the streams: the scene, and how the run was made.
        let name = scene_path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or("scene.toml".into());
        std::fs::copy(&scene_path, dir.join(&name)).map_err(|e| Failure(format!("{}: {e}", scene_path.display())))?;
        let recording = json!({
            "format": crate::replay_cmd::FORMAT, "scene": name, "method": args.method, "seed": args.seed,
            "mode": args.mode, "robot": args.robot, "rate": rate, "phim": env!("CARGO_PKG_VERSION"),
        });
        std::fs::write(dir.join("recording.json"), serde_json::to_string_pretty(&recording)?)?;
    }
    let _remove_config = args.record.is_none().then(|| RemoveOnDrop(config_path.clone()));
    let shared = Shared { prefix: &prefix, config: &config_path, scene: &scene_path, joints: ready.as_slice(), rate };
    let arguments = launch::arguments(args, &shared)?;

    let node = process::node()?;
    let viewed = args.view_file.is_some() || args.view.is_some();
    let streams = Streams::open(&node, &Services::with_prefix(&prefix), viewed)?;
    let scaled = if args.time_scale != 1.0 { format!(", {}× real time", args.time_scale) } else { String::new() };
    let robot = if baxter { format!("Baxter ({} arm)", args.side) } else { "the twin".into() };
    say.line(format!(
        "phim run: {} on {}, {robot}, {}, perception {}, {} Hz{scaled} (services {prefix}/…)",
        args.method,
        scene.name,
        args.mode,
        args.perception.join(" "),
        rate,
    ));
    let mut children = Children { children: Vec::new() };
    for (role, role_args) in &arguments {
        children.children.push((role, launch::spawn(role, role_args, logs.as_deref(), &bar)?));
    }
    bar.enable_steady_tick(Duration::from_millis(120));

    let started = Instant::now();
    let epoch_ns =
        std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos() as u64);
    let view = if viewed {
        let to = crate::view::Outputs { file: args.view_file.as_deref(), live: args.view };
        let what = args
            .view_file
            .as_ref()
            .map_or_else(|| format!("the live view on port {:?}", args.view), |p| p.display().to_string());
        let view = crate::view::View::create(to, &scene, config, chain, epoch_ns)
            .map_err(|e| Failure(format!("{what}: {e}")))?;
        if let Some(live) = &view.live {
            say.line(format!(
                "live view on ws://localhost:{}: in Foxglove, Open connection → Foxglove WebSocket → this URL",
                live.port
            ));
        }
        Some(view)
    } else {
        None
    };
    let mut sinks = sinks::Sinks::new(record, view, epoch_ns, started, args.time_scale);
    let mut watch = Watch::default();
    let ending = watch_until_the_end(args, &node, &streams, &mut children, &mut watch, &mut sinks, &say, started)?;
    // Let the last ground truth in before the twin stops.
    std::thread::sleep(Duration::from_millis(50));
    while let Ok(Some(t)) = streams.truth.receive() {
        watch.on_truth(&t);
    }
    children.stop(Duration::from_secs(3));
    // A child that had to be killed left its iceoryx2 resources behind: clean them.
    if let Ok(n) = process::remove_dead_nodes().map_err(|e| say.line(format!("cleaning up: {e}"))) {
        if n > 0 {
            say.line(format!("removed what {n} killed processes left in shared memory"));
        }
    }
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64() * args.time_scale;
    let lift = (!baxter).then_some(watch.lift);
    if let (Some(view), Some(path)) = (sinks.view.take(), &args.view_file) {
        let counts = view.counts();
        view.finish().map_err(|e| Failure(format!("{}: {e}", path.display())))?;
        let topics = crate::view::TOPICS.iter().zip(counts).map(|(t, n)| format!("{t} {n}")).collect::<Vec<_>>();
        say.line(format!("view written to {} ({}); open it in Foxglove", path.display(), topics.join(", ")));
    }
    report(args, rate, &scene.name, &prefix, &watch, &ending, seconds, lift, sinks.record.take(), &say)
}

/// The last line, `summary.json` and the run's result: retrieved or not, or an error
/// when interrupted.
#[allow(clippy::too_many_arguments)]
fn report(
    args: &RunArgs,
    rate: f64,
    scene: &str,
    prefix: &str,
    watch: &Watch,
    ending: &Ending,
    seconds: f64,
    lift: Option<f64>,
    record: Option<Record>,
    say: &Say,
) -> Result<bool, Failure> {
    let last = watch.last.unwrap_or_default();
    let (outcome, retrieved) = watch::outcome(ending, &last, lift);
    say.line(format!(
        "{outcome}: {seconds:.1} s, {} plans, {} replans, last drift {:.1} cm, {} holds, {} messages rejected",
        watch.plans,
        last.replans,
        last.max_drift * 100.0,
        watch.holds,
        last.rejected
    ));
    let summary = json!({
        "retrieved": retrieved, "outcome": outcome, "seconds": seconds, "mode": args.mode,
        "method": args.method, "scene": scene, "plans": watch.plans, "replans": last.replans,
        "max_drift": last.max_drift, "rejected": last.rejected, "holds": watch.holds,
        "target_lift": lift, "robot": args.robot, "rate": rate, "time_scale": args.time_scale, "prefix": prefix,
    });
    if let Some(r) = record {
        r.finish(&summary)?;
        say.line(format!("recorded into {}", args.record.as_ref().map_or(String::new(), |d| d.display().to_string())));
    }
    if ending.interrupted {
        return Err(Failure("interrupted".into()));
    }
    Ok(retrieved)
}

/// Watches the streams until the executor exits, another child dies, a signal comes or
/// `--max-seconds` of pipeline time pass.
#[allow(clippy::too_many_arguments)]
fn watch_until_the_end(
    args: &RunArgs,
    node: &process::Node,
    streams: &Streams,
    children: &mut Children,
    watch: &mut Watch,
    sinks: &mut sinks::Sinks,
    say: &Say,
    started: Instant,
) -> Result<Ending, Failure> {
    let mut ending = Ending::default();
    loop {
        if node.wait(Duration::from_millis(5)).is_err() {
            ending.interrupted = true;
            return Ok(ending);
        }
        while let Some(p) = streams.plan.receive().map_err(ipc_error)? {
            if p.validate().is_ok() {
                say.line(watch.on_plan(&p));
                sinks.plan(&p)?;
            }
        }
        while let Some(t) = streams.tags.receive().map_err(ipc_error)? {
            sinks.frame(&t)?;
        }
        while let Some(t) = streams.truth.receive().map_err(ipc_error)? {
            watch.on_truth(&t);
            sinks.truth(&t)?;
        }
        while let Some(c) = streams.command.receive().map_err(ipc_error)? {
            sinks.command(&c)?;
        }
        if let Some(joints) = &streams.joints {
            while let Some(j) = joints.receive().map_err(ipc_error)? {
                sinks.joints(&j)?;
            }
        }
        while let Some(s) = streams.status.receive().map_err(ipc_error)? {
            sinks.status(&s)?;
            let (lines, message) = watch.on_status(&s);
            lines.into_iter().for_each(|l| say.line(l));
            say.bar.set_message(message);
        }
        for (role, child) in &mut children.children {
            if let Ok(Some(code)) = child.try_wait() {
                if *role == "executor" {
                    ending.executor = Some((code.success(), code.to_string()));
                } else if ending.died.is_none() {
                    ending.died = Some((role, code.to_string()));
                }
            }
        }
        if ending.executor.is_some() || ending.died.is_some() {
            return Ok(ending);
        }
        if started.elapsed().as_secs_f64() * args.time_scale > args.max_seconds {
            say.line(format!("phim run: no result after {} s of pipeline time; stopping", args.max_seconds));
            return Ok(ending);
        }
    }
}

/// `phim run ARGV...` parsed (the tests').
#[cfg(test)]
fn parse_args(argv: &[&str]) -> RunArgs {
    use clap::Parser;
    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        run: RunArgs,
    }
    Cli::try_parse_from(std::iter::once("run").chain(argv.iter().copied())).unwrap().run
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config_of(argv: &[&str], config: &Config) -> Result<Config, Failure> {
        run_config(&parse_args(argv), config)
    }

    #[test]
    fn every_process_gets_the_arm_and_on_a_robot_half_its_speed_unless_told() {
        let base = Config::default();
        let twin = config_of(&[], &base).unwrap();
        assert_eq!((twin.executor.velocity_scale, twin.pusher.side), (1.0, world::config::ArmSide::Right));
        let robot = config_of(&["--robot", "baxter", "--side", "left"], &base).unwrap();
        assert_eq!((robot.executor.velocity_scale, robot.pusher.side), (0.5, world::config::ArmSide::Left));
        let mut listed = base.clone();
        listed.executor.velocity_limits = vec![1.0; 7];
        let slow = config_of(&["--robot", "baxter", "--velocity-scale", "0.3"], &listed).unwrap();
        assert_eq!(slow.executor.velocity_limits, vec![0.3; 7], "explicit limits are scaled too");
        for bad in ["0", "1.5", "NaN"] {
            let e = config_of(&["--velocity-scale", bad], &base).err().unwrap();
            assert!(e.0.contains("--velocity-scale") && e.0.contains("(0, 1]"), "{}", e.0);
        }
    }
}
