//! The online interface, phase synchronisation, position bounds and bad input.

use otg::{Limits, Otg, OtgError, Problem, State, Status, Synchronization, Trajectory};

fn limits3() -> [Limits; 3] {
    [Limits::symmetric(1.0, 2.0, 10.0), Limits::symmetric(0.5, 1.0, 5.0), Limits::symmetric(2.0, 4.0, 40.0)]
}

fn rest(p: [f64; 3]) -> [State; 3] {
    p.map(|p| State::new(p, 0.0, 0.0))
}

#[test]
fn online_reaches_the_target_in_the_offline_duration() {
    let problem = Problem::new(rest([0.0, 0.0, 0.0]), rest([1.0, -0.5, 2.0]), limits3());
    let offline = Trajectory::calculate(&problem).unwrap();
    let mut otg = Otg::<3>::new(0.001).unwrap();
    let mut input = problem;
    let mut out = [State::default(); 3];
    let mut cycles = 0;
    loop {
        let status = otg.update(&input, &mut out).unwrap();
        cycles += 1;
        // The stream is the offline trajectory sampled at the cycle time.
        let expected = offline.at_time(cycles as f64 * 0.001);
        for k in 0..3 {
            assert!((out[k].p - expected[k].p).abs() < 1e-12 || status == Status::Finished);
        }
        input.current = out;
        if status == Status::Finished {
            break;
        }
        assert!(cycles < 100_000);
    }
    assert_eq!(out, problem.target);
    assert_eq!(otg.recalculations(), 1, "an unchanged input is not recomputed");
    assert_eq!(cycles, (offline.duration / 0.001 - 1e-9).ceil() as usize);
}

#[test]
fn a_new_target_mid_motion_is_followed_without_a_jump() {
    let limits = limits3();
    let mut input = Problem::new(rest([0.0, 0.0, 0.0]), rest([1.0, 1.0, 1.0]), limits);
    let mut otg = Otg::<3>::new(0.001).unwrap();
    let mut out = [State::default(); 3];
    for _ in 0..300 {
        otg.update(&input, &mut out).unwrap();
        input.current = out;
    }
    let before = out;
    assert!(before[0].v > 0.1, "moving when the target changes");
    input.target = rest([-1.0, 0.2, 0.5]);
    otg.update(&input, &mut out).unwrap();
    assert_eq!(otg.recalculations(), 2);
    for k in 0..3 {
        // One cycle on from the moving state: position moves by about v·dt, no more.
        let step = (out[k].p - before[k].p).abs();
        assert!(step <= limits[k].v_max * 0.001 + 1e-12, "dof {k} jumped {step}");
        assert!((out[k].a - before[k].a).abs() <= limits[k].j_max * 0.001 + 1e-12);
    }
    input.current = out;
    let mut status = Status::Working;
    for _ in 0..20_000 {
        status = otg.update(&input, &mut out).unwrap();
        input.current = out;
        if status == Status::Finished {
            break;
        }
    }
    assert_eq!(status, Status::Finished);
    assert_eq!(out, input.target);
}

#[test]
fn phase_synchronisation_keeps_a_straight_line_straight() {
    let mut problem = Problem::new(rest([0.0, 1.0, -1.0]), rest([1.0, 0.5, 1.0]), limits3());
    problem.synchronization = Synchronization::Phase;
    let t = Trajectory::calculate(&problem).unwrap();
    let time_synced = Trajectory::calculate(&Problem { synchronization: Synchronization::Time, ..problem }).unwrap();
    assert!((t.duration - time_synced.duration).abs() < 1e-12, "phase sync costs no time here");
    let direction = [1.0, -0.5, 2.0];
    let mut off_line_time_sync = 0.0f64;
    for i in 0..=200 {
        let time = t.duration * i as f64 / 200.0;
        for (trajectory, worst) in [(&t, None), (&time_synced, Some(&mut off_line_time_sync))] {
            let s = trajectory.at_time(time);
            let progress = s[0].p; // dof 0 goes 0 → 1
            let off =
                (0..3).map(|k| (s[k].p - problem.current[k].p - progress * direction[k]).abs()).fold(0.0, f64::max);
            match worst {
                None => assert!(off < 1e-9, "phase-synchronised motion leaves the line by {off} at {time}"),
                Some(w) => *w = w.max(off),
            }
        }
    }
    assert!(off_line_time_sync > 1e-3, "time synchronisation alone bends the line ({off_line_time_sync})");
}

#[test]
fn position_bounds_refuse_an_overshooting_trajectory() {
    let limits = [Limits::symmetric(1.0, 1.0, 1.0)];
    // Moving at full speed towards a target just ahead: the braking overshoots it.
    let mut problem = Problem::new([State::new(0.0, 1.0, 0.0)], [State::new(0.1, 0.0, 0.0)], limits);
    let (lo, hi) = Trajectory::calculate(&problem).unwrap().profiles[0].position_extremes();
    assert!(hi > 0.5 && lo >= 0.0, "overshoot to {hi}");
    problem.position_max = [0.3];
    let err = Trajectory::calculate(&problem).unwrap_err();
    assert!(matches!(err, OtgError::PositionBounds { dof: 0, .. }), "{err}");
    assert!(err.to_string().contains("would leave them"), "{err}");
    problem.position_max = [1.0];
    assert!(Trajectory::calculate(&problem).is_ok());
    problem.position_max = [0.05];
    let err = Trajectory::calculate(&problem).unwrap_err();
    assert!(err.to_string().contains("target position is outside"), "{err}");
}

#[test]
fn bad_input_is_named() {
    let limits = limits3();
    let mut p = Problem::new(rest([0.0, 0.0, 0.0]), rest([1.0, 1.0, 1.0]), limits);
    p.current[1].v = f64::NAN;
    let e = Trajectory::calculate(&p).unwrap_err();
    assert_eq!(e.to_string(), "dof 1: current velocity is NaN, not a finite number");

    let mut p = Problem::new(rest([0.0, 0.0, 0.0]), rest([1.0, 1.0, 1.0]), limits);
    p.limits[2].j_max = 0.0;
    assert!(matches!(Trajectory::calculate(&p).unwrap_err(), OtgError::Limit { dof: 2, field: "j_max", .. }));

    let mut p = Problem::new(rest([0.0, 0.0, 0.0]), rest([1.0, 1.0, 1.0]), limits);
    p.target[0].v = 1.5;
    let e = Trajectory::calculate(&p).unwrap_err();
    assert!(matches!(e, OtgError::TargetOutsideLimits { dof: 0, field: "velocity", .. }), "{e}");

    let mut p = Problem::new(rest([0.0, 0.0, 0.0]), rest([1.0, 1.0, 1.0]), limits);
    p.target[0] = State::new(1.0, 1.0, -1.9); // arriving at full speed, slowing: came from above v_max
    let e = Trajectory::calculate(&p).unwrap_err();
    assert!(e.to_string().contains("before arriving"), "{e}");

    assert_eq!(Otg::<3>::new(0.0).unwrap_err(), OtgError::CycleTime(0.0));
    let mut otg = Otg::<3>::new(0.001).unwrap();
    let mut out = [State::new(9.0, 9.0, 9.0); 3];
    let mut p = Problem::new(rest([0.0, 0.0, 0.0]), rest([1.0, 1.0, 1.0]), limits);
    p.target[2].p = f64::INFINITY;
    assert!(otg.update(&p, &mut out).is_err());
    assert_eq!(out, [State::new(9.0, 9.0, 9.0); 3], "an error leaves the output untouched");
}

#[test]
fn zero_distance_is_finished_at_once() {
    let p = Problem::new(rest([0.3, 0.3, 0.3]), rest([0.3, 0.3, 0.3]), limits3());
    let t = Trajectory::calculate(&p).unwrap();
    assert_eq!(t.duration, 0.0);
    let mut otg = Otg::<3>::new(0.01).unwrap();
    let mut out = [State::default(); 3];
    assert_eq!(otg.update(&p, &mut out).unwrap(), Status::Finished);
    assert_eq!(out, p.target);
}
