//! Simulated arm pushes per second: every paper scene's first planned action, executed
//! by the arm's whole body from a restored snapshot (as the planner does per tree node:
//! out of the shelf, the joint move to the entry, the sweep, the objects settling).
//!
//! cargo bench -p planner --bench arm_push

use criterion::{criterion_group, criterion_main, Criterion};
use planner::actions::Action;
use planner::mcts;
use planner::pusher::{planning_scene, SimWorld};
use std::hint::black_box;
use std::path::PathBuf;
use world::scene::{self, LoadOptions};
use world::Config;

fn first_actions(config: &Config) -> Vec<(String, SimWorld, Action)> {
    let names = (1..=5).map(|i| format!("S{i}")).chain((1..=10).map(|i| format!("M{i}")));
    names
        .map(|name| {
            let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenes/paper/{name}.txt"));
            let s = scene::load(&path, config, LoadOptions::default()).unwrap().scene;
            let plan = mcts::plan(&s, config, 0).unwrap();
            let action = plan.actions[0].action.clone();
            let world = SimWorld::new(&planning_scene(&s, config), config).unwrap();
            (name, world, action)
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let mut config = Config::default();
    config.planner.threads = 1;
    let speed = config.pusher.speed;
    let mut scenes = first_actions(&config);
    for (name, world, action) in &mut scenes {
        let start = world.snapshot();
        let steps = world.try_action(&start, action, speed).unwrap().0.steps;
        eprintln!("{name}: first action, {steps} physics steps");
    }
    let starts: Vec<_> = scenes.iter().map(|(_, w, _)| w.snapshot()).collect();
    c.bench_function("arm_push/s2_first_action", |b| {
        let (_, world, action) = &mut scenes[1];
        b.iter(|| black_box(world.try_action(&starts[1], action, speed).unwrap()))
    });
    c.bench_function("arm_push/paper_first_actions_15", |b| {
        b.iter(|| {
            for ((_, world, action), start) in scenes.iter_mut().zip(&starts) {
                black_box(world.try_action(start, action, speed).unwrap());
            }
        })
    });
}

criterion_group! {
    name = arm_push;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(6));
    targets = benches
}
criterion_main!(arm_push);
