//! Seeded random 7-DoF problems against Ruckig (C++ through cxx) and rsruckig (pure Rust).
//!
//! Tolerances: the final state equals the target to 1e-8 (acceleration 1e-10), every sample
//! keeps the limits to 1e-9 (from the first sample within them, for starts outside), and the
//! duration is within 1e-6 relative of the references' wherever they succeed. Every
//! disagreement and every failure is printed; none may fail (32 of these 100,000 did before
//! step 2's plateau family, `otg/src/plateau.rs`).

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
