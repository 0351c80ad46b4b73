//! `phim-sim`: see `sim::cli`.

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "phim-sim", about = "The twin of robot and shelf: JointCommands in, JointState and ground truth out.")]
struct Cli {
    #[command(flatten)]
    args: sim::cli::Args,
}

use sim::cli::run;
fn main() -> ExitCode {
    shm_types::process::exit("phim-sim", run(&Cli::parse().args))
}
