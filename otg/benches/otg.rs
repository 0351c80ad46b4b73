//! Calculation time of 7-DoF state-to-state problems: ours beside Ruckig (C++ through its
//! cxx wrapper) and rsruckig, the same problems interleaved in one run.
//!
//!     cargo bench -p otg --bench otg
//!
//! Two sets, as in Ruckig's own benchmark: starts and targets anywhere within the limits
//! (moving targets), and the same with jerk limits 10–100× lower. Symmetric limits only (the
//! C++ wrapper has no minimum limits). Each problem is timed alone, best of `REPEATS`, so a
//! preemption does not count as the problem's cost; mean and worst are over problems.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use std::hint::black_box;
use std::time::Instant;

const PROBLEMS: usize = 5_000;
const REPEATS: usize = 5;

struct Stats {
    times: Vec<f64>,
    failed: usize,
}

impl Stats {
    fn new() -> Self {
        Self { times: Vec::with_capacity(PROBLEMS), failed: 0 }
    }
    fn line(&mut self, name: &str) -> String {
        self.times.sort_by(f64::total_cmp);
        let n = self.times.len().max(1);
        let mean = self.times.iter().sum::<f64>() / n as f64;
        let median = self.times[n / 2];
        let p99 = self.times[(n * 99 / 100).min(n - 1)];
        let worst = self.times[n - 1];
        format!("| {name} | {mean:.2} | {median:.2} | {p99:.2} | {worst:.2} | {} |", self.failed)
    }
}

fn time<T>(mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut out = None;
    for _ in 0..REPEATS {
        let start = Instant::now();
        let r = black_box(f());
        best = best.min(start.elapsed().as_secs_f64() * 1e6);
        out = Some(r);
    }
    (best, out.unwrap())
}

fn main() {
    let mut cpp = CppRuckig::new();
    let mut rs = RsRuckig::new();
    for (kind, title) in [(Kind::StateToState, "state to state"), (Kind::LowJerk, "low jerk, moving boundary states")] {
        let mut rng = Rng::new(2024);
        let problems: Vec<_> = (0..PROBLEMS).map(|_| problem_with(&mut rng, kind, false)).collect();
        let (mut ours, mut c, mut r) = (Stats::new(), Stats::new(), Stats::new());
        let mut max_difference = 0.0f64;
        for p in &problems {
            let (t_ours, d_ours) = time(|| ours_duration(p));
            cpp.set(p);
            let (t_cpp, d_cpp) = time(|| cpp.calculate());
            let (t_rs, d_rs) = time(|| rs.duration(p));
            for (stats, t, d) in [(&mut ours, t_ours, d_ours), (&mut c, t_cpp, d_cpp), (&mut r, t_rs, d_rs)] {
                match d {
                    Some(_) => stats.times.push(t),
                    None => stats.failed += 1,
                }
            }
            if let (Some(a), Some(b)) = (d_ours, d_cpp) {
                max_difference = max_difference.max((a - b).abs() / b.max(1e-9));
            }
        }
        println!("\n{title}: {PROBLEMS} problems, 7 DoF, µs per calculation (best of {REPEATS} per problem)\n");
        println!("| implementation | mean | median | p99 | worst | failed |\n|---|---|---|---|---|---|");
        println!("{}", ours.line("otg (ours)"));
        println!("{}", c.line("Ruckig 0.19.4 (C++, cxx wrapper)"));
        println!("{}", r.line("rsruckig 3.0.1"));
        println!("\nlargest relative duration difference, ours vs Ruckig: {max_difference:.2e}");
    }
    waypoints();
}

/// Through waypoints (`otg::Passage`): the time to compute one, and its duration beside the
/// rest-to-rest chain through the same waypoints and, on a line, the line's own trajectory
/// (which ignores the waypoints). Ruckig's waypoints are in its closed-source Pro edition:
/// no peer in this run.
fn waypoints() {
    const CHAINS: usize = 400;
    let mut rng = Rng::new(77);
    let mut times = Stats::new();
    let (mut on_line, mut anywhere, mut straight) = (Vec::new(), Vec::new(), Vec::new());
    let mut count = 0;
    for i in 0..CHAINS {
        let (current, waypoints, target, limits) = waypoint_chain(&mut rng, i);
        count += waypoints.len();
        let start = Instant::now();
        let passage = black_box(otg::Passage::calculate(current, &waypoints, target, limits));
        times.times.push(start.elapsed().as_secs_f64() * 1e3);
        let (Ok(passage), Ok(chain)) = (passage, otg::Passage::rest_to_rest(current, &waypoints, target, limits))
        else {
            times.failed += 1;
            continue;
        };
        let ratio = passage.duration / chain.duration;
        if i % 2 == 0 {
            on_line.push(ratio);
            let direct = otg::Trajectory::calculate(&otg::Problem::new(current, target, limits)).unwrap();
            straight.push(passage.duration / direct.duration);
        } else {
            anywhere.push(ratio);
        }
    }
    let summary = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        let mean = v.iter().sum::<f64>() / v.len().max(1) as f64;
        format!("{mean:.3} | {:.3} | {:.3} | {:.3}", v[0], v[v.len() / 2], v[v.len() - 1])
    };
    println!("\nthrough waypoints: {CHAINS} chains, 7 DoF, {count} waypoints (1–6 per chain)\n");
    println!("| ms per passage | mean | median | p99 | worst | failed |\n|---|---|---|---|---|---|");
    println!("{}", times.line("otg::Passage::calculate"));
    println!("\n| duration ratio | mean | best | median | worst |\n|---|---|---|---|---|");
    println!("| on a line, to the rest-to-rest chain | {} |", summary(&mut on_line));
    println!("| anywhere, to the rest-to-rest chain | {} |", summary(&mut anywhere));
    println!("| on a line, to the line's own trajectory | {} |", summary(&mut straight));
}

fn ours_duration(p: &otg::Problem<DOF>) -> Option<f64> {
    ours(p).ok().map(|t| t.duration)
}
