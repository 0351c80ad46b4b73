//! How much where within a physics step the arm's motion begins moves a plan's outcome:
//! each scene's plan replayed in fresh planning worlds with the motion begun 0, 0.1, …
//! 0.9 of a step late; per action, the largest distance of an object from where the plan
//! expected it (mm). `FILE@SEED` plans with that seed (0 otherwise).
//!
//! `--config FILE` first plans and simulates with that config.
//!
//! cargo run --release -p planner --example phase -- scenes/paper/S3.txt scenes/paper/M7.txt

use planner::mcts;
use planner::pusher::{planning_scene, SimWorld};
use world::scene::{self, LoadOptions};
use world::Config;

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let config = if args.first().is_some_and(|a| a == "--config") && args.len() > 1 {
        let file = args.remove(1);
        args.remove(0);
        Config::load(std::path::Path::new(&file)).unwrap_or_else(|e| fail(&e.to_string()))
    } else {
        Config::default()
    };
    for arg in args {
        let (name, seed) = match arg.split_once('@') {
            None => (arg.as_str(), 0),
            Some((name, seed)) => {
                (name, seed.parse().unwrap_or_else(|_| fail(&format!("{arg}: the seed is not a number"))))
            }
        };
        let s = match scene::load(std::path::Path::new(name), &config, LoadOptions::default()) {
            Ok(l) => l.scene,
            Err(e) => fail(&e.to_string()),
        };
        let plan = mcts::plan(&s, &config, seed).unwrap_or_else(|e| fail(&format!("{name}: {e}")));
        let success = plan.expected_success.unwrap_or(1.0);
        println!("{name}: {} action(s), expected success {success:.2}", plan.actions.len());
        for phase in [0.0, 0.1, 0.25, 0.5, 0.75, 0.9] {
            let mut world =
                SimWorld::new(&planning_scene(&s, &config), &config).unwrap_or_else(|e| fail(&e.to_string()));
            world.set_phase(phase);
            let mut state = world.snapshot();
            let mut drifts = Vec::new();
            for planned in &plan.actions {
                let (outcome, after) = world
                    .try_action(&state, &planned.action, config.pusher.speed)
                    .unwrap_or_else(|e| fail(&format!("{name}: {e}")));
                state = after;
                let d = outcome
                    .objects
                    .iter()
                    .zip(&planned.objects)
                    .map(|(o, e)| (o.position[0] - e.position[0]).hypot(o.position[1] - e.position[1]));
                drifts.push(format!("{:.1}", d.fold(0.0, f64::max) * 1e3));
            }
            println!("  phase {phase}: {}", drifts.join(", "));
        }
    }
}

fn fail(message: &str) -> ! {
    eprintln!("{message}");
    std::process::exit(2);
}
