//! The executor loop's cycle jitter at 1 kHz: the control loop of `phim executor` — the
//! executor's cycle, its command and status published over iceoryx2, absolute-deadline
//! sleeping through the iceoryx2 node — run for 100,000 cycles (100 s) on S2's PHIM plan,
//! open loop (the arm executes both sweeps and the grasp, then holds), perception fed at
//! 30 Hz. Lateness is how long after its deadline a cycle woke; a missed deadline is a
//! cycle that woke a whole period late or later.
//!
//! Each spin given (default 0 and 200 µs) is one run of the loop, one after the other:
//! sleeping to the deadline, and sleeping to `spin` before it and spinning the rest.
//!
//! cargo bench -p executor --bench loop_jitter [-- CYCLES [SPIN_US ...]]

use executor::pacing::Pacer;
use executor::{Executor, ExecutorOptions, Mode};
use perception_bridge::tags_of;
use planner::baselines::Method;
use planner_node::PlannerNode;
use robot::baxter::Side;
use shm_types::process;
use shm_types::services::Services;
use shm_types::{arm, ExecutorStatus, JointCommand, JointState};
use std::time::{Duration, Instant};
use world::scene::{self, LoadOptions};
use world::Config;

fn percentile(sorted: &[u64], q: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * q).round() as usize] as f64 / 1e3
}

fn main() {
    let numbers: Vec<u64> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let cycles = numbers.first().copied().unwrap_or(100_000) as usize;
    let spins = if numbers.len() > 1 { numbers[1..].to_vec() } else { vec![0, 200] };
    for spin in spins {
        run(cycles, Duration::from_micros(spin));
    }
}

fn run(cycles: usize, spin: Duration) {
    let rate = 1000.0;
    let config = Config::default();
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/paper/S2.txt");
    let scene = scene::load(std::path::Path::new(path), &config, LoadOptions::default()).unwrap().scene;
    let options = ExecutorOptions { mode: Mode::OpenLoop, rate, ..ExecutorOptions::default() };
    let policy = motion::Policy::baxter(Side::Right, &scene, &config).unwrap();
    let start = policy.ready(scene.pusher.tip[1]).unwrap();
    let mut executor = Executor::new(policy, options, arm::RIGHT, &scene, &config).unwrap();
    let tags = tags_of(&scene, 1, 0);
    let mut planner = PlannerNode::new(scene.clone(), config.clone(), Method::Phim, 0);
    planner.on_tags(&tags).unwrap();
    let plan = planner.poll().unwrap().unwrap();
    let js = JointState { arm: arm::RIGHT, positions: start.into(), ..JointState::default() };

    let prefix = format!("phim-bench-jitter-{}", std::process::id());
    let services = Services::with_prefix(&prefix);
    let node = process::node().unwrap();
    let commands = process::publisher::<JointCommand>(&node, &services.joint_command).unwrap();
    let status = process::publisher::<ExecutorStatus>(&node, &services.executor_status).unwrap();

    let mut lateness = Vec::with_capacity(cycles);
    let mut work = Vec::with_capacity(cycles);
    let mut pacer = Pacer::new(rate, spin);
    let mut late_by_a_period = 0usize;
    let mut states = [0usize; 5];
    for k in 0..cycles {
        let began = Instant::now();
        let now = pacer.now();
        executor.on_joint_state(now, &js).unwrap();
        if k % 33 == 0 {
            executor.on_tags(now, &shm_types::TagPoses { seq: k as u64 + 1, ..tags }).unwrap();
        }
        if k == 1 {
            executor.on_plan(now, &plan).unwrap();
        }
        let out = executor.cycle(now);
        if let Some(c) = out.command {
            commands.send_copy(c).unwrap();
        }
        if k % 10 == 0 {
            status.send_copy(out.status).unwrap();
        }
        states[(out.status.state as usize).min(4)] += 1;
        work.push(began.elapsed().as_nanos() as u64);
        match pacer.wait(|d| node.wait(d).is_ok()) {
            Some(late) => {
                if late >= Duration::from_secs_f64(1.0 / rate) {
                    late_by_a_period += 1;
                }
                lateness.push(late.as_nanos() as u64);
            }
            None => break,
        }
    }
    lateness.sort_unstable();
    work.sort_unstable();
    let row = |name: &str, v: &[u64]| {
        println!(
            "| {name} | {} | {:.1} | {:.1} | {:.1} | {:.1} |",
            v.len(),
            percentile(v, 0.5),
            percentile(v, 0.99),
            percentile(v, 0.999),
            *v.last().unwrap() as f64 / 1e3
        )
    };
    println!(
        "executor loop at {rate} Hz, {cycles} cycles, spinning the last {spin:?}: {} executing, {} holding, {} done",
        states[1], states[2], states[3]
    );
    println!("| what | cycles | p50 (µs) | p99 (µs) | p99.9 (µs) | max (µs) |");
    println!("|---|---|---|---|---|---|");
    row("wake-up lateness", &lateness);
    row("cycle work", &work);
    println!(
        "missed deadlines: {late_by_a_period} woke a period (1 ms) late or later; {} started after their deadline",
        pacer.missed
    );
}
