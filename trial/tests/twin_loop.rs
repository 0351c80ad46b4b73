//! The executor around the twin, in one process on the twin's clock: both modes retrieve
//! the target on S2; a disturbance makes closed loop replan and open loop miss.

use executor::{Event, Mode};
use shm_types::state;
use trial::{Run, Setup};

fn s2() -> (world::Scene, world::Config) {
    let config = trial::with_arm(&world::Config::default());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/paper/S2.txt");
    let scene = world::scene::load(std::path::Path::new(path), &config, Default::default()).unwrap().scene;
    (scene, config)
}

fn run_with(setup: Setup) -> Run {
    let (scene, config) = s2();
    trial::run(&scene, &config, &setup).unwrap()
}

fn run(mode: Mode, rate: f64, disturb: Option<(f64, [f64; 2])>, max_seconds: f64) -> Run {
    run_with(Setup { mode, rate: Some(rate), disturb, max_seconds, ..Setup::default() })
}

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
        !r.events.iter().any(|e| matches!(e, Event::ReplanRequested { reason, .. } if reason.is_replan())),
        "{:?}",
        r.events
    );
}

/// Every object moved 4 cm toward the left wall during the plan's second action (of
/// three), while the arm comes down outside the shelf to its sweep: the rest of the plan
/// no longer fits the scene, and the target is not where the plan leaves it. (At 33–36 s,
/// before the last action, the shift toward the wall moved the cans only 2.3 cm.)
const DISTURBANCE: (f64, [f64; 2]) = (13.0, [0.0, 0.04]);

fn replans_after(r: &Run, t: f64) -> Vec<f64> {
    r.events
        .iter()
        .zip(&r.times)
        .filter_map(|(e, &at)| match e {
            Event::ReplanRequested { drift, reason, .. } if at > t && reason.is_replan() => Some(*drift),
            _ => None,
        })
        .collect()
}

#[test]
fn a_disturbance_makes_closed_loop_replan_and_still_retrieve() {
    let r = run(Mode::ClosedLoop, 100.0, Some(DISTURBANCE), 150.0);
    let drifts = replans_after(&r, DISTURBANCE.0);
    assert!(drifts.first().is_some_and(|&d| d > 0.035), "replans after the disturbance: {drifts:?}; {:?}", r.events);
    assert!(r.retrieved, "events: {:?}", r.events);
}

#[test]
fn a_disturbance_in_open_loop_is_measured_reported_and_not_acted_on() {
    let r = run(Mode::OpenLoop, 100.0, Some(DISTURBANCE), 150.0);
    assert!(replans_after(&r, 0.0).is_empty(), "{:?}", r.events);
    let last = r.outputs.last().unwrap().status;
    assert!(last.max_drift > 0.035, "drift reported after the last action: {}", last.max_drift);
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
    let (rate, from, to) = (100.0, 6.0, 8.0);
    let r = run_with(Setup { rate: Some(rate), max_seconds: 150.0, blackout: Some((from, to)), ..Setup::default() });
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

#[test]
fn a_trial_is_the_same_run_cycle_for_cycle() {
    let a = run(Mode::ClosedLoop, 100.0, None, 120.0);
    let b = run(Mode::ClosedLoop, 100.0, None, 120.0);
    assert_eq!(a.summary(), b.summary());
    let commands = |r: &Run| r.outputs.iter().filter_map(|o| o.command).map(|c| c.positions).collect::<Vec<_>>();
    assert_eq!(commands(&a), commands(&b));
}

/// Inside the shelf at push height the tool comes to rest only where a sweep ends (and
/// where the grasp opens and closes its gripper), never between a sweep's waypoints: the
/// three-segment sweeps run through their corners.
#[test]
fn the_tool_stops_only_at_the_end_of_each_sweep() {
    let (scene, config) = s2();
    let r = trial::run(&scene, &config, &Setup { mode: Mode::OpenLoop, ..Setup::default() }).unwrap();
    assert!(r.retrieved, "{:?}", r.events);
    let policy = motion::Policy::baxter(robot::baxter::Side::Right, &scene, &config).unwrap();
    let tool: Vec<[f64; 3]> = r
        .outputs
        .iter()
        .filter_map(|o| o.command)
        .map(|c| {
            let t = policy.tool_pose(&nalgebra::SVector::from(c.positions)).translation.vector;
            [t.x, t.y, t.z]
        })
        .collect();
    let mut stops = 0;
    let mut stopped = false;
    for w in tool.windows(2) {
        let in_sweep = w[1][0] > scene.shelf.interior_x[0] && (w[1][2] - policy.push_z()).abs() < 1e-3;
        let still = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) < 1e-6;
        if in_sweep && still && !stopped {
            stops += 1;
        }
        stopped = in_sweep && still;
    }
    let actions = r.events.iter().filter(|e| matches!(e, Event::ActionDone { .. })).count();
    assert!(actions >= 1, "{:?}", r.events);
    assert!(stops <= actions + 2, "{stops} stops for {actions} sweeps and the grasp");
}

/// The left arm (`pusher.side = "left"`) on a shelf to the robot's left: planned with the
/// left arm's body, executed by the left arm's executor, pushed and grasped by the twin's
/// left arm.
#[test]
fn the_left_arm_retrieves_the_target_from_a_shelf_on_its_side() {
    let mut config = trial::with_arm(&world::Config::default());
    config.pusher.side = world::config::ArmSide::Left;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/left_shelf.toml");
    let scene = world::scene::load(std::path::Path::new(path), &config, Default::default()).unwrap().scene;
    let r =
        trial::run(&scene, &config, &Setup { mode: Mode::ClosedLoop, max_seconds: 120.0, ..Setup::default() }).unwrap();
    assert!(r.retrieved, "events: {:?}", r.events);
    let pushed = r.events.iter().filter(|e| matches!(e, Event::ActionDone { .. })).count();
    assert!(pushed >= 1, "it pushed: {:?}", r.events);
}
