//! Simulated pushes per second: S2's first sweep of the original PHIM plan, from a
//! restored snapshot each time (as the planner does per tree node), and the cost of a
//! snapshot and a restore.
//!
//! cargo bench -p world --bench push

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::PathBuf;
use world::scene::{self, LoadOptions};
use world::{Config, ShelfWorld};

/// From the tip (0.72, −0.30): 0.0825 m toward −y, 0.2405 m forward, 0.1881 m toward +y.
const S2_SWEEP: [[f64; 2]; 3] = [[0.72, -0.38249], [0.96045, -0.38249], [0.96045, -0.19438]];

fn s2_world(config: &Config) -> ShelfWorld {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    let scene = scene::load(&path, config, LoadOptions::default()).unwrap().scene;
    ShelfWorld::new(&scene, config).unwrap()
}

fn benches(c: &mut Criterion) {
    let config = Config::default();
    let mut world = s2_world(&config);
    let start = world.snapshot();
    let steps = world.push(&S2_SWEEP, config.pusher.speed).unwrap().steps;
    eprintln!("S2 first sweep: {steps} physics steps per push at dt {:.5} s", config.physics.dt);

    c.bench_function("push/s2_first_sweep", |b| {
        b.iter(|| {
            world.restore(&start);
            black_box(world.push(black_box(&S2_SWEEP), config.pusher.speed).unwrap())
        })
    });
    c.bench_function("step/s2_during_sweep", |b| {
        // Steps with the pusher in contact: restore the state halfway through the sweep.
        world.restore(&start);
        world.push(&S2_SWEEP[..2], config.pusher.speed).unwrap();
        let mid = world.snapshot();
        let mut n = 0;
        b.iter(|| {
            if n % 60 == 0 {
                world.restore(&mid);
            }
            n += 1;
            world.step();
        })
    });
    c.bench_function("snapshot/s2", |b| b.iter(|| black_box(world.snapshot())));
    c.bench_function("restore/s2", |b| b.iter(|| world.restore(black_box(&start))));
}

criterion_group! {
    name = push;
    config = Criterion::default().sample_size(30).measurement_time(std::time::Duration::from_secs(4));
    targets = benches
}
criterion_main!(push);
