//! `phim`: the front door. Each subcommand parses its arguments here and calls the
//! library crates; the work itself lives in them.

mod bench_cmd;
mod demo_cmd;
mod h0_cmd;
mod kinematics_cmd;
mod otg_cmd;
mod ph_cmd;
mod plan_cmd;
mod push_cmd;
mod replay_cmd;
mod roles;
mod run;
mod scene_cmd;
mod scene_set;
mod svg;
mod tags_cmd;
mod trial_cmd;
mod view;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;
use world::Config;

#[derive(Parser)]
#[command(
    name = "phim",
    version,
    about = "Retrieve a target from a cluttered shelf by pushing obstacles aside (PHIM).",
    long_about = "Retrieve a target from a cluttered shelf by pushing obstacles aside (PHIM).\n\n\
        Scenes are TOML files (see scenes/example.toml) or the original code's config.txt \
        format (scenes/paper/S1.txt ... M10.txt). Units are metres in Baxter's base frame: \
        x into the shelf, y to the robot's left, z up.",
    after_help = "The pipeline's processes, which `phim run` starts, run alone too:\n  \
        phim sim | perception | planner | executor | baxter --help"
)]
struct Cli {
    /// A TOML file overriding any constant of the config (shelf, objects, pusher, physics,
    /// feasibility, planner); keys left out keep the paper's defaults.
    #[arg(long, global = true, value_name = "FILE")]
    config: Option<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Load and check a scene and summarise it, or generate a random one.
    Scene(scene_cmd::SceneArgs),
    /// Simulate one push of the paper's stick, its tip through waypoints, from the scene's start.
    Push(push_cmd::PushArgs),
    /// The H0 persistence diagram of a scene's obstacles, the persistent radii, the clusters.
    Ph(ph_cmd::PhArgs),
    /// Plan the pushes that clear the path to the target (PHIM).
    Plan(plan_cmd::PlanArgs),
    /// The paper's experiment: methods × scenes, plans executed under noise; CSV, summary, figures.
    Bench(bench_cmd::BenchArgs),
    /// Forward kinematics: the tip pose of a 7-joint arm for given joints.
    Fk(kinematics_cmd::FkArgs),
    /// Inverse kinematics: joints that put the tip at a pose (in-house solver).
    Ik(kinematics_cmd::IkArgs),
    /// H0 persistence of a file of planar points, timed (benchmarks).
    H0(h0_cmd::H0Args),
    /// A jerk-limited, time-optimal trajectory between two states (in-house, Ruckig-style).
    Otg(otg_cmd::OtgArgs),
    /// The demo: S2's first sweep of the original PHIM plan, simulated, with a picture.
    Demo(demo_cmd::DemoArgs),
    /// The live pipeline: twin, perception, planner and executor as processes over
    /// iceoryx2, until the target is retrieved (exit 0) or not (exit 1); with `--robot
    /// baxter`, a real Baxter over ROS 1 instead of the twin. Every process reads the
    /// config given with `phim --config FILE run`.
    Run(run::RunArgs),
    /// A recording of `phim run --record DIR` run again: its plans made again from the
    /// frames they came from, the executor fed its journaled inputs cycle by cycle; every
    /// plan and command compared bit for bit (`--check`: exit 1 at the first difference).
    Replay(replay_cmd::ReplayArgs),
    /// Plans executed by the executor in the twin, in one process on the twin's clock,
    /// closed and open loop: retrieved, replans, drift per action; deterministic.
    Trial(trial_cmd::TrialArgs),
    /// The AprilTags of camera frames in the robot frame: id, role, position, yaw, margin.
    Tags(tags_cmd::TagsArgs),
    /// The camera's pose (robot_from_camera) from ≥ 4 calibration tags of known position.
    Calibrate(tags_cmd::CalibrateArgs),
}

/// Bad input or a failure to carry out the command: the message. Exits 2.
#[derive(Debug)]
pub struct Failure(pub String);

impl<E: std::fmt::Display> From<E> for Failure {
    fn from(e: E) -> Failure {
        Failure(e.to_string())
    }
}

/// Writes a file the user asked for, saying so on stderr.
pub fn write_file(path: &std::path::Path, contents: &str) -> Result<(), Failure> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Failure(format!("{}: {e}", dir.display())))?;
    }
    std::fs::write(path, contents).map_err(|e| Failure(format!("{}: {e}", path.display())))?;
    eprintln!("wrote {}", path.display());
    Ok(())
}

fn main() -> ExitCode {
    if let Some(code) = roles::dispatch() {
        return code;
    }
    let cli = Cli::parse();
    // Ok(false): the command ran but found nothing (a plan that could not be made): exit 1.
    let run = || -> Result<bool, Failure> {
        let config = match &cli.config {
            Some(path) => Config::load(path)?,
            None => Config::default(),
        };
        match &cli.command {
            Command::Scene(args) => scene_cmd::run(args, &config).map(|()| true),
            Command::Push(args) => push_cmd::run(args, &config).map(|()| true),
            Command::Ph(args) => ph_cmd::run(args, &config).map(|()| true),
            Command::Plan(args) => plan_cmd::run(args, &config),
            Command::Demo(args) => demo_cmd::run(args, &config).map(|()| true),
            Command::H0(args) => h0_cmd::run(args).map(|()| true),
            Command::Fk(args) => kinematics_cmd::fk(args).map(|()| true),
            Command::Ik(args) => kinematics_cmd::ik(args),
            Command::Bench(args) => bench_cmd::run(args, &config).map(|()| true),
            Command::Otg(args) => otg_cmd::run(args, &config).map(|()| true),
            Command::Run(args) => run::run(args, &config),
            Command::Trial(args) => trial_cmd::run(args, &config),
            Command::Replay(args) => replay_cmd::run(args),
            Command::Tags(args) => tags_cmd::tags(args, &config),
            Command::Calibrate(args) => tags_cmd::calibrate_cmd(args),
        }
    };
    match run() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::from(1),
        Err(Failure(message)) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}
