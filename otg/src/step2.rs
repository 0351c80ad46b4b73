//! Step 2: a profile of one degree of freedom that lasts exactly a given duration, longer
//! than its fastest (the synchronised duration of all degrees of freedom).
//!
//! The family searched is "change the velocity to a cruise velocity v_c, cruise, change it to
//! the target's": both changes are time-optimal (full jerk, the acceleration held at its
//! limit if reached), so for each v_c the cruise time is what the duration leaves over, and
//! the position reached is one continuous function of v_c, increasing wherever the cruise
//! time is ≥ 0 (its derivative is derived at `cruise`). Its root is bracketed by walking
//! samples of v_c — the ends of [v_min, v_max] and where the family changes, from the one
//! nearest the average velocity toward the side the error's sign points to — and refined by
//! Newton inside the bracket; the edge of the velocities that leave a cruise time ≥ 0 by
//! Anderson–Björck (`roots::sign_change_root`). Stretching a profile this way lowers its
//! peak velocity as classical trapezoidal profiles do.

use crate::profile::{check, Segments};
use crate::roots::sign_change_root;
use crate::state::{Limits, State};

/// A time-optimal change of velocity in three segments: ramp, hold, ramp; `peak` is the
/// magnitude of the acceleration it reaches.
#[derive(Clone, Copy, Debug, Default)]
struct Pulse {
    t: [f64; 3],
    j: [f64; 3],
    peak: f64,
}

impl Pulse {
    fn duration(&self) -> f64 {
        self.t[0] + self.t[1] + self.t[2]
    }
}

/// From (v, a) to (v_to, 0) as fast as the limits allow; `inv_j` is 1/j_max (a division
/// less per member: the family is evaluated some ten times per call).
fn pulse_to_zero_acceleration(v: f64, a: f64, v_to: f64, lim: &Limits, inv_j: f64) -> Pulse {
    let j = lim.j_max;
    // Ramping straight to zero acceleration changes the velocity by a|a|/2j.
    if v_to >= v + 0.5 * a * a.abs() * inv_j {
        let mut peak = (a * a / 2.0 + j * (v_to - v)).max(0.0).sqrt();
        let mut hold = 0.0;
        if peak > lim.a_max {
            peak = lim.a_max;
            hold = (v_to - v - 0.5 * (2.0 * peak * peak - a * a) * inv_j) / peak;
        }
        Pulse { t: [(peak - a) * inv_j, hold, peak * inv_j], j: [j, 0.0, -j], peak }
    } else {
        let mut trough = -(a * a / 2.0 + j * (v - v_to)).max(0.0).sqrt();
        let mut hold = 0.0;
        if trough < lim.a_min {
            trough = lim.a_min;
            hold = (v_to - v - 0.5 * (a * a - 2.0 * trough * trough) * inv_j) / trough;
        }
        Pulse { t: [(a - trough) * inv_j, hold, -trough * inv_j], j: [-j, 0.0, j], peak: -trough }
    }
}

/// From (v_from, 0) to (v_to, a_to) as fast as the limits allow.
fn pulse_from_zero_acceleration(v_from: f64, v_to: f64, a_to: f64, lim: &Limits, inv_j: f64) -> Pulse {
    let j = lim.j_max;
    if v_to - v_from >= 0.5 * a_to * a_to.abs() * inv_j {
        let mut peak = (a_to * a_to / 2.0 + j * (v_to - v_from)).max(0.0).sqrt();
        let mut hold = 0.0;
        if peak > lim.a_max {
            peak = lim.a_max;
            hold = (v_to - v_from - 0.5 * (2.0 * peak * peak - a_to * a_to) * inv_j) / peak;
        }
        Pulse { t: [peak * inv_j, hold, (peak - a_to) * inv_j], j: [j, 0.0, -j], peak }
    } else {
        let mut trough = -(a_to * a_to / 2.0 + j * (v_from - v_to)).max(0.0).sqrt();
        let mut hold = 0.0;
        if trough < lim.a_min {
            trough = lim.a_min;
            hold = (v_to - v_from - 0.5 * (a_to * a_to - 2.0 * trough * trough) * inv_j) / trough;
        }
        Pulse { t: [-trough * inv_j, hold, (a_to - trough) * inv_j], j: [-j, 0.0, j], peak: -trough }
    }
}

/// The cruise-family member of velocity `vc`: its cruise time, position error and
/// segments, and the error's derivative in `vc`.
///
/// The derivative: the position reached is p0 + vc·D + F1 + F2, with F = ∫(v − vc) dt over
/// each change of velocity. Raising vc by δ shifts the velocity of a change by 2(t − t0)·δ
/// after its peak at t0 (the hold, where there is one, only lengthens), which integrates
/// to δ·|peak|/2J; the second change is the first's time reversal. So
/// d(error)/d(vc) = tc + (|peak1| + |peak2|)/2J, positive wherever tc ≥ 0: the error
/// grows with vc, and Newton's step is safe inside a bracket.
fn cruise(s0: State, target: State, vc: f64, duration: f64, lim: &Limits) -> (f64, f64, Segments, f64) {
    let inv_j = 1.0 / lim.j_max;
    let first = pulse_to_zero_acceleration(s0.v, s0.a, vc, lim, inv_j);
    let second = pulse_from_zero_acceleration(vc, target.v, target.a, lim, inv_j);
    let tc = duration - first.duration() - second.duration();
    let seg = Segments {
        t: [first.t[0], first.t[1], first.t[2], tc, second.t[0], second.t[1], second.t[2]],
        j: [first.j[0], first.j[1], first.j[2], 0.0, second.j[0], second.j[1], second.j[2]],
    };
    let mut s = s0;
    for k in 0..7 {
        s = s.integrate(seg.t[k].max(0.0), seg.j[k]);
    }
    let slope = tc + 0.5 * (first.peak + second.peak) * inv_j;
    (tc, s.p - target.p, seg, slope)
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

    // Start at a sample next to the average velocity and walk toward the root first: the
    // position error grows with v_c wherever the cruise time is ≥ 0, so its sign says which
    // way. Then the other way, so that every pair of neighbours is still tried (the
    // members between may have no cruise time, and a root lie beyond them).
    let average = ((target.p - s0.p) / duration).clamp(lim.v_min, lim.v_max);
    let start = samples.partition_point(|&x| x < average).min(samples.len() - 1);
    let (tc, err, seg, _) = cruise(s0, target, samples[start], duration, lim);
    if tc >= 0.0 && err == 0.0 {
        if let Some(seg) = check(s0, seg, target, lim) {
            return Some(seg);
        }
    }
    let down_first = err > 0.0;
    for down in [down_first, !down_first] {
        let mut previous = (samples[start], tc, err);
        let mut i = start;
        loop {
            if down {
                if i == 0 {
                    break;
                }
                i -= 1;
            } else {
                i += 1;
                if i == samples.len() {
                    break;
                }
            }
            let vc = samples[i];
            if vc == previous.0 {
                continue;
            }
            let (tc, err, seg, _) = cruise(s0, target, vc, duration, lim);
            if tc >= 0.0 && err == 0.0 {
                if let Some(seg) = check(s0, seg, target, lim) {
                    return Some(seg);
                }
            }
            let (v_prev, tc_prev, err_prev) = previous;
            let found = match (tc_prev >= 0.0, tc >= 0.0) {
                (true, true) => bracket(s0, target, duration, lim, (v_prev, err_prev), (vc, err)),
                (true, false) => edge(s0, target, duration, lim, (v_prev, err_prev), vc),
                (false, true) => edge(s0, target, duration, lim, (vc, err), v_prev),
                (false, false) => None,
            };
            if found.is_some() {
                return found;
            }
            previous = (vc, tc, err);
        }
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
    let (_, err, seg, _) = cruise(s0, target, at_edge, duration, lim);
    if err.abs() < 1e-12 {
        if let Some(seg) = check(s0, seg, target, lim) {
            return Some(seg);
        }
    }
    bracket(s0, target, duration, lim, inside, (at_edge, err))
}

/// A root of the position error between two members whose errors differ in sign: Newton,
/// kept inside the bracket (bisecting where a step would leave it).
fn bracket(s0: State, target: State, duration: f64, lim: &Limits, a: (f64, f64), b: (f64, f64)) -> Option<Segments> {
    if (a.1 < 0.0) == (b.1 < 0.0) {
        return None;
    }
    // The ends where the error is below and above zero.
    let (mut below, mut above) = if a.1 < 0.0 { (a, b) } else { (b, a) };
    let mut x = below.0 - below.1 * (above.0 - below.0) / (above.1 - below.1);
    for _ in 0..100 {
        if !(x > below.0.min(above.0) && x < below.0.max(above.0)) {
            x = 0.5 * (below.0 + above.0);
        }
        let (tc, err, seg, slope) = cruise(s0, target, x, duration, lim);
        if tc < 0.0 {
            return None;
        }
        if err.abs() < 1e-12 || (above.0 - below.0).abs() < 1e-15 * x.abs().max(1.0) {
            return check(s0, seg, target, lim);
        }
        if err < 0.0 {
            below = (x, err);
        } else {
            above = (x, err);
        }
        x -= err / slope;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64, as the integration tests draw.
    fn uniform(seed: &mut u64, lo: f64, hi: f64) -> f64 {
        *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        lo + (hi - lo) * ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The derivative `cruise` gives, against central differences on 20,000 seeded members
    /// with a cruise (both changes up or down, held at a limit or not): within 1e-6 of the
    /// difference quotient's scale, and never below zero.
    #[test]
    fn the_position_error_grows_with_the_cruise_velocity_at_the_derived_rate() {
        let mut seed = 0x0053_5445_5032_u64;
        let mut compared = 0;
        let mut held = 0;
        for _ in 0..20_000 {
            let (v, a) = (uniform(&mut seed, 0.3, 3.0), uniform(&mut seed, 0.5, 8.0));
            let lim = Limits::symmetric(v, a, uniform(&mut seed, 0.05, 60.0));
            let s0 = State::new(0.0, uniform(&mut seed, -v, v), uniform(&mut seed, -a, a) * 0.5);
            let target =
                State::new(uniform(&mut seed, -3.0, 3.0), uniform(&mut seed, -v, v), uniform(&mut seed, -a, a) * 0.5);
            let vc = uniform(&mut seed, -v, v);
            let duration = uniform(&mut seed, 1.0, 30.0);
            let h = 1e-6 * v;
            let (tc, _, seg, slope) = cruise(s0, target, vc, duration, &lim);
            let (tc_minus, e_minus, ..) = cruise(s0, target, vc - h, duration, &lim);
            let (tc_plus, e_plus, ..) = cruise(s0, target, vc + h, duration, &lim);
            if tc_minus < 0.0 || tc < 0.0 || tc_plus < 0.0 {
                continue;
            }
            let quotient = (e_plus - e_minus) / (2.0 * h);
            assert!(slope > 0.0, "slope {slope} at vc {vc}");
            assert!((slope - quotient).abs() <= 1e-6 * quotient.abs().max(duration), "{slope} vs {quotient}");
            compared += 1;
            held += usize::from(seg.t[1] > 0.0 || seg.t[5] > 0.0);
        }
        assert!(compared > 5_000 && held > 500, "{compared} members compared, {held} held at a limit");
    }
}
