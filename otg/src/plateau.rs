//! Step 2's plateau family: profiles stretched by an acceleration plateau below the
//! limits, for the moving targets whose stretched profile never passes zero acceleration
//! (so no cruise can stretch it). Tried right after the cruise family's first pass.
//!
//! The family: a ramp from the start's acceleration to a plateau level `a_p`, the plateau
//! held for `h`, then a change of (velocity, acceleration) to the target's — ramps at full
//! jerk up to a peak and back (or down to a trough and back), the peak held where it
//! reaches the limit — or its time reversal (that change first, the plateau last). For
//! each `a_p` the duration equation is a quadratic in the peak (linear in `h` where the
//! peak is held), so the holds are closed-form; the position error of the k-th shortest
//! hold is then one function of `a_p`, whose roots are bracketed on a grid of levels and
//! refined by Anderson–Björck. The peak may be below zero where both ends are: a slower
//! change than the time-optimal one, but one that keeps the family continuous where
//! the time-optimal change turns from up to down (three of 1,000,000 seeded problems
//! had their profile only there).

use crate::profile::{check, Segments};
use crate::roots::sign_change_root;
use crate::state::{Limits, State};

/// The branches of the hold equation: the change of velocity up or down, each with its
/// peak (trough) below the limit — the two roots of a quadratic — or held at the limit.
const BRANCHES: usize = 6;

/// One solution of the hold equation: the hold at the level, and the change of velocity
/// that follows (or precedes) it — ramps at `sign`·J to `peak` and back, `held` at the peak.
#[derive(Clone, Copy, Debug)]
struct Hold {
    h: f64,
    sign: f64,
    peak: f64,
    held: f64,
}

/// The holds `h` that make `fixed + h + T = duration`, where T is a change of velocity by
/// `dv0 − a_p·h` from acceleration `a_from` to `a_to` — up (ramps +J, −J) or down, its peak
/// below the limit (the two roots of a quadratic, of either sign) or held at it. One per
/// branch, None where a branch has none.
fn holds(
    fixed: f64,
    dv0: f64,
    a_from: f64,
    a_to: f64,
    a_p: f64,
    duration: f64,
    lim: &Limits,
) -> [Option<Hold>; BRANCHES] {
    let mut out = [None; BRANCHES];
    let j = lim.j_max;
    let left = duration - fixed;
    // Down is up mirrored: accelerations, velocities and the limit change sign.
    for (m, sign, limit) in [(0, 1.0, lim.a_max), (3, -1.0, -lim.a_min)] {
        let (a_from, a_to, a_p, dv0) = (sign * a_from, sign * a_to, sign * a_p, sign * dv0);
        let lowest = a_from.max(a_to) - 1e-12;
        let q = 0.5 * (a_from * a_from + a_to * a_to);
        // Peak P below the limit: P² = q + J·(dv0 − a_p·h), h = left − (2P − a_from − a_to)/J,
        // so P² − 2·a_p·P − c = 0.
        let c = q + j * dv0 - j * a_p * left - a_p * (a_from + a_to);
        let disc = a_p * a_p + c;
        if disc >= 0.0 {
            let root = disc.sqrt();
            for (k, peak) in [a_p + root, a_p - root].into_iter().enumerate() {
                let h = left - (2.0 * peak - a_from - a_to) / j;
                if peak >= lowest && peak <= limit + 1e-12 && h >= -1e-12 {
                    out[m + k] = Some(Hold { h: h.max(0.0), sign, peak: peak.max(a_from).max(a_to), held: 0.0 });
                }
            }
        }
        // Held at the limit for `held`: T = (2L − a_from − a_to)/J + held, with
        // held = (dv − (2L² − a_from² − a_to²)/2J)/L — linear in h.
        let slope = 1.0 - a_p / limit;
        if slope.abs() > 1e-12 && limit >= lowest {
            let rest = left
                - (2.0 * limit - a_from - a_to) / j
                - (dv0 - (2.0 * limit * limit - a_from * a_from - a_to * a_to) / (2.0 * j)) / limit;
            let h = rest / slope;
            let held = left - h - (2.0 * limit - a_from - a_to) / j;
            if h >= -1e-12 && held >= -1e-12 {
                out[m + 2] = Some(Hold { h: h.max(0.0), sign, peak: limit, held: held.max(0.0) });
            }
        }
    }
    out
}

/// The members of plateau level `a_p` lasting `duration`, by the length of their hold
/// (shortest first), as (position error, segments); None past the last.
fn members(
    s0: State,
    target: State,
    a_p: f64,
    duration: f64,
    late: bool,
    lim: &Limits,
) -> [Option<(f64, Segments)>; BRANCHES] {
    let j = lim.j_max;
    let (ramp, jr, mut found) = if !late {
        let ramp = (a_p - s0.a).abs() / j;
        let jr = (a_p - s0.a).signum() * j;
        let v1 = s0.integrate(ramp, jr).v;
        (ramp, jr, holds(ramp, target.v - v1, a_p, target.a, a_p, duration, lim))
    } else {
        let ramp = (target.a - a_p).abs() / j;
        let jr = (target.a - a_p).signum() * j;
        let v_end = target.v - a_p * ramp - jr * ramp * ramp / 2.0;
        (ramp, jr, holds(ramp, v_end - s0.v, s0.a, a_p, a_p, duration, lim))
    };
    // By hold, shortest first, each member once (two branches meet where a peak reaches
    // its limit or a ramp vanishes): the k-th shortest hold is continuous in the level
    // across the branches' junctions, where a branch alone is not.
    let hold_of = |m: &Option<Hold>| m.map_or(f64::INFINITY, |m| m.h);
    found.sort_by(|a, b| hold_of(a).total_cmp(&hold_of(b)));
    let mut out = [None; BRANCHES];
    let mut n = 0;
    let mut last_h = f64::NAN;
    for hold in found.into_iter().flatten() {
        if (hold.h - last_h).abs() <= 1e-9 * duration.max(1.0) {
            continue;
        }
        last_h = hold.h;
        let (a_from, a_to) = if late { (s0.a, a_p) } else { (a_p, target.a) };
        let up = (hold.peak - hold.sign * a_from) / j;
        let down = (hold.peak - hold.sign * a_to) / j;
        let (js, h) = (hold.sign * j, hold.h);
        let seg = if !late {
            Segments { t: [ramp, h, up, hold.held, down, 0.0, 0.0], j: [jr, 0.0, js, 0.0, -js, 0.0, 0.0] }
        } else {
            Segments { t: [up, hold.held, down, h, ramp, 0.0, 0.0], j: [js, 0.0, -js, 0.0, jr, 0.0, 0.0] }
        };
        out[n] = Some((end_position(s0, &seg) - target.p, seg));
        n += 1;
    }
    out
}

/// Where a member ends (its position).
fn end_position(s0: State, seg: &Segments) -> f64 {
    let mut s = s0;
    for k in 0..7 {
        s = s.integrate(seg.t[k], seg.j[k]);
    }
    s.p
}

/// Plateau levels sampled on the first pass, then on the second should the first find no
/// root: on the 1,000,000 problems of `tests/compare_ruckig.rs` (at 200,000 per kind) the
/// family was called 2,146 times, and 15 of them needed the second pass.
const PASSES: [usize; 2] = [12, 48];

/// A profile of the plateau family lasting `duration`, within the limits, or None.
pub fn fixed_duration(s0: State, target: State, duration: f64, lim: &Limits) -> Option<Segments> {
    PASSES.iter().find_map(|&levels| search(s0, target, duration, levels, lim))
}

/// Over a grid of plateau levels, a sign change of the k-th shortest hold's position error
/// between neighbouring levels, refined by Anderson–Björck on the level.
fn search(s0: State, target: State, duration: f64, levels: usize, lim: &Limits) -> Option<Segments> {
    // The acceleration goes from the start's to the level and on to the target's, at most
    // at full jerk: only levels with |a_p − a0| + |a_p − a_f| ≤ J·duration have members.
    let reach = 0.5 * lim.j_max * duration;
    let middle = 0.5 * (s0.a + target.a);
    let (lo, hi) = (lim.a_min.max(middle - reach), lim.a_max.min(middle + reach));
    if lo > hi {
        return None;
    }
    for late in [false, true] {
        let mut previous: [Option<(f64, f64)>; BRANCHES] = [None; BRANCHES];
        for k in 0..=levels {
            let a_p = lo + (hi - lo) * k as f64 / levels as f64;
            let here = members(s0, target, a_p, duration, late, lim);
            for rank in 0..BRANCHES {
                let Some((f, seg)) = here[rank] else {
                    previous[rank] = None;
                    continue;
                };
                if f == 0.0 {
                    if let Some(seg) = check(s0, seg, target, lim) {
                        return Some(seg);
                    }
                }
                if let Some((a0, f0)) = previous[rank] {
                    if (f0 < 0.0) != (f < 0.0) {
                        if let Some(seg) = refine(s0, target, duration, late, rank, (a0, f0), (a_p, f), lim) {
                            return Some(seg);
                        }
                    }
                }
                previous[rank] = Some((a_p, f));
            }
        }
    }
    None
}

/// The root of the `rank`-th member's position error between two levels where it changes
/// sign.
#[allow(clippy::too_many_arguments)]
fn refine(
    s0: State,
    target: State,
    duration: f64,
    late: bool,
    rank: usize,
    a: (f64, f64),
    b: (f64, f64),
    lim: &Limits,
) -> Option<Segments> {
    let seg = sign_change_root(a, b, 1e-13, |a_p| members(s0, target, a_p, duration, late, lim)[rank])?;
    check(s0, seg, target, lim)
}
