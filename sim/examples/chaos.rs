//! How chaotic a push is: each paper scene's arm plan replayed in the planner's own world
//! with one obstacle moved by 1 µm, 10 µm and 0.1 mm; printed, per action, the largest
//! distance of an object from where the unmoved plan left it (m).
//!
//! cargo run --release -p sim --example chaos [SCENE...]   (default: the paper's S1–S5)

use world::config::PusherModel;
use world::scene::{self, LoadOptions};
use world::Config;

fn main() {
    let mut config = Config::default();
    config.pusher.model = PusherModel::Arm;
    let mut paths: Vec<String> = std::env::args().skip(1).collect();
    if paths.is_empty() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/paper");
        paths = ["S1", "S2", "S3", "S4", "S5"].iter().map(|n| format!("{dir}/{n}.txt")).collect();
    }
    for path in &paths {
        let scene = scene::load(std::path::Path::new(path), &config, LoadOptions::default()).unwrap().scene;
        let name = &scene.name;
        let plan = planner::mcts::plan(&scene, &config, 0).unwrap();
        if !plan.success {
            println!("{name}: no plan with the arm");
            continue;
        }
        for shift in [1e-6, 1e-5, 1e-4] {
            // Along x, whichever way does not overlap a neighbour.
            let replayed = [shift, -shift].into_iter().find_map(|dx| {
                let mut moved = scene.clone();
                moved.obstacles[0].position[0] += dx;
                planner::mcts::replay(&moved, &config, &plan.actions).ok()
            });
            let Some(outcomes) = replayed else {
                println!("{name}: obstacle 1 cannot move {shift} m either way along x");
                continue;
            };
            let drift: Vec<String> = plan
                .actions
                .iter()
                .zip(&outcomes)
                .map(|(a, o)| {
                    let d = a
                        .objects
                        .iter()
                        .zip(&o.objects)
                        .map(|(e, r)| (e.position[0] - r.position[0]).hypot(e.position[1] - r.position[1]));
                    format!("{:.1}", d.fold(0.0, f64::max) * 1e3)
                })
                .collect();
            println!("{name}, obstacle 1 moved {:>3.0} µm: drift per action [{}] mm", shift * 1e6, drift.join(", "));
        }
    }
}
