//! Real roots of polynomials up to degree four inside an interval.
//!
//! The profile equations of step 1 are quartics at most. Closed forms (Ferrari) lose digits
//! to cancellation near double roots, exactly where profiles change shape; isolating roots
//! between the critical points (roots of the derivative, found the same way) and then
//! bracketed Newton iteration keeps every root to a few ulps, allocation-free.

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
    if f_left.abs() <= rounding(c, lo) {
        out.push(lo);
    }
    for i in 0..=critical.len {
        let right = if i < critical.len { critical.values[i] } else { hi };
        let f_right = eval(c, right);
        if (f_left < 0.0 && f_right > 0.0) || (f_left > 0.0 && f_right < 0.0) {
            out.push(bracketed(c, left, right, f_left, tolerance));
        }
        if f_right.abs() <= rounding(c, right) {
            out.push(right);
        }
        left = right;
        f_left = f_right;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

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
