//! Step 2's plateau family: profiles stretched by an acceleration plateau below the
//! limits, for the moving targets whose stretched profile never passes zero acceleration
//! (so no cruise can stretch it). Tried after the cruise family, before the reduced jerk.
//!
//! The family: a ramp from the start's acceleration to a plateau level `a_p`, the plateau
//! held for `t_h`, then the time-optimal change of (velocity, acceleration) to the
//! target's — or its time reversal (that change first, the plateau last). For each `a_p`
//! the hold `t_h` is the root of the duration equation; the position error is then one
//! function of `a_p`, whose roots are bracketed on a grid and refined by bisection.

use crate::profile::{check, Segments};
use crate::state::{Limits, State};

/// The time-optimal change from (v, a) to (v_to, a_to), position free: a ramp to a peak
/// (or trough), held at the limit if it would pass it, and a ramp to `a_to`. As
/// (durations, jerks), or None when the limits leave none.
fn velocity_change(v: f64, a: f64, v_to: f64, a_to: f64, lim: &Limits) -> Option<([f64; 3], [f64; 3])> {
    let j = lim.j_max;
    // A single ramp from a to a_to changes the velocity by this much.
    let direct = (a_to * a_to - a * a) / (2.0 * j) * (a_to - a).signum();
    let up = v_to - v >= direct;
    let (sign, a, a_to, dv, limit) =
        if up { (1.0, a, a_to, v_to - v, lim.a_max) } else { (-1.0, -a, -a_to, v - v_to, -lim.a_min) };
    // Up: +j to the peak, −j to a_to: Δv = (2 peak² − a² − a_to²) / 2j.
    let mut peak = ((a * a + a_to * a_to) / 2.0 + j * dv).max(0.0).sqrt();
    let mut hold = 0.0;
    if peak > limit {
        peak = limit;
        hold = (dv - (2.0 * peak * peak - a * a - a_to * a_to) / (2.0 * j)) / peak;
    }
    let t = [(peak - a) / j, hold, (peak - a_to) / j];
    (t.iter().all(|t| *t >= -1e-12) && hold.is_finite()).then(|| (t.map(|t| t.max(0.0)), [sign * j, 0.0, -sign * j]))
}

/// The member of plateau level `a_p` lasting `duration`, plateau first (`late` false) or
/// last; None where no hold makes it last `duration`.
fn member(
    s0: State,
    target: State,
    a_p: f64,
    duration: f64,
    late: bool,
    grid: usize,
    lim: &Limits,
) -> Option<Segments> {
    let j = lim.j_max;
    // The segments and their total duration for a hold `h`.
    let build = |h: f64| -> Option<Segments> {
        if !late {
            let ramp = (a_p - s0.a).abs() / j;
            let s1 = s0.integrate(ramp, (a_p - s0.a).signum() * j);
            let s2 = s1.integrate(h, 0.0);
            let (t, jerk) = velocity_change(s2.v, s2.a, target.v, target.a, lim)?;
            Some(Segments {
                t: [ramp, h, t[0], t[1], t[2], 0.0, 0.0],
                j: [(a_p - s0.a).signum() * j, 0.0, jerk[0], jerk[1], jerk[2], 0.0, 0.0],
            })
        } else {
            // The ramp into the target from the plateau, and the velocities it implies.
            let ramp = (target.a - a_p).abs() / j;
            let jr = (target.a - a_p).signum() * j;
            let v_end = target.v - a_p * ramp - jr * ramp * ramp / 2.0;
            let v_start = v_end - a_p * h;
            let (t, jerk) = velocity_change(s0.v, s0.a, v_start, a_p, lim)?;
            Some(Segments {
                t: [t[0], t[1], t[2], h, ramp, 0.0, 0.0],
                j: [jerk[0], jerk[1], jerk[2], 0.0, jr, 0.0, 0.0],
            })
        }
    };
    let excess = |h: f64| build(h).map(|seg| seg.duration() - duration);
    // The hold: the duration grows with it past some point; bracket on a grid, bisect.
    let mut previous: Option<(f64, f64)> = None;
    for k in 0..=grid {
        let h = duration * k as f64 / grid as f64;
        let Some(f) = excess(h) else {
            previous = None;
            continue;
        };
        if f == 0.0 {
            return build(h);
        }
        if let Some((h0, f0)) = previous {
            if (f0 < 0.0) != (f < 0.0) {
                let (mut lo, mut hi, mut f_lo) = (h0, h, f0);
                for _ in 0..56 {
                    let mid = 0.5 * (lo + hi);
                    match excess(mid) {
                        Some(fm) if (fm < 0.0) == (f_lo < 0.0) => {
                            lo = mid;
                            f_lo = fm;
                        }
                        Some(_) => hi = mid,
                        None => break,
                    }
                }
                return build(0.5 * (lo + hi));
            }
        }
        previous = Some((h, f));
    }
    None
}

/// Where a member ends (its position).
fn end_position(s0: State, seg: &Segments) -> f64 {
    let mut s = s0;
    for k in 0..7 {
        s = s.integrate(seg.t[k], seg.j[k]);
    }
    s.p
}

/// (plateau levels, hold grid) of the coarse pass, then of the fine one: most problems
/// are solved on the coarse grid, a few only on the fine (measured on the 100,000
/// problems of `tests/compare_ruckig.rs`).
const PASSES: [(usize, usize); 2] = [(12, 8), (48, 24)];

/// A profile of the plateau family lasting `duration`, within the limits, or None.
pub fn fixed_duration(s0: State, target: State, duration: f64, lim: &Limits) -> Option<Segments> {
    PASSES.iter().find_map(|&(levels, grid)| search(s0, target, duration, levels, grid, lim))
}

fn search(s0: State, target: State, duration: f64, levels: usize, grid: usize, lim: &Limits) -> Option<Segments> {
    for late in [false, true] {
        let at = |a_p: f64| {
            member(s0, target, a_p, duration, late, grid, lim).map(|seg| (end_position(s0, &seg) - target.p, seg))
        };
        let mut previous: Option<(f64, f64)> = None;
        for k in 0..=levels {
            let a_p = lim.a_min + (lim.a_max - lim.a_min) * k as f64 / levels as f64;
            let Some((f, seg)) = at(a_p) else {
                previous = None;
                continue;
            };
            if f == 0.0 {
                if let Some(seg) = check(s0, seg, target, lim) {
                    return Some(seg);
                }
            }
            if let Some((a0, f0)) = previous {
                if (f0 < 0.0) != (f < 0.0) {
                    let (mut lo, mut hi, mut f_lo) = (a0, a_p, f0);
                    let mut best = None;
                    for _ in 0..64 {
                        let mid = 0.5 * (lo + hi);
                        let Some((fm, seg)) = at(mid) else { break };
                        best = Some(seg);
                        if fm.abs() < 1e-13 {
                            break;
                        }
                        if (fm < 0.0) == (f_lo < 0.0) {
                            lo = mid;
                            f_lo = fm;
                        } else {
                            hi = mid;
                        }
                    }
                    if let Some(seg) = best.and_then(|seg| check(s0, seg, target, lim)) {
                        return Some(seg);
                    }
                }
            }
            previous = Some((a_p, f));
        }
    }
    None
}
