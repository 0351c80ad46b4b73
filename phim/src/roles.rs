//! `phim sim | perception | planner | executor | baxter`: the pipeline's processes from the one
//! `phim` binary, so that `phim run` can start them without knowing where cargo put the
//! separate `phim-*` binaries. Each parses its own arguments (they have a `--config` of
//! their own, which phim's global one would clash with).

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "phim sim", about = "The twin of robot and shelf: JointCommands in, JointState and ground truth out.")]
struct Sim {
    #[command(flatten)]
    args: sim::cli::Args,
}

#[derive(Parser)]
#[command(name = "phim perception", about = "The perception bridge: TagPoses at a fixed rate over iceoryx2.")]
struct Perception {
    #[command(flatten)]
    args: perception_bridge::cli::Args,
}

#[derive(Parser)]
#[command(name = "phim planner", about = "The planner process: TagPoses in, Plans out, over iceoryx2.")]
struct Planner {
    #[command(flatten)]
    args: planner_node::cli::Args,
}

#[derive(Parser)]
#[command(name = "phim executor", about = "The executor: PHIM plans in, Baxter joint commands out, over iceoryx2.")]
struct Executor {
    #[command(flatten)]
    args: executor::cli::Args,
}

#[derive(Parser)]
#[command(
    name = "phim baxter",
    about = "The Baxter bridge: the executor's joint stream to a Baxter over ROS 1, its joint states back.",
    long_about = "The Baxter bridge: the executor's joint stream to a Baxter over ROS 1, its joint states back.\n\n\
        Enables the robot (refusing an e-stopped one) and calibrates the gripper, then forwards \
        every JointCommand as baxter_core_msgs/JointCommand (POSITION_MODE) on \
        /robot/limb/<side>/joint_command and republishes /robot/joint_states (mapped by name) \
        with the robot's state, so the executor holds when the robot is disabled, e-stopped or in \
        error. Between late commands it brakes along the last one, so the robot never goes 0.2 s \
        without a command while moving; stopped (Ctrl-C, SIGTERM), it brakes to rest, then stops."
)]
struct Baxter {
    #[command(flatten)]
    args: baxter_bridge::cli::Args,
}

/// Runs a process role named by the first argument; None when it names none.
pub fn dispatch() -> Option<ExitCode> {
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let role = argv.get(1)?.to_str()?;
    let rest = &argv[1..];
    let exit = shm_types::process::exit;
    Some(match role {
        "sim" => exit("phim sim", sim::cli::run(&Sim::parse_from(rest).args)),
        "perception" => exit("phim perception", perception_bridge::cli::run(&Perception::parse_from(rest).args)),
        "planner" => exit("phim planner", planner_node::cli::run(&Planner::parse_from(rest).args)),
        "executor" => executor::cli::exit(executor::cli::run(&Executor::parse_from(rest).args)),
        "baxter" => exit("phim baxter", baxter_bridge::cli::run(&Baxter::parse_from(rest).args)),
        _ => return None,
    })
}
