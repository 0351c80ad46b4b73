//! Step 1: every extremal (locally time-optimal or time-maximal) profile of one degree of
//! freedom, whose durations bound the set of durations it can be synchronised to.
//!
//! Time-optimal jerk-limited profiles apply the full jerk with at most three switches, with
//! plateaus where the acceleration or velocity limit is reached. In the up direction the
//! jerk pattern is +J, 0, −J, 0, −J, 0, +J (the down direction is its mirror): a first
//! ramp to a peak acceleration (held if it is a_max), a ramp down — through a cruise at v_max
//! if the distance is long enough — to a trough (held if it is a_min), and a last ramp to
//! the target acceleration.
//!
//! With a cruise the two halves are independent and closed-form. Without one the profile
//! has one free parameter once the velocity equation is solved; the position equation is
//! then a polynomial in it of degree ≤ 4, derived in `otg/tools/derive_step1.py`, and its
//! roots in the parameter's range give the candidates. Every candidate is checked by
//! integration (`profile::check`).

use crate::profile::{check, Segments};
use crate::roots::{quartic_roots_in, roots_in};
use crate::state::{Limits, State};

/// Most valid profiles a problem can have (both directions, every shape).
pub const MAX_EXTREMALS: usize = 12;

/// The valid extremal profiles found, ascending by duration.
#[derive(Clone, Copy, Debug, Default)]
pub struct Extremals {
    pub profiles: [Segments; MAX_EXTREMALS],
    pub durations: [f64; MAX_EXTREMALS],
    pub len: usize,
}

impl Extremals {
    fn push(&mut self, seg: Segments) {
        let duration = seg.duration();
        // The same profile is found as two shapes at the border between them.
        for k in 0..self.len {
            if (self.durations[k] - duration).abs() <= 1e-12 * duration.max(1.0) {
                return;
            }
        }
        if self.len == MAX_EXTREMALS {
            return;
        }
        let mut k = self.len;
        while k > 0 && self.durations[k - 1] > duration {
            self.profiles[k] = self.profiles[k - 1];
            self.durations[k] = self.durations[k - 1];
            k -= 1;
        }
        self.profiles[k] = seg;
        self.durations[k] = duration;
        self.len += 1;
    }

    pub fn as_slice(&self) -> &[Segments] {
        &self.profiles[..self.len]
    }
}

/// All extremal profiles from `s0` (within the limits: braking comes first) to `target`.
pub fn extremals(s0: State, target: State, lim: &Limits) -> Extremals {
    let mut out = Extremals::default();
    if s0.p == target.p && s0.v == target.v && s0.a == target.a {
        out.push(Segments::default());
        return out;
    }
    let mut add = |t: [f64; 7], sign: f64| {
        let j = lim.j_max * sign;
        let seg = Segments { t, j: [j, 0.0, -j, 0.0, -j, 0.0, j] };
        if let Some(seg) = check(s0, seg, target, lim) {
            out.push(seg);
        }
    };
    up(s0, target, lim, &mut |t| add(t, 1.0));
    up(s0.mirrored(), target.mirrored(), &lim.mirrored(), &mut |t| add(t, -1.0));
    out
}

/// The candidate durations of the up-direction shapes (jerk pattern +J, 0, −J, 0, −J, 0, +J),
/// one function per shape.
fn up(s0: State, target: State, lim: &Limits, emit: &mut dyn FnMut([f64; 7])) {
    one_ramp(s0, target, lim, emit);
    with_cruise(s0, target, lim, emit);
    let t = Terms::new(s0, target, lim);
    no_plateau(&t, emit);
    plateau_at_max(&t, emit);
    plateau_at_min(&t, emit);
    both_plateaus(&t, lim, emit);
}

/// One ramp of the acceleration straight to the target's: the shape in which every other
/// phase has vanished. A state on the switching curve has it — one braking time-optimally
/// to its stopping point, as every state of a hold's brake is. It is the no-plateau
/// shape's limit at x = 0, which that shape cannot take (its peak divides by x); without
/// it such a problem had no profile at all. The check keeps it only if it lands on the
/// target.
fn one_ramp(s0: State, target: State, lim: &Limits, emit: &mut dyn FnMut([f64; 7])) {
    let d = target.a - s0.a;
    // Only a state on the switching curve has it: its velocity after the ramp, v0 + (a0 +
    // af)·t/2, is the target's. Most are not (the check would integrate in vain).
    let t = d.abs() / lim.j_max;
    let v_end = s0.v + 0.5 * (s0.a + target.a) * t;
    if (v_end - target.v).abs() > 1e3 * crate::profile::STATE_TOLERANCE {
        return;
    }
    if d > 0.0 {
        emit([d / lim.j_max, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    } else if d < 0.0 {
        emit([0.0, 0.0, -d / lim.j_max, 0.0, 0.0, 0.0, 0.0]);
    }
}

/// With a cruise at v_max: the first half reaches (v_max, 0), the second leaves it.
fn with_cruise(s0: State, target: State, lim: &Limits, emit: &mut dyn FnMut([f64; 7])) {
    let j = lim.j_max;
    let (v0, a0, vf, af) = (s0.v, s0.a, target.v, target.a);
    let (a_max, a_min, v_max) = (lim.a_max, lim.a_min, lim.v_max);
    let first = a0 * a0 / 2.0 + j * (v_max - v0);
    let second = af * af / 2.0 + j * (v_max - vf);
    if first >= 0.0 && second >= 0.0 {
        let mut t = [0.0; 7];
        // A start that reaches v_max by the ramp down alone (on a brake's end, say) has its
        // first ramp vanish: the peak is then a0 itself, not the square root's rounding of
        // it, whose difference held over a long cruise carries the velocity past v_max. A
        // peak below a0 by more than rounding fails the check on the velocity it reaches.
        let peak = first.sqrt().max(a0);
        if peak > a_max {
            t[0] = (a_max - a0) / j;
            t[1] = (v_max - v0 - (2.0 * a_max * a_max - a0 * a0) / (2.0 * j)) / a_max;
            t[2] = a_max / j;
        } else {
            t[0] = (peak - a0) / j;
            t[2] = peak / j;
        }
        let trough = (-second.sqrt()).min(af);
        if trough < a_min {
            t[4] = -a_min / j;
            t[5] = (vf - v_max - (af * af - 2.0 * a_min * a_min) / (2.0 * j)) / a_min;
            t[6] = (af - a_min) / j;
        } else {
            t[4] = -trough / j;
            t[6] = (af - trough) / j;
        }
        let pattern = [j, 0.0, -j, 0.0, -j, 0.0, j];
        let mut s = s0;
        for k in 0..7 {
            s = s.integrate(t[k], pattern[k]);
        }
        t[3] = (target.p - s.p) / v_max;
        emit(t);
    }
}

/// No plateau: x is the middle ramp's duration, the peak follows from the velocity equation.
fn no_plateau(t: &Terms, emit: &mut dyn FnMut([f64; 7])) {
    let Terms {
        j,
        j2,
        j3,
        j4,
        a0,
        a0_2,
        a0_3,
        a0_4,
        af,
        af_2,
        af_3,
        af_4,
        v0,
        vf,
        v0_2,
        vf_2,
        pd,
        k_vel,
        a_max,
        a_min,
        ..
    } = *t;
    let lo = ((a0 - af) / j).max(0.0);
    let hi = (a_max - a_min) / j;
    // The peak (k/2 + j²x²)/2jx ≤ a_max and the trough, j·x below it, ≥ a_min hold only
    // between the roots of two quadratics in x: where they leave nothing, skip the quartic.
    let Some((lo, hi)) = within_acceleration_limits(j, k_vel, a_max, a_min, lo, hi) else { return };
    let c2 = -3.0 * a0_4 / 2.0 + 3.0 * a0_2 * af_2 + 6.0 * a0_2 * j * v0
        - 6.0 * a0_2 * j * vf
        - 3.0 * af_4 / 2.0
        - 6.0 * af_2 * j * v0
        + 6.0 * af_2 * j * vf
        - 6.0 * j2 * v0_2
        + 12.0 * j2 * v0 * vf
        - 6.0 * j2 * vf_2;
    let c3 = 8.0 * a0_3 * j - 24.0 * a0 * j2 * v0 - 8.0 * af_3 * j + 24.0 * af * j2 * vf - 24.0 * j3 * pd;
    let c4 = -12.0 * a0_2 * j2 - 12.0 * af_2 * j2 + 24.0 * j3 * v0 + 24.0 * j3 * vf;
    for &x in quartic_roots_in(&[c2, c3, c4, 0.0, 6.0 * j4], lo, hi).as_slice() {
        if x <= 0.0 {
            continue;
        }
        let peak = (k_vel / 2.0 + j2 * x * x) / (2.0 * j * x);
        emit([(peak - a0) / j, 0.0, x, 0.0, 0.0, 0.0, (af - peak + j * x) / j]);
    }
}

/// Plateau at a_max: x is the ramp down from it to the trough.
fn plateau_at_max(t: &Terms, emit: &mut dyn FnMut([f64; 7])) {
    let Terms {
        j,
        j2,
        j3,
        j4,
        j5,
        a0,
        a0_2,
        a0_3,
        a0_4,
        af,
        af_2,
        af_3,
        af_4,
        v0,
        vf,
        v0_2,
        vf_2,
        pd,
        a_max,
        a_min,
        v_max,
        ..
    } = *t;
    let am = a_max;
    let (am2, am3) = (am * am, am * am * am);
    let lo = ((am - af) / j).max(0.0);
    let hi = (am - a_min) / j;
    // The hold at a_max is t1 ≥ 0 only where trough² ≥ (2a_max² − a0² + af² − 2j(vf − v0))/2,
    // and the trough am − j·x lies in [a_min, am − j·lo].
    let needed = (2.0 * am2 - a0_2 + af_2 - 2.0 * j * (vf - v0)) / 2.0;
    let largest = a_min.powi(2).max((am - j * lo).powi(2));
    if needed > largest * (1.0 + 1e-9) + 1e-12 {
        return;
    }
    // The velocity rises until the hold at a_max begins, v0 + (a_max² − a0²)/2j, and on
    // through it: no higher than v_max, nor, where every trough is below zero, the peak
    // a_max²/2j past it (at low jerk most problems fail one of them).
    let at_hold = v0 + (am2 - a0_2) / (2.0 * j);
    let v_bound = v_max * (1.0 + 1e-9) + 1e-12;
    if at_hold > v_bound || (am - j * lo < 0.0 && at_hold + am2 / (2.0 * j) > v_bound) {
        return;
    }
    let c0 = -3.0 * a0_4 * am * j + 8.0 * a0_3 * am2 * j - 6.0 * a0_2 * am3 * j + 12.0 * a0_2 * am * j2 * v0
        - 24.0 * a0 * am2 * j2 * v0
        + 6.0 * am3 * af_2 * j
        + 12.0 * am3 * j2 * v0
        - 12.0 * am3 * j2 * vf
        - 8.0 * am2 * af_3 * j
        + 24.0 * am2 * af * j2 * vf
        - 24.0 * am2 * j3 * pd
        + 3.0 * am * af_4 * j
        - 12.0 * am * af_2 * j2 * vf
        - 12.0 * am * j3 * v0_2
        + 12.0 * am * j3 * vf_2;
    let c2 = 12.0 * am3 * j3 - 12.0 * am * af_2 * j3 + 24.0 * am * j4 * vf;
    let c3 = -24.0 * am2 * j4;
    let c4 = 12.0 * am * j5;
    for &x in quartic_roots_in(&[c0, 0.0, c2, c3, c4], lo, hi).as_slice() {
        let trough = am - j * x;
        let t1 = (vf - v0 - (2.0 * am2 - a0_2 - 2.0 * trough * trough + af_2) / (2.0 * j)) / am;
        emit([(am - a0) / j, t1, x, 0.0, 0.0, 0.0, (af - trough) / j]);
    }
}

/// Plateau at a_min: x is the first ramp, up to the peak.
fn plateau_at_min(t: &Terms, emit: &mut dyn FnMut([f64; 7])) {
    let Terms {
        j,
        j2,
        j3,
        j4,
        j5,
        a0,
        a0_2,
        a0_3,
        a0_4,
        af,
        af_2,
        af_3,
        af_4,
        v0,
        vf,
        v0_2,
        vf_2,
        pd,
        a_max,
        a_min,
        v_max,
        ..
    } = *t;
    let an = a_min;
    let (an2, an3) = (an * an, an * an * an);
    let lo = ((an - a0) / j).max(0.0);
    let hi = (a_max - a0) / j;
    // The hold at a_min is t5 ≥ 0 only where peak² ≥ (2j(vf − v0) + a0² + 2a_min² − af²)/2,
    // and the peak a0 + j·x lies between a0 + j·lo and a0 + j·hi.
    let needed = (2.0 * j * (vf - v0) + a0_2 + 2.0 * an2 - af_2) / 2.0;
    let largest = (a0 + j * lo).powi(2).max((a0 + j * hi).powi(2));
    if needed > largest * (1.0 + 1e-9) + 1e-12 {
        return;
    }
    // Back from the target: the hold at a_min begins at vf − (af² − a_min²)/2j or higher,
    // and where the peak is above zero, the velocity was a_min²/2j higher still where it
    // turned: neither above v_max.
    let at_hold = vf - (af_2 - an2) / (2.0 * j);
    let v_bound = v_max * (1.0 + 1e-9) + 1e-12;
    if at_hold > v_bound || (a0 + j * lo > 0.0 && at_hold + an2 / (2.0 * j) > v_bound) {
        return;
    }
    let c0 = -3.0 * a0_4 * an * j + 8.0 * a0_3 * an2 * j - 6.0 * a0_2 * an3 * j - 12.0 * a0_2 * an * j2 * v0
        + 24.0 * a0 * an2 * j2 * v0
        + 6.0 * an3 * af_2 * j
        - 12.0 * an3 * j2 * v0
        - 12.0 * an3 * j2 * vf
        - 8.0 * an2 * af_3 * j
        + 24.0 * an2 * af * j2 * vf
        - 24.0 * an2 * j3 * pd
        + 3.0 * an * af_4 * j
        - 12.0 * an * af_2 * j2 * vf
        - 12.0 * an * j3 * v0_2
        + 12.0 * an * j3 * vf_2;
    let c1 = -24.0 * a0_3 * an * j2 + 48.0 * a0_2 * an2 * j2 - 24.0 * a0 * an3 * j2 - 48.0 * a0 * an * j3 * v0
        + 48.0 * an2 * j3 * v0;
    let c2 = -60.0 * a0_2 * an * j3 + 72.0 * a0 * an2 * j3 - 12.0 * an3 * j3 - 24.0 * an * j4 * v0;
    let c3 = -48.0 * a0 * an * j4 + 24.0 * an2 * j4;
    let c4 = -12.0 * an * j5;
    for &x in quartic_roots_in(&[c0, c1, c2, c3, c4], lo, hi).as_slice() {
        let peak = a0 + j * x;
        let t5 = (vf - v0 - (2.0 * peak * peak - a0_2 - 2.0 * an2 + af_2) / (2.0 * j)) / an;
        emit([x, 0.0, (peak - an) / j, 0.0, 0.0, t5, (af - an) / j]);
    }
}

/// Both plateaus: x is the time held at a_min; the velocity equation gives the a_max hold.
fn both_plateaus(t: &Terms, lim: &Limits, emit: &mut dyn FnMut([f64; 7])) {
    let Terms { j, j2, a0, a0_2, a0_3, a0_4, af, af_2, af_3, af_4, v0, vf, v0_2, vf_2, pd, a_max, a_min, .. } = *t;
    let (am, an) = (a_max, a_min);
    let (am2, an2, an3, an4) = (am * am, an * an, an * an * an, an * an * an * an);
    // Both holds are in it: the velocity where each begins no higher than v_max (as in the
    // shapes with one of them).
    let v_bound = lim.v_max * (1.0 + 1e-9) + 1e-12;
    if v0 + (am2 - a0_2) / (2.0 * j) > v_bound || vf - (af_2 - an2) / (2.0 * j) > v_bound {
        return;
    }
    let c0 = -3.0 * a0_4 + 8.0 * a0_3 * am - 6.0 * a0_2 * am2 + 12.0 * a0_2 * j * v0 - 24.0 * a0 * am * j * v0
        + 12.0 * am2 * an2
        - 6.0 * am2 * af_2
        + 12.0 * am2 * j * v0
        + 12.0 * am2 * j * vf
        - 24.0 * am * an3
        + 24.0 * am * an * af_2
        - 48.0 * am * an * j * vf
        - 8.0 * am * af_3
        + 24.0 * am * af * j * vf
        - 24.0 * am * j2 * pd
        + 12.0 * an4
        - 12.0 * an2 * af_2
        + 24.0 * an2 * j * vf
        + 3.0 * af_4
        - 12.0 * af_2 * j * vf
        - 12.0 * j2 * v0_2
        + 12.0 * j2 * vf_2;
    let c1 = -12.0 * am2 * an * j + 36.0 * am * an2 * j - 12.0 * am * af_2 * j + 24.0 * am * j2 * vf - 24.0 * an3 * j
        + 12.0 * an * af_2 * j
        - 24.0 * an * j2 * vf;
    let c2 = -12.0 * am * an * j2 + 12.0 * an2 * j2;
    let cv = vf - v0 - (2.0 * am2 - a0_2 - 2.0 * an2 + af_2) / (2.0 * j);
    // Holding a_min longer than it takes to cross the velocity range twice is never needed.
    let hi = 2.0 * (lim.v_max - lim.v_min) / -an;
    for &x in roots_in(&[c0, c1, c2], 0.0, hi).as_slice() {
        emit([(am - a0) / j, (cv - an * x) / am, (am - an) / j, 0.0, 0.0, x, (af - an) / j]);
    }
}

/// The part of `[lo, hi]` where the no-plateau shape keeps its peak (k/2 + j²x²)/2jx ≤
/// a_max and its trough (k/2 − j²x²)/2jx ≥ a_min (x > 0), widened by rounding; `None` if
/// empty. A necessary condition of the check, so it loses no profile.
fn within_acceleration_limits(j: f64, k: f64, a_max: f64, a_min: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    // Peak: j²x² − 2j·a_max·x + k/2 ≤ 0; trough: j²x² + 2j·a_min·x − k/2 ≤ 0.
    let peak_disc = a_max * a_max - k / 2.0;
    let trough_disc = a_min * a_min + k / 2.0;
    let slack = 1e-9 * (a_max * a_max + a_min * a_min + k.abs()) + 1e-12;
    if peak_disc < -slack || trough_disc < -slack {
        return None;
    }
    let (rp, rt) = (peak_disc.max(0.0).sqrt(), trough_disc.max(0.0).sqrt());
    let margin = 1e-9 * (a_max - a_min) / j;
    let l = lo.max((a_max - rp) / j - margin).max((-a_min - rt) / j - margin);
    let h = hi.min((a_max + rp) / j + margin).min((-a_min + rt) / j + margin);
    (l <= h).then_some((l, h))
}

/// The problem's terms and their powers, shared by the shapes' polynomials.
#[derive(Clone, Copy)]
struct Terms {
    j: f64,
    j2: f64,
    j3: f64,
    j4: f64,
    j5: f64,
    a0: f64,
    a0_2: f64,
    a0_3: f64,
    a0_4: f64,
    af: f64,
    af_2: f64,
    af_3: f64,
    af_4: f64,
    v0: f64,
    vf: f64,
    v0_2: f64,
    vf_2: f64,
    /// The distance to go.
    pd: f64,
    /// 2J(vf − v0) + a0² − af²: the velocity equation's constant.
    k_vel: f64,
    a_max: f64,
    a_min: f64,
    v_max: f64,
}

impl Terms {
    fn new(s0: State, target: State, lim: &Limits) -> Self {
        let j = lim.j_max;
        let (v0, a0, vf, af) = (s0.v, s0.a, target.v, target.a);
        let (a0_2, af_2) = (a0 * a0, af * af);
        let j4 = j * j * j * j;
        Terms {
            j,
            j2: j * j,
            j3: j * j * j,
            j4,
            j5: j4 * j,
            a0,
            a0_2,
            a0_3: a0_2 * a0,
            a0_4: a0_2 * a0_2,
            af,
            af_2,
            af_3: af_2 * af,
            af_4: af_2 * af_2,
            v0,
            vf,
            v0_2: v0 * v0,
            vf_2: vf * vf,
            pd: target.p - s0.p,
            k_vel: 2.0 * j * (vf - v0) + a0_2 - af_2,
            a_max: lim.a_max,
            a_min: lim.a_min,
            v_max: lim.v_max,
        }
    }
}
