//! Inverse kinematics: damped least squares (Levenberg–Marquardt) with joint limits, and
//! random restarts within a time budget.
//!
//! One attempt starts from a seed and iterates dq = Jᵀ(JJᵀ + λI)⁻¹e on the 6-D pose error e
//! (position, and the rotation vector of R_target·Rᵀ), clamping each step to the joint
//! limits. A step that lowers the error is taken and λ shrinks; one that does not is
//! retried with a larger λ on the same Jacobian, so a rejected step costs one forward
//! kinematics and a 6×6 Cholesky solve. An attempt that stalls (λ huge, or no progress)
//! gives way to a restart from random joints within the limits, seeded, until the pose is
//! reached to tolerance or the budget runs out. The first attempt starts from the caller's
//! seed (the current joints), so the solution found first is the one nearest it.
//!
//! With `free_yaw` the rotation about the world z axis is left free: the z component of
//! the rotation error and its Jacobian row are dropped (a horizontal push cares about the
//! gripper's height, pitch and roll, not its heading).

use crate::chain::Chain;
use nalgebra::{Isometry3, Matrix6, SVector, Vector6};
use std::time::{Duration, Instant};

/// A descent whose squared error has not fallen below `STALL_RATIO` of what it was
/// `STALL_WINDOW` iterations ago, while still above `STALL_COST`, is abandoned for a
/// restart. The last attempt has no restart to give way to: it goes on while it improves.
const STALL_WINDOW: usize = 3;
const STALL_RATIO: f64 = 0.5;
const STALL_COST: f64 = 1e-8;

/// Tolerances and budgets of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkOptions {
    /// Largest position error accepted (m).
    pub position_tolerance: f64,
    /// Largest rotation error accepted (rad).
    pub rotation_tolerance: f64,
    /// Iterations of one attempt.
    pub max_iterations: usize,
    /// Wall time for the whole solve, restarts included.
    pub time_budget: Duration,
    /// Attempts at most (the seed, then random restarts).
    pub max_attempts: usize,
    /// Seed of the restarts' random joints.
    pub seed: u64,
    /// Leave the rotation about the world z axis free.
    pub free_yaw: bool,
    /// How far inside its limits every joint of a solution stays (rad; a joint whose
    /// range is narrower than twice this stays at its middle). A spline through
    /// solutions can overshoot a solution that rests on a limit: a margin keeps the
    /// curve between them within the limits too.
    pub limit_margin: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        IkOptions {
            position_tolerance: 1e-5,
            rotation_tolerance: 1e-4,
            max_iterations: 80,
            time_budget: Duration::from_millis(5),
            max_attempts: 200,
            seed: 0x1c_5eed,
            free_yaw: false,
            limit_margin: 0.0,
        }
    }
}

/// A solution.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkSolution<const N: usize> {
    pub joints: SVector<f64, N>,
    pub position_error: f64,
    pub rotation_error: f64,
    /// Iterations over all attempts, and the attempts made.
    pub iterations: usize,
    pub attempts: usize,
    pub elapsed: Duration,
}

/// Why there is no solution.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum IkError {
    #[error("pose unreachable: best residual {position_error:.2e} m, {rotation_error:.2e} rad after {attempts} attempts ({iterations} iterations) in {elapsed:?}")]
    Unreachable { position_error: f64, rotation_error: f64, attempts: usize, iterations: usize, elapsed: Duration },
    #[error("the target pose or the seed is not finite")]
    NotFinite,
}

/// xorshift64*: the restarts' random joints.
struct Restarts(u64);

impl Restarts {
    fn unit(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The 6-D pose error (position, rotation vector) from `pose` to `target`, base frame.
fn pose_error(pose: &Isometry3<f64>, target: &Isometry3<f64>, free_yaw: bool) -> Vector6<f64> {
    let dp = target.translation.vector - pose.translation.vector;
    let mut dr = (target.rotation * pose.rotation.inverse()).scaled_axis();
    if free_yaw {
        dr.z = 0.0;
    }
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

fn norms(e: &Vector6<f64>) -> (f64, f64) {
    (e.fixed_rows::<3>(0).norm(), e.fixed_rows::<3>(3).norm())
}

impl<const N: usize> Chain<N> {
    /// Joints that put the tip at `target`, within limits, starting from `seed`.
    pub fn inverse(
        &self,
        target: &Isometry3<f64>,
        seed: &SVector<f64, N>,
        options: &IkOptions,
    ) -> Result<IkSolution<N>, IkError> {
        let started = Instant::now();
        let finite = target
            .translation
            .vector
            .iter()
            .chain(target.rotation.coords.iter())
            .chain(seed.iter())
            .all(|v| v.is_finite());
        if !finite {
            return Err(IkError::NotFinite);
        }
        let (lower, upper) = self.limits_within(options.limit_margin);
        // Random restarts draw continuous joints within ±π.
        let lo = lower.map(|v| v.max(-std::f64::consts::PI));
        let hi = upper.map(|v| v.min(std::f64::consts::PI));
        let clamp = |q: SVector<f64, N>| q.zip_zip_map(&lower, &upper, |v, l, u| v.clamp(l, u));
        let mut rng = Restarts(options.seed | 1);
        let (mut best_p, mut best_r, mut iterations) = (f64::INFINITY, f64::INFINITY, 0);
        let mut start = clamp(*seed);
        for attempt in 1..=options.max_attempts.max(1) {
            if attempt > 1 {
                if started.elapsed() >= options.time_budget {
                    return Err(IkError::Unreachable {
                        position_error: best_p,
                        rotation_error: best_r,
                        attempts: attempt - 1,
                        iterations,
                        elapsed: started.elapsed(),
                    });
                }
                start = SVector::from_fn(|i, _| lo[i] + (hi[i] - lo[i]) * rng.unit());
            }
            let last = attempt == options.max_attempts.max(1);
            let (q, e, its) = self.descend(target, start, options, !last, (&lower, &upper));
            iterations += its;
            let (ep, er) = norms(&e);
            if ep <= options.position_tolerance && er <= options.rotation_tolerance {
                return Ok(IkSolution {
                    joints: q,
                    position_error: ep,
                    rotation_error: er,
                    iterations,
                    attempts: attempt,
                    elapsed: started.elapsed(),
                });
            }
            if ep + er < best_p + best_r {
                (best_p, best_r) = (ep, er);
            }
        }
        Err(IkError::Unreachable {
            position_error: best_p,
            rotation_error: best_r,
            attempts: options.max_attempts.max(1),
            iterations,
            elapsed: started.elapsed(),
        })
    }

    /// One Levenberg–Marquardt descent from `q`, abandoned where it stalls if `may_stall`;
    /// returns the last joints, their error and the iterations used.
    fn descend(
        &self,
        target: &Isometry3<f64>,
        mut q: SVector<f64, N>,
        options: &IkOptions,
        may_stall: bool,
        (lower, upper): (&SVector<f64, N>, &SVector<f64, N>),
    ) -> (SVector<f64, N>, Vector6<f64>, usize) {
        let clamp = |q: SVector<f64, N>| q.zip_zip_map(lower, upper, |v, l, u| v.clamp(l, u));
        let mut lambda = 1e-4;
        let (pose, mut jac) = self.pose_and_jacobian(&q);
        let mut e = pose_error(&pose, target, options.free_yaw);
        let mut cost = e.norm_squared();
        let mut last_costs = [f64::INFINITY; STALL_WINDOW];
        for it in 1..=options.max_iterations {
            let (ep, er) = norms(&e);
            if ep <= options.position_tolerance && er <= options.rotation_tolerance {
                return (q, e, it - 1);
            }
            // A descent that has stopped improving is stuck in a local minimum (often
            // against the limits): give way to a restart rather than spend the budget. Near
            // a singularity (the arm stretched at the edge of its reach) a descent that
            // converges slowly looks the same, so one without a restart goes on.
            let before = last_costs[it % STALL_WINDOW];
            if may_stall && cost > STALL_COST && cost > before * STALL_RATIO {
                return (q, e, it - 1);
            }
            last_costs[it % STALL_WINDOW] = cost;
            if options.free_yaw {
                jac.fixed_view_mut::<1, N>(5, 0).fill(0.0);
            }
            let mut taken = false;
            while lambda < 1e3 {
                // Joints resting on a limit that the step would push further are taken out
                // of the Jacobian (an active set), so the others do the work instead of
                // the clamp eating the step.
                let mut active = jac;
                let mut step = SVector::<f64, N>::zeros();
                for _ in 0..2 {
                    let a: Matrix6<f64> = active * active.transpose() + Matrix6::identity() * lambda;
                    let Some(chol) = a.cholesky() else { break };
                    step = active.transpose() * chol.solve(&e);
                    let mut pinned_any = false;
                    for k in 0..N {
                        let pinned = (q[k] <= lower[k] && step[k] < 0.0) || (q[k] >= upper[k] && step[k] > 0.0);
                        if pinned && active.column(k).iter().any(|&v| v != 0.0) {
                            active.column_mut(k).fill(0.0);
                            pinned_any = true;
                        }
                    }
                    if !pinned_any {
                        break;
                    }
                }
                let trial = clamp(q + step);
                // The trial's Jacobian comes with its pose: if the step is taken, the next
                // iteration needs no kinematics of its own.
                let (trial_pose, trial_jac) = self.pose_and_jacobian(&trial);
                let trial_e = pose_error(&trial_pose, target, options.free_yaw);
                let trial_cost = trial_e.norm_squared();
                if trial_cost < cost {
                    (q, e, cost, jac) = (trial, trial_e, trial_cost, trial_jac);
                    lambda = (lambda / 3.0).max(1e-9);
                    taken = true;
                    break;
                }
                lambda *= 4.0;
            }
            if !taken {
                return (q, e, it);
            }
        }
        (q, e, options.max_iterations)
    }

    /// The joints' limits brought `margin` inside (to the middle where a range is
    /// narrower than twice the margin; a margin that is not a positive number is none).
    fn limits_within(&self, margin: f64) -> (SVector<f64, N>, SVector<f64, N>) {
        let (lower, upper) = self.limits();
        let margin = if margin > 0.0 { margin } else { 0.0 };
        let inner = |l: f64, u: f64| {
            let m = margin.min((u - l) / 2.0);
            (l + m, u - m)
        };
        (lower.zip_map(&upper, |l, u| inner(l, u).0), lower.zip_map(&upper, |l, u| inner(l, u).1))
    }
}
