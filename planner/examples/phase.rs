//! How much where within a physics step the arm's motion begins moves a push's outcome:
//! each scene's first planned action replayed in fresh planning worlds with the motion
//! begun 0, 0.1, … 0.9 of a step late; the largest distance of an object from where the
//! plan expected it (mm).
//!
//! cargo run --release -p planner --example phase -- scenes/paper/S3.txt scenes/paper/M7.txt

use planner::mcts;
use planner::pusher::{planning_scene, SimWorld};
use world::scene::{self, LoadOptions};
use world::Config;

fn main() {
    let config = Config::default();
    for name in std::env::args().skip(1) {
        let s = match scene::load(std::path::Path::new(&name), &config, LoadOptions::default()) {
            Ok(l) => l.scene,
            Err(e) => {
                eprintln!("{e}");
                std::process::exit(2);
            }
        };
        let plan = mcts::plan(&s, &config, 0).expect("a plannable scene");
        let Some(first) = plan.actions.first() else { continue };
        let drifts: Vec<String> = [0.0, 0.1, 0.25, 0.5, 0.75, 0.9]
            .iter()
            .map(|&phase| {
                let mut world = SimWorld::new(&planning_scene(&s, &config), &config).expect("the scene's world");
                world.set_phase(phase);
                let start = world.snapshot();
                let (outcome, _) = world.try_action(&start, &first.action, config.pusher.speed).expect("simulated");
                let d = outcome
                    .objects
                    .iter()
                    .zip(&first.objects)
                    .map(|(o, e)| (o.position[0] - e.position[0]).hypot(o.position[1] - e.position[1]));
                format!("{phase}: {:.1}", d.fold(0.0, f64::max) * 1e3)
            })
            .collect();
        println!("{name}: {}", drifts.join(", "));
    }
}
