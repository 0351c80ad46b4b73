//! Planning time and plan length: every paper scene (default search, and the whole
//! 256-expansion budget), and generated scenes of 8 to 64 obstacles. Prints Markdown
//! tables for docs/BENCHMARKS.md.
//!
//! cargo bench -p planner --bench plan

use planner::mcts;
use std::path::PathBuf;
use std::time::Instant;
use world::scene::{self, GeneratorOptions, LoadOptions};
use world::Config;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    // The paper's planner, the stick: its figures in docs/BENCHMARKS.md; the arm's
    // planning time is measured by `phim plan` there.
    let config = Config::paper();
    let mut full = config.clone();
    full.planner.prune_longer = false;
    let names: Vec<String> = (1..=5).map(|i| format!("S{i}")).chain((1..=10).map(|i| format!("M{i}"))).collect();
    println!("| scene | obstacles in Π | actions | expansions | planning time (ms, median of 5) | full budget: expansions | full budget: time (ms) | full budget: actions |");
    println!("|---|---|---|---|---|---|---|---|");
    let (mut worst, mut worst_full) = (0.0f64, 0.0f64);
    for name in &names {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper").join(format!("{name}.txt"));
        let s = scene::load(&path, &config, LoadOptions::default()).unwrap().scene;
        let runs: Vec<_> = (0..5).map(|_| mcts::plan(&s, &config, 0).unwrap()).collect();
        let t = median(runs.iter().map(|p| p.planning_time_s * 1e3).collect());
        let f = mcts::plan(&s, &full, 0).unwrap();
        worst = worst.max(t);
        worst_full = worst_full.max(f.planning_time_s * 1e3);
        let p = &runs[0];
        println!(
            "| {name} | {} | {} | {} | {t:.0} | {} | {:.0} | {} |",
            p.initial_in_region,
            if p.success { p.actions.len().to_string() } else { "fail".into() },
            p.iterations,
            f.iterations,
            f.planning_time_s * 1e3,
            if f.success { f.actions.len().to_string() } else { "fail".into() }
        );
    }
    println!("\nslowest paper scene: {worst:.0} ms (default), {worst_full:.0} ms (full budget)\n");

    println!("| obstacles | scenes | planned | mean actions | mean time (ms) | max time (ms) | mean expansions |");
    println!("|---|---|---|---|---|---|---|");
    for n in [8, 16, 32, 64] {
        let seeds = 10;
        let (mut planned, mut actions, mut times, mut expansions) = (0, 0, Vec::new(), 0);
        for seed in 0..seeds {
            let o = GeneratorOptions { seed, obstacles: n, min_in_path: 3.min(n), ..Default::default() };
            let s = scene::generate(&o, &config).unwrap();
            let t = Instant::now();
            let p = mcts::plan(&s, &config, seed).unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            expansions += p.iterations;
            if p.success {
                planned += 1;
                actions += p.actions.len();
            }
        }
        let mean_actions = if planned > 0 { format!("{:.2}", actions as f64 / planned as f64) } else { "–".into() };
        println!(
            "| {n} | {seeds} | {planned} | {mean_actions} | {:.0} | {:.0} | {:.0} |",
            times.iter().sum::<f64>() / times.len() as f64,
            times.iter().cloned().fold(0.0, f64::max),
            expansions as f64 / seeds as f64
        );
    }
}
