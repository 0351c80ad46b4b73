//! The executor around the twin, in one process on the twin's clock: both modes retrieve
//! the target on S2; a disturbance makes closed loop replan and open loop miss.

mod common;

use common::{run, Run};
use executor::{Event, Mode};
use shm_types::reason::NO_PLAN;
use shm_types::state;

#[test]
fn closed_loop_retrieves_the_target_on_s2() {
    let r = run(Mode::ClosedLoop, 100.0, None, 120.0);
    assert!(r.retrieved, "events: {:?}", r.events);
    assert_eq!(r.outputs.last().unwrap().status.state, state::DONE);
}

#[test]
fn open_loop_retrieves_the_target_on_s2_without_replanning() {
    let r = run(Mode::OpenLoop, 100.0, None, 120.0);
    assert!(r.retrieved, "events: {:?}", r.events);
    assert!(
        !r.events.iter().any(|e| matches!(e, Event::ReplanRequested { reason, .. } if *reason != NO_PLAN)),
        "{:?}",
        r.events
    );
}

/// Every object moved 6 cm toward the right wall during the plan's last action: the
/// target is no longer where the plan left it, by more than the open fingers' slack.
const DISTURBANCE: (f64, [f64; 2]) = (18.0, [0.0, -0.06]);

fn replans_after(r: &Run, t: f64) -> Vec<f64> {
    r.events
        .iter()
        .zip(&r.times)
        .filter_map(|(e, &at)| match e {
            Event::ReplanRequested { drift, reason, .. } if at > t && *reason != NO_PLAN => Some(*drift),
            _ => None,
        })
        .collect()
}

#[test]
fn a_disturbance_makes_closed_loop_replan_and_still_retrieve() {
    let r = run(Mode::ClosedLoop, 100.0, Some(DISTURBANCE), 150.0);
    let drifts = replans_after(&r, DISTURBANCE.0);
    assert!(drifts.first().is_some_and(|&d| d > 0.05), "replans after the disturbance: {drifts:?}; {:?}", r.events);
    assert!(r.retrieved, "events: {:?}", r.events);
}

#[test]
fn a_disturbance_in_open_loop_is_measured_reported_and_not_acted_on() {
    let r = run(Mode::OpenLoop, 100.0, Some(DISTURBANCE), 150.0);
    assert!(replans_after(&r, 0.0).is_empty(), "{:?}", r.events);
    let last = r.outputs.last().unwrap().status;
    assert!(last.max_drift > 0.05, "drift reported after the last action: {}", last.max_drift);
    // The grasp went where the plan expected the target: it missed.
    assert!(!r.retrieved, "events: {:?}", r.events);
}

/// The command stream's largest |velocity|, |acceleration| and |jerk| per joint, from the
/// commanded states and their differences.
fn check_limits(r: &Run, rate: f64, limits: &[otg::Limits; 7], lower: &[f64; 7], upper: &[f64; 7]) {
    let commands: Vec<_> = r.outputs.iter().filter_map(|o| o.command).collect();
    for (i, c) in commands.iter().enumerate() {
        for k in 0..7 {
            let l = &limits[k];
            assert!(c.positions[k] >= lower[k] - 1e-9 && c.positions[k] <= upper[k] + 1e-9, "cycle {i} joint {k}");
            assert!(c.velocities[k].abs() <= l.v_max * (1.0 + 1e-9), "cycle {i} joint {k} v {}", c.velocities[k]);
            assert!(c.accelerations[k].abs() <= l.a_max * (1.0 + 1e-9), "cycle {i} joint {k} a {}", c.accelerations[k]);
            if i > 0 {
                let jerk = (c.accelerations[k] - commands[i - 1].accelerations[k]) * rate;
                assert!(jerk.abs() <= l.j_max * (1.0 + 1e-6), "cycle {i} joint {k} jerk {jerk}");
            }
        }
    }
}

#[test]
fn a_perception_blackout_holds_the_arm_within_half_a_second_and_it_resumes() {
    use common::{run_with, Setup};
    let (rate, from, to) = (100.0, 6.0, 8.0);
    let r = run_with(Mode::ClosedLoop, rate, 150.0, Setup { blackout: Some((from, to)), ..Setup::default() });
    assert!(r.retrieved, "{:?}", r.events);
    let held = r.outputs.iter().position(|o| o.status.hold == shm_types::hold::STALE_PERCEPTION).unwrap();
    let held_at = held as f64 / rate;
    // The last frame came just before `from`; stale 0.5 s after it.
    assert!(held_at > from && held_at <= from + 0.5 + 2.0 / rate, "held at {held_at}");
    // Stopped within the jerk limits and at rest until the frames came back.
    let before_resume = (to * rate) as usize;
    let v = r.outputs[before_resume - 1].command.unwrap().velocities;
    assert!(v.iter().all(|v| v.abs() < 1e-9), "still moving at the end of the blackout: {v:?}");
    let chain = robot::baxter::arm(robot::baxter::Side::Right, robot::baxter::ELECTRIC_GRIPPER).unwrap();
    let urdf: [f64; 7] = std::array::from_fn(|k| chain.joints[k].velocity);
    let l = world::Config::default().executor.joint_limits(&urdf);
    let limits = std::array::from_fn(|k| otg::Limits::symmetric(l[k][0], l[k][1], l[k][2]));
    let lower = std::array::from_fn(|k| chain.joints[k].lower);
    let upper = std::array::from_fn(|k| chain.joints[k].upper);
    check_limits(&r, rate, &limits, &lower, &upper);
}
