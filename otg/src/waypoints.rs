//! Through waypoints: one jerk-limited trajectory from a state, through a sequence of joint
//! positions without stopping, to a target state.
//!
//! Between two consecutive waypoints the motion is a time-optimal synchronised
//! state-to-state trajectory ([`Trajectory::calculate`]), so every limit holds on every
//! piece and position, velocity and acceleration are continuous where pieces meet. What is
//! chosen is the state at each intermediate waypoint: at rest gives the chain of
//! rest-to-rest moves; here each passes at a velocity along the path and zero
//! acceleration.
//!
//! - Direction: per degree of freedom, a monotone tangent (the mean of the slopes into and
//!   out of the waypoint over the rest-to-rest durations, at most three times the smaller,
//!   as in Fritsch–Carlson interpolation), zero where the degree of freedom turns back or
//!   stands still: a waypoint is passed, not overshot, in each coordinate.
//! - Speed: a scale of that tangent, up to the largest the velocity limits allow, chosen by
//!   golden-section search on the duration of the two pieces it joins, waypoint after
//!   waypoint, sweeping until a sweep gains nothing (three at most). A scale is only
//!   taken when it shortens the trajectory, and the search starts from rest: the result
//!   is never slower than the rest-to-rest chain.
//!
//! Computing one allocates (the waypoints' states, the pieces): it is done when a motion is
//! planned, not in the control loop; sampling ([`Passage::at_time`]) allocates nothing.

use crate::error::OtgError;
use crate::state::{Limits, State};
use crate::trajectory::{Problem, Trajectory};

/// Golden-section steps per waypoint and sweep: the scale to 0.618^n of its range.
const GOLDEN_STEPS: usize = 12;
/// Sweeps over the waypoints at most; the next waypoint's scale changes the best of this one.
const SWEEPS: usize = 3;
/// A sweep that shortens the trajectory by less than this (relative) ends the search.
const GAIN: f64 = 1e-6;

/// A trajectory through waypoints: consecutive pieces, each a synchronised trajectory.
#[derive(Clone, Debug, PartialEq)]
pub struct Passage<const N: usize> {
    /// From the start to the first waypoint, …, from the last waypoint to the target.
    pub pieces: Vec<Trajectory<N>>,
    /// When each piece begins; `starts[0]` is 0.
    pub starts: Vec<f64>,
    pub duration: f64,
}

impl<const N: usize> Passage<N> {
    /// From `current` through every position of `waypoints` to `target`, passing each
    /// waypoint without stopping where the path goes on (see the module).
    pub fn calculate(
        current: [State; N],
        waypoints: &[[f64; N]],
        target: [State; N],
        limits: [Limits; N],
    ) -> Result<Self, OtgError> {
        let mut states = Self::waypoint_states(current, waypoints, target, limits)?;
        let mut pieces = Self::pieces_through(&states, limits)?;
        let inner = states.len() - 2;
        if inner > 0 {
            let tangents = tangents(&states, &pieces, &limits);
            let mut total: f64 = pieces.iter().map(|p| p.duration).sum();
            for _ in 0..SWEEPS {
                let before = total;
                for i in 0..inner {
                    let (tangent, s_max) = tangents[i];
                    if s_max <= 0.0 {
                        continue;
                    }
                    let at = |s: f64| {
                        let mut via = states[i + 1];
                        for k in 0..N {
                            via[k] = State::new(via[k].p, s * tangent[k], 0.0);
                        }
                        via
                    };
                    let joined = |s: f64| -> Option<(f64, Trajectory<N>, Trajectory<N>)> {
                        let via = at(s);
                        let into = Trajectory::calculate(&Problem::new(states[i], via, limits)).ok()?;
                        let out = Trajectory::calculate(&Problem::new(via, states[i + 2], limits)).ok()?;
                        Some((into.duration + out.duration, into, out))
                    };
                    let current_cost = pieces[i].duration + pieces[i + 1].duration;
                    let best = golden(0.0, s_max, |s| joined(s).map_or(f64::INFINITY, |j| j.0));
                    if let Some((cost, into, out)) = joined(best) {
                        if cost < current_cost - 1e-12 * current_cost.max(1.0) {
                            states[i + 1] = at(best);
                            pieces[i] = into;
                            pieces[i + 1] = out;
                            total += cost - current_cost;
                        }
                    }
                }
                if before - total <= GAIN * before.max(1e-9) {
                    break;
                }
            }
        }
        Ok(Self::from_pieces(pieces))
    }

    /// The chain of rest-to-rest moves through the same waypoints: what `calculate` improves
    /// on, and never does worse than.
    pub fn rest_to_rest(
        current: [State; N],
        waypoints: &[[f64; N]],
        target: [State; N],
        limits: [Limits; N],
    ) -> Result<Self, OtgError> {
        let states = Self::waypoint_states(current, waypoints, target, limits)?;
        Ok(Self::from_pieces(Self::pieces_through(&states, limits)?))
    }

    /// The state and each degree of freedom's jerk `t` seconds after the start.
    pub fn at_time_with_jerk(&self, t: f64) -> ([State; N], [f64; N]) {
        let k = self.piece_at(t);
        self.pieces[k].at_time_with_jerk(t - self.starts[k])
    }

    /// The state `t` seconds after the start.
    pub fn at_time(&self, t: f64) -> [State; N] {
        self.at_time_with_jerk(t).0
    }

    /// When the trajectory passes waypoint `i` (the end of piece `i`).
    pub fn waypoint_time(&self, i: usize) -> Option<f64> {
        (i + 1 < self.pieces.len()).then(|| self.starts[i + 1])
    }

    fn piece_at(&self, t: f64) -> usize {
        // The last piece whose start is ≤ t.
        self.starts.partition_point(|&s| s <= t).saturating_sub(1)
    }

    fn from_pieces(pieces: Vec<Trajectory<N>>) -> Self {
        let mut starts = Vec::with_capacity(pieces.len());
        let mut time = 0.0;
        for piece in &pieces {
            starts.push(time);
            time += piece.duration;
        }
        Self { pieces, starts, duration: time }
    }

    /// Start, waypoints at rest, target; waypoints checked finite.
    fn waypoint_states(
        current: [State; N],
        waypoints: &[[f64; N]],
        target: [State; N],
        limits: [Limits; N],
    ) -> Result<Vec<[State; N]>, OtgError> {
        for (index, w) in waypoints.iter().enumerate() {
            for (dof, &value) in w.iter().enumerate() {
                if !value.is_finite() {
                    return Err(OtgError::Waypoint { index, dof, value });
                }
            }
        }
        // Start and target are checked by the first and last pieces' problems.
        Problem::new(current, target, limits).validate()?;
        let mut states = Vec::with_capacity(waypoints.len() + 2);
        states.push(current);
        states.extend(waypoints.iter().map(|w| w.map(|p| State::new(p, 0.0, 0.0))));
        states.push(target);
        Ok(states)
    }

    fn pieces_through(states: &[[State; N]], limits: [Limits; N]) -> Result<Vec<Trajectory<N>>, OtgError> {
        states
            .windows(2)
            .enumerate()
            .map(|(piece, w)| {
                Trajectory::calculate(&Problem::new(w[0], w[1], limits))
                    .map_err(|error| OtgError::Piece { piece, error: Box::new(error) })
            })
            .collect()
    }
}

/// Per intermediate waypoint: the tangent (velocity per unit scale) and the largest scale
/// the velocity limits allow.
fn tangents<const N: usize>(
    states: &[[State; N]],
    pieces: &[Trajectory<N>],
    limits: &[Limits; N],
) -> Vec<([f64; N], f64)> {
    (1..states.len() - 1)
        .map(|i| {
            let (h_in, h_out) = (pieces[i - 1].duration, pieces[i].duration);
            let mut tangent = [0.0; N];
            let mut s_max = f64::INFINITY;
            for k in 0..N {
                let d_in = states[i][k].p - states[i - 1][k].p;
                let d_out = states[i + 1][k].p - states[i][k].p;
                if d_in * d_out <= 0.0 || h_in <= 0.0 || h_out <= 0.0 {
                    continue;
                }
                let (m_in, m_out) = (d_in / h_in, d_out / h_out);
                let m = 0.5 * (m_in + m_out);
                let cap = 3.0 * m_in.abs().min(m_out.abs());
                tangent[k] = m.clamp(-cap, cap);
                let bound = if tangent[k] > 0.0 { limits[k].v_max } else { -limits[k].v_min };
                s_max = s_max.min(bound / tangent[k].abs());
            }
            // Just inside, so that rounding does not put the velocity a hair past its limit.
            s_max = if s_max.is_finite() { s_max * (1.0 - 1e-12) } else { 0.0 };
            (tangent, s_max)
        })
        .collect()
}

/// The scale in `[lo, hi]` the golden-section search settles on for `cost`, or `lo` where
/// nothing is better than it.
fn golden(lo: f64, hi: f64, cost: impl Fn(f64) -> f64) -> f64 {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - ratio * (b - a);
    let mut x2 = a + ratio * (b - a);
    let (mut f1, mut f2) = (cost(x1), cost(x2));
    for _ in 0..GOLDEN_STEPS {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - ratio * (b - a);
            f1 = cost(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + ratio * (b - a);
            f2 = cost(x2);
        }
    }
    let (x, f) = if f1 <= f2 { (x1, f1) } else { (x2, f2) };
    // The ends are candidates too: the best scale is often the velocity limit itself.
    let f_hi = cost(hi);
    if f_hi <= f {
        hi
    } else if f.is_finite() {
        x
    } else {
        lo
    }
}
