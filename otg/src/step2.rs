//! Step 2: a profile of one degree of freedom that lasts exactly a given duration, longer
//! than its fastest (the synchronised duration of all degrees of freedom).
//!
//! The family searched is "change the velocity to a cruise velocity v_c, cruise, change it to
//! the target's": both changes are time-optimal (full jerk, the acceleration held at its
//! limit if reached), so for each v_c the cruise time is what the duration leaves over, and
//! the position reached is one continuous function of v_c. Its root is bracketed by scanning
//! v_c — first at the ends of [v_min, v_max] and where the family changes, then over a grid —
//! and refined by the Anderson–Björck variant of regula falsi, as is the edge of the velocities
//! that leave a cruise time ≥ 0. Stretching a
//! profile this way lowers its peak velocity as classical trapezoidal profiles do.

use crate::profile::{check, Segments};
use crate::roots::sign_change_root;
use crate::state::{Limits, State};

/// A time-optimal change of velocity in three segments: ramp, hold, ramp.
#[derive(Clone, Copy, Debug, Default)]
struct Pulse {
    t: [f64; 3],
    j: [f64; 3],
}

impl Pulse {
    fn duration(&self) -> f64 {
        self.t[0] + self.t[1] + self.t[2]
    }
}

/// From (v, a) to (v_to, 0) as fast as the limits allow.
fn pulse_to_zero_acceleration(v: f64, a: f64, v_to: f64, lim: &Limits) -> Pulse {
    let j = lim.j_max;
    // Ramping straight to zero acceleration changes the velocity by a|a|/2j.
    if v_to >= v + a * a.abs() / (2.0 * j) {
        let mut peak = (a * a / 2.0 + j * (v_to - v)).max(0.0).sqrt();
        let mut hold = 0.0;
        if peak > lim.a_max {
            peak = lim.a_max;
            hold = (v_to - v - (2.0 * peak * peak - a * a) / (2.0 * j)) / peak;
        }
        Pulse { t: [(peak - a) / j, hold, peak / j], j: [j, 0.0, -j] }
    } else {
        let mut trough = -(a * a / 2.0 + j * (v - v_to)).max(0.0).sqrt();
        let mut hold = 0.0;
        if trough < lim.a_min {
            trough = lim.a_min;
            hold = (v_to - v - (a * a - 2.0 * trough * trough) / (2.0 * j)) / trough;
        }
        Pulse { t: [(a - trough) / j, hold, -trough / j], j: [-j, 0.0, j] }
    }
}

/// From (v_from, 0) to (v_to, a_to) as fast as the limits allow.
fn pulse_from_zero_acceleration(v_from: f64, v_to: f64, a_to: f64, lim: &Limits) -> Pulse {
    let j = lim.j_max;
    if v_to - v_from >= a_to * a_to.abs() / (2.0 * j) {
        let mut peak = (a_to * a_to / 2.0 + j * (v_to - v_from)).max(0.0).sqrt();
        let mut hold = 0.0;
        if peak > lim.a_max {
            peak = lim.a_max;
            hold = (v_to - v_from - (2.0 * peak * peak - a_to * a_to) / (2.0 * j)) / peak;
        }
        Pulse { t: [peak / j, hold, (peak - a_to) / j], j: [j, 0.0, -j] }
    } else {
        let mut trough = -(a_to * a_to / 2.0 + j * (v_from - v_to)).max(0.0).sqrt();
        let mut hold = 0.0;
        if trough < lim.a_min {
            trough = lim.a_min;
            hold = (v_to - v_from - (a_to * a_to - 2.0 * trough * trough) / (2.0 * j)) / trough;
        }
        Pulse { t: [-trough / j, hold, (a_to - trough) / j], j: [-j, 0.0, j] }
    }
}

/// The cruise-family member of velocity `vc`: its cruise time and position error.
fn cruise(s0: State, target: State, vc: f64, duration: f64, lim: &Limits) -> (f64, f64, Segments) {
    let first = pulse_to_zero_acceleration(s0.v, s0.a, vc, lim);
    let second = pulse_from_zero_acceleration(vc, target.v, target.a, lim);
    let tc = duration - first.duration() - second.duration();
    let seg = Segments {
        t: [first.t[0], first.t[1], first.t[2], tc, second.t[0], second.t[1], second.t[2]],
        j: [first.j[0], first.j[1], first.j[2], 0.0, second.j[0], second.j[1], second.j[2]],
    };
    let mut s = s0;
    for k in 0..7 {
        s = s.integrate(seg.t[k].max(0.0), seg.j[k]);
    }
    (tc, s.p - target.p, seg)
}

/// Velocities sampled over the range on the cruise family's later passes, tried after the
/// plateau family. The first pass samples only the ends of the range and the velocities
/// where the family changes (see `cruise_family`): it finds the root of all but 1 in 10,000
/// step-2 calls of state-to-state problems, 15 in 10,000 of low-jerk ones, and the plateau
/// family the rest — on the 1,000,000 problems of `tests/compare_ruckig.rs` at 200,000 per
/// kind, the later passes and the reduced jerk are never reached. They stay as a net.
const COARSE: usize = 10;
const FINE: usize = 80;

/// A profile from `s0` to `target` lasting `duration`: a member of the cruise family, or
/// failing that (moving targets whose fastest profile never passes zero acceleration) a
/// member of the plateau family (`plateau.rs`: stretched by an acceleration plateau below
/// the limits), or the cruise family searched on a grid, or the fastest profile under a
/// lower jerk limit chosen to last `duration`.
pub fn fixed_duration(s0: State, target: State, duration: f64, lim: &Limits) -> Option<Segments> {
    cruise_family::<1>(s0, target, duration, lim)
        .or_else(|| crate::plateau::fixed_duration(s0, target, duration, lim))
        .or_else(|| cruise_family::<COARSE>(s0, target, duration, lim))
        .or_else(|| cruise_family::<FINE>(s0, target, duration, lim))
        .or_else(|| reduced_jerk(s0, target, duration, lim))
}

fn cruise_family<const GRID: usize>(s0: State, target: State, duration: f64, lim: &Limits) -> Option<Segments> {
    // A grid over the velocity range, and the velocities where either change of velocity is
    // shortest (the family's cruise time is longest near them: short motions live there).
    let j = lim.j_max;
    let natural_first = s0.v + s0.a * s0.a.abs() / (2.0 * j);
    let natural_second = target.v - target.a * target.a.abs() / (2.0 * j);
    let mut buffer = [0.0; FINE + 6];
    let samples = &mut buffer[..GRID + 6];
    for (i, x) in samples.iter_mut().take(GRID + 1).enumerate() {
        *x = lim.v_min + (lim.v_max - lim.v_min) * i as f64 / GRID as f64;
    }
    let extra = [natural_first, natural_second, 0.5 * (natural_first + natural_second), 0.0, target.v];
    for (x, e) in samples[GRID + 1..].iter_mut().zip(extra) {
        *x = e.clamp(lim.v_min, lim.v_max);
    }
    samples.sort_by(f64::total_cmp);

    let mut previous: Option<(f64, f64, f64)> = None;
    for &vc in samples.iter() {
        let (tc, err, seg) = cruise(s0, target, vc, duration, lim);
        if tc >= 0.0 && err == 0.0 {
            if let Some(seg) = check(s0, seg, target, lim) {
                return Some(seg);
            }
        }
        if let Some((v_prev, tc_prev, err_prev)) = previous {
            let found = match (tc_prev >= 0.0, tc >= 0.0) {
                (true, true) => bracket(s0, target, duration, lim, (v_prev, err_prev), (vc, err)),
                (true, false) => edge(s0, target, duration, lim, (v_prev, err_prev), vc),
                (false, true) => edge(s0, target, duration, lim, (vc, err), v_prev),
                (false, false) => None,
            };
            if found.is_some() {
                return found;
            }
        }
        previous = Some((vc, tc, err));
    }
    None
}

/// The fastest profile under the jerk limit j ≤ j_max that makes it last `duration`: the
/// fastest duration only grows as the jerk limit is lowered, so j is bracketed by halving
/// and found by regula falsi on log j.
fn reduced_jerk(s0: State, target: State, duration: f64, lim: &Limits) -> Option<Segments> {
    let fastest = |j: f64| {
        let reduced = Limits { j_max: j, ..*lim };
        let ex = crate::step1::extremals(s0, target, &reduced);
        (ex.len > 0).then(|| (ex.durations[0], ex.profiles[0]))
    };
    let (mut fast, mut f_fast) = (lim.j_max.ln(), fastest(lim.j_max)?.0 - duration);
    if f_fast > 0.0 {
        return None;
    }
    let mut slow = fast;
    let mut f_slow = f_fast;
    for _ in 0..64 {
        slow -= std::f64::consts::LN_2;
        match fastest(slow.exp()) {
            Some((d, _)) => f_slow = d - duration,
            None => f_slow = f64::INFINITY,
        }
        if f_slow >= 0.0 {
            break;
        }
        fast = slow;
        f_fast = f_slow;
    }
    if f_slow < 0.0 {
        return None;
    }
    let mut best: Option<Segments> = None;
    for _ in 0..100 {
        let x =
            if f_slow.is_finite() { (fast * f_slow - slow * f_fast) / (f_slow - f_fast) } else { 0.5 * (fast + slow) };
        let x = if x > slow.min(fast) && x < slow.max(fast) { x } else { 0.5 * (fast + slow) };
        let Some((d, seg)) = fastest(x.exp()) else {
            slow = x;
            f_slow = f64::INFINITY;
            continue;
        };
        let f = d - duration;
        if f.abs() <= 1e-12 * duration.max(1.0) {
            return Some(seg);
        }
        if f < 0.0 {
            fast = x;
            f_fast = f;
            best = Some(seg);
            f_slow /= 2.0;
        } else {
            slow = x;
            f_slow = f;
            f_fast /= 2.0;
        }
        if (slow - fast).abs() < 1e-15 {
            break;
        }
    }
    best.filter(|seg| (seg.duration() - duration).abs() <= 1e-9 * duration.max(1.0))
}

/// Between `inside` (cruise time ≥ 0) and `outside` (< 0): the edge of the family, where the
/// cruise time is zero, then a root between `inside` and it.
fn edge(s0: State, target: State, duration: f64, lim: &Limits, inside: (f64, f64), outside: f64) -> Option<Segments> {
    // The cruise time is continuous in the velocity (bisection would take 60 evaluations).
    let cruise_time = |vc: f64| cruise(s0, target, vc, duration, lim).0;
    let ends = ((inside.0, cruise_time(inside.0)), (outside, cruise_time(outside)));
    let at_edge = sign_change_root(ends.0, ends.1, 1e-15 * duration.max(1.0), |vc| Some((cruise_time(vc), vc)))?;
    let (_, err, seg) = cruise(s0, target, at_edge, duration, lim);
    if err.abs() < 1e-12 {
        if let Some(seg) = check(s0, seg, target, lim) {
            return Some(seg);
        }
    }
    bracket(s0, target, duration, lim, inside, (at_edge, err))
}

/// A root of the position error between two members whose errors differ in sign.
fn bracket(s0: State, target: State, duration: f64, lim: &Limits, a: (f64, f64), b: (f64, f64)) -> Option<Segments> {
    let seg = sign_change_root(a, b, 1e-12, |vc| {
        let (tc, err, seg) = cruise(s0, target, vc, duration, lim);
        (tc >= 0.0).then_some((err, seg))
    })?;
    check(s0, seg, target, lim)
}
