//! Random messages, as a corrupted or hostile publisher could write them: validation never
//! panics, and what it lets through is what the readers rely on (counts within the
//! arrays, codes known, every number used finite and in range).

use fuzz_input::{cases, no_panic, Mutator};
use shm_types::*;

fn tag(m: &mut Mutator) -> Tag {
    Tag {
        id: m.count(70),
        role: m.count(3),
        x: m.f64(),
        y: m.f64(),
        z: m.f64(),
        yaw: m.f64(),
        quality: m.f64(),
        flags: m.count(3),
        _reserved: 0,
    }
}

fn frame(m: &mut Mutator) -> TagPoses {
    let mut f = TagPoses::empty(m.next_u64(), m.next_u64());
    f.count = m.count(MAX_TAGS as u32);
    for k in 0..MAX_TAGS.min(8 + m.below(MAX_TAGS)) {
        f.tags[k] = tag(m);
    }
    f
}

fn plan(m: &mut Mutator) -> Box<Plan> {
    let mut p = Box::new(Plan::empty(m.next_u64(), m.next_u64()));
    (p.count, p.success, p.replan_seq) = (m.count(MAX_ACTIONS as u32), m.count(1), m.next_u64());
    for a in p.actions.iter_mut().take(1 + m.below(4)) {
        (a.waypoint_count, a.object_count, a.yaw) =
            (m.count(MAX_WAYPOINTS as u32), m.count(MAX_OBJECTS as u32), m.f64());
        for w in a.waypoints.iter_mut() {
            *w = [m.f64(), m.f64()];
        }
        for e in a.expected.iter_mut().take(12) {
            *e = ObjectPose { id: m.count(70), _reserved: 0, x: m.f64(), y: m.f64(), yaw: m.f64() };
        }
    }
    p
}

fn in_range(v: f64, max: f64) -> bool {
    v.is_finite() && v.abs() <= max
}

#[test]
fn a_tag_frame_that_validates_holds_only_known_roles_and_finite_poses() {
    let accepted = no_panic(1, cases(20_000), frame, |f| {
        let ok = f.validate().is_ok();
        if ok {
            assert!(f.tags().len() == f.count as usize && f.tags().len() <= MAX_TAGS);
            for t in f.tags() {
                assert!([role::TARGET, role::OBSTACLE, role::WALL].contains(&t.role), "{t:?}");
                assert!([t.x, t.y, t.z].iter().all(|&v| in_range(v, MAX_DISTANCE)), "{t:?}");
                assert!(t.yaw.is_finite() && (0.0..=1.0).contains(&t.quality), "{t:?}");
            }
        }
        ok
    });
    assert!(accepted > 0, "some frames are valid: the generator reaches both sides");
}

#[test]
fn a_plan_that_validates_has_its_counts_within_the_arrays_and_finite_geometry() {
    let accepted = no_panic(2, cases(20_000), plan, |p| {
        let ok = p.validate().is_ok();
        if ok {
            assert!(p.count as usize <= MAX_ACTIONS && p.success <= 1);
            for a in &p.actions[..p.count as usize] {
                assert!(a.waypoint_count as usize <= MAX_WAYPOINTS && a.object_count as usize <= MAX_OBJECTS);
                let waypoints = a.waypoints[..a.waypoint_count as usize].iter().flatten();
                assert!(waypoints.copied().all(|v| in_range(v, MAX_DISTANCE)), "{a:?}");
                for e in &a.expected[..a.object_count as usize] {
                    assert!(in_range(e.x, MAX_DISTANCE) && in_range(e.y, MAX_DISTANCE));
                    assert!(e.yaw.is_finite());
                }
            }
        }
        ok
    });
    assert!(accepted > 0);
}

#[test]
fn joint_messages_requests_and_statuses_that_validate_are_finite_with_known_codes() {
    let joints = |m: &mut Mutator| -> [f64; ARM_JOINTS] { std::array::from_fn(|_| m.f64()) };
    let command = |m: &mut Mutator| JointCommand {
        seq: m.next_u64(),
        stamp_ns: m.next_u64(),
        arm: m.count(1),
        mode: m.count(1),
        gripper: m.count(1),
        _reserved: 0,
        positions: joints(m),
        velocities: joints(m),
        accelerations: joints(m),
    };
    let accepted = no_panic(3, cases(20_000), command, |c| {
        let ok = c.validate().is_ok();
        if ok {
            assert!(c.positions.iter().all(|&q| in_range(q, MAX_JOINT)));
            assert!(c.velocities.iter().chain(&c.accelerations).all(|v| v.is_finite()));
            assert!(c.arm <= 1 && c.mode <= 1 && c.gripper <= 1);
        }
        ok
    });
    assert!(accepted > 0);
    let state = |m: &mut Mutator| JointState {
        seq: m.next_u64(),
        stamp_ns: m.next_u64(),
        arm: m.count(1),
        robot_state: m.count(3),
        positions: joints(m),
        velocities: joints(m),
    };
    no_panic(4, cases(20_000), state, |s| {
        let ok = s.validate().is_ok();
        assert!(!ok || s.positions.iter().chain(&s.velocities).all(|v| v.is_finite()));
        assert!(!ok || s.robot_state <= shm_types::robot_state::ERROR, "{s:?}");
        ok
    });
    let request = |m: &mut Mutator| ReplanRequest {
        seq: m.next_u64(),
        stamp_ns: m.next_u64(),
        reason: m.count(3),
        has_tip: m.count(1),
        drift: m.f64(),
        plan_id: m.next_u64(),
        tip: [m.f64(), m.f64()],
    };
    no_panic(5, cases(20_000), request, |r| {
        let ok = r.validate().is_ok();
        assert!(!ok || (r.drift.is_finite() && r.tip.iter().all(|&v| in_range(v, MAX_DISTANCE))));
        ok
    });
    let status = |m: &mut Mutator| ExecutorStatus {
        stamp_ns: m.next_u64(),
        plan_id: m.next_u64(),
        state: m.count(4),
        action_index: m.count(MAX_ACTIONS as u32),
        action_count: m.count(MAX_ACTIONS as u32),
        hold: m.count(5),
        replans: m.count(8),
        rejected: m.count(8),
        max_drift: m.f64(),
    };
    no_panic(6, cases(20_000), status, |s| {
        let ok = s.validate().is_ok();
        assert!(!ok || (s.max_drift.is_finite() && !state::name(s.state).is_empty()));
        ok
    });
}
