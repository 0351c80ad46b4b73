//! The twin process over real iceoryx2: it follows commands, publishes joint states and
//! the truth at its rate, and applies a scheduled disturbance.

use shm_types::process;
use shm_types::services::Services;
use shm_types::{arm, mode, JointCommand, JointState, TagPoses};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The executor's ready pose for S2: the gripper level in front of the shelf.
const START_JOINTS: [f64; 7] = [-0.5716, 0.2496, 0.3402, 2.5019, -1.2188, -1.5705, -1.2162];

/// Service names of this test's own (tests run in parallel).
fn unique_prefix(test: &str) -> String {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    format!("phim-test-sim-{test}-{}-{nanos}", std::process::id())
}

fn s2() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt")
}

#[test]
fn the_twin_process_follows_commands_and_reports_the_truth() {
    let prefix = unique_prefix("follows");
    let services = Services::with_prefix(&prefix);
    // Every party opens the services the same way (shm_types::process).
    let node = process::node().unwrap();
    let commands = process::service::<JointCommand>(&node, &services.joint_command).unwrap();
    let states = process::service::<JointState>(&node, &services.joint_state).unwrap();
    let truth = process::service::<TagPoses>(&node, &services.ground_truth).unwrap();
    let command_pub = commands.publisher_builder().create().unwrap();
    let state_sub = states.subscriber_builder().create().unwrap();
    let truth_sub = truth.subscriber_builder().buffer_size(16).create().unwrap();

    let start_joints = START_JOINTS;
    let s2 = s2();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_phim-sim"))
        .args([
            "--prefix",
            &prefix,
            "--scene",
            s2.to_str().unwrap(),
            "--rate",
            "100",
            "--max-seconds",
            "2.5",
            "--disturb-at",
            "1.0",
            "--disturb-offset",
            "0.03,0",
            "--joints",
            &start_joints.map(|q| q.to_string()).join(","),
        ])
        .env("IOX2_LOG_LEVEL", "Error")
        .spawn()
        .unwrap();
    let mut goal = START_JOINTS;
    goal[0] -= 0.2;
    let (mut first_truth, mut last_truth, mut last_state, mut states_seen) = (None, None, None, 0);
    let deadline = Instant::now() + Duration::from_secs(15);
    let mut seq = 0;
    while Instant::now() < deadline {
        seq += 1;
        let c = JointCommand { seq, arm: arm::RIGHT, mode: mode::POSITION, positions: goal, ..Default::default() };
        command_pub.loan_uninit().unwrap().write_payload(c).send().unwrap();
        while let Some(s) = state_sub.receive().unwrap() {
            s.validate().unwrap();
            last_state = Some(*s);
            states_seen += 1;
        }
        while let Some(t) = truth_sub.receive().unwrap() {
            t.validate().unwrap();
            first_truth.get_or_insert(*t);
            last_truth = Some(*t);
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(child.wait().unwrap().success());
    let state = last_state.expect("joint states arrived");
    assert!((state.positions[0] - goal[0]).abs() < 1e-9, "the arm reached the commanded joints: {:?}", state.positions);
    assert!(states_seen >= 100, "{states_seen} joint states in 2.5 s at 100 Hz (buffer 2 may drop some)");
    let (a, b) = (first_truth.unwrap(), last_truth.unwrap());
    assert_eq!(a.count, 8);
    // The scheduled disturbance moved everything 3 cm in x (the arm stayed clear of the cans).
    for (p, q) in a.tags().iter().zip(b.tags()) {
        assert!((q.x - p.x - 0.03).abs() < 2e-3 && (q.y - p.y).abs() < 2e-3, "{p:?} -> {q:?}");
    }
    assert!(b.stamp_ns > a.stamp_ns + 1_000_000_000);
}

/// At the physics rate (no `--rate`) the twin steps once per command as it arrives: the
/// executor's cycle is its step, in phase. Sixty commands sent 2 ms apart (a tenth of a
/// real period) take the twin a second of its time further, each one's positions the
/// joints after its step to the last bit, though the commands carry a velocity.
#[test]
fn at_the_physics_rate_the_twin_steps_once_per_command() {
    let prefix = unique_prefix("lockstep");
    let services = Services::with_prefix(&prefix);
    let node = process::node().unwrap();
    let command_pub = process::publisher::<JointCommand>(&node, &services.joint_command).unwrap();
    let state_sub = process::control_subscriber::<JointState>(&node, &services.joint_state).unwrap();
    let s2 = s2();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_phim-sim"))
        .args(["--prefix", &prefix, "--scene", s2.to_str().unwrap(), "--max-seconds", "30"])
        .args(["--joints", &START_JOINTS.map(|q| q.to_string()).join(",")])
        .env("IOX2_LOG_LEVEL", "Error")
        .spawn()
        .unwrap();
    // The twin is up once its first joint state arrives.
    let deadline = Instant::now() + Duration::from_secs(15);
    let first = loop {
        if let Some(s) = state_sub.receive().unwrap() {
            break *s;
        }
        assert!(Instant::now() < deadline, "no joint state from the twin");
        std::thread::sleep(Duration::from_millis(1));
    };
    let (mut states, mut exact) = (Vec::new(), 0);
    let commands: Vec<[f64; 7]> = (1..=60)
        .map(|k| {
            let mut q = START_JOINTS;
            q[0] += 1e-3 * k as f64;
            q
        })
        .collect();
    let sent = Instant::now();
    for (k, q) in commands.iter().enumerate() {
        let mut velocities = [0.0; 7];
        velocities[0] = 0.06;
        let c = JointCommand {
            seq: k as u64 + 1,
            arm: arm::RIGHT,
            mode: mode::POSITION,
            positions: *q,
            velocities,
            ..Default::default()
        };
        process::send(&command_pub, c).unwrap();
        std::thread::sleep(Duration::from_millis(2));
        while let Some(s) = state_sub.receive().unwrap() {
            states.push(*s);
        }
    }
    let took = sent.elapsed();
    std::thread::sleep(Duration::from_millis(50));
    while let Some(s) = state_sub.receive().unwrap() {
        states.push(*s);
    }
    let _ = child.kill();
    let _ = child.wait();
    for q in &commands {
        exact += states.iter().any(|s| s.positions == *q) as usize;
    }
    let twin_seconds = (states.last().unwrap().stamp_ns - first.stamp_ns) as f64 * 1e-9;
    assert_eq!(exact, commands.len(), "every command the joints after its step, exactly");
    assert!(took < Duration::from_millis(600), "the test sent too slowly to tell ({took:?})");
    assert!(twin_seconds >= 59.0 / 60.0 - 1e-6, "{twin_seconds} s of twin time for 60 commands in {took:?}");
}
