//! `phim demo`: the plan-free demo. S2 (a real-robot scene of the paper) and the first
//! sweep of the plan the original PHIM code made for it, simulated here, with a picture.
//! The scene is built into the binary, so the demo runs from any directory.

use crate::push_cmd::print_outcome;
use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use world::scene::{self, OriginalShapes};
use world::{Config, ShelfWorld};

const S2: &str = include_str!("../../scenes/paper/S2.txt");
/// From shared/scenes/paper/plans/S2_PHIM.txt: from the tip (0.72, −0.30), 0.0825 m toward
/// −y, 0.2405 m forward, 0.1881 m toward +y.
const S2_FIRST_SWEEP: [[f64; 2]; 3] = [[0.72, -0.38249], [0.96045, -0.38249], [0.96045, -0.19438]];

#[derive(Args)]
pub struct DemoArgs {
    /// Where to draw the before/after picture.
    #[arg(long, value_name = "FILE", default_value = "target/demo/s2_first_sweep.svg")]
    pub svg: PathBuf,
}

pub fn run(args: &DemoArgs, config: &Config) -> Result<(), Failure> {
    let loaded = scene::parse_original(S2, "scenes/paper/S2.txt", "S2", config, OriginalShapes::Cylinders)?;
    for note in &loaded.notes {
        eprintln!("note: {note}");
    }
    let mut scene = loaded.scene;
    // The original plan's sweep starts at (0.72, −0.30); S2's recorded gripper is 0.1 mm off it.
    scene.pusher.tip = [0.72, -0.30];
    println!("S2, first sweep of the original PHIM plan: tip {:?} then {:?}", scene.pusher.tip, S2_FIRST_SWEEP);
    let mut world = ShelfWorld::new(&scene, config)?;
    let started = std::time::Instant::now();
    let outcome = world.push(&S2_FIRST_SWEEP, config.pusher.speed)?;
    let elapsed = started.elapsed();
    print_outcome(&scene, &outcome);
    println!("simulated in {:.1} ms", elapsed.as_secs_f64() * 1e3);
    crate::write_file(&args.svg, &crate::svg::push_picture(&scene, &config.pusher, &S2_FIRST_SWEEP, Some(&outcome.objects)))?;
    Ok(())
}
