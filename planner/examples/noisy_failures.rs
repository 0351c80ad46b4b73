//! Why a plan fails under noise: each scene planned as `phim bench` plans it (seed 0,
//! scenes numbered in the order given), each of its 20 trials' worlds drawn as the bench
//! draws them (3 cm ring noise, the world displaced) and the plan replayed open loop in
//! it. One character per trial: `.` Π clear, `t` clear although the target moved more
//! than 1 cm, `T` obstacles left in Π with the target moved more than 1 cm, `o` obstacles
//! left with the target in place, `X` a push infeasible. Then how far the plan moves the
//! target as planned, and the obstacles left in Π counted by whether the target moved.
//! Given in the bench's order, the rows are the bench's rows trial for trial.
//!
//! cargo run --release -p planner --example noisy_failures -- scenes/paper/S?.txt scenes/paper/M?.txt scenes/paper/M10.txt

use planner::experiment::mix;
use planner::pusher::{planning_scene, SimWorld};
use planner::{actions, execute, mcts};
use world::scene::{self, LoadOptions};
use world::Config;

const TRIALS: u64 = 20;

fn main() {
    let config = Config::default();
    let noise = execute::Noise::default();
    let (mut left_moved, mut left_in_place) = (0, 0);
    for (index, path) in std::env::args().skip(1).enumerate() {
        let loaded = scene::load(std::path::Path::new(&path), &config, LoadOptions::default())
            .unwrap_or_else(|e| fail(&e.to_string()))
            .scene;
        let planned = planning_scene(&loaded, &config);
        let plan = mcts::plan(&planned, &config, mix(&[0, index as u64])).unwrap_or_else(|e| fail(&e.to_string()));
        let Some(last) = plan.actions.last() else {
            println!("{}: no plan", planned.name);
            continue;
        };
        let mut line = String::new();
        for trial in 0..TRIALS {
            let draw = execute::draw(&loaded, &config, &noise, mix(&[0, index as u64, trial + 1]));
            let actual = planning_scene(&draw.actual, &config);
            let mut world = SimWorld::new(&actual, &config).unwrap_or_else(|e| fail(&e.to_string()));
            let mut poses = actions::scene_poses(&actual);
            let mut feasible = true;
            for a in &plan.actions {
                let out = world.push(&a.action.waypoints, a.action.yaw, config.pusher.speed);
                let out = out.unwrap_or_else(|e| fail(&e.to_string()));
                poses = actions::outcome_poses(&out);
                feasible = out.feasible;
                if !feasible {
                    break;
                }
            }
            if !feasible {
                line.push('X');
                continue;
            }
            let moved = distance(poses[0].0, actual.target.position) > 0.01;
            let left = actions::in_true_region(&actual, &poses, &config);
            if moved {
                left_moved += left;
            } else {
                left_in_place += left;
            }
            line.push(match (left, moved) {
                (0, false) => '.',
                (0, true) => 't',
                (_, true) => 'T',
                (_, false) => 'o',
            });
        }
        let target_moved = distance(last.objects[0].position, planned.target.position);
        println!("{:>4} {line}  target moved {:.1} mm as planned", planned.name, target_moved * 1e3);
    }
    println!("obstacles left in Π: {left_moved} with the target moved, {left_in_place} with it in place");
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn fail(message: &str) -> ! {
    eprintln!("{message}");
    std::process::exit(2);
}
