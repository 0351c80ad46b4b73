//! Real roots of polynomials up to degree four inside an interval.
//!
//! The profile equations of step 1 are quartics at most. Two ways, allocation-free:
//!
//! - [`roots_in`] isolates the roots between the critical points (roots of the derivative,
//!   found the same way) and refines each by bracketed Newton iteration: every root to a few
//!   ulps, near double roots too, but a dozen polynomial evaluations per root.
//! - [`quartic_roots_in`] takes Ferrari's closed form (one cubic, two quadratics) and polishes
//!   each root by Newton on the quartic itself. Closed forms lose digits to cancellation
//!   near double roots, exactly where profiles change shape, so the polish restores them,
//!   a quadratic factor negative by rounding only still gives its double root, and where
//!   the count cannot be right — the quartic changes sign over the interval an even number
//!   of times by the closed form — the isolation answers instead.
//!
//! Step 2's families are not polynomials in their parameter: [`sign_change_root`] refines a root of
//! any continuous function between two points where it changes sign.

/// A root of a continuous function between `a` and `b`, given as (x, value) with values of
/// opposite signs, by Anderson–Björck's regula falsi: where the same end is replaced twice
/// running, the other end's value is scaled by how much the replaced one shrank (halved, as
/// Illinois does, when it did not), so neither end sticks. `f` gives the value at x and
/// what it computed there, or None where it is undefined (the bracket's middle is tried
/// once instead). Returns what `f` computed at the first point within `tolerance` of zero
/// or where the bracket has shrunk to rounding; None otherwise, after 100 steps at most.
pub fn sign_change_root<T>(
    (mut x0, mut f0): (f64, f64),
    (mut x1, mut f1): (f64, f64),
    tolerance: f64,
    mut f: impl FnMut(f64) -> Option<(f64, T)>,
) -> Option<T> {
    if (f0 < 0.0) == (f1 < 0.0) {
        return None;
    }
    let mut side = 0;
    for _ in 0..100 {
        let x = (x0 * f1 - x1 * f0) / (f1 - f0);
        let mut x = if x.is_finite() && x > x0.min(x1) && x < x0.max(x1) { x } else { 0.5 * (x0 + x1) };
        let (fx, computed) = match f(x) {
            Some(value) => value,
            None => {
                x = 0.5 * (x0 + x1);
                f(x)?
            }
        };
        if fx.abs() < tolerance || (x1 - x0).abs() < 1e-15 * x.abs().max(1.0) {
            return Some(computed);
        }
        let scale = |replaced: f64| {
            let m = 1.0 - fx / replaced;
            if m > 0.0 {
                m
            } else {
                0.5
            }
        };
        if (fx < 0.0) == (f0 < 0.0) {
            if side == -1 {
                f1 *= scale(f0);
            }
            x0 = x;
            f0 = fx;
            side = -1;
        } else {
            if side == 1 {
                f0 *= scale(f1);
            }
            x1 = x;
            f1 = fx;
            side = 1;
        }
    }
    None
}

/// Up to four roots, ascending.
#[derive(Clone, Copy, Debug, Default)]
pub struct Roots {
    pub values: [f64; 4],
    pub len: usize,
}

impl Roots {
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }

    fn push(&mut self, x: f64) {
        if self.len > 0 && (x - self.values[self.len - 1]).abs() <= 1e-14 * x.abs().max(1.0) {
            return;
        }
        if self.len < 4 {
            self.values[self.len] = x;
            self.len += 1;
        }
    }
}

#[inline]
fn eval(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &ci| acc * x + ci)
}

/// Value and derivative by Horner's scheme.
#[inline]
fn eval_with_derivative(c: &[f64], x: f64) -> (f64, f64) {
    let mut f = 0.0;
    let mut df = 0.0;
    for &ci in c.iter().rev() {
        df = df * x + f;
        f = f * x + ci;
    }
    (f, df)
}

/// How large rounding makes the value at `x`: a root closer to zero than this is a root.
#[inline]
fn rounding(c: &[f64], x: f64) -> f64 {
    let ax = x.abs();
    c.iter().rev().fold(0.0, |acc, &ci| acc * ax + ci.abs()) * 64.0 * f64::EPSILON
}

/// A root of `c` in `[lo, hi]`, where the values at the ends have opposite signs.
fn bracketed(c: &[f64], mut lo: f64, mut hi: f64, mut f_lo: f64, tolerance: f64) -> f64 {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..80 {
        let (f, df) = eval_with_derivative(c, x);
        if f == 0.0 {
            return x;
        }
        if (f < 0.0) == (f_lo < 0.0) {
            lo = x;
            f_lo = f;
        } else {
            hi = x;
        }
        let newton = x - f / df;
        let next = if df != 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        if (next - x).abs() <= tolerance * x.abs().max(f64::MIN_POSITIVE) || hi - lo <= f64::EPSILON * hi.abs() {
            return next;
        }
        x = next;
    }
    x
}

/// Roots of c0 + c1 x + c2 x² in [lo, hi], by the cancellation-free form of the formula; a
/// discriminant negative by rounding only is a double root.
fn quadratic(c0: f64, c1: f64, c2: f64, lo: f64, hi: f64) -> Roots {
    let mut out = Roots::default();
    let mut disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        if -disc > 64.0 * f64::EPSILON * (c1 * c1 + (4.0 * c2 * c0).abs()) {
            return out;
        }
        disc = 0.0;
    }
    let q = -0.5 * (c1 + disc.sqrt().copysign(c1));
    let (mut a, mut b) = (q / c2, if q != 0.0 { c0 / q } else { q / c2 });
    if a > b {
        std::mem::swap(&mut a, &mut b);
    }
    for x in [a, b] {
        if x >= lo && x <= hi {
            out.push(x);
        }
    }
    out
}

/// Real roots of `c[0] + c[1] x + ... + c[n] x^n` in `[lo, hi]`, n ≤ 4, to a few ulps.
pub fn roots_in(c: &[f64], lo: f64, hi: f64) -> Roots {
    roots_to(c, lo, hi, 2.0 * f64::EPSILON)
}

/// As `roots_in`, each root to the relative `tolerance`. Critical points only split the
/// interval into monotonic pieces and need far less than the roots themselves.
fn roots_to(c: &[f64], lo: f64, hi: f64, tolerance: f64) -> Roots {
    let mut out = Roots::default();
    if !lo.is_finite() || !hi.is_finite() || lo > hi {
        return out;
    }
    // A vanishing leading coefficient lowers the degree.
    let scale = c.iter().fold(0.0f64, |m, ci| m.max(ci.abs()));
    let mut n = c.len();
    while n > 0 && c[n - 1].abs() <= 1e-15 * scale {
        n -= 1;
    }
    let c = &c[..n];
    match n {
        0 | 1 => return out,
        2 => {
            let x = -c[0] / c[1];
            if x >= lo && x <= hi {
                out.push(x);
            }
            return out;
        }
        3 => return quadratic(c[0], c[1], c[2], lo, hi),
        _ => {}
    }
    let mut derivative = [0.0; 4];
    for k in 1..n {
        derivative[k - 1] = c[k] * k as f64;
    }
    let critical = roots_to(&derivative[..n - 1], lo, hi, 1e-9);
    let mut left = lo;
    let mut f_left = eval(c, lo);
    let mut left_is_root = f_left.abs() <= rounding(c, lo);
    if left_is_root {
        out.push(lo);
    }
    for i in 0..=critical.len {
        let right = if i < critical.len { critical.values[i] } else { hi };
        let f_right = eval(c, right);
        let right_is_root = f_right.abs() <= rounding(c, right);
        // A monotonic piece with a root at an end has no other: a sign change against a
        // value that is zero by rounding would only find that root again, off by noise.
        let changes = (f_left < 0.0 && f_right > 0.0) || (f_left > 0.0 && f_right < 0.0);
        if changes && !left_is_root && !right_is_root {
            out.push(bracketed(c, left, right, f_left, tolerance));
        }
        if right_is_root {
            out.push(right);
        }
        left = right;
        f_left = f_right;
        left_is_root = right_is_root;
    }
    out
}

/// Real roots of `c[0] + c[1] x + ... + c[4] x^4` in `[lo, hi]`, ascending: Ferrari's
/// closed form polished by Newton, the isolation of [`roots_in`] where the closed form's count
/// is impossible (see the module). Lower degrees go to [`roots_in`].
pub fn quartic_roots_in(c: &[f64; 5], lo: f64, hi: f64) -> Roots {
    let scale = c.iter().fold(0.0f64, |m, ci| m.max(ci.abs()));
    if !lo.is_finite() || !hi.is_finite() || lo > hi || c[4].abs() <= 1e-15 * scale {
        return roots_in(c, lo, hi);
    }
    let inv = 1.0 / c[4];
    let (a, b, cc, d) = (c[3] * inv, c[2] * inv, c[1] * inv, c[0] * inv);
    let mut candidates = [0.0; 4];
    let n = monic_quartic(a, b, cc, d, &mut candidates);
    let mut sorted = [0.0; 4];
    let mut len = 0;
    let margin = 1e-6 * (hi - lo).max(lo.abs()).max(hi.abs()).max(1.0);
    for &x in &candidates[..n] {
        // Polishing moves a root by far less than this: one outside stays out.
        if x < lo - margin || x > hi + margin {
            continue;
        }
        let x = polish(c, x);
        let slack = 1e-12 * x.abs().max(1.0);
        // A candidate from a factor taken as a double root is one only if it polishes to
        // (near) zero; a complex pair close to the axis does not.
        if eval(c, x).abs() > 1024.0 * rounding(c, x) {
            continue;
        }
        if x >= lo - slack && x <= hi + slack {
            sorted[len] = x.clamp(lo, hi);
            len += 1;
        }
    }
    // With both ends clearly off zero, the quartic changes sign over [lo, hi] exactly when
    // it has an odd number of roots there, counted with multiplicity (as the closed form
    // gives them). A count of the other parity has lost a root: the isolation decides.
    let (f_lo, f_hi) = (eval(c, lo), eval(c, hi));
    let (lo_is_root, hi_is_root) = (f_lo.abs() <= rounding(c, lo), f_hi.abs() <= rounding(c, hi));
    if ((f_lo < 0.0) != (f_hi < 0.0)) != (len % 2 == 1) && !lo_is_root && !hi_is_root {
        return roots_in(c, lo, hi);
    }
    // An end that is a root by rounding is one, as the isolation has it: a profile on the
    // border of its shape (a phase of zero length) lives there, and the closed form's root
    // may have polished to just outside.
    for (is_root, x) in [(lo_is_root, lo), (hi_is_root, hi)] {
        if is_root && len < 4 {
            sorted[len] = x;
            len += 1;
        }
    }
    sorted[..len].sort_unstable_by(f64::total_cmp);
    let mut out = Roots::default();
    for &x in &sorted[..len] {
        out.push(x);
    }
    out
}

/// Newton on `c` from `x`, a few steps at most, stopping when a step no longer shrinks the
/// residual: a closed-form root's last digits. Each step also tries the double-root step
/// (twice as long), which converges where plain Newton only halves the error: next to a
/// double root, where the closed form is least accurate.
#[inline]
fn polish(c: &[f64; 5], mut x: f64) -> f64 {
    let (mut f, mut df) = eval_with_derivative(c, x);
    for _ in 0..8 {
        if f == 0.0 || df == 0.0 {
            break;
        }
        let step = f / df;
        let (mut next, (mut f_next, mut df_next)) = (x - step, eval_with_derivative(c, x - step));
        // Plain Newton cuts the residual by far more than this near a simple root; next to
        // a double root by a quarter only.
        if f_next.abs() > 0.1 * f.abs() {
            let double = x - 2.0 * step;
            let (f_double, df_double) = eval_with_derivative(c, double);
            if f_double.abs() < f_next.abs() {
                (next, f_next, df_next) = (double, f_double, df_double);
            }
        }
        if f_next.abs() >= f.abs() {
            break;
        }
        let converged = (next - x).abs() <= 4.0 * f64::EPSILON * x.abs();
        (x, f, df) = (next, f_next, df_next);
        if converged {
            break;
        }
    }
    x
}

/// Real roots of x⁴ + a x³ + b x² + c x + d by Ferrari (with repeats, unordered).
fn monic_quartic(a: f64, b: f64, c: f64, d: f64, out: &mut [f64; 4]) -> usize {
    // Depressed: x = y − a/4, y⁴ + p y² + q y + r.
    let shift = -0.25 * a;
    let a2 = a * a;
    let p = b - 0.375 * a2;
    let q = c - 0.5 * a * b + 0.125 * a2 * a;
    let r = d - 0.25 * a * c + 0.0625 * a2 * b - 3.0 / 256.0 * a2 * a2;
    let mut n = 0;
    let mut push_quadratic = |bq: f64, cq: f64, n: &mut usize| {
        // y² + bq y + cq = 0, a discriminant negative by rounding only is a double root.
        let mut disc = bq * bq - 4.0 * cq;
        if disc < 0.0 {
            // Far enough below zero to be a complex pair whatever the rounding.
            if -disc > 1e-5 * (bq * bq + (4.0 * cq).abs()) {
                return;
            }
            disc = 0.0;
        }
        let s = disc.sqrt();
        let qq = -0.5 * (bq + s.copysign(bq));
        let y1 = qq;
        let y2 = if qq != 0.0 { cq / qq } else { 0.0 };
        out[*n] = y1 + shift;
        out[*n + 1] = y2 + shift;
        *n += 2;
    };
    // q is of the third power of y, p of the second, r of the fourth: q ≈ 0 on their scale.
    let cube = (p.abs() * p * p).abs().max(r.abs() * r.abs().sqrt());
    if q * q <= 1e-28 * cube {
        // Biquadratic: y² = z with z² + p z + r = 0.
        let mut disc = p * p - 4.0 * r;
        if disc < 0.0 {
            if -disc > 1e-5 * (p * p + (4.0 * r).abs()) {
                return 0;
            }
            disc = 0.0;
        }
        let s = disc.sqrt();
        let qq = -0.5 * (p + s.copysign(p));
        let zs = [qq, if qq != 0.0 { r / qq } else { 0.0 }];
        for z in zs {
            if z >= -1e-14 * p.abs().max(r.abs().sqrt()) {
                let y = z.max(0.0).sqrt();
                out[n] = y + shift;
                out[n + 1] = -y + shift;
                n += 2;
            }
        }
        return n;
    }
    // (y² + p/2 + m)² = 2m y² − q y + m² + m p + p²/4 − r, a square in y when
    // 8m³ + 8p m² + (2p² − 8r) m − q² = 0: the resolvent's largest root, positive.
    let m = resolvent_largest(p, 0.25 * p * p - r, -0.125 * q * q);
    if m.is_nan() || m <= 0.0 {
        return 0;
    }
    let s = (2.0 * m).sqrt();
    let k = q / (2.0 * s);
    push_quadratic(-s, 0.5 * p + m + k, &mut n);
    push_quadratic(s, 0.5 * p + m - k, &mut n);
    n
}

/// x^(1/3) to about 1e-13 relative: an exponent-thirding first guess (within 4 %) and two
/// Halley steps. Enough for the resolvent, whose root the quartic's polish does not need
/// exact, at a third of the cost of the correctly rounded one.
#[inline]
fn cube_root(x: f64) -> f64 {
    let magnitude = x.abs();
    if !magnitude.is_normal() {
        return x.cbrt();
    }
    let mut y = f64::from_bits(magnitude.to_bits() / 3 + 0x2A9F_7893_782D_A1CE);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * magnitude) / (2.0 * y3 + magnitude);
    }
    y.copysign(x)
}

/// The largest real root of m³ + A m² + B m + C.
fn resolvent_largest(a: f64, b: f64, c: f64) -> f64 {
    // Depressed: m = t − A/3, t³ + P t + Q.
    let shift = -a / 3.0;
    let pp = b - a * a / 3.0;
    let qq = 2.0 * a * a * a / 27.0 - a * b / 3.0 + c;
    let half = 0.5 * qq;
    let third = pp / 3.0;
    let disc = half * half + third * third * third;
    let t = if disc > 0.0 {
        // One real root, Cardano in its cancellation-free form.
        let u = cube_root(-half - disc.sqrt().copysign(half));
        if u != 0.0 {
            u - third / u
        } else {
            0.0
        }
    } else if third < 0.0 {
        // Three real roots, the largest by the trigonometric form.
        let rho = (-third).sqrt();
        let cos = (-half / (rho * rho * rho)).clamp(-1.0, 1.0);
        2.0 * rho * (cos.acos() / 3.0).cos()
    } else {
        0.0
    };
    // Not polished: the quartic's roots are, on the quartic itself.
    t + shift
}

#[cfg(test)]
mod tests {
    use super::*;

    /// exp(x) = k for 1,000 values of k from 1e-3 to 1e3, in brackets of every width: the
    /// root to 1e-12, in fewer than 40 evaluations; and a function undefined left of its root
    /// (a member that stops existing) still gives it, from the bracket's middle.
    #[test]
    fn a_sign_change_is_refined_to_the_root() {
        for i in 0..1_000 {
            let k = 10f64.powf(-3.0 + 6.0 * i as f64 / 999.0);
            let (lo, hi) = (k.ln() - 1.0 - (i % 7) as f64, k.ln() + 0.1 + (i % 5) as f64);
            let mut evaluations = 0;
            let f = |x: f64| {
                evaluations += 1;
                Some((x.exp() - k, x))
            };
            let x = sign_change_root((lo, lo.exp() - k), (hi, hi.exp() - k), 1e-12 * k, f).unwrap();
            assert!((x - k.ln()).abs() < 1e-12, "k {k}: {x} vs {}", k.ln());
            assert!(evaluations < 40, "k {k}: {evaluations} evaluations");
        }
        // Regula falsi's first point, 0.125, is in the hole.
        let mut tried = Vec::new();
        let hole = |x: f64| {
            tried.push(x);
            (x > 0.3).then_some((x * x * x - 0.125, x))
        };
        let x = sign_change_root((0.0, -0.125), (1.0, 0.875), 1e-14, hole).unwrap();
        assert_eq!(tried[..2], [0.125, 0.5]);
        assert!((x - 0.5).abs() < 1e-14, "{x}");
        // Same signs: no bracket.
        assert!(sign_change_root((0.0, 1.0), (1.0, 2.0), 1e-14, |x| Some((x, x))).is_none());
    }

    fn from_roots(r: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &x in r {
            let mut next = vec![0.0; c.len() + 1];
            for (k, &ck) in c.iter().enumerate() {
                next[k + 1] += ck;
                next[k] -= x * ck;
            }
            c = next;
        }
        c
    }

    #[test]
    fn quartic_with_four_roots_is_solved_to_ulps() {
        let c = from_roots(&[-1.5, 0.25, 0.5, 3.0]);
        let r = roots_in(&c, -10.0, 10.0);
        assert_eq!(r.as_slice().len(), 4);
        for (got, want) in r.as_slice().iter().zip([-1.5, 0.25, 0.5, 3.0]) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
    }

    #[test]
    fn only_roots_inside_the_interval_count() {
        let c = from_roots(&[-2.0, 1.0, 4.0]);
        assert_eq!(roots_in(&c, 0.0, 3.0).as_slice(), &[1.0]);
    }

    #[test]
    fn a_double_root_is_found_once() {
        let c = from_roots(&[0.7, 0.7, -3.0]);
        let r = roots_in(&c, 0.0, 2.0);
        assert_eq!(r.len, 1);
        assert!((r.values[0] - 0.7).abs() < 1e-7);
    }

    /// The closed form finds every real root of seeded random quartics, and nothing else:
    /// four distinct roots, a close pair (1e-6 apart), a double root, a complex pair; roots
    /// scaled by 1e-3 to 1e3, leading coefficients by 1e-4 to 1e4. A root is found to 1e-9
    /// of the scale; one of a pair or a double root to 3e-5: rounding the coefficients by δ
    /// moves a double root by √δ, whichever way it is solved.
    #[test]
    fn closed_form_quartics_find_their_roots() {
        let mut seed = 0xfe44a41_u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for i in 0..20_000 {
            let scale = 10f64.powf(next() * 6.0 - 3.0);
            let mut r: Vec<f64> = (0..4).map(|_| (next() * 10.0 - 5.0) * scale).collect();
            match i % 4 {
                1 => r[1] = r[0] * (1.0 + 1e-6),
                2 => r[1] = r[0],
                _ => {}
            }
            let mut c = from_roots(&r);
            if i % 4 == 3 {
                // The pair r0, r1 replaced by a complex one: (x − r2)(x − r3)(x² + s).
                let real = from_roots(&r[2..]);
                let s = scale * scale * (0.1 + next());
                c = vec![0.0; 5];
                for (k, &ck) in real.iter().enumerate() {
                    c[k] += s * ck;
                    c[k + 2] += ck;
                }
                r.drain(..2);
            }
            let lead = 10f64.powf(next() * 8.0 - 4.0);
            let c: [f64; 5] = std::array::from_fn(|k| c[k] * lead);
            // Half the problems on an interval that cuts the roots.
            let (lo, hi) = if i % 2 == 0 { (-6.0 * scale, 6.0 * scale) } else { (-scale, 2.0 * scale) };
            let found = quartic_roots_in(&c, lo, hi);
            let tol = if i % 4 == 1 || i % 4 == 2 { 3e-5 * scale } else { 1e-9 * scale };
            let inside = |x: f64| x >= lo + tol && x <= hi - tol;
            for &want in r.iter().filter(|&&x| inside(x)) {
                assert!(
                    found.as_slice().iter().any(|x| (x - want).abs() <= tol),
                    "#{i} {r:?} in [{lo}, {hi}]: {want} not among {:?}",
                    found.as_slice()
                );
            }
            for &got in found.as_slice() {
                assert!(got >= lo && got <= hi, "#{i}: {got} outside [{lo}, {hi}]");
                assert!(r.iter().any(|x| (x - got).abs() <= tol), "#{i} {r:?}: {got} is no root");
            }
        }
    }

    #[test]
    fn the_cube_root_is_within_1e13_over_the_whole_range() {
        let mut worst = 0.0f64;
        for e in -300..300 {
            for m in [1.0, 1.1, 1.37, 1.5, 1.83, 1.99] {
                let x = m * 10f64.powi(e);
                for x in [x, -x] {
                    let (got, want) = (cube_root(x), x.cbrt());
                    worst = worst.max(((got - want) / want).abs());
                }
            }
        }
        assert!(worst < 1e-13, "worst relative error {worst:e}");
        assert_eq!(cube_root(0.0), 0.0);
        assert!(cube_root(f64::NAN).is_nan());
        assert_eq!(cube_root(f64::NEG_INFINITY), f64::NEG_INFINITY);
    }

    #[test]
    fn seeded_random_quartics_agree_with_their_roots() {
        let mut seed = 0x5eed_u64;
        let mut next = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 10.0 - 5.0
        };
        for _ in 0..2000 {
            let mut r = [next(), next(), next(), next()];
            r.sort_by(f64::total_cmp);
            if r.windows(2).any(|w| w[1] - w[0] < 1e-3) {
                continue;
            }
            let c = from_roots(&r);
            let got = roots_in(&c, -6.0, 6.0);
            assert_eq!(got.len, 4, "{r:?} gave {:?}", got.as_slice());
            for (g, w) in got.as_slice().iter().zip(r) {
                assert!((g - w).abs() < 1e-9 * w.abs().max(1.0), "{g} vs {w} in {r:?}");
            }
        }
    }
}
