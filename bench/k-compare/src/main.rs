//! The `k` crate's Jacobian IK on the very problems `cargo bench -p robot --bench ik`
//! solved: the same Baxter URDF, the same target poses and seed joints, the same
//! tolerances (1e-5 m, 1e-4 rad). The targets are for the electric gripper's tool frame,
//! 0.1577 m beyond `{side}_hand` along its z; k solves for `{side}_hand`, so each target
//! is moved back by that offset first.
//!
//!     cargo bench -p robot --bench ik          # writes target/ik_problems_{left,right}.txt
//!     cd bench/k-compare && cargo run --release

use k::nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use k::{InverseKinematicsSolver, SerialChain};
use std::time::Instant;

fn main() {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../robot/urdf/baxter.urdf");
    let tool = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.1577), UnitQuaternion::identity());
    println!("| solver | arm | poses | solved | success | median (µs) | p99 (µs) | mean (µs) |");
    println!("|---|---|---|---|---|---|---|---|");
    for (restarts, side) in [(false, "left"), (false, "right"), (true, "left"), (true, "right")] {
        let problems = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../target/").to_string() + &format!("ik_problems_{side}.txt"))
            .expect("run `cargo bench -p robot --bench ik` first");
        let chain = k::Chain::<f64>::from_urdf_file(urdf).expect("the Baxter URDF");
        let hand = chain.find(&format!("{side}_hand")).expect("the hand link");
        let arm = SerialChain::from_end(hand);
        let solver = k::JacobianIkSolver::new(1e-5, 1e-4, 0.5, 100);
        let limits: Vec<(f64, f64)> = arm.iter_joints().filter_map(|j| j.limits.map(|l| (l.min, l.max))).collect();
        let mut state = 0x6b_u64;
        let (mut times, mut solved, mut n) = (Vec::new(), 0, 0);
        for line in problems.lines() {
            let v: Vec<f64> = line.split_whitespace().map(|w| w.parse().unwrap()).collect();
            let goal = Isometry3::from_parts(Translation3::new(v[0], v[1], v[2]), UnitQuaternion::from_quaternion(Quaternion::new(v[6], v[3], v[4], v[5])));
            let target = goal * tool.inverse();
            arm.set_joint_positions_clamped(&v[7..14]);
            let t = Instant::now();
            let mut ok = solver.solve(&arm, &target).is_ok();
            // With restarts: up to 9 more tries from random joints within the limits, as
            // phim's solver does (k 0.32 has no restart wrapper of its own).
            for _ in 0..if restarts { 9 } else { 0 } {
                if ok {
                    break;
                }
                let q: Vec<f64> = limits
                    .iter()
                    .map(|&(lo, hi)| {
                        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                        lo + (hi - lo) * ((state >> 11) as f64 / (1u64 << 53) as f64)
                    })
                    .collect();
                arm.set_joint_positions_clamped(&q);
                ok = solver.solve(&arm, &target).is_ok();
            }
            times.push(t.elapsed().as_secs_f64() * 1e6);
            solved += ok as usize;
            n += 1;
        }
        let mean = times.iter().sum::<f64>() / n as f64;
        times.sort_by(f64::total_cmp);
        let name = if restarts { "k JacobianIkSolver, 10 tries" } else { "k JacobianIkSolver" };
        println!("| {name} | {side} | {n} | {solved} | {:.2} % | {:.1} | {:.1} | {mean:.1} |", 100.0 * solved as f64 / n as f64, times[n / 2], times[n * 99 / 100]);
    }
}
