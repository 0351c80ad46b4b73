//! Trajectories through waypoints against the rest-to-rest chain they replace.
//!
//! Tolerances: every sample keeps velocity and acceleration to 1e-9 and jerk to 1e-12
//! relative; each waypoint is passed at its time to 1e-8; the pieces meet in position,
//! velocity and acceleration to 1e-9; a passage is never slower than the chain (1e-9 s).

mod common;

use common::*;
use otg::{Limits, OtgError, Passage, Problem, State, Trajectory};

fn verify(
    passage: &Passage<DOF>,
    waypoints: &[[f64; DOF]],
    target: &[State; DOF],
    limits: &[Limits; DOF],
) -> Result<(), String> {
    for (i, w) in waypoints.iter().enumerate() {
        let t = passage.waypoint_time(i).ok_or(format!("no time for waypoint {i}"))?;
        let at = passage.at_time(t);
        for d in 0..DOF {
            if (at[d].p - w[d]).abs() > 1e-8 {
                return Err(format!("waypoint {i} dof {d}: passed at {} for {}", at[d].p, w[d]));
            }
        }
    }
    for pair in passage.pieces.windows(2) {
        let (end, begin) = (pair[0].at_time(pair[0].duration), pair[1].at_time(0.0));
        for d in 0..DOF {
            let gap = [(end[d].p - begin[d].p), (end[d].v - begin[d].v), (end[d].a - begin[d].a)];
            if gap.iter().any(|g| g.abs() > 1e-9) {
                return Err(format!("dof {d}: pieces meet with a gap {gap:?}"));
            }
        }
    }
    let end = passage.at_time(passage.duration);
    for d in 0..DOF {
        if (end[d].p - target[d].p).abs() > 1e-8 || (end[d].v - target[d].v).abs() > 1e-8 {
            return Err(format!("dof {d}: ends at {:?}, target {:?}", end[d], target[d]));
        }
    }
    let samples = 2000;
    for s in 0..=samples {
        let t = passage.duration * s as f64 / samples as f64;
        let (states, jerks) = passage.at_time_with_jerk(t);
        for d in 0..DOF {
            let (x, l) = (states[d], &limits[d]);
            let tol = 1e-9;
            if x.v > l.v_max + tol || x.v < l.v_min - tol || x.a > l.a_max + tol || x.a < l.a_min - tol {
                return Err(format!("dof {d}: {x:?} outside {l:?} at t = {t}"));
            }
            if jerks[d].abs() > l.j_max * (1.0 + 1e-12) {
                return Err(format!("dof {d}: jerk {} at t = {t}", jerks[d]));
            }
        }
    }
    Ok(())
}

#[test]
fn a_passage_is_never_slower_than_the_rest_to_rest_chain_and_keeps_every_limit() {
    let mut rng = Rng::new(0x3a790);
    let (mut faster, mut sum_ratio_line, mut lines) = (0, 0.0, 0);
    for i in 0..120 {
        let (current, waypoints, target, limits) = waypoint_chain(&mut rng, i);
        let passage = Passage::calculate(current, &waypoints, target, limits).unwrap();
        let chain = Passage::rest_to_rest(current, &waypoints, target, limits).unwrap();
        assert!(
            passage.duration <= chain.duration + 1e-9,
            "#{i}: {} s through, {} s rest to rest",
            passage.duration,
            chain.duration
        );
        if let Err(e) = verify(&passage, &waypoints, &target, &limits) {
            panic!("#{i}: {e}");
        }
        if passage.duration < 0.99 * chain.duration {
            faster += 1;
        }
        if i % 2 == 0 {
            sum_ratio_line += passage.duration / chain.duration;
            lines += 1;
        }
    }
    // On a line every waypoint is passed moving: far faster than stopping at each.
    let mean_line = sum_ratio_line / lines as f64;
    assert!(mean_line < 0.75, "on lines, {mean_line:.3} of the rest-to-rest duration on average");
    assert!(faster >= 60, "only {faster} of 120 passages beat the chain by 1 %");
}

#[test]
fn waypoints_on_a_line_are_passed_moving_and_nearly_as_fast_as_the_line_itself() {
    let limits =
        [Limits::symmetric(1.0, 2.0, 10.0), Limits::symmetric(0.8, 1.5, 8.0), Limits::symmetric(1.2, 3.0, 20.0)];
    let start = [0.0, 0.5, -1.0];
    let end = [2.0, -0.5, 1.0];
    let waypoints: Vec<[f64; 3]> =
        (1..=3).map(|w| std::array::from_fn(|d| start[d] + w as f64 / 4.0 * (end[d] - start[d]))).collect();
    let rest = |p: [f64; 3]| p.map(|p| State::new(p, 0.0, 0.0));
    let passage = Passage::calculate(rest(start), &waypoints, rest(end), limits).unwrap();
    let chain = Passage::rest_to_rest(rest(start), &waypoints, rest(end), limits).unwrap();
    let direct = Trajectory::calculate(&Problem::new(rest(start), rest(end), limits)).unwrap();
    for i in 0..3 {
        let at = passage.at_time(passage.waypoint_time(i).unwrap());
        for d in 0..3 {
            let direction = (end[d] - start[d]).signum();
            assert!(at[d].v * direction > 0.05, "waypoint {i} dof {d}: passed at {:?}", at[d]);
        }
    }
    assert!(passage.duration < 0.7 * chain.duration, "{} vs {} s rest to rest", passage.duration, chain.duration);
    // The line's own trajectory ignores the waypoints; through them, acceleration is zero at
    // each, which costs a little.
    assert!(passage.duration < 1.15 * direct.duration, "{} vs {} s straight", passage.duration, direct.duration);
}

#[test]
fn a_degree_of_freedom_that_turns_back_at_a_waypoint_stops_there() {
    let limits = [Limits::symmetric(1.0, 2.0, 10.0); 2];
    let rest = |p: [f64; 2]| p.map(|p| State::new(p, 0.0, 0.0));
    // dof 0 goes out and back; dof 1, the slower, goes on.
    let waypoints = [[0.2, 2.0]];
    let passage = Passage::calculate(rest([0.0, 0.0]), &waypoints, rest([0.0, 4.0]), limits).unwrap();
    let at = passage.at_time(passage.waypoint_time(0).unwrap());
    assert!(at[0].v.abs() < 1e-12 && at[0].a.abs() < 1e-12, "dof 0 at its turn: {:?}", at[0]);
    assert!(at[1].v > 0.05, "dof 1 goes on: {:?}", at[1]);
    // It never goes past its turning point.
    let farthest = (0..=1000).map(|k| passage.at_time(passage.duration * k as f64 / 1000.0)[0].p).fold(0.0, f64::max);
    assert!(farthest <= 0.2 + 1e-9, "dof 0 reached {farthest}");
}

#[test]
fn no_waypoints_is_the_direct_trajectory() {
    let limits = [Limits::symmetric(1.0, 2.0, 10.0); 2];
    let (from, to) = ([State::new(0.0, 0.2, 0.0); 2], [State::new(1.0, 0.0, 0.0), State::new(-1.0, 0.0, 0.0)]);
    let passage = Passage::calculate(from, &[], to, limits).unwrap();
    let direct = Trajectory::calculate(&Problem::new(from, to, limits)).unwrap();
    assert_eq!(passage.pieces, vec![direct]);
    assert_eq!(passage.duration, direct.duration);
    assert_eq!(passage.waypoint_time(0), None);
}

#[test]
fn bad_waypoints_and_states_are_named() {
    let limits = [Limits::symmetric(1.0, 2.0, 10.0); 3];
    let rest = [State::default(); 3];
    let error = Passage::calculate(rest, &[[0.1, 0.2, 0.3], [0.0, 1.0, f64::NAN]], rest, limits).unwrap_err();
    assert!(matches!(error, OtgError::Waypoint { index: 1, dof: 2, .. }), "{error:?}");
    assert!(error.to_string().starts_with("waypoint 1, dof 2: position is NaN"), "{error}");
    let fast = [State::new(1.0, 5.0, 0.0), State::default(), State::default()];
    let error = Passage::calculate(rest, &[[0.5; 3]], fast, limits).unwrap_err();
    assert!(matches!(error, OtgError::TargetOutsideLimits { dof: 0, field: "velocity", .. }), "{error:?}");
}
