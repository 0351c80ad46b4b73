//! A natural cubic spline through joint vectors at evenly spaced path parameters: twice
//! continuously differentiable, so that a motion along it at a jerk-limited speed keeps
//! every joint's jerk bounded.

use nalgebra::SVector;

/// q(s) for s in [0, h·(n−1)] through `n` knots h apart.
#[derive(Clone, Debug, PartialEq)]
pub struct Spline<const N: usize> {
    h: f64,
    knots: Vec<SVector<f64, N>>,
    /// Second derivatives at the knots (zero at both ends).
    second: Vec<SVector<f64, N>>,
}

/// Bounds of a spline's derivatives over its whole length, per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DerivativeBounds<const N: usize> {
    pub first: SVector<f64, N>,
    pub second: SVector<f64, N>,
    pub third: SVector<f64, N>,
}

impl<const N: usize> Spline<N> {
    /// The spline through `knots` (at least one), `h` > 0 apart.
    pub fn new(knots: Vec<SVector<f64, N>>, h: f64) -> Spline<N> {
        let n = knots.len();
        let mut second = vec![SVector::zeros(); n];
        if n >= 3 {
            // M[i−1] + 4 M[i] + M[i+1] = 6 (y[i+1] − 2 y[i] + y[i−1]) / h², M[0] = M[n−1] = 0:
            // the Thomas algorithm on the interior unknowns.
            let m = n - 2;
            let mut c = vec![0.0; m];
            let mut d = vec![SVector::<f64, N>::zeros(); m];
            for i in 0..m {
                let rhs = (knots[i + 2] - knots[i + 1] * 2.0 + knots[i]) * (6.0 / (h * h));
                let (ci_prev, di_prev) = if i == 0 { (0.0, SVector::zeros()) } else { (c[i - 1], d[i - 1]) };
                let denominator = 4.0 - ci_prev;
                c[i] = 1.0 / denominator;
                d[i] = (rhs - di_prev) / denominator;
            }
            for i in (0..m).rev() {
                let next = if i + 1 < m { second[i + 2] } else { SVector::zeros() };
                second[i + 1] = d[i] - next * c[i];
            }
        }
        Spline { h, knots, second }
    }

    /// The parameter's range: [0, length].
    pub fn length(&self) -> f64 {
        self.h * (self.knots.len().saturating_sub(1)) as f64
    }

    pub fn first(&self) -> SVector<f64, N> {
        self.knots[0]
    }

    pub fn last(&self) -> SVector<f64, N> {
        self.knots[self.knots.len() - 1]
    }

    fn interval(&self, s: f64) -> (usize, f64) {
        if self.knots.len() < 2 {
            return (0, 0.0);
        }
        let s = s.clamp(0.0, self.length());
        let i = ((s / self.h) as usize).min(self.knots.len() - 2);
        (i, s - i as f64 * self.h)
    }

    /// q, q′, q″ at `s` (clamped to the range).
    pub fn eval(&self, s: f64) -> [SVector<f64, N>; 3] {
        if self.knots.len() < 2 {
            return [self.knots[0], SVector::zeros(), SVector::zeros()];
        }
        let (i, t) = self.interval(s);
        let h = self.h;
        let (y0, y1, m0, m1) = (self.knots[i], self.knots[i + 1], self.second[i], self.second[i + 1]);
        let b = (y1 - y0) / h - (m0 * 2.0 + m1) * (h / 6.0);
        let dm = (m1 - m0) / h;
        let q = y0 + b * t + m0 * (t * t / 2.0) + dm * (t * t * t / 6.0);
        let dq = b + m0 * t + dm * (t * t / 2.0);
        let ddq = m0 + dm * t;
        [q, dq, ddq]
    }

    /// The number of intervals between knots (each `h` long; interval i spans
    /// [i·h, (i+1)·h]).
    pub fn intervals(&self) -> usize {
        self.knots.len().saturating_sub(1)
    }

    /// The knots' spacing h.
    pub fn spacing(&self) -> f64 {
        self.h
    }

    /// The largest |q′|, |q″| and |q‴| of each joint anywhere on the spline.
    pub fn bounds(&self) -> DerivativeBounds<N> {
        (0..self.intervals()).map(|i| self.interval_bounds(i)).fold(DerivativeBounds::zero(), |a, b| a.max(&b))
    }

    /// The largest |q′|, |q″| and |q‴| of each joint on interval `i`.
    pub fn interval_bounds(&self, i: usize) -> DerivativeBounds<N> {
        let mut b = DerivativeBounds::zero();
        let h = self.h;
        let (m0, m1) = (self.second[i], self.second[i + 1]);
        let slope = (self.knots[i + 1] - self.knots[i]) / h - (m0 * 2.0 + m1) * (h / 6.0);
        for k in 0..N {
            let dm = (m1[k] - m0[k]) / h;
            let dq = |t: f64| slope[k] + m0[k] * t + dm * t * t / 2.0;
            let mut first = dq(0.0).abs().max(dq(h).abs());
            if dm != 0.0 {
                let vertex = -m0[k] / dm;
                if vertex > 0.0 && vertex < h {
                    first = first.max(dq(vertex).abs());
                }
            }
            b.first[k] = first;
            b.second[k] = m0[k].abs().max(m1[k].abs());
            b.third[k] = dm.abs();
        }
        b
    }
}

impl<const N: usize> DerivativeBounds<N> {
    fn zero() -> Self {
        DerivativeBounds { first: SVector::zeros(), second: SVector::zeros(), third: SVector::zeros() }
    }

    /// The larger of each bound.
    pub fn max(&self, other: &Self) -> Self {
        DerivativeBounds {
            first: self.first.sup(&other.first),
            second: self.second.sup(&other.second),
            third: self.third.sup(&other.third),
        }
    }
}
