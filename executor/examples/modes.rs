//! Closed loop beside open loop on every paper scene: the executor around the twin in one
//! process, on the twin's clock (tests/common), 100 Hz, perception the twin's truth.
//!
//! cargo run --release -p executor --example modes

#[path = "../tests/common/mod.rs"]
mod common;

use common::{run_with, Setup};
use executor::{Event, Mode};

fn main() {
    std::env::set_var("PHIM_QUIET", "1");
    let scenes = ["S1", "S2", "S3", "S4", "S5", "M1", "M2", "M3", "M4", "M5", "M6", "M7", "M8", "M9", "M10"];
    println!("| scene | closed loop | replans | s | open loop | s |");
    println!("|---|---|---|---|---|---|");
    let mut totals = [0, 0];
    for name in scenes {
        let path = format!("scenes/paper/{name}.txt");
        let setup = Setup { scene: Some(&path), ..Setup::default() };
        let closed = run_with(Mode::ClosedLoop, 100.0, 240.0, setup);
        let open = run_with(Mode::OpenLoop, 100.0, 240.0, setup);
        let replans = closed
            .events
            .iter()
            .filter(|e| matches!(e, Event::ReplanRequested { reason, .. } if *reason != shm_types::reason::NO_PLAN))
            .count();
        let mark = |r: bool| if r { "retrieved" } else { "**not**" };
        totals[0] += closed.retrieved as usize;
        totals[1] += open.retrieved as usize;
        println!(
            "| {name} | {} | {replans} | {:.0} | {} | {:.0} |",
            mark(closed.retrieved),
            closed.seconds,
            mark(open.retrieved),
            open.seconds
        );
    }
    println!("| all | {}/15 | | | {}/15 | |", totals[0], totals[1]);
}
