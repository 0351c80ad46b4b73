//! `phim-planner`: see `planner_node::cli`.

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "phim-planner", about = "The planner process: TagPoses in, Plans out, over iceoryx2.")]
struct Cli {
    #[command(flatten)]
    args: planner_node::cli::Args,
}

use planner_node::cli::run;
fn main() -> ExitCode {
    shm_types::process::exit("phim-planner", run(&Cli::parse().args))
}
