//! The Baxter arms: forward kinematics against an independent hand computation, IK round
//! trips, limits, unreachable poses, Cartesian segments.

// The URDF writes its angles as literals (1.57079632679, -0.7854): kept as written.
#![allow(clippy::approx_constant)]

use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};
use robot::baxter::{self, Side};
use robot::cartesian::SegmentOptions;
use robot::ik::{IkError, IkOptions};
use std::time::Duration;

/// By hand: the right arm's joints as written in robot/urdf/baxter.urdf — each origin's
/// (xyz, rpy), every axis z — composed as plain 4×4 matrices
/// T = Trans(xyz)·Rz(yaw)·Ry(pitch)·Rx(roll)·Rz(q) (URDF's rpy convention), with no
/// nalgebra and no URDF parser. Fixed joints: torso_t0 (identity), right_torso_arm_mount,
/// and after w2 right_hand (z 0.11355) then the tool 0.025 m.
const RIGHT: [([f64; 3], [f64; 3], bool); 10] = [
    ([0.024645, -0.219645, 0.118588], [0.0, 0.0, -0.7854], false),
    ([0.055695, 0.0, 0.011038], [0.0, 0.0, 0.0], true),
    ([0.069, 0.0, 0.27035], [-1.57079632679, 0.0, 0.0], true),
    ([0.102, 0.0, 0.0], [1.57079632679, 0.0, 1.57079632679], true),
    ([0.069, 0.0, 0.26242], [-1.57079632679, -1.57079632679, 0.0], true),
    ([0.10359, 0.0, 0.0], [1.57079632679, 0.0, 1.57079632679], true),
    ([0.01, 0.0, 0.2707], [-1.57079632679, -1.57079632679, 0.0], true),
    ([0.115975, 0.0, 0.0], [1.57079632679, 0.0, 1.57079632679], true),
    ([0.0, 0.0, 0.11355], [0.0, 0.0, 0.0], false),
    ([0.0, 0.0, 0.025], [0.0, 0.0, 0.0], false),
];
/// The left arm differs only in its mount (mirrored in y, yaw +45°).
const LEFT_MOUNT: ([f64; 3], [f64; 3], bool) = ([0.024645, 0.219645, 0.118588], [0.0, 0.0, 0.7854], false);

type M4 = [[f64; 4]; 4];

fn mul(a: &M4, b: &M4) -> M4 {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn rot(axis: usize, t: f64) -> M4 {
    let (s, c) = t.sin_cos();
    let mut m = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]];
    let (i, j) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    m[i][i] = c;
    m[j][j] = c;
    m[i][j] = -s;
    m[j][i] = s;
    m
}

fn by_hand(joints: &[([f64; 3], [f64; 3], bool)], q: &[f64; 7]) -> M4 {
    let mut t = rot(2, 0.0);
    let mut k = 0;
    for &(xyz, rpy, moving) in joints {
        let mut trans = rot(2, 0.0);
        (trans[0][3], trans[1][3], trans[2][3]) = (xyz[0], xyz[1], xyz[2]);
        t = mul(&t, &trans);
        t = mul(&t, &mul(&rot(2, rpy[2]), &mul(&rot(1, rpy[1]), &rot(0, rpy[0]))));
        if moving {
            t = mul(&t, &rot(2, q[k]));
            k += 1;
        }
    }
    t
}

fn random_q(chain: &robot::Chain<7>, state: &mut u64) -> SVector<f64, 7> {
    SVector::from_fn(|i, _| {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let u = (*state >> 11) as f64 / (1u64 << 53) as f64;
        let j = &chain.joints[i];
        j.lower + (j.upper - j.lower) * u
    })
}

#[test]
fn forward_kinematics_matches_the_hand_computation_for_both_arms() {
    let mut left_joints = RIGHT;
    left_joints[0] = LEFT_MOUNT;
    for (side, joints) in [(Side::Right, RIGHT), (Side::Left, left_joints)] {
        let chain = baxter::arm(side, baxter::SHIPPED_GRIPPER).unwrap();
        assert_eq!(chain.joints.iter().map(|j| j.name.as_str()).collect::<Vec<_>>()[0], format!("{}_s0", side.name()));
        let mut state = 5;
        for trial in 0..50 {
            let q = if trial == 0 { SVector::zeros() } else { random_q(&chain, &mut state) };
            let expected = by_hand(&joints, &q.into());
            let pose = chain.pose(&q).to_homogeneous();
            for i in 0..3 {
                for j in 0..4 {
                    assert!(
                        (pose[(i, j)] - expected[i][j]).abs() < 1e-9,
                        "{side:?} q {q:?}: [{i}][{j}] {} vs {}",
                        pose[(i, j)],
                        expected[i][j]
                    );
                }
            }
        }
    }
    // At zero the arms mirror each other in y.
    let (r, l) = (baxter::arm(Side::Right, 0.025).unwrap(), baxter::arm(Side::Left, 0.025).unwrap());
    let (pr, pl) = (r.pose(&SVector::zeros()).translation.vector, l.pose(&SVector::zeros()).translation.vector);
    assert!((pr.x - pl.x).abs() < 1e-4 && (pr.y + pl.y).abs() < 1e-4 && (pr.z - pl.z).abs() < 1e-9, "{pr:?} {pl:?}");
}

#[test]
fn the_jacobian_matches_finite_differences() {
    let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
    let mut state = 9;
    for _ in 0..20 {
        let q = random_q(&chain, &mut state);
        let jac = chain.jacobian(&q);
        let p0 = chain.pose(&q);
        for k in 0..7 {
            let mut dq = q;
            dq[k] += 1e-7;
            let p1 = chain.pose(&dq);
            let v = (p1.translation.vector - p0.translation.vector) / 1e-7;
            let w = (p1.rotation * p0.rotation.inverse()).scaled_axis() / 1e-7;
            for r in 0..3 {
                assert!((jac[(r, k)] - v[r]).abs() < 1e-5 && (jac[(r + 3, k)] - w[r]).abs() < 1e-5, "joint {k}");
            }
        }
    }
}

#[test]
fn ik_round_trips_random_poses_within_limits() {
    for side in [Side::Left, Side::Right] {
        let chain = baxter::arm(side, baxter::ELECTRIC_GRIPPER).unwrap();
        let options = IkOptions::default();
        let mut state = 77;
        let (mut solved, n) = (0, 300);
        for _ in 0..n {
            let goal = chain.pose(&random_q(&chain, &mut state));
            let seed = random_q(&chain, &mut state);
            if let Ok(sol) = chain.inverse(&goal, &seed, &options) {
                solved += 1;
                assert!(chain.within_limits(&sol.joints, 0.0), "{:?}", sol.joints);
                let reached = chain.pose(&sol.joints);
                assert!((reached.translation.vector - goal.translation.vector).norm() <= 1e-5);
                assert!((reached.rotation * goal.rotation.inverse()).angle() <= 1e-4);
            }
        }
        assert!(solved as f64 >= 0.99 * n as f64, "{side:?}: {solved}/{n}");
    }
}

#[test]
fn ik_from_a_nearby_seed_stays_near_it() {
    let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
    let mut state = 3;
    for _ in 0..50 {
        let q = random_q(&chain, &mut state);
        let goal = chain.pose(&q);
        let seed = q + SVector::from_element(0.02);
        let sol = chain.inverse(&goal, &chain.clamp_to_limits(seed), &IkOptions::default()).unwrap();
        assert_eq!(sol.attempts, 1);
        assert!((sol.joints - q).abs().max() < 0.1, "{:?} vs {q:?}", sol.joints);
    }
}

#[test]
fn an_unreachable_pose_is_an_error_within_the_budget() {
    let chain = baxter::arm(Side::Left, baxter::ELECTRIC_GRIPPER).unwrap();
    let far = Isometry3::from_parts(Translation3::new(3.0, 0.0, 0.5), UnitQuaternion::identity());
    let budget = Duration::from_millis(5);
    let e =
        chain.inverse(&far, &SVector::zeros(), &IkOptions { time_budget: budget, ..IkOptions::default() }).unwrap_err();
    match e {
        IkError::Unreachable { position_error, elapsed, attempts, .. } => {
            assert!(position_error > 1.0, "{position_error}");
            assert!(elapsed < budget + Duration::from_millis(5), "{elapsed:?}");
            assert!(attempts > 1);
        }
        other => panic!("{other:?}"),
    }
    let nan = Isometry3::from_parts(Translation3::new(f64::NAN, 0.0, 0.5), UnitQuaternion::identity());
    assert_eq!(chain.inverse(&nan, &SVector::zeros(), &IkOptions::default()).unwrap_err(), IkError::NotFinite);
}

#[test]
fn free_yaw_reaches_a_pose_turned_about_world_z() {
    let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
    let mut state = 11;
    let options = IkOptions { free_yaw: true, ..IkOptions::default() };
    let mut solved = 0;
    for _ in 0..50 {
        let goal = chain.pose(&random_q(&chain, &mut state));
        // Any heading about world z is as good: ask for the pose turned by 0.7 rad.
        let turned = Isometry3::from_parts(
            goal.translation,
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7) * goal.rotation,
        );
        if let Ok(sol) = chain.inverse(&turned, &random_q(&chain, &mut state), &options) {
            solved += 1;
            let r = chain.pose(&sol.joints);
            assert!((r.translation.vector - goal.translation.vector).norm() < 1e-5);
            // The tool's tilt (its z axis against world z) is the asked one.
            let (a, b) = (r.rotation * Vector3::z(), turned.rotation * Vector3::z());
            assert!((a.z - b.z).abs() < 1e-3, "{a:?} {b:?}");
        }
    }
    assert!(solved >= 48, "{solved}/50");
}

#[test]
fn a_straight_gripper_motion_stays_on_the_line_with_bounded_joint_steps() {
    let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
    // A gripper pose in front of the robot, then 10 cm straight ahead (the arm would be
    // fully stretched 14.7 cm ahead).
    let start_q = SVector::<f64, 7>::from([0.3, -0.6, 0.3, 1.4, -0.2, 0.8, 0.1]);
    let start = chain.pose(&start_q);
    let goal = Isometry3::from_parts(
        Translation3::from(start.translation.vector + Vector3::new(0.1, 0.0, 0.0)),
        start.rotation,
    );
    let options = SegmentOptions::default();
    let path = chain.straight_line(&start_q, &goal, &options).unwrap();
    assert!(path.len() > 2);
    let (a, b) = (start.translation.vector, goal.translation.vector);
    for w in path.windows(2) {
        assert!((w[1] - w[0]).abs().max() <= options.max_joint_step + 1e-12);
        assert!(chain.within_limits(&w[1], 0.0));
        for t in [0.0, 0.25, 0.5, 0.75, 1.0] {
            let p = chain.pose(&(w[0] * (1.0 - t) + w[1] * t)).translation.vector;
            let s = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
            assert!(
                (p - (a + (b - a) * s)).norm() <= 0.003,
                "{:.2} mm off the line",
                (p - (a + (b - a) * s)).norm() * 1e3
            );
        }
    }
    let end = chain.pose(path.last().unwrap());
    assert!((end.translation.vector - b).norm() < 1e-5);
    // Two metres out is not reachable: the first unreachable point is reported.
    let far = Isometry3::from_parts(
        Translation3::from(start.translation.vector + Vector3::new(2.0, 0.0, 0.0)),
        start.rotation,
    );
    match chain.straight_line(&start_q, &far, &options) {
        Err(robot::cartesian::SegmentError::Unreachable { fraction, point, .. }) => {
            assert!(fraction > 0.0 && fraction < 0.5, "{fraction}");
            assert!(point.x > start.translation.x);
        }
        other => panic!("{other:?}"),
    }
}

/// A solution keeps `limit_margin` inside every joint's limits, even for a pose whose
/// nearest joints rest on a limit (seeded: poses of joints pushed onto a limit).
#[test]
fn a_limit_margin_keeps_every_joint_inside_its_limits() {
    let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
    let (lower, upper) = chain.limits();
    let margin = 0.02;
    let options = IkOptions { limit_margin: margin, ..IkOptions::default() };
    let mut state = 23;
    let mut solved = 0;
    for k in 0..40 {
        let mut q = random_q(&chain, &mut state);
        // One joint on a limit: the margin-free solution would be the pose's own joints.
        let j = k % 7;
        q[j] = if k % 2 == 0 { lower[j] } else { upper[j] };
        let Ok(sol) = chain.inverse(&chain.pose(&q), &q, &options) else { continue };
        solved += 1;
        for i in 0..7 {
            let v = sol.joints[i];
            assert!(v >= lower[i] + margin - 1e-12 && v <= upper[i] - margin + 1e-12, "joint {i} = {v} on pose {k}");
        }
        assert!((chain.pose(&sol.joints).translation.vector - chain.pose(&q).translation.vector).norm() < 1e-4);
    }
    assert!(solved >= 30, "the redundant arm reaches most such poses away from the limit: {solved}/40");
}
