//! The wire types: validation names what is wrong, and a message crosses processes over
//! real iceoryx2 shared memory intact.

use iceoryx2::prelude::*;
use shm_types::*;
use std::time::{Duration, Instant};

fn frame(seq: u64) -> TagPoses {
    let mut f = TagPoses::empty(seq, 1_000 * seq);
    f.count = 3;
    for i in 0..3 {
        f.tags[i] = Tag {
            id: i as u32,
            role: if i == 0 { role::TARGET } else { role::OBSTACLE },
            x: 0.8 + 0.01 * seq as f64,
            y: -0.3 + 0.1 * i as f64,
            z: 0.117,
            yaw: 0.0,
            quality: 1.0,
            flags: if i == 2 { tag_flags::STALE } else { 0 },
            _reserved: 0,
        };
    }
    f
}

#[test]
fn validation_accepts_good_messages_and_names_what_is_wrong() {
    assert_eq!(frame(1).validate(), Ok(()));
    let mut f = frame(1);
    f.tags[2].y = f64::NAN;
    assert!(
        matches!(f.validate(), Err(WireError::NotFinite { ref field, .. }) if field.to_string() == "tags[2]"),
        "{:?}",
        f.validate()
    );
    let mut f = frame(1);
    f.count = 65;
    assert!(matches!(f.validate(), Err(WireError::TooMany { count: 65, max: 64, .. })));
    let mut f = frame(1);
    f.tags[1].role = 9;
    let e = f.validate().unwrap_err();
    assert_eq!(e.to_string(), "TagPoses.tags[1].role: unknown code 9");
    let mut f = frame(1);
    f.tags[0].quality = 1.5;
    assert!(matches!(f.validate(), Err(WireError::OutOfRange { .. })));
    // Entries past the count are not looked at.
    let mut f = frame(1);
    f.tags[10].x = f64::INFINITY;
    assert_eq!(f.validate(), Ok(()));

    let mut c = JointCommand { arm: arm::RIGHT, ..Default::default() };
    assert_eq!(c.validate(), Ok(()));
    c.velocities[3] = f64::NAN;
    assert_eq!(c.validate().unwrap_err().to_string(), "JointCommand.velocities: NaN is not finite");
    c.velocities[3] = 0.0;
    c.mode = 7;
    assert!(matches!(c.validate(), Err(WireError::UnknownCode { .. })));
    let s = ExecutorStatus { state: 12, ..Default::default() };
    assert!(s.validate().is_err());
    let r = ReplanRequest { drift: f64::NEG_INFINITY, ..Default::default() };
    assert!(r.validate().is_err());
    let j = JointState { arm: 5, ..Default::default() };
    assert!(j.validate().is_err());
}

#[test]
fn plans_validate_their_actions_and_expected_poses() {
    let action = PlanAction {
        waypoint_count: 4,
        object_count: 2,
        yaw: 0.0,
        settle: 0.4,
        waypoints: [[0.7, -0.3]; MAX_WAYPOINTS],
        expected: [ObjectPose::default(); MAX_OBJECTS],
    };
    let mut p = Plan { count: 2, success: 1, actions: [action; MAX_ACTIONS], ..Plan::empty(1, 4) };
    assert_eq!(p.validate(), Ok(()));
    p.actions[1].waypoints[3][0] = f64::NAN;
    assert_eq!(p.validate().unwrap_err().to_string(), "Plan.actions[1].waypoints[3]: NaN is not finite");
    p.actions[1].waypoints[3][0] = 0.8;
    p.actions[1].settle = -0.1;
    assert_eq!(p.validate().unwrap_err().to_string(), "Plan.actions[1].settle: -0.1 is outside [0, 60]");
    p.actions[1].settle = 0.4;
    p.actions[0].waypoint_count = 9;
    assert!(matches!(p.validate(), Err(WireError::TooMany { field: "actions[].waypoint_count", .. })));
    p.actions[0].waypoint_count = 4;
    // The frame's poses the plan was made on are checked as the expected ones are.
    p.start_count = 3;
    p.start[2].y = f64::INFINITY;
    assert_eq!(p.validate().unwrap_err().to_string(), "Plan.start[2]: inf is not finite");
    p.start[2].y = 0.0;
    p.start_count = 66;
    assert!(matches!(p.validate(), Err(WireError::TooMany { field: "start_count", .. })));
}

#[test]
fn service_names_carry_the_wire_version_and_a_prefix() {
    let s = services::Services::with_prefix("test-42");
    assert_eq!(s.tag_poses, format!("test-42/v{}/perception/tag_poses", services::WIRE_VERSION));
    assert_ne!(s.plan, s.joint_command);
    assert_eq!(services::Services::default().plan, format!("phim/v{}/planner/plan", services::WIRE_VERSION));
}

const CHILD: &str = "PHIM_SHM_TEST_PUBLISH_TO";
const FRAMES: u64 = 20;

/// The child process: publish `FRAMES` frames on the service named in `CHILD`.
fn publish(name: &str) {
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let service =
        node.service_builder(&name.try_into().unwrap()).publish_subscribe::<TagPoses>().open_or_create().unwrap();
    let publisher = service.publisher_builder().create().unwrap();
    for seq in 1..=FRAMES {
        let sample = publisher.loan_uninit().unwrap();
        sample.write_payload(frame(seq)).send().unwrap();
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn tag_poses_cross_processes_intact() {
    if let Ok(name) = std::env::var(CHILD) {
        publish(&name);
        return;
    }
    // A name of its own, so tests in parallel (and other runs) never meet.
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let name = format!("phim-test-{}-{nanos}/tag_poses", std::process::id());
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let service = node
        .service_builder(&name.as_str().try_into().unwrap())
        .publish_subscribe::<TagPoses>()
        .open_or_create()
        .unwrap();
    let subscriber = service.subscriber_builder().create().unwrap();
    let mut child = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "tag_poses_cross_processes_intact", "--nocapture"])
        .env(CHILD, &name)
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut received = Vec::new();
    while Instant::now() < deadline && received.last().is_none_or(|&s| s < FRAMES) {
        while let Some(sample) = subscriber.receive().unwrap() {
            let f: TagPoses = *sample;
            f.validate().unwrap();
            assert_eq!(f, frame(f.seq), "frame {} arrived altered", f.seq);
            received.push(f.seq);
        }
        if child.try_wait().unwrap().is_some() && received.last().is_some_and(|&s| s == FRAMES) {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(child.wait().unwrap().success(), "the publishing process failed");
    assert!(received.len() >= (FRAMES / 2) as usize, "only {received:?} arrived");
    assert!(received.windows(2).all(|w| w[0] < w[1]), "in order: {received:?}");
    assert_eq!(received.last(), Some(&FRAMES));
}
