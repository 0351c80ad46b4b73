//! A tool path turned into a joint path: IK at knots a centimetre apart, each solved from
//! the previous knot's joints (the arm stays on one branch: no knot may jump), then a
//! natural cubic spline through them; and the speed, acceleration and jerk along the path
//! that keep every joint within its limits anywhere on it.
//!
//! With q(s) the spline and s(t) the path parameter, q̇ = q′ṡ, q̈ = q″ṡ² + q′s̈ and
//! q⃛ = q‴ṡ³ + 3q″ṡs̈ + q′s⃛. Bounding |q′|, |q″|, |q‴| over the whole spline bounds each
//! joint's velocity, acceleration and jerk for any s(t) within (v, a, j). The tool's own
//! limits are scaled by λ, λ², λ³ (the same motion, slowed down) with the largest λ ≤ 1
//! that keeps every joint within its limits, stretch by stretch ([`crate::path_speed`]).

use crate::path_speed::{self, Zone};
use crate::spline::Spline;
use crate::tool_path::ToolPath;
use nalgebra::SVector;
use robot::ik::{IkError, IkOptions};
use robot::Chain;
use std::time::Duration;

pub type Joints = SVector<f64, 7>;

/// Velocity, acceleration and jerk limits (magnitudes).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits3 {
    pub v: f64,
    pub a: f64,
    pub j: f64,
}

impl Limits3 {
    /// The smaller of each limit.
    pub fn min(&self, other: &Limits3) -> Limits3 {
        Limits3 { v: self.v.min(other.v), a: self.a.min(other.a), j: self.j.min(other.j) }
    }
}

/// How a tool path is solved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathOptions {
    /// Distance between knots along the path (m).
    pub knot_spacing: f64,
    /// Largest change of any joint between two knots (rad): more is a branch jump.
    pub max_joint_step: f64,
    pub ik: IkOptions,
    /// The speed set zone by zone ([`crate::path_speed::zones`]); else one speed over the
    /// whole path ([`crate::path_speed::uniform`]).
    pub zoned: bool,
}

impl Default for PathOptions {
    fn default() -> Self {
        PathOptions {
            knot_spacing: 0.01,
            max_joint_step: 0.3,
            // One descent from the previous knot, converged far below the tolerances a push
            // needs (the spline's curvature would amplify residual noise). No wall-time
            // budget: the same path gives the same joints on any machine and load.
            ik: IkOptions {
                position_tolerance: 1e-7,
                rotation_tolerance: 1e-6,
                max_iterations: 400,
                max_attempts: 1,
                time_budget: Duration::from_secs(3600),
                // The spline through the knots overshoots a knot that rests on a limit (by
                // 8e-5 rad on S5's first sweep); this keeps such overshoots inside.
                limit_margin: 0.005,
                ..IkOptions::default()
            },
            zoned: true,
        }
    }
}

/// Why the arm cannot follow a tool path.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PathError {
    #[error("unreachable {s:.3} m along the path, at ({:.3}, {:.3}, {:.3}): {source}", point[0], point[1], point[2])]
    Unreachable { s: f64, point: [f64; 3], source: IkError },
    #[error("the arm would change branch {s:.3} m along the path (joint {joint} moves {step:.2} rad between knots)")]
    BranchJump { s: f64, joint: usize, step: f64 },
    #[error("the path starts {distance:.4} m away from where the joints put the tool")]
    StartOffPath { distance: f64 },
}

impl PathError {
    /// How far along the path the arm stopped following it (None: it did not start).
    pub fn at(&self) -> Option<f64> {
        match *self {
            PathError::Unreachable { s, .. } | PathError::BranchJump { s, .. } => Some(s),
            PathError::StartOffPath { .. } => None,
        }
    }
}

/// A joint path along a tool path, with the motion of its path parameter s.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPath {
    pub spline: Spline<7>,
    /// Its stretches in order, each with its limits of s (m/s, m/s², m/s³) and the speeds
    /// at its ends ([`crate::path_speed`]).
    pub zones: Vec<Zone>,
}

impl JointPath {
    /// The arm from `start` (whose tool pose is the path's start) along `path`, the tool
    /// within `tool` and every joint within `joints`.
    pub fn along(
        chain: &Chain<7>,
        path: &ToolPath,
        start: &Joints,
        tool: Limits3,
        joints: &[Limits3; 7],
        options: &PathOptions,
    ) -> Result<JointPath, PathError> {
        let length = path.length();
        let here = chain.pose(start).translation.vector;
        let distance = (here - path.position(0.0)).norm();
        if distance > 1e-3 {
            return Err(PathError::StartOffPath { distance });
        }
        let n = ((length / options.knot_spacing).ceil() as usize).max(1);
        let h = if length > 0.0 { length / n as f64 } else { options.knot_spacing };
        let mut knots = Vec::with_capacity(n + 1);
        knots.push(*start);
        if length > 0.0 {
            let mut q = *start;
            for i in 1..=n {
                let s = i as f64 * h;
                let pose = path.pose(s);
                let solved = chain.inverse(&pose, &q, &options.ik).map_err(|source| {
                    let p = pose.translation.vector;
                    PathError::Unreachable { s, point: [p.x, p.y, p.z], source }
                })?;
                let step = solved.joints - q;
                let (joint, jump) =
                    step.iter().enumerate().fold((0, 0.0), |m, (k, &d)| if d.abs() > m.1 { (k, d.abs()) } else { m });
                if jump > options.max_joint_step {
                    return Err(PathError::BranchJump { s, joint, step: jump });
                }
                q = solved.joints;
                knots.push(q);
            }
        }
        let spline = Spline::new(knots, h);
        let zones = if options.zoned {
            path_speed::zones(&spline, tool, joints)
        } else {
            path_speed::uniform(&spline, tool, joints)
        };
        Ok(JointPath { spline, zones })
    }

    pub fn length(&self) -> f64 {
        self.spline.length()
    }

    /// The zone `s` lies in (the last one past its end).
    pub fn zone_at(&self, s: f64) -> usize {
        self.zones.iter().position(|z| s < z.end).unwrap_or(self.zones.len() - 1)
    }
}
