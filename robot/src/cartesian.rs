//! Straight gripper motions as joint paths: samples along the line from the current pose
//! to a goal pose, each solved by IK from the previous sample, so that the path is
//! continuous in joint space and the gripper stays near the line between samples.
//!
//! A step is accepted when every joint moves at most `max_joint_step` (no jump to another
//! IK branch between samples) and the joint-space midpoint of the step puts the gripper
//! within `max_deviation` of the line; otherwise the step is halved. A step that cannot be
//! made small enough marks the first unreachable point.

use crate::chain::Chain;
use crate::ik::{IkError, IkOptions};
use nalgebra::{Isometry3, Point3, SVector, Translation3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentOptions {
    /// Largest distance of the gripper from the straight line (m).
    pub max_deviation: f64,
    /// Largest change of any joint between two samples (rad or m).
    pub max_joint_step: f64,
    /// Smallest step along the line, as a fraction of it, before giving up.
    pub min_step: f64,
    pub ik: IkOptions,
}

impl Default for SegmentOptions {
    fn default() -> Self {
        SegmentOptions {
            max_deviation: 0.002,
            max_joint_step: 0.1,
            min_step: 1e-4,
            ik: IkOptions { max_attempts: 1, ..IkOptions::default() },
        }
    }
}

/// Why a straight motion cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SegmentError {
    #[error("unreachable at {fraction:.3} of the way, point ({:.4}, {:.4}, {:.4}): {why}", point.x, point.y, point.z)]
    Unreachable { fraction: f64, point: Point3<f64>, why: String },
    #[error("the start joints violate the limits of joint `{joint}`")]
    StartOutOfLimits { joint: String },
}

/// Distance from `p` to the segment a–b.
fn distance_to_segment(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).norm()
}

/// The pose a fraction `s` of the way from `a` to `b`: position linear, rotation slerped.
pub fn interpolate(a: &Isometry3<f64>, b: &Isometry3<f64>, s: f64) -> Isometry3<f64> {
    let t = a.translation.vector.lerp(&b.translation.vector, s);
    Isometry3::from_parts(Translation3::from(t), a.rotation.slerp(&b.rotation, s))
}

impl<const N: usize> Chain<N> {
    /// The joint path of a straight motion from the pose at `start` to `goal`; the first
    /// sample is `start`, the last reaches `goal`.
    pub fn straight_line(
        &self,
        start: &SVector<f64, N>,
        goal: &Isometry3<f64>,
        options: &SegmentOptions,
    ) -> Result<Vec<SVector<f64, N>>, SegmentError> {
        if let Some(j) = self.joints.iter().zip(start.iter()).find(|(j, &v)| v < j.lower || v > j.upper) {
            return Err(SegmentError::StartOutOfLimits { joint: j.0.name.clone() });
        }
        let from = self.pose(start);
        let (a, b) = (Point3::from(from.translation.vector), Point3::from(goal.translation.vector));
        let mut path = vec![*start];
        let (mut s, mut ds) = (0.0f64, 0.05f64);
        let mut q = *start;
        while s < 1.0 {
            let next_s = (s + ds).min(1.0);
            let target = interpolate(&from, goal, next_s);
            let unreachable = |why: String| SegmentError::Unreachable {
                fraction: next_s,
                point: Point3::from(target.translation.vector),
                why,
            };
            let accepted = match self.inverse(&target, &q, &options.ik) {
                Ok(sol) => {
                    let jump = (sol.joints - q).abs().max();
                    let mid = self.pose(&((sol.joints + q) / 2.0));
                    let off = distance_to_segment(&Point3::from(mid.translation.vector), &a, &b);
                    (jump <= options.max_joint_step && off <= options.max_deviation).then_some(sol.joints)
                }
                Err(IkError::NotFinite) => return Err(unreachable("not finite".into())),
                Err(e) => {
                    if ds <= options.min_step {
                        return Err(unreachable(e.to_string()));
                    }
                    None
                }
            };
            match accepted {
                Some(next) => {
                    q = next;
                    s = next_s;
                    path.push(q);
                    ds = (ds * 1.5).min(0.25);
                }
                None if ds <= options.min_step => {
                    return Err(unreachable(format!(
                        "no joint path within {} rad per step and {} m of the line",
                        options.max_joint_step, options.max_deviation
                    )));
                }
                None => ds /= 2.0,
            }
        }
        Ok(path)
    }
}
