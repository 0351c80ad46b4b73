//! One degree of freedom's trajectory: up to two braking segments, then seven segments of
//! constant jerk; and the test that a candidate is a valid profile.

use crate::state::{Limits, State};

/// Segments: two of braking (zero when the start is within the limits), then seven.
pub const SEGMENTS: usize = 9;

/// A candidate's final state must match the target this closely (position, velocity) …
pub const STATE_TOLERANCE: f64 = 1e-8;
/// … and its acceleration this closely.
pub const ACCELERATION_TOLERANCE: f64 = 1e-10;
/// How far a limit may be exceeded by rounding.
pub const LIMIT_TOLERANCE: f64 = 1e-12;
/// Segment durations this negative are rounding and read as zero.
const TIME_TOLERANCE: f64 = 1e-12;

/// Durations and jerks of the seven main segments, before they are checked.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Segments {
    pub t: [f64; 7],
    pub j: [f64; 7],
}

impl Segments {
    pub fn duration(&self) -> f64 {
        self.t.iter().sum()
    }
}

/// A checked trajectory of one degree of freedom, from its initial state to its target.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Profile {
    /// Segment durations, braking first.
    pub t: [f64; SEGMENTS],
    /// Segment jerks.
    pub j: [f64; SEGMENTS],
    /// State at the start of each segment; `start[SEGMENTS]` is the end.
    pub start: [State; SEGMENTS + 1],
    /// Time at the end of each segment.
    pub t_end: [f64; SEGMENTS],
    /// The target: returned exactly from the end of the profile on.
    pub target: State,
}

impl Profile {
    pub fn duration(&self) -> f64 {
        self.t_end[SEGMENTS - 1]
    }

    /// A profile that stays at `state` (nothing to do).
    pub fn at_rest(state: State) -> Self {
        Self { start: [state; SEGMENTS + 1], target: state, ..Self::default() }
    }

    /// State and jerk `t` seconds after the start. Past the end the target's motion goes on
    /// with zero jerk, so that a late sample of a moving target is not stopped short.
    pub fn state_at(&self, t: f64) -> (State, f64) {
        if t >= self.duration() {
            let end = self.target;
            let beyond = t - self.duration();
            return (end.integrate(beyond, 0.0), 0.0);
        }
        let t = t.max(0.0);
        let mut begin = 0.0;
        for k in 0..SEGMENTS {
            if t < self.t_end[k] {
                return (self.start[k].integrate(t - begin, self.j[k]), self.j[k]);
            }
            begin = self.t_end[k];
        }
        (self.target, 0.0)
    }

    /// Joins a braking prefix and checked main segments.
    pub fn assemble(initial: State, brake: &Brake, main: &Segments, target: State) -> Self {
        let mut profile = Self::default();
        profile.assemble_from(initial, brake, main, target);
        profile
    }

    /// As [`Profile::assemble`], in place.
    pub fn assemble_from(&mut self, initial: State, brake: &Brake, main: &Segments, target: State) {
        self.target = target;
        self.t[..2].copy_from_slice(&brake.t);
        self.j[..2].copy_from_slice(&brake.j);
        self.t[2..].copy_from_slice(&main.t);
        self.j[2..].copy_from_slice(&main.j);
        let mut state = initial;
        let mut time = 0.0;
        for k in 0..SEGMENTS {
            self.start[k] = state;
            state = state.integrate(self.t[k], self.j[k]);
            time += self.t[k];
            self.t_end[k] = time;
        }
        self.start[SEGMENTS] = state;
    }

    /// Largest and smallest position over the profile (for position bounds).
    pub fn position_extremes(&self) -> (f64, f64) {
        let mut lo = self.start[0].p.min(self.target.p);
        let mut hi = self.start[0].p.max(self.target.p);
        for k in 0..SEGMENTS {
            let (s, t, j) = (self.start[k], self.t[k], self.j[k]);
            for tau in velocity_zeros(s, j, t).into_iter().flatten() {
                let p = s.integrate(tau, j).p;
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }
}

/// Times in `(0, t)` at which the velocity of a segment vanishes.
fn velocity_zeros(s: State, j: f64, t: f64) -> [Option<f64>; 2] {
    let mut out = [None, None];
    if j == 0.0 {
        if s.a != 0.0 {
            let tau = -s.v / s.a;
            if tau > 0.0 && tau < t {
                out[0] = Some(tau);
            }
        }
        return out;
    }
    let disc = s.a * s.a - 2.0 * j * s.v;
    if disc < 0.0 {
        return out;
    }
    let root = disc.sqrt();
    for (i, tau) in [(-s.a + root) / j, (-s.a - root) / j].into_iter().enumerate() {
        if tau > 0.0 && tau < t {
            out[i] = Some(tau);
        }
    }
    out
}

/// The two braking segments that first bring a state outside the limits back inside.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Brake {
    pub t: [f64; 2],
    pub j: [f64; 2],
}

impl Brake {
    pub fn duration(&self) -> f64 {
        self.t[0] + self.t[1]
    }

    pub fn apply(&self, s: State) -> State {
        s.integrate(self.t[0], self.j[0]).integrate(self.t[1], self.j[1])
    }
}

/// Checks candidate segments from `s0`: durations not negative, the accelerations and
/// velocities reached within the limits, the target met. Negative rounding in a duration is
/// set to zero. Returns the checked segments.
pub fn check(s0: State, mut seg: Segments, target: State, lim: &Limits) -> Option<Segments> {
    for t in &mut seg.t {
        // NaN fails too.
        if t.is_nan() || *t < -TIME_TOLERANCE {
            return None;
        }
        *t = t.max(0.0);
    }
    let a_hi = lim.a_max + LIMIT_TOLERANCE;
    let a_lo = lim.a_min - LIMIT_TOLERANCE;
    let v_hi = lim.v_max + LIMIT_TOLERANCE;
    let v_lo = lim.v_min - LIMIT_TOLERANCE;
    let mut s = s0;
    for k in 0..7 {
        let (t, j) = (seg.t[k], seg.j[k]);
        if t == 0.0 {
            continue;
        }
        // The velocity peaks where the acceleration crosses zero inside the segment.
        if j != 0.0 {
            let tau = -s.a / j;
            if tau > 0.0 && tau < t {
                let v = s.v - s.a * s.a / (2.0 * j);
                if v > v_hi || v < v_lo {
                    return None;
                }
            }
        }
        s = s.integrate(t, j);
        if s.a > a_hi || s.a < a_lo {
            return None;
        }
        // Between the points of zero acceleration the velocity is monotonic, so only those
        // can break its limits; a start braked to the edge of them may still be outside.
        if s.a.abs() < 1e-9 && (s.v > v_hi || s.v < v_lo) {
            return None;
        }
    }
    let ok = (s.p - target.p).abs() < STATE_TOLERANCE
        && (s.v - target.v).abs() < STATE_TOLERANCE
        && (s.a - target.a).abs() < ACCELERATION_TOLERANCE;
    ok.then_some(seg)
}
