//! `phim run --robot baxter` against a real ROS master (Debian's roscore) and a rospy node
//! that stands in for the robot (tests/ros/baxter_standin.py): it enables on
//! /robot/set_super_enable, publishes /robot/joint_states at 100 Hz in the robot's own
//! order from a pose of its own, follows POSITION_MODE commands at the URDF's velocity
//! limits, drops out of command mode after 0.2 s without commands, and records everything
//! it receives (JSON lines) for the tests to check.

use ros1::roscore::Roscore;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// One pipeline at a time: on two cores, two would disturb each other's rate.
fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static ROBOT: std::sync::Mutex<()> = std::sync::Mutex::new(());
    ROBOT.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

const SCENE: &str = "phim/tests/data/clear.toml";
const JOINTS: [&str; 7] = ["right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2"];
const POSE: [f64; 7] = [0.1, -0.6, 0.2, 1.3, -0.1, 0.9, 0.3];

/// A test's directory: removed when the test passes, kept to read when it fails.
struct Dir(PathBuf);

impl Dir {
    fn new(test: &str) -> Dir {
        let d = std::env::temp_dir().join(format!("phim-baxter-{test}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Dir(d)
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// The stand-in robot, stopped when dropped.
struct StandIn {
    child: Child,
    record: PathBuf,
}

impl StandIn {
    fn start(core: &Roscore, dir: &Path, extra: &[&str]) -> StandIn {
        let record = dir.join("robot.jsonl");
        let pose = POSE.map(|q| q.to_string()).join(",");
        let child = Command::new("/usr/bin/python3")
            .arg(root().join("phim/tests/ros/baxter_standin.py"))
            .args(["--msg-dir", &root().join("ros1/msg/baxter_core_msgs").display().to_string()])
            .args(["--urdf", &root().join("robot/urdf/baxter.urdf").display().to_string()])
            .args(["--record", &record.display().to_string(), "--pose", &pose, "--max-seconds", "120"])
            .args(extra)
            .envs(core.env())
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(dir.join("standin.log")).unwrap())
            .spawn()
            .expect("/usr/bin/python3 with rospy (Debian: python3-rospy; .ci/run installs it)");
        let s = StandIn { child, record };
        let until = Instant::now() + Duration::from_secs(30);
        while !s.lines().iter().any(|l| l["kind"] == "start") {
            assert!(Instant::now() < until, "the stand-in did not start: see {}", dir.join("standin.log").display());
            std::thread::sleep(Duration::from_millis(50));
        }
        s
    }

    fn lines(&self) -> Vec<Value> {
        let text = std::fs::read_to_string(&self.record).unwrap_or_default();
        text.lines().filter_map(|l| serde_json::from_str(l).ok()).collect()
    }

    fn of_kind(&self, kind: &str) -> Vec<Value> {
        self.lines().into_iter().filter(|l| l["kind"] == kind).collect()
    }

    fn velocity_limits(&self) -> [f64; 7] {
        let start = self.of_kind("start").remove(0);
        JOINTS.map(|j| start["velocity_limits"][j].as_f64().unwrap())
    }
}

impl Drop for StandIn {
    fn drop(&mut self) {
        // SAFETY: kill(2) on our own child, not yet reaped.
        unsafe { libc::kill(self.child.id() as libc::pid_t, libc::SIGTERM) };
        let until = Instant::now() + Duration::from_secs(5);
        while matches!(self.child.try_wait(), Ok(None)) && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn phim_run(core_uri: &str, test: &str, extra: &[&str]) -> Command {
    let prefix = format!("phim-test-baxter-{test}-{}", std::process::id());
    let mut c = Command::new(env!("CARGO_BIN_EXE_phim"));
    c.args(["run", "--robot", "baxter", "--ros-master", core_uri, "--headless", "--prefix", &prefix])
        .args(["--scene", SCENE, "--perception", "scene", SCENE])
        .args(extra)
        .current_dir(root())
        .stdin(Stdio::null());
    c
}

fn positions(command: &Value) -> Vec<f64> {
    command["command"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn a_whole_run_streams_position_commands_from_the_robots_own_pose_within_the_limits() {
    let _one = one_at_a_time();
    let dir = Dir::new("whole");
    let core = Roscore::start().unwrap();
    let robot = StandIn::start(&core, &dir.0, &[]);
    let o = phim_run(&core.uri, "whole", &["--max-seconds", "90"]).output().unwrap();
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("plan and grasp executed"), "{out}");

    let commands = robot.of_kind("command");
    assert!(commands.len() > 500, "{} commands", commands.len());
    for c in &commands {
        assert_eq!(c["mode"], 1, "POSITION_MODE: {c}");
        assert_eq!(c["names"], serde_json::json!(JOINTS), "{c}");
        assert_eq!(c["followed"], true, "the robot was enabled first: {c}");
    }
    // The first command is the robot's own pose, measured.
    let first = positions(&commands[0]);
    for k in 0..7 {
        assert!((first[k] - POSE[k]).abs() < 0.01, "joint {k}: {} vs the robot's {}", first[k], POSE[k]);
    }
    // About 100 Hz, never a gap the robot would drop out of command mode for.
    let times: Vec<f64> = commands.iter().map(|c| c["t"].as_f64().unwrap()).collect();
    let rate = (commands.len() - 1) as f64 / (times[times.len() - 1] - times[0]);
    assert!((90.0..=110.0).contains(&rate), "{rate:.1} commands per second");
    let longest = times.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
    assert!(longest < 0.2, "a gap of {longest:.3} s");
    // No step faster than the limits the run used: the URDF's at the default 0.5 scale,
    // over one 10 ms period (5 % for the executor's and the bridge's rounding).
    let limits = robot.velocity_limits();
    let mut fastest = [0.0f64; 7];
    for w in commands.windows(2) {
        let (a, b) = (positions(&w[0]), positions(&w[1]));
        for k in 0..7 {
            fastest[k] = fastest[k].max((b[k] - a[k]).abs() / 0.01);
        }
    }
    for k in 0..7 {
        assert!(
            fastest[k] <= 0.5 * limits[k] * 1.05,
            "{}: {:.3} rad/s, limit {:.3}",
            JOINTS[k],
            fastest[k],
            0.5 * limits[k]
        );
    }
    assert!(fastest.iter().any(|v| *v > 0.1), "the arm moved: {fastest:?}");
    // The robot was enabled, the gripper calibrated, then closed to push, opened to
    // approach the target and closed on it.
    assert!(robot.of_kind("enable").iter().any(|e| e["data"] == true));
    let gripper: Vec<String> =
        robot.of_kind("gripper").iter().map(|g| g["command"].as_str().unwrap().to_string()).collect();
    assert_eq!(gripper.first().map(String::as_str), Some("calibrate"), "{gripper:?}");
    assert!(gripper.windows(2).any(|w| w == ["release", "grip"]), "{gripper:?}");
    assert!(robot.of_kind("gripper").iter().all(|g| g["sender"] == "phim" && g["id"] == 65538));
    // The robot never dropped out of command mode while the run streamed.
    let last = times[times.len() - 1];
    let dropped: Vec<f64> =
        robot.of_kind("command_timeout").iter().map(|t| t["t"].as_f64().unwrap()).filter(|t| *t < last).collect();
    assert!(dropped.is_empty(), "command timeouts during the run at {dropped:?}");
}

#[test]
fn joint_states_that_stop_hold_the_executor_which_says_so() {
    let _one = one_at_a_time();
    let dir = Dir::new("stale");
    let core = Roscore::start().unwrap();
    let robot = StandIn::start(&core, &dir.0, &["--stop-joint-states-after", "6"]);
    let o = phim_run(&core.uri, "stale", &["--max-seconds", "10"]).output().unwrap();
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(out.contains("holding: joint states stale"), "{out}");
    assert!(out.contains("no joint states from the robot for 0.1 s"), "{out}");
    // Held: the last second of commands stands still.
    let commands = robot.of_kind("command");
    let end = commands.last().unwrap()["t"].as_f64().unwrap();
    let tail: Vec<Vec<f64>> = commands.iter().filter(|c| c["t"].as_f64().unwrap() > end - 1.0).map(positions).collect();
    assert!(tail.len() > 50, "still commanded while holding: {}", tail.len());
    let moved = tail.windows(2).map(|w| (0..7).map(|k| (w[1][k] - w[0][k]).abs()).fold(0.0, f64::max));
    assert!(moved.fold(0.0, f64::max) < 1e-9, "the arm holds still");
}

#[test]
fn a_robot_that_does_not_enable_is_refused_with_a_clear_message() {
    let _one = one_at_a_time();
    let dir = Dir::new("disabled");
    let core = Roscore::start().unwrap();
    let robot = StandIn::start(&core, &dir.0, &["--refuse-enable"]);
    let started = Instant::now();
    let o = phim_run(&core.uri, "disabled", &["--max-seconds", "60"]).output().unwrap();
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(started.elapsed() < Duration::from_secs(20), "{:?}", started.elapsed());
    assert!(out.contains("the robot did not enable within 5 s: it reports enabled=false"), "{out}");
    assert!(out.contains("`phim baxter` exited early"), "{out}");
    assert!(robot.of_kind("command").iter().all(|c| c["followed"] == false), "nothing moved");
}

#[test]
fn no_ros_master_is_a_clear_error_within_seconds() {
    let _one = one_at_a_time();
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let uri = format!("http://127.0.0.1:{port}");
    let started = Instant::now();
    let o = phim_run(&uri, "nomaster", &["--max-seconds", "60"]).output().unwrap();
    let out = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(started.elapsed() < Duration::from_secs(15), "{:?}", started.elapsed());
    assert!(out.contains(&format!("no ROS master at {uri}")), "{out}");
    // The bridge alone says the same, at once.
    let started = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_phim")).args(["baxter", "--ros-master", &uri]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("phim baxter: error: no ROS master at"), "{}", text(&o));
    assert!(started.elapsed() < Duration::from_secs(4), "{:?}", started.elapsed());
}

/// CLOCK_MONOTONIC, the stand-in's clock (Python's time.monotonic()).
fn monotonic() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec it is given.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

#[test]
fn ctrl_c_brakes_to_rest_then_stops_publishing() {
    let _one = one_at_a_time();
    let dir = Dir::new("ctrlc");
    let core = Roscore::start().unwrap();
    let robot = StandIn::start(&core, &dir.0, &[]);
    let limits = robot.velocity_limits();
    let run = phim_run(&core.uri, "ctrlc", &["--max-seconds", "60"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the arm moves at a good fraction of its speed.
    let speed = |w: &[Value]| {
        (0..7).map(|k| (positions(&w[1])[k] - positions(&w[0])[k]).abs() / 0.01 / limits[k]).fold(0.0, f64::max)
    };
    let until = Instant::now() + Duration::from_secs(40);
    let signalled_at = loop {
        let commands = robot.of_kind("command");
        if commands.len() > 2 && speed(&commands[commands.len() - 2..]) > 0.2 {
            break monotonic();
        }
        assert!(Instant::now() < until, "the arm never moved");
        std::thread::sleep(Duration::from_millis(20));
    };
    // SAFETY: kill(2) on our own child.
    unsafe { libc::kill(run.id() as libc::pid_t, libc::SIGINT) };
    let o = run.wait_with_output().unwrap();
    assert!(!o.status.success(), "interrupted");
    std::thread::sleep(Duration::from_millis(500));
    let commands = robot.of_kind("command");
    let after: Vec<&Value> = commands.iter().filter(|c| c["t"].as_f64().unwrap() >= signalled_at).collect();
    assert!(after.len() > 5, "a brake, not a stop: {} commands after the signal", after.len());
    // A jerk-limited brake: an arm still accelerating speeds up a little before it slows
    // (it cannot drop its acceleration at once), then slows steadily to rest; never beyond
    // the acceleration limit (2 rad/s², the config's), every joint at rest at the end.
    let p: Vec<Vec<f64>> = after.iter().map(|c| positions(c)).collect();
    let v: Vec<Vec<f64>> = p.windows(2).map(|w| (0..7).map(|k| (w[1][k] - w[0][k]) / 0.01).collect()).collect();
    for w in v.windows(2) {
        for k in 0..7 {
            let a = (w[1][k] - w[0][k]) / 0.01;
            assert!(a.abs() <= 2.0 * 1.05, "{}: {a:.2} rad/s² in {v:?}", JOINTS[k]);
        }
    }
    let speeds: Vec<f64> = v.iter().map(|v| (0..7).map(|k| v[k].abs() / limits[k]).fold(0.0, f64::max)).collect();
    let peak = speeds.iter().cloned().enumerate().fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a }).0;
    assert!(speeds[peak..].windows(2).all(|w| w[1] <= w[0] + 1e-9), "slowing to rest after the peak: {speeds:?}");
    assert!(speeds.last().unwrap() < &1e-3, "at rest at the end: {speeds:?}");
    // Then silence: the robot dropped out of command mode after the last command.
    let last = commands.last().unwrap()["t"].as_f64().unwrap();
    assert!(robot.of_kind("command_timeout").iter().any(|t| t["t"].as_f64().unwrap() > last), "streaming stopped");
    assert!(text(&o).contains("after braking"), "{}", text(&o));
}
