//! `phim-executor`: see `executor::cli`.

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "phim-executor",
    about = "The executor: PHIM plans in, Baxter joint commands out, over iceoryx2.",
    long_about = "The executor: PHIM plans in, Baxter joint commands out, over iceoryx2.\n\n\
        Turns each push sweep into gripper poses, joint waypoints (IK) and a jerk-limited \
        joint stream; holds the arm when perception goes stale (0.5 s), a message fails \
        validation or there is no plan; in closed loop asks for a new plan when the objects \
        drift from what the plan expected. Exits 0 once the grasp is done, 1 if it failed."
)]
struct Cli {
    #[command(flatten)]
    args: executor::cli::Args,
}

use executor::cli::run;
fn main() -> ExitCode {
    executor::cli::exit(run(&Cli::parse().args))
}
