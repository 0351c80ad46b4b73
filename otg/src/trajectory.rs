//! A synchronised trajectory of N degrees of freedom: every degree of freedom braked into
//! its limits, its fastest profile and blocked durations found (step 1), the earliest
//! duration no degree of freedom is blocked at chosen, and each one stretched to it (step 2).

use crate::block::Block;
use crate::brake::brake;
use crate::error::OtgError;
use crate::profile::{Brake, Profile, Segments};
use crate::state::{Limits, State};
use crate::{step1, step2};

/// How the degrees of freedom are made to arrive together.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Synchronization {
    /// All arrive at the same time (the slowest's).
    #[default]
    Time,
    /// Like `Time`, and where the problem is a straight line in joint space (every degree
    /// of freedom's distance, start and target velocity and acceleration in one ratio) the
    /// others are scaled copies of the slowest, so the motion stays on the line.
    Phase,
    /// Each degree of freedom runs its own fastest profile.
    None,
}

/// One state-to-state problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Problem<const N: usize> {
    pub current: [State; N],
    pub target: [State; N],
    pub limits: [Limits; N],
    pub synchronization: Synchronization,
    /// The trajectory lasts at least this long.
    pub minimum_duration: Option<f64>,
    /// Positions each degree of freedom must stay within (±∞ by default). A trajectory that
    /// would leave them is refused, not bent: the caller holds and replans.
    pub position_min: [f64; N],
    pub position_max: [f64; N],
}

impl<const N: usize> Problem<N> {
    pub fn new(current: [State; N], target: [State; N], limits: [Limits; N]) -> Self {
        Self {
            current,
            target,
            limits,
            synchronization: Synchronization::Time,
            minimum_duration: None,
            position_min: [f64::NEG_INFINITY; N],
            position_max: [f64::INFINITY; N],
        }
    }

    /// Finite inputs, valid limits, a target whose velocity and acceleration are within them.
    pub fn validate(&self) -> Result<(), OtgError> {
        for dof in 0..N {
            for (which, s) in [("current", self.current[dof]), ("target", self.target[dof])] {
                for (field, value) in [("position", s.p), ("velocity", s.v), ("acceleration", s.a)] {
                    if !value.is_finite() {
                        return Err(OtgError::NonFinite { dof, which, field, value });
                    }
                }
            }
            let lim = &self.limits[dof];
            lim.validate(dof)?;
            let (lo, hi) = (self.position_min[dof], self.position_max[dof]);
            let bounds = |why| OtgError::PositionBounds { dof, min: lo, max: hi, why };
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(bounds("they are not an interval"));
            }
            if self.current[dof].p < lo || self.current[dof].p > hi {
                return Err(bounds("the current position is outside them"));
            }
            if self.target[dof].p < lo || self.target[dof].p > hi {
                return Err(bounds("the target position is outside them"));
            }
            let t = self.target[dof];
            // Arriving with an acceleration means the velocity was lower (higher) just before.
            let before = t.v - t.a * t.a.abs() / (2.0 * lim.j_max);
            let checks = [
                ("velocity", t.v, lim.v_min, lim.v_max, 0.0),
                ("velocity before arriving with its acceleration", before, lim.v_min, lim.v_max, 1e-12),
                ("acceleration", t.a, lim.a_min, lim.a_max, 0.0),
            ];
            for (field, value, min, max, slack) in checks {
                if value > max + slack || value < min - slack {
                    return Err(OtgError::TargetOutsideLimits { dof, field, value, min, max });
                }
            }
        }
        if let Some(d) = self.minimum_duration {
            if !(d.is_finite() && d >= 0.0) {
                return Err(OtgError::NonFinite { dof: 0, which: "problem", field: "minimum_duration", value: d });
            }
        }
        Ok(())
    }
}

/// Profiles of every degree of freedom, all `duration` long (unless unsynchronised).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trajectory<const N: usize> {
    pub profiles: [Profile; N],
    pub duration: f64,
}

impl<const N: usize> Trajectory<N> {
    /// The state of every degree of freedom `t` seconds after the start.
    pub fn at_time(&self, t: f64) -> [State; N] {
        std::array::from_fn(|k| self.profiles[k].state_at(t).0)
    }

    /// As `at_time`, with each degree of freedom's jerk.
    pub fn at_time_with_jerk(&self, t: f64) -> ([State; N], [f64; N]) {
        let mut states = [State::default(); N];
        let mut jerks = [0.0; N];
        for k in 0..N {
            (states[k], jerks[k]) = self.profiles[k].state_at(t);
        }
        (states, jerks)
    }

    /// Computes the time-optimal synchronised trajectory. Allocation-free.
    pub fn calculate(problem: &Problem<N>) -> Result<Self, OtgError> {
        problem.validate()?;
        let mut brakes = [Brake::default(); N];
        let mut starts = [State::default(); N];
        let mut blocks = [Block::default(); N];
        let mut t_min = problem.minimum_duration.unwrap_or(0.0);
        for dof in 0..N {
            let (s0, lim) = (problem.current[dof], &problem.limits[dof]);
            brakes[dof] = brake(s0.v, s0.a, lim);
            starts[dof] = brakes[dof].apply(s0);
            let extremals = step1::extremals(starts[dof], problem.target[dof], lim);
            blocks[dof] = Block::new(&extremals).ok_or(OtgError::NoProfile {
                dof,
                from: starts[dof],
                to: problem.target[dof],
            })?;
            t_min = t_min.max(brakes[dof].duration() + blocks[dof].t_min);
        }
        if problem.synchronization == Synchronization::None {
            let profiles = std::array::from_fn(|dof| {
                Profile::assemble(problem.current[dof], &brakes[dof], &blocks[dof].fastest, problem.target[dof])
            });
            let duration = (0..N).map(|d| brakes[d].duration() + blocks[d].t_min).fold(0.0, f64::max);
            let trajectory = Self { profiles, duration };
            trajectory.within_position_bounds(problem)?;
            return Ok(trajectory);
        }
        let duration = synchronised_duration(&blocks, &brakes, t_min);

        if problem.synchronization == Synchronization::Phase {
            if let Some(trajectory) = crate::phase::synchronise(problem, &brakes, &blocks, duration) {
                trajectory.within_position_bounds(problem)?;
                return Ok(trajectory);
            }
        }
        // Filled in place: a trajectory is a few kilobytes, and copying it shows.
        let mut trajectory = Self { profiles: [Profile::default(); N], duration };
        for dof in 0..N {
            let (lim, target) = (&problem.limits[dof], problem.target[dof]);
            let stretch = duration - brakes[dof].duration();
            let main: Segments = match blocks[dof].extremal_of(stretch) {
                Some(seg) => seg,
                None => step2::fixed_duration(starts[dof], target, stretch, lim)
                    .ok_or(OtgError::NoSynchronisedProfile { dof, duration })?,
            };
            trajectory.profiles[dof].assemble_from(problem.current[dof], &brakes[dof], &main, target);
        }
        trajectory.within_position_bounds(problem)?;
        Ok(trajectory)
    }

    fn within_position_bounds(&self, problem: &Problem<N>) -> Result<(), OtgError> {
        for dof in 0..N {
            let (lo, hi) = (problem.position_min[dof], problem.position_max[dof]);
            if lo == f64::NEG_INFINITY && hi == f64::INFINITY {
                continue;
            }
            let (min, max) = self.profiles[dof].position_extremes();
            if min < lo - 1e-12 || max > hi + 1e-12 {
                return Err(OtgError::PositionBounds {
                    dof,
                    min: lo,
                    max: hi,
                    why: "the trajectory would leave them (its braking or overshoot reaches past)",
                });
            }
        }
        Ok(())
    }
}

/// The earliest duration ≥ `t_min` that no degree of freedom is blocked at: `t_min` itself
/// or the right end of a blocked interval.
fn synchronised_duration<const N: usize>(blocks: &[Block; N], brakes: &[Brake; N], t_min: f64) -> f64 {
    let blocked = |t: f64| (0..N).any(|d| blocks[d].is_blocked(t - brakes[d].duration()));
    if !blocked(t_min) {
        return t_min;
    }
    let mut best = f64::INFINITY;
    for d in 0..N {
        for k in 0..blocks[d].len {
            let t = blocks[d].blocked[k].1 + brakes[d].duration();
            if t >= t_min && t < best && !blocked(t) {
                best = t;
            }
        }
    }
    if best.is_finite() {
        best
    } else {
        t_min
    }
}
