//! The physics tuning table: for each time step, solver iteration count and push speed,
//! the cost of S2's first sweep and how far its outcome lands from a fine reference
//! (dt 1/960 s, 8 iterations, 0.1 m/s). Prints a Markdown table for docs/BENCHMARKS.md.
//!
//! cargo bench -p world --bench physics_tuning

use std::path::PathBuf;
use std::time::Instant;
use world::scene::{self, LoadOptions};
use world::{Config, PushOutcome, Scene, ShelfWorld};

const S2_SWEEP: [[f64; 2]; 3] = [[0.72, -0.38249], [0.96045, -0.38249], [0.96045, -0.19438]];

fn outcome(scene: &Scene, config: &Config, speed: f64) -> (PushOutcome, f64) {
    let mut world = ShelfWorld::new(scene, config).unwrap();
    let start = world.snapshot();
    let out = world.push(&S2_SWEEP, speed).unwrap();
    // Time enough pushes for a stable mean.
    let n = 40;
    let t = Instant::now();
    for _ in 0..n {
        world.restore(&start);
        std::hint::black_box(world.push(&S2_SWEEP, speed).unwrap());
    }
    (out, t.elapsed().as_secs_f64() / n as f64)
}

fn deviation(a: &PushOutcome, b: &PushOutcome) -> f64 {
    a.objects
        .iter()
        .zip(&b.objects)
        .map(|(p, q)| (p.position[0] - q.position[0]).hypot(p.position[1] - q.position[1]))
        .fold(0.0, f64::max)
}

fn main() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    let base = Config::default();
    let scene = scene::load(&path, &base, LoadOptions::default()).unwrap().scene;
    let with = |dt: f64, iterations: usize| {
        let mut c = base.clone();
        c.physics.dt = dt;
        c.physics.solver_iterations = iterations;
        c
    };
    let (reference, _) = outcome(&scene, &with(1.0 / 960.0, 8), 0.1);
    println!("| dt (s) | solver iterations | speed (m/s) | steps | pushes/s | worst object vs reference (mm) | vs dt/2 (mm) | feasible |");
    println!("|---|---|---|---|---|---|---|---|");
    for &speed in &[0.1, 0.2, 0.3] {
        for &hz in &[30.0, 60.0, 120.0, 240.0] {
            for &iterations in &[2, 4, 8] {
                let (out, secs) = outcome(&scene, &with(1.0 / hz, iterations), speed);
                let (half, _) = outcome(&scene, &with(0.5 / hz, iterations), speed);
                println!(
                    "| 1/{hz} | {iterations} | {speed} | {} | {:.0} | {:.1} | {:.1} | {} |",
                    out.steps,
                    1.0 / secs,
                    deviation(&out, &reference) * 1e3,
                    deviation(&out, &half) * 1e3,
                    out.feasible
                );
            }
        }
    }
}
