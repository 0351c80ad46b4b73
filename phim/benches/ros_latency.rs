//! The Baxter bridge's command path over a real ROS master: an executor's JointCommand
//! (iceoryx2) → `phim baxter` → baxter_core_msgs/JointCommand (TCPROS) → a subscriber
//! standing in for the robot. Latency per command (p50, p99, max) and the stream's jitter at
//! 100 Hz (the subscriber's arrival intervals against the 10 ms period), with TCP_NODELAY
//! on and off, interleaved in rounds.
//!
//! `cargo bench -p phim --bench ros_latency` (needs roscore: Debian's ros-core).

use ros1::msgs::{AssemblyState, EndEffectorState, JointCommand};
use ros1::roscore::Roscore;
use ros1::Node;
use shm_types::process;
use shm_types::services::Services;
use shm_types::{arm, gripper, mode};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

const PERIOD: Duration = Duration::from_millis(10);
const COMMANDS: u64 = 1500;
const ROUNDS: usize = 2;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

struct Bridge(Child);

impl Drop for Bridge {
    fn drop(&mut self) {
        // SAFETY: kill(2) on our own child.
        unsafe { libc::kill(self.0.id() as libc::pid_t, libc::SIGTERM) };
        let _ = self.0.wait();
    }
}

/// One run of `COMMANDS` commands: (latencies in ms, arrival intervals in ms).
fn run(core: &Roscore, nodelay: bool, round: usize) -> (Vec<f64>, Vec<f64>) {
    let prefix = format!("phim-bench-ros-{}-{round}-{nodelay}", std::process::id());
    // The robot's side: enabled, a calibrated gripper, and the command topic's subscriber.
    let robot = Node::new(&core.uri, &format!("bench_robot_{round}_{nodelay}")).unwrap();
    let state = robot.advertise::<AssemblyState>("/robot/state", true, true).unwrap();
    state.publish(&AssemblyState { ready: true, enabled: true, ..Default::default() });
    let grip = robot.advertise::<EndEffectorState>("/robot/end_effector/right_gripper/state", true, true).unwrap();
    grip.publish(&EndEffectorState { id: 65538, calibrated: 1, ..Default::default() });
    let commands = robot.subscribe::<JointCommand>("/robot/limb/right/joint_command", 4096).unwrap();

    let bridge = Bridge(
        Command::new(env!("CARGO_BIN_EXE_phim"))
            .args(["baxter", "--prefix", &prefix, "--ros-master", &core.uri, "--tcp-nodelay", &nodelay.to_string()])
            .stdin(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap(),
    );
    let node = process::node().unwrap();
    let publisher =
        process::publisher::<shm_types::JointCommand>(&node, &Services::with_prefix(&prefix).joint_command).unwrap();
    let until = Instant::now() + Duration::from_secs(20);
    while commands.publishers() == 0 {
        assert!(Instant::now() < until, "the bridge never published");
        std::thread::sleep(Duration::from_millis(10));
    }
    // The bridge subscribes to iceoryx2 before it connects to ROS: it is listening.
    std::thread::sleep(Duration::from_millis(300));
    let sent: Arc<Mutex<Vec<Instant>>> = Arc::new(Mutex::new(Vec::new()));
    let arrived = std::thread::scope(|scope| {
        // The robot's side takes each command as it comes, on a thread of its own.
        let receiver = scope.spawn(|| {
            let mut arrived: Vec<(u64, Instant)> = Vec::new();
            while let Some(c) = commands.recv_timeout(Duration::from_millis(500)) {
                arrived.push(((c.command[6] / 1e-4).round() as u64, Instant::now()));
            }
            arrived
        });
        let started = Instant::now();
        for seq in 0..COMMANDS {
            let deadline = started + PERIOD * seq as u32;
            std::thread::sleep(deadline.saturating_duration_since(Instant::now()));
            let mut c = shm_types::JointCommand {
                seq,
                arm: arm::RIGHT,
                mode: mode::POSITION,
                gripper: gripper::CLOSED,
                ..Default::default()
            };
            // The sequence number rides in a joint's position (1e-4 rad apart).
            c.positions[6] = seq as f64 * 1e-4;
            sent.lock().unwrap().push(Instant::now());
            process::send(&publisher, c).unwrap();
        }
        receiver.join().unwrap()
    });
    drop(bridge);
    let sent = sent.lock().unwrap();
    // The first arrival of each sequence number (the bridge may fill in a late one).
    let mut latencies = Vec::new();
    let mut seen = vec![false; COMMANDS as usize];
    let mut times = Vec::new();
    for (seq, at) in &arrived {
        if (*seq as usize) < seen.len() && !seen[*seq as usize] {
            seen[*seq as usize] = true;
            latencies.push(at.duration_since(sent[*seq as usize]).as_secs_f64() * 1e3);
            times.push(*at);
        }
    }
    let intervals = times.windows(2).map(|w| w[1].duration_since(w[0]).as_secs_f64() * 1e3).collect();
    (latencies, intervals)
}

fn main() {
    let core = Roscore::start().expect("roscore (Debian: apt-get install ros-core)");
    let mut results: Vec<(bool, Vec<f64>, Vec<f64>)> = Vec::new();
    for round in 0..ROUNDS {
        for nodelay in [true, false] {
            let (l, i) = run(&core, nodelay, round);
            eprintln!("round {round}, TCP_NODELAY {nodelay}: {} of {COMMANDS} arrived", l.len());
            results.push((nodelay, l, i));
        }
    }
    println!("| TCP_NODELAY | commands | latency p50 (ms) | p99 | max | interval p1 .. p99 (ms) | interval std (ms) |");
    println!("|---|---|---|---|---|---|---|");
    for nodelay in [true, false] {
        let mut l: Vec<f64> = results.iter().filter(|r| r.0 == nodelay).flat_map(|r| r.1.clone()).collect();
        let mut i: Vec<f64> = results.iter().filter(|r| r.0 == nodelay).flat_map(|r| r.2.clone()).collect();
        l.sort_by(f64::total_cmp);
        i.sort_by(f64::total_cmp);
        let mean = i.iter().sum::<f64>() / i.len() as f64;
        let std = (i.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / i.len() as f64).sqrt();
        println!(
            "| {} | {} | {:.3} | {:.3} | {:.3} | {:.2} .. {:.2} | {:.3} |",
            if nodelay { "on" } else { "off" },
            l.len(),
            percentile(&l, 0.5),
            percentile(&l, 0.99),
            l[l.len() - 1],
            percentile(&i, 0.01),
            percentile(&i, 0.99),
            std
        );
    }
}
