//! Can Baxter's right arm (electric gripper, 0.1577 m beyond right_hand) reach every
//! waypoint of the PHIM plans for the paper scenes, gripper horizontal and pointing along
//! the stick's heading at the push height? Prints one line per scene.
//!
//! cargo run --release -p phim --example reach

use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};
use robot::baxter::{self, Side};
use robot::ik::IkOptions;
use std::path::PathBuf;
use world::scene::{self, LoadOptions};
use world::Config;

fn main() {
    let config = Config::default();
    // PHIM_TOOL=0.025 checks the shipped URDF's placeholder gripper frame instead.
    let tool = std::env::var("PHIM_TOOL").ok().and_then(|t| t.parse().ok()).unwrap_or(baxter::ELECTRIC_GRIPPER);
    let arm = baxter::arm(Side::Right, tool).unwrap();
    let options =
        IkOptions { time_budget: std::time::Duration::from_millis(20), max_attempts: 2000, ..IkOptions::default() };
    let names: Vec<String> = (1..=5).map(|i| format!("S{i}")).chain((1..=10).map(|i| format!("M{i}"))).collect();
    let (mut total, mut reached) = (0, 0);
    for name in &names {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenes/paper/{name}.txt"));
        let s = scene::load(&path, &config, LoadOptions::default()).unwrap().scene;
        let plan = planner::mcts::plan(&s, &config, 0).unwrap();
        let z = s.shelf.table_top_z + s.pusher.height;
        let mut misses = Vec::new();
        let mut seed = nalgebra::SVector::<f64, 7>::from([0.3, -0.5, 0.0, 1.2, 0.0, 0.9, 0.0]);
        for (k, a) in plan.actions.iter().enumerate() {
            // Tool z along the stick's heading, tool x down: the gripper horizontal.
            let (c, sn) = (a.action.yaw.cos(), a.action.yaw.sin());
            let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
                Vector3::new(0.0, 0.0, -1.0),
                Vector3::new(-sn, c, 0.0),
                Vector3::new(c, sn, 0.0),
            ]));
            for (w, p) in a.action.waypoints.iter().enumerate() {
                total += 1;
                let goal =
                    Isometry3::from_parts(Translation3::new(p[0], p[1], z), UnitQuaternion::from_rotation_matrix(&r));
                match arm.inverse(&goal, &seed, &options) {
                    Ok(sol) => {
                        reached += 1;
                        seed = sol.joints;
                    }
                    Err(_) => misses.push(format!("action {} waypoint {w} ({:.3}, {:.3})", k + 1, p[0], p[1])),
                }
            }
        }
        println!(
            "{name}: {} actions; unreachable: {}",
            plan.actions.len(),
            if misses.is_empty() { "none".to_string() } else { misses.join(", ") }
        );
    }
    println!("{reached}/{total} waypoints reachable");
}
