//! Seeded random 7-DoF problems against Ruckig (C++ through cxx) and rsruckig (pure Rust).
//!
//! Tolerances: the final state equals the target to 1e-8 (acceleration 1e-10), every sample
//! keeps the limits to 1e-9 (from the first sample within them, for starts outside), and the
//! duration is within 1e-6 relative of the references' wherever they succeed. Every
//! disagreement and every failure is printed; none may fail (32 of these 100,000 did before
//! step 2's plateau family, `otg/src/plateau.rs`). At `PER_KIND = 200_000` (1,000,000
//! problems, run by hand) none fails either; the four that did before stop 28 are tested
//! by name below.

mod common;

use common::*;
use otg::{Problem, Trajectory};

const PER_KIND: usize = 20_000;
const KINDS: [Kind; 5] = [Kind::ToRest, Kind::StateToState, Kind::LowJerk, Kind::OutsideLimits, Kind::Degenerate];

#[derive(Default)]
struct Tally {
    solved: usize,
    failed: usize,
    compared_cpp: usize,
    compared_rs: usize,
    slower: usize,
    faster: usize,
}

/// Every sample from the first one within the limits (and not bound to leave them) keeps them
/// to 1e-9; the end is the target.
fn verify(p: &Problem<DOF>, t: &Trajectory<DOF>) -> Result<(), String> {
    for d in 0..DOF {
        let profile = &t.profiles[d];
        let end = profile.start[otg::profile::SEGMENTS];
        let target = p.target[d];
        if (end.p - target.p).abs() > 1e-8 || (end.v - target.v).abs() > 1e-8 || (end.a - target.a).abs() > 1e-10 {
            return Err(format!("dof {d}: ends at {end:?}, target {target:?}"));
        }
        if (profile.duration() - t.duration).abs() > 1e-9 * t.duration.max(1.0) {
            return Err(format!("dof {d}: lasts {} of {}", profile.duration(), t.duration));
        }
    }
    let lim = &p.limits;
    let mut inside = [false; DOF];
    let samples = 400;
    for i in 0..=samples {
        let time = t.duration * i as f64 / samples as f64;
        let (states, jerks) = t.at_time_with_jerk(time);
        for d in 0..DOF {
            let (s, l) = (states[d], &lim[d]);
            let tol = 1e-9;
            let within = s.v <= l.v_max + tol && s.v >= l.v_min - tol && s.a <= l.a_max + tol && s.a >= l.a_min - tol;
            // A start far outside may be bound to overshoot once more: inside means to stay.
            let peak = s.v + s.a * s.a.abs() / (2.0 * l.j_max);
            let settled = within && peak <= l.v_max + tol && peak >= l.v_min - tol;
            if jerks[d].abs() > l.j_max * (1.0 + 1e-12) {
                return Err(format!("dof {d}: jerk {} at t = {time}", jerks[d]));
            }
            if inside[d] && !within {
                return Err(format!("dof {d}: {s:?} outside {l:?} at t = {time} of {}", t.duration));
            }
            inside[d] |= settled;
        }
    }
    Ok(())
}

#[test]
fn matches_ruckig_on_seeded_random_problems() {
    let mut cpp = CppRuckig::new();
    let mut rs = RsRuckig::new();
    let mut problems_failed = Vec::new();
    let mut disagreements = Vec::new();
    let mut total = Tally::default();
    for (k, kind) in KINDS.into_iter().enumerate() {
        let mut rng = Rng::new(0xC0FFEE + k as u64);
        let mut tally = Tally::default();
        for i in 0..PER_KIND {
            let p = problem(&mut rng, kind);
            let ours = match Trajectory::calculate(&p) {
                Ok(t) => t,
                Err(e) => {
                    tally.failed += 1;
                    problems_failed.push(format!("{kind:?} #{i}: {e}"));
                    continue;
                }
            };
            tally.solved += 1;
            if let Err(why) = verify(&p, &ours) {
                panic!("{kind:?} #{i}: {why}\n{p:?}");
            }
            for (name, reference) in [("ruckig", cpp.duration(&p)), ("rsruckig", rs.duration(&p))] {
                let Some(r) = reference else { continue };
                if name == "ruckig" {
                    tally.compared_cpp += 1;
                } else {
                    tally.compared_rs += 1;
                }
                let relative = (ours.duration - r) / r.max(1e-9);
                if relative.abs() > 1e-6 {
                    if relative > 0.0 {
                        tally.slower += 1;
                    } else {
                        tally.faster += 1;
                    }
                    disagreements.push(format!("{kind:?} #{i}: ours {} s, {name} {r} s", ours.duration));
                }
            }
        }
        println!(
            "{kind:?}: {} solved, {} failed; durations compared with ruckig {}, rsruckig {}; ours slower {}, faster {}",
            tally.solved, tally.failed, tally.compared_cpp, tally.compared_rs, tally.slower, tally.faster
        );
        total.solved += tally.solved;
        total.failed += tally.failed;
        total.slower += tally.slower;
        total.faster += tally.faster;
    }
    for line in problems_failed.iter().chain(&disagreements) {
        println!("{line}");
    }
    assert!(total.slower == 0, "{} problems slower than Ruckig (listed above)", total.slower);
    assert!(total.faster == 0, "{} problems faster than Ruckig: a limit broken? (listed above)", total.faster);
    assert!(total.failed == 0, "{} of {} problems unsolved (listed above)", total.failed, total.solved + total.failed);
}

/// The problem `index` of `kind`'s seeded stream in the test above.
fn seeded_problem(kind: Kind, index: usize) -> Problem<DOF> {
    let k = KINDS.iter().position(|&x| x == kind).unwrap();
    let mut rng = Rng::new(0xC0FFEE + k as u64);
    for _ in 0..index {
        problem(&mut rng, kind);
    }
    problem(&mut rng, kind)
}

/// The four of the 1,000,000 problems that had no profile until stop 28, each solved in the
/// duration the references find:
/// - three low-jerk ones whose synchronised duration only the plateau family's slower
///   changes of velocity reach (a peak below zero between two negative accelerations);
/// - one whose start is braked onto the curve that reaches v_max by the ramp down alone,
///   then cruises for 316 s: the first ramp's rounding (−2e-15 s, read as zero) left an
///   acceleration of 4e-15 that carried the cruise 1.4e-12 past v_max.
#[test]
fn the_four_problems_once_unsolved_are_solved_as_the_references_solve_them() {
    let mut cpp = CppRuckig::new();
    let mut rs = RsRuckig::new();
    for (kind, index) in
        [(Kind::LowJerk, 74_792), (Kind::LowJerk, 76_155), (Kind::LowJerk, 115_349), (Kind::OutsideLimits, 64_432)]
    {
        let p = seeded_problem(kind, index);
        let ours = Trajectory::calculate(&p).unwrap_or_else(|e| panic!("{kind:?} #{index}: {e}"));
        verify(&p, &ours).unwrap_or_else(|why| panic!("{kind:?} #{index}: {why}"));
        let mut compared = 0;
        for reference in [cpp.duration(&p), rs.duration(&p)].into_iter().flatten() {
            assert!(
                (ours.duration - reference).abs() <= 1e-9 * reference,
                "{kind:?} #{index}: {} vs {reference}",
                ours.duration
            );
            compared += 1;
        }
        assert!(compared > 0, "{kind:?} #{index}: no reference solved it");
    }
}
