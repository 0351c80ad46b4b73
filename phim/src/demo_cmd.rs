//! `phim demo`: the main job until the live pipeline arrives. S2, a real-robot scene of
//! the paper: plan with PHIM, execute the plan open-loop in a fresh physics world, report
//! whether the path to the target is clear, and draw the plan. The scene is built into
//! the binary, so the demo runs from any directory.

use crate::Failure;
use clap::Args;
use planner::mcts;
use std::path::PathBuf;
use world::scene::{self, OriginalShapes};
use world::Config;

const S2: &str = include_str!("../../scenes/paper/S2.txt");

#[derive(Args)]
pub struct DemoArgs {
    /// Where to draw the plan.
    #[arg(long, value_name = "FILE", default_value = "target/demo/s2_plan.svg")]
    pub svg: PathBuf,
    /// Seed of the search.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

pub fn run(args: &DemoArgs, config: &Config) -> Result<(), Failure> {
    let loaded = scene::parse_original(S2, "scenes/paper/S2.txt", "S2", config, OriginalShapes::Cylinders)?;
    for note in &loaded.notes {
        eprintln!("note: {note}");
    }
    let scene = loaded.scene;
    let plan = mcts::plan(&scene, config, args.seed)?;
    println!(
        "S2: {} obstacles block the path to the target; PHIM planned {} push(es) in {:.0} ms ({} simulated pushes)",
        plan.initial_in_region,
        plan.actions.len(),
        plan.planning_time_s * 1e3,
        plan.iterations
    );
    for (k, a) in plan.actions.iter().enumerate() {
        println!(
            "  {}. sweep the cluster {:?} (radius {:.3} m) {:?}: {} obstacle(s) out of the path",
            k + 1,
            a.action.cluster,
            a.action.radius,
            a.action.direction,
            a.removed
        );
    }
    let outcomes = mcts::replay(&scene, config, &plan.actions)?;
    let feasible = outcomes.iter().all(|o| o.feasible);
    let left = outcomes
        .last()
        .map(|o| {
            mcts::in_region_after(&scene, config, &o.objects.iter().map(|p| (p.position, p.yaw)).collect::<Vec<_>>())
        })
        .unwrap_or(plan.initial_in_region);
    println!(
        "executed open-loop in a fresh simulation: {} — {left} obstacle(s) left in the path",
        if feasible && left == 0 { "the path to the target is clear" } else { "the path is NOT clear" }
    );
    crate::write_file(&args.svg, &crate::svg::plan_picture(&scene, config, &plan))?;
    Ok(())
}
