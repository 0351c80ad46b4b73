//! IK on 10,000 random reachable poses per Baxter arm (FK of random joints within limits,
//! seed fixed), each from random seed joints: success rate, median and p99 solve time.
//! The poses and seeds are also written to target/ik_problems_{side}.txt so that
//! bench/k-compare runs the `k` crate's solver on the very same problems.
//!
//! cargo bench -p robot --bench ik

use nalgebra::SVector;
use robot::baxter::{self, Side};
use robot::ik::IkOptions;
use std::fmt::Write as _;
use std::time::Instant;

fn main() {
    let n = 10_000;
    println!("| arm | poses | solved | success | median (µs) | p99 (µs) | mean (µs) | mean iterations |");
    println!("|---|---|---|---|---|---|---|---|");
    for side in [Side::Left, Side::Right] {
        let chain = baxter::arm(side, baxter::ELECTRIC_GRIPPER).unwrap();
        let mut state = 0x5eed_u64 + side as u64;
        let mut unit = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut random_q = || {
            SVector::<f64, 7>::from_fn(|i, _| {
                chain.joints[i].lower + (chain.joints[i].upper - chain.joints[i].lower) * unit()
            })
        };
        let problems: Vec<_> = (0..n).map(|_| (random_q(), random_q())).collect();
        let mut file = String::new();
        let options = IkOptions::default();
        let (mut times, mut solved, mut iterations) = (Vec::with_capacity(n), 0, 0);
        for (goal_q, seed) in &problems {
            let goal = chain.pose(goal_q);
            let t = Instant::now();
            let r = chain.inverse(&goal, seed, &options);
            times.push(t.elapsed().as_secs_f64() * 1e6);
            if let Ok(s) = r {
                solved += 1;
                iterations += s.iterations;
            }
            let (p, q) = (goal.translation.vector, goal.rotation);
            let _ = writeln!(
                file,
                "{} {} {} {} {} {} {} {}",
                p.x,
                p.y,
                p.z,
                q.i,
                q.j,
                q.k,
                q.w,
                seed.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(" ")
            );
        }
        let _ = std::fs::create_dir_all("../target");
        let _ = std::fs::write(format!("../target/ik_problems_{}.txt", side.name()), file);
        let mean = times.iter().sum::<f64>() / n as f64;
        times.sort_by(f64::total_cmp);
        println!(
            "| {} | {n} | {solved} | {:.2} % | {:.1} | {:.1} | {mean:.1} | {:.1} |",
            side.name(),
            100.0 * solved as f64 / n as f64,
            times[n / 2],
            times[n * 99 / 100],
            iterations as f64 / solved.max(1) as f64
        );
    }
}
