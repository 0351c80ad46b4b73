//! `phim-perception`: see `perception_bridge::cli`.

use clap::Parser;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "phim-perception", about = "The perception bridge: TagPoses at a fixed rate over iceoryx2.")]
struct Cli {
    #[command(flatten)]
    args: perception_bridge::cli::Args,
}

use perception_bridge::cli::run;
fn main() -> ExitCode {
    shm_types::process::exit("phim-perception", run(&Cli::parse().args))
}
