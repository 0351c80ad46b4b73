//! The online interface: one call per control cycle.
//!
//! Each call gets the current state and the (possibly changed) target and limits. While they
//! are what the last call left (the current state equal to the last output), the trajectory
//! computed before is sampled one cycle further; otherwise it is recomputed from the
//! current state, which is what makes a replan take effect within one cycle. A call is
//! allocation-free and its time bounded by one calculation.

use crate::error::OtgError;
use crate::state::State;
use crate::trajectory::{Problem, Trajectory};

/// What a cycle left.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// On the way; call again next cycle.
    Working,
    /// The target is reached (the output is the target).
    Finished,
}

/// Online trajectory generator for N degrees of freedom at cycle time `dt`.
#[derive(Clone, Debug)]
pub struct Otg<const N: usize> {
    dt: f64,
    last: Option<(Problem<N>, [State; N])>,
    trajectory: Option<Trajectory<N>>,
    /// Cycles into the current trajectory (counted, not summed: no drift in the time).
    cycle: u64,
    recalculations: u64,
}

impl<const N: usize> Otg<N> {
    pub fn new(dt: f64) -> Result<Self, OtgError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(OtgError::CycleTime(dt));
        }
        Ok(Self { dt, last: None, trajectory: None, cycle: 0, recalculations: 0 })
    }

    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The trajectory being followed, once one was computed.
    pub fn trajectory(&self) -> Option<&Trajectory<N>> {
        self.trajectory.as_ref()
    }

    /// Seconds into the current trajectory.
    pub fn time(&self) -> f64 {
        self.cycle as f64 * self.dt
    }

    /// How many times a trajectory was computed.
    pub fn recalculations(&self) -> u64 {
        self.recalculations
    }

    /// Advances one cycle and writes the state to command into `out`.
    pub fn update(&mut self, problem: &Problem<N>, out: &mut [State; N]) -> Result<Status, OtgError> {
        let unchanged = match &self.last {
            Some((p, output)) => {
                p.target == problem.target
                    && p.limits == problem.limits
                    && p.synchronization == problem.synchronization
                    && p.minimum_duration == problem.minimum_duration
                    && *output == problem.current
            }
            None => false,
        };
        if !unchanged || self.trajectory.is_none() {
            let trajectory = Trajectory::calculate(problem)?;
            self.trajectory = Some(trajectory);
            self.cycle = 0;
            self.recalculations += 1;
        }
        let trajectory = self.trajectory.as_ref().expect("computed above");
        self.cycle += 1;
        let time = self.time();
        let status = if time >= trajectory.duration - 1e-12 {
            *out = problem.target;
            Status::Finished
        } else {
            *out = trajectory.at_time(time);
            Status::Working
        };
        self.last = Some((*problem, *out));
        Ok(status)
    }
}
