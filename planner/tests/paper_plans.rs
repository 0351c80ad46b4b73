//! Every paper scene gets a plan within the default budget, and each plan, replayed in a
//! fresh physics world, clears Π.

use planner::mcts;
use std::path::PathBuf;
use world::scene::{self, LoadOptions};
use world::Config;

fn load(name: &str, config: &Config) -> world::Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper").join(name);
    scene::load(&path, config, LoadOptions::default()).unwrap().scene
}

#[test]
fn every_paper_scene_is_planned_and_the_plan_clears_the_path() {
    let config = Config::default();
    let names: Vec<String> =
        (1..=5).map(|i| format!("S{i}.txt")).chain((1..=10).map(|i| format!("M{i}.txt"))).collect();
    let mut report = String::new();
    let mut failures = Vec::new();
    for name in &names {
        let scene = load(name, &config);
        let plan = mcts::plan(&scene, &config, 1).unwrap();
        report += &format!(
            "{name}: success {} actions {} iterations {} nodes {} stop {:?} in Π {} time {:.3}s\n",
            plan.success,
            plan.actions.len(),
            plan.iterations,
            plan.nodes,
            plan.stop,
            plan.initial_in_region,
            plan.planning_time_s
        );
        if !plan.success {
            failures.push(format!("{name}: no plan"));
            continue;
        }
        let outcomes = mcts::replay(&scene, &config, &plan.actions).unwrap();
        let last = outcomes.last().unwrap();
        let poses: Vec<_> = last.objects.iter().map(|o| (o.position, o.yaw)).collect();
        let left = mcts::in_region_after(&scene, &config, &poses);
        if left != 0 || outcomes.iter().any(|o| !o.feasible) {
            failures.push(format!("{name}: replay leaves {left} in Π"));
        }
        // The replay reproduces the planner's simulation exactly.
        assert_eq!(last.objects, plan.actions.last().unwrap().objects, "{name}");
    }
    eprintln!("{report}");
    assert!(failures.is_empty(), "{failures:?}\n{report}");
}
