//! The twin: the arm pushes what its gripper meets, follows commands at its velocity
//! limits, holds when commands stop, and reports the truth.

use nalgebra::{Isometry3, Matrix3, Rotation3, SVector, Translation3, UnitQuaternion, Vector3};
use robot::baxter::{self, Side};
use robot::ik::IkOptions;
use shm_types::{arm, mode, JointCommand};
use sim::{Twin, TwinOptions};
use world::{Config, Scene};

/// The gripper horizontal, pointing into the shelf (+x), at the push height.
fn push_pose(x: f64, y: f64) -> Isometry3<f64> {
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[-Vector3::z(), Vector3::y(), Vector3::x()]));
    Isometry3::from_parts(Translation3::new(x, y, 0.117), UnitQuaternion::from_rotation_matrix(&r))
}

fn setup(obstacles: &[[f64; 2]]) -> (Twin, robot::Chain<7>, SVector<f64, 7>, SVector<f64, 7>) {
    let mut config = Config::default();
    config.physics.dt = 0.01; // the twin steps at the 100 Hz command rate
    let scene = Scene::with_cylinders(&config, "twin", [1.15, -0.10], obstacles);
    let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
    let seed = SVector::from([0.3, -0.5, 0.0, 1.2, 0.0, 0.9, 0.0]);
    let options = IkOptions { time_budget: std::time::Duration::from_millis(200), ..IkOptions::default() };
    let a = chain.inverse(&push_pose(0.76, -0.47), &seed, &options).unwrap().joints;
    let b = chain.inverse(&push_pose(0.76, -0.22), &a, &options).unwrap().joints;
    let twin = Twin::new(&scene, &config, chain.clone(), arm::RIGHT, a, TwinOptions::default()).unwrap();
    (twin, chain, a, b)
}

fn command(seq: u64, q: SVector<f64, 7>) -> JointCommand {
    JointCommand { seq, arm: arm::RIGHT, mode: mode::POSITION, positions: q.into(), ..Default::default() }
}

#[test]
fn the_gripper_pushes_the_can_it_sweeps_through() {
    let (mut twin, _, a, b) = setup(&[[0.78, -0.36]]);
    let start = twin.ground_truth(0).tags()[1];
    // A 3 s joint-space sweep from a to b at 100 Hz, then a second to settle.
    for k in 0..=300u64 {
        let s = k as f64 / 300.0;
        twin.command(&command(k, a * (1.0 - s) + b * s)).unwrap();
        twin.step();
    }
    for _ in 0..100 {
        twin.command(&command(301, b)).unwrap();
        twin.step();
    }
    let end = twin.ground_truth(1).tags()[1];
    assert!(end.y - start.y > 0.05, "the can went from {} to {}", start.y, end.y);
    let tool = twin.tool_pose().translation.vector;
    assert!((tool - Vector3::new(0.76, -0.22, 0.117)).norm() < 1e-3, "{tool:?}");
    // The target, far away, did not move.
    let target = twin.ground_truth(2).tags()[0];
    assert!((target.x - 1.15).abs() < 1e-3 && (target.y + 0.10).abs() < 1e-3);
}

#[test]
fn joints_follow_at_their_velocity_limits_and_hold_when_commands_stop() {
    let (mut twin, chain, a, _) = setup(&[]);
    // A target 1 rad away on whichever side has room.
    let mut far = a;
    let room_up = chain.joints[0].upper - a[0];
    far[0] = if room_up > 1.0 { a[0] + 1.0 } else { a[0] - 1.0 };
    let sign = (far[0] - a[0]).signum();
    twin.command(&command(1, far)).unwrap();
    for _ in 0..10 {
        twin.step();
    }
    // 0.1 s at 1.5 rad/s.
    let moved = (twin.joints()[0] - a[0]) * sign;
    assert!((moved - 0.15).abs() < 1e-9, "{moved}");
    for _ in 0..20 {
        twin.step();
    }
    let held = twin.joints();
    for _ in 0..50 {
        twin.step();
    }
    assert_eq!(twin.joints(), held, "no command for longer than 0.2 s: the arm holds");
    // It followed for the 0.2 s timeout (0.3 rad at 1.5 rad/s, give or take the one step
    // the timeout's edge falls on), then stopped.
    let travelled = (held[0] - a[0]) * sign;
    assert!((travelled - 0.3).abs() <= 0.015 + 1e-9, "{travelled}");
    assert!(twin.joint_state(3).velocities.iter().all(|&v| v == 0.0));
}

#[test]
fn bad_commands_are_rejected_and_counted() {
    let (mut twin, _, a, _) = setup(&[]);
    let mut nan = command(1, a);
    nan.positions[2] = f64::NAN;
    assert!(twin.command(&nan).is_err());
    let mut left = command(2, a * 0.0);
    left.arm = arm::LEFT;
    twin.command(&left).unwrap();
    for _ in 0..10 {
        twin.step();
    }
    assert_eq!(twin.joints(), a, "neither command moved the arm");
    assert_eq!(twin.rejected, 2);
}

#[test]
fn a_disturbance_moves_every_object_and_the_truth_reports_it() {
    let (mut twin, _, _, _) = setup(&[[0.95, -0.45]]);
    let before = twin.ground_truth(0);
    twin.disturb([0.02, -0.01]);
    twin.step();
    let after = twin.ground_truth(1);
    after.validate().unwrap();
    for (b, a) in before.tags().iter().zip(after.tags()) {
        assert!((a.x - b.x - 0.02).abs() < 1e-3 && (a.y - b.y + 0.01).abs() < 1e-3, "{b:?} -> {a:?}");
    }
}

#[test]
fn a_disturbance_presses_no_can_into_a_wall() {
    // A can 1 cm from the right wall (y = −0.555): 4 cm toward it would put it into the wall.
    let near_wall = -0.555 + 0.039 + 0.01;
    let (mut twin, _, _, _) = setup(&[[0.95, near_wall], [0.9, -0.30]]);
    let before = twin.ground_truth(0);
    let applied = twin.disturb([0.0, -0.04]);
    assert!(applied[1] > -0.0101 && applied[1] < 0.0 && applied[0] == 0.0, "applied {applied:?}");
    for _ in 0..200 {
        twin.step();
    }
    let after = twin.ground_truth(1);
    assert_eq!(after.count, before.count);
    for (b, a) in before.tags().iter().zip(after.tags()) {
        assert!((a.z - b.z).abs() < 1e-3, "object {} toppled or sank: z {} -> {}", a.id, b.z, a.z);
        assert!((a.y - b.y - applied[1]).abs() < 2e-3, "object {}: y {} -> {}", a.id, b.y, a.y);
    }
}

/// The arm waits outside the shelf: a can right behind the front, where the paper's stick
/// would start (0.72, −0.30), stands in the twin where the scene puts it. (The world used
/// to hold the stick there while it settled, and refused the scene.)
#[test]
fn a_can_where_the_stick_would_start_stays_where_the_scene_puts_it() {
    let (twin, ..) = setup(&[[0.73, -0.30]]);
    let can = twin.ground_truth(0).tags()[1];
    let off = (can.x - 0.73).hypot(can.y + 0.30);
    assert!(off < 1e-3, "the can moved {:.1} mm as the twin settled", off * 1e3);
}

/// A command's positions are where the joints are to be one sender's cycle after it
/// arrives. When that cycle is the twin's step, the joints after the step are the
/// command's positions to the last bit, whatever its velocity says; when the step is
/// longer, the velocity carries them on over the rest of the step.
#[test]
fn a_command_is_for_the_end_of_the_senders_cycle() {
    let (_, chain, a, _) = setup(&[]);
    let mut config = Config::default();
    config.physics.dt = 0.01;
    let scene = Scene::with_cylinders(&config, "twin", [1.15, -0.10], &[]);
    let mut velocities = [0.0; 7];
    velocities[0] = 0.3;
    let mut goal = a;
    goal[0] += 0.002;
    let c = JointCommand { velocities, ..command(1, goal) };
    let options = TwinOptions { command_lead: 0.01, ..TwinOptions::default() };
    let mut in_step = Twin::new(&scene, &config, chain.clone(), arm::RIGHT, a, options).unwrap();
    in_step.command(&c).unwrap();
    in_step.step();
    assert_eq!(in_step.joints(), goal, "one cycle = one step: the commanded positions exactly");
    // A 100 Hz sender, a 60 Hz step: 1/60 − 1/100 s more of the command's velocity.
    config.physics.dt = 1.0 / 60.0;
    let mut longer = Twin::new(&scene, &config, chain, arm::RIGHT, a, options).unwrap();
    longer.command(&c).unwrap();
    longer.step();
    let carried = longer.joints()[0] - goal[0];
    assert!((carried - 0.3 * (1.0 / 60.0 - 0.01)).abs() < 1e-12, "carried {carried} rad");
    assert_eq!(longer.joints().remove_row(0), goal.remove_row(0));
}
