//! The client against a real ROS master (Debian's roscore) and real ROS tools (rostopic,
//! rospy): registration, TCPROS both ways, the MD5 handshake, latching, errors.

use ros1::msgs::{Bool, Header, JointCommand, JointState};
use ros1::roscore::Roscore;
use ros1::{Node, RosError, Time};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Polls `f` every 10 ms until it gives something or `seconds` pass.
fn within<T>(seconds: f64, mut f: impl FnMut() -> Option<T>) -> Option<T> {
    let until = Instant::now() + Duration::from_secs_f64(seconds);
    while Instant::now() < until {
        if let Some(v) = f() {
            return Some(v);
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    None
}

#[test]
fn our_publisher_reaches_our_subscriber_through_the_master() {
    let core = Roscore::start().unwrap();
    let a = Node::new(&core.uri, "phim_test_a").unwrap();
    let b = Node::new(&core.uri, "phim_test_b").unwrap();
    let publisher = a.advertise::<JointCommand>("/robot/limb/right/joint_command", false, true).unwrap();
    let subscriber = b.subscribe::<JointCommand>("/robot/limb/right/joint_command", 10).unwrap();
    assert!(within(5.0, || (publisher.subscribers() == 1).then_some(())).is_some(), "{:?}", subscriber.last_error());
    let command = JointCommand { mode: 1, command: vec![0.1, -0.2], names: vec!["right_s0".into(), "right_s1".into()] };
    for k in 0..5 {
        let mut c = command.clone();
        c.command[0] = k as f64;
        assert_eq!(publisher.publish(&c), 1);
    }
    let got: Vec<JointCommand> = (0..5).filter_map(|_| subscriber.recv_timeout(Duration::from_secs(2))).collect();
    assert_eq!(got.iter().map(|c| c.command[0]).collect::<Vec<_>>(), [0.0, 1.0, 2.0, 3.0, 4.0]);
    assert_eq!(got[4].names, command.names);
    // The publisher goes away: the subscriber's connection ends.
    drop(publisher);
    assert!(within(5.0, || (subscriber.publishers() == 0).then_some(())).is_some());
}

#[test]
fn a_subscriber_that_comes_later_is_connected_by_the_masters_update_and_gets_the_latched_message() {
    let core = Roscore::start().unwrap();
    let b = Node::new(&core.uri, "phim_test_late_sub").unwrap();
    let early = b.subscribe::<Bool>("/robot/set_super_enable", 4).unwrap();
    let a = Node::new(&core.uri, "phim_test_latcher").unwrap();
    let publisher = a.advertise::<Bool>("/robot/set_super_enable", true, true).unwrap();
    // The master tells the early subscriber about the new publisher (publisherUpdate).
    assert!(within(5.0, || (early.publishers() == 1).then_some(())).is_some(), "{:?}", early.last_error());
    publisher.publish(&Bool { data: true });
    assert_eq!(early.recv_timeout(Duration::from_secs(2)), Some(Bool { data: true }));
    let late = b.subscribe::<Bool>("/other", 1);
    assert!(late.is_ok());
    let c = Node::new(&core.uri, "phim_test_latecomer").unwrap();
    let latecomer = c.subscribe::<Bool>("/robot/set_super_enable", 4).unwrap();
    assert_eq!(latecomer.recv_timeout(Duration::from_secs(5)), Some(Bool { data: true }), "latched");
}

fn rostopic(core: &Roscore, args: &[&str]) -> Command {
    let mut c = Command::new("rostopic");
    c.args(args).envs(core.env()).stdin(Stdio::null());
    c
}

#[test]
fn rostopic_echoes_what_we_publish_and_we_receive_what_rostopic_publishes() {
    let core = Roscore::start().unwrap();
    let node = Node::new(&core.uri, "phim_test_interop").unwrap();
    let publisher = node.advertise::<JointState>("/robot/joint_states", false, true).unwrap();
    let echo = rostopic(&core, &["echo", "-n", "1", "/robot/joint_states"]).stdout(Stdio::piped()).spawn().unwrap();
    let state = JointState {
        header: Header { seq: 3, stamp: Time { secs: 12, nsecs: 5 }, frame_id: "base".into() },
        name: vec!["right_s0".into(), "right_e1".into()],
        position: vec![0.25, -1.5],
        velocity: vec![0.0, 0.0],
        effort: vec![],
    };
    assert!(within(20.0, || (publisher.subscribers() == 1).then_some(())).is_some(), "rostopic never connected");
    let stop = std::sync::atomic::AtomicBool::new(false);
    let publishing = std::thread::scope(|s| {
        let h = s.spawn(|| {
            while !stop.load(std::sync::atomic::Ordering::SeqCst) {
                publisher.publish(&state);
                std::thread::sleep(Duration::from_millis(20));
            }
        });
        let out = echo.wait_with_output().unwrap();
        stop.store(true, std::sync::atomic::Ordering::SeqCst);
        h.join().unwrap();
        out
    });
    let text = String::from_utf8_lossy(&publishing.stdout).to_string();
    for expected in ["secs: 12", "frame_id: \"base\"", "name: \n  - right_s0\n  - right_e1", "position: [0.25, -1.5]"] {
        assert!(text.contains(expected), "{expected:?} not in:\n{text}");
    }

    let subscriber = node.subscribe::<Bool>("/robot/set_super_enable", 4).unwrap();
    let mut pubber = rostopic(&core, &["pub", "-r", "10", "/robot/set_super_enable", "std_msgs/Bool", "data: true"])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let got = subscriber.recv_timeout(Duration::from_secs(20));
    let _ = pubber.kill();
    let _ = pubber.wait();
    assert_eq!(got, Some(Bool { data: true }), "{:?}", subscriber.last_error());
}

#[test]
fn a_publisher_of_another_type_is_refused_by_its_md5sum() {
    let core = Roscore::start().unwrap();
    let node = Node::new(&core.uri, "phim_test_md5").unwrap();
    // Same topic, another type: rostopic publishes std_msgs/Bool where we expect JointCommand.
    let subscriber = node.subscribe::<JointCommand>("/mixed", 4).unwrap();
    let mut pubber = rostopic(&core, &["pub", "-r", "10", "/mixed", "std_msgs/Bool", "data: true"])
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let error = within(20.0, || subscriber.last_error());
    let _ = pubber.kill();
    let _ = pubber.wait();
    let error = error.expect("an error for the mismatched type");
    // rospy compares the types before the sums; either way the connection is refused,
    // and the error says by whom and why.
    assert!(error.contains("refused the connection"), "{error}");
    assert!(error.contains("baxter_core_msgs/JointCommand") && error.contains("std_msgs/Bool"), "{error}");
    assert_eq!(subscriber.received(), 0);
}

#[test]
fn no_master_is_a_clear_error_within_seconds_and_a_bad_uri_says_what_is_wrong() {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let started = Instant::now();
    let error = Node::new(&format!("http://127.0.0.1:{port}"), "phim_alone").err().unwrap();
    assert!(started.elapsed() < Duration::from_secs(3), "{:?}", started.elapsed());
    assert!(matches!(error, RosError::MasterUnreachable { .. }), "{error}");
    assert!(error.to_string().starts_with(&format!("no ROS master at http://127.0.0.1:{port}")), "{error}");
    // An address that drops packets (TEST-NET-1, RFC 5737) times out instead of refusing.
    let started = Instant::now();
    assert!(Node::new("http://192.0.2.1:11311", "phim_alone").is_err());
    assert!(started.elapsed() < Duration::from_secs(4), "{:?}", started.elapsed());
    let bad = Node::new("localhost:11311", "phim_alone").err().unwrap();
    assert!(bad.to_string().contains("not an http:// URI"), "{bad}");
}

/// roslaunch runs the master and rosout in sessions of their own: with roscore killed
/// before it could stop them, dropping the handle still stops both.
#[test]
fn dropping_the_master_stops_what_roscore_started_even_when_roscore_is_gone() {
    let core = Roscore::start().unwrap();
    // Gone, or a zombie with no command line left to reap.
    let alive = |pid: libc::pid_t| std::fs::read(format!("/proc/{pid}/cmdline")).is_ok_and(|c| !c.is_empty());
    let started = within(5.0, || {
        let p = core.processes();
        (p.len() >= 2).then_some(p)
    });
    let started = started.expect("the master and rosout name the master's home in their arguments");
    let roscore = core.pid() as libc::pid_t;
    // SAFETY: a signal to the roscore this test started.
    unsafe { libc::kill(roscore, libc::SIGKILL) };
    assert!(within(5.0, || (!alive(roscore)).then_some(())).is_some(), "roscore still running");
    let orphans = core.processes();
    assert_eq!(orphans, started, "the master and rosout outlive roscore");
    drop(core);
    let left = within(5.0, || (!orphans.iter().any(|&p| alive(p))).then_some(()));
    let running: Vec<_> = orphans.iter().filter(|&&p| alive(p)).collect();
    assert!(left.is_some(), "still running after the drop: {running:?}");
}
