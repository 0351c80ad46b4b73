//! What the search can choose at the root under noise: each root action of a scene (the
//! sweeps of R(X) × {up, down} and of the closest obstacle alone), simulated in the scene
//! as given and in the 20 noisy worlds `phim bench` draws for it (3 cm ring noise, the
//! world displaced, seed 0, scenes numbered in the order given). One character per world:
//! `.` feasible, else the first letter of why not (`o` object toppled or fell, `p` pusher
//! blocked, `w` wall moved, `u` unreachable, `n` not settled).
//!
//! cargo run --release -p planner --example root_actions -- scenes/paper/S1.txt scenes/paper/S2.txt scenes/paper/S5.txt scenes/paper/M2.txt scenes/paper/M10.txt

use planner::experiment::mix;
use planner::pusher::{planning_scene, SimWorld};
use planner::{actions, execute};
use world::scene::{self, LoadOptions};
use world::Config;

const TRIALS: u64 = 20;

fn main() {
    let config = Config::default();
    let noise = execute::Noise::default();
    for (index, path) in std::env::args().skip(1).enumerate() {
        let loaded = scene::load(std::path::Path::new(&path), &config, LoadOptions::default())
            .unwrap_or_else(|e| fail(&e.to_string()))
            .scene;
        let planned = planning_scene(&loaded, &config);
        let tip = planned.pusher.tip;
        let view = actions::view(&planned, &actions::scene_poses(&planned), tip, &config);
        let mut offered = view.actions(&planned, tip, &config);
        let single = view.fallback_actions(&offered, &planned, tip, &config);
        offered.extend(single);
        println!("{}: {} in Π, {} actions", planned.name, view.in_region.len(), offered.len());
        let worlds: Vec<_> = (0..TRIALS)
            .map(|t| {
                planning_scene(&execute::draw(&loaded, &config, &noise, mix(&[0, index as u64, t + 1])).actual, &config)
                    .into_owned()
            })
            .collect();
        let push = |scene: &world::Scene, a: &actions::Action| {
            let mut world = SimWorld::new(scene, &config).unwrap_or_else(|e| fail(&e.to_string()));
            world.push(&a.waypoints, a.yaw, config.pusher.speed).unwrap_or_else(|e| fail(&e.to_string()))
        };
        for a in &offered {
            let nominal = push(&planned, a);
            let left = if nominal.feasible {
                let after = actions::view(&planned, &actions::outcome_poses(&nominal), tip, &config);
                format!("{} left in Π", after.in_region.len())
            } else {
                format!("infeasible ({})", nominal.infeasibility.map_or("?", |i| i.kind()))
            };
            let line: String = worlds
                .iter()
                .map(|w| match push(w, a).infeasibility {
                    None => '.',
                    Some(why) => match why.kind() {
                        "object_toppled" | "object_fell" => 'o',
                        kind => kind.chars().next().unwrap_or('?'),
                    },
                })
                .collect();
            println!("  radius {:.3} {:?}, {} obstacle(s): {left} | {line}", a.radius, a.direction, a.cluster.len());
        }
    }
}

fn fail(why: &str) -> ! {
    eprintln!("root_actions: {why}");
    std::process::exit(1)
}
