//! From push sweeps to joint waypoints: the gripper's poses along a plan's tip waypoints,
//! each straight tool segment solved by IK into a dense joint path
//! ([`robot::Chain::straight_line`]), then thinned to the few joint waypoints between
//! which a straight joint-space line keeps the tool within `tolerance` of the segment.
//!
//! The trajectory generator moves between consecutive waypoints rest to rest with phase
//! synchronisation, which keeps each move on its joint-space line: the tool follows the
//! planned sweep to within the tolerance, and every sample respects the joint limits.

use crate::options::ExecutorOptions;
use nalgebra::{Isometry3, Point3, SVector};
use robot::cartesian::SegmentOptions;
use robot::ik::IkOptions;
use robot::Chain;
use shm_types::{gripper, PlanAction};
use std::time::Duration;

pub type Joints = SVector<f64, 7>;

/// One stop of a motion: the joints to reach (at rest), the gripper command on the way
/// there, and how long to wait once there (a gripper closing).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Waypoint {
    pub q: [f64; 7],
    pub gripper: u32,
    pub dwell: f64,
}

/// Why a motion cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MotionError {
    #[error("{what}: {source}")]
    Segment { what: String, source: robot::cartesian::SegmentError },
    #[error("{what}: {source}")]
    Ik { what: String, source: robot::ik::IkError },
}

/// The gripper level at a tip position (see [`robot::baxter::level_pose`]).
pub use robot::baxter::level_pose as push_pose;

/// Turns tool motions into joint waypoints for one arm.
#[derive(Clone, Debug)]
pub struct MotionPlanner {
    pub chain: Chain<7>,
    pub options: ExecutorOptions,
    segment: SegmentOptions,
}

fn distance_to_segment(p: &Point3<f64>, a: &Point3<f64>, b: &Point3<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (p - (a + ab * t)).norm()
}

impl MotionPlanner {
    pub fn new(chain: Chain<7>, options: ExecutorOptions) -> MotionPlanner {
        let segment = SegmentOptions {
            // One descent from the previous sample (a restart could jump to another
            // branch), given the iterations that poses with the arm near full stretch need,
            // to 0.05 mm: there the descent crawls below 1e-4 m (S5, M9 and M10 stalled at
            // 1.1–1.8e-5 m after 300 iterations). Below 1e-4 m the IK's stall test is off.
            ik: IkOptions {
                max_attempts: 1,
                max_iterations: 300,
                position_tolerance: 5e-5,
                rotation_tolerance: 5e-4,
                time_budget: Duration::from_millis(20),
                ..IkOptions::default()
            },
            ..SegmentOptions::default()
        };
        MotionPlanner { chain, options, segment }
    }

    fn tool_point(&self, q: &Joints) -> Point3<f64> {
        Point3::from(self.chain.pose(q).translation.vector)
    }

    /// A straight tool motion from the joints `from` to `goal`, appended to `out` as the
    /// thinned joint waypoints; returns the joints at the goal.
    pub fn line(
        &self,
        from: &Joints,
        goal: &Isometry3<f64>,
        gripper_code: u32,
        what: &str,
        out: &mut Vec<Waypoint>,
    ) -> Result<Joints, MotionError> {
        let dense = self
            .chain
            .straight_line(from, goal, &self.segment)
            .map_err(|source| MotionError::Segment { what: what.to_string(), source })?;
        let (a, b) = (self.tool_point(from), Point3::from(goal.translation.vector));
        let tolerance = self.options.path_tolerance;
        let keeps_to_line = |q0: &Joints, q1: &Joints| {
            (1..8).all(|k| {
                let s = k as f64 / 8.0;
                distance_to_segment(&self.tool_point(&(q0 * (1.0 - s) + q1 * s)), &a, &b) <= tolerance
            })
        };
        let mut i = 0;
        while i + 1 < dense.len() {
            let mut j = i + 1;
            while j + 1 < dense.len() && keeps_to_line(&dense[i], &dense[j + 1]) {
                j += 1;
            }
            out.push(Waypoint { q: dense[j].into(), gripper: gripper_code, dwell: 0.0 });
            i = j;
        }
        Ok(*dense.last().unwrap_or(from))
    }

    /// Joints that put the tool at `pose`, nearest `seed` (a joint-space move's goal).
    fn reach(&self, pose: &Isometry3<f64>, seed: &Joints, what: &str) -> Result<Joints, MotionError> {
        let ik = IkOptions { time_budget: Duration::from_millis(100), ..IkOptions::default() };
        self.chain
            .inverse(pose, seed, &ik)
            .map(|s| s.joints)
            .map_err(|source| MotionError::Ik { what: what.into(), source })
    }

    /// The height of the tool during pushes.
    pub fn push_z(&self) -> f64 {
        self.options.table_top_z + self.options.push_height
    }

    /// From wherever the arm is to the tip position `tip` at push height. Inside the shelf
    /// the gripper rises straight up above the objects, crosses over and comes down (a
    /// move back out at push height would drag whatever stands behind the finger); from
    /// outside it moves, level, to in front of `tip` and straight in.
    pub fn approach(
        &self,
        from: &Joints,
        tip: [f64; 2],
        gripper_code: u32,
        out: &mut Vec<Waypoint>,
    ) -> Result<Joints, MotionError> {
        let z = self.push_z();
        let pose = self.chain.pose(from);
        let here = pose.translation.vector;
        let level = pose.rotation.angle_to(&push_pose(tip, z, 0.0).rotation) < 0.05;
        if (here.xy() - nalgebra::Vector2::from(tip)).norm() < 0.005 && (here.z - z).abs() < 0.005 && level {
            return Ok(*from);
        }
        let out_x = self.options.front_x - self.options.front_clearance;
        let mut q = *from;
        if here.x > out_x && level {
            let high = self.options.table_top_z + self.options.transit_height;
            q =
                self.line(&q, &push_pose([here.x, here.y], high, 0.0), gripper_code, "rising above the objects", out)?;
            q = self.line(&q, &push_pose(tip, high, 0.0), gripper_code, "crossing above the objects", out)?;
            return self.line(&q, &push_pose(tip, z, 0.0), gripper_code, "coming down to the push height", out);
        }
        let front = push_pose([out_x, tip[1]], z, 0.0);
        if level {
            q = self.line(&q, &front, gripper_code, "moving in front of the shelf", out)?;
        } else {
            q = self.reach(&front, &q, "the pose in front of the shelf")?;
            out.push(Waypoint { q: q.into(), gripper: gripper_code, dwell: 0.0 });
        }
        self.line(&q, &push_pose(tip, z, 0.0), gripper_code, "entering the shelf", out)
    }

    /// One push action: to its first waypoint, then along the sweep.
    pub fn action(
        &self,
        from: &Joints,
        action: &PlanAction,
        index: usize,
    ) -> Result<(Vec<Waypoint>, Joints), MotionError> {
        let mut out = Vec::new();
        let n = action.waypoint_count as usize;
        let waypoints = &action.waypoints[..n];
        let Some(first) = waypoints.first() else { return Ok((out, *from)) };
        let z = self.push_z();
        let mut q = self.approach(from, *first, gripper::CLOSED, &mut out)?;
        for (k, w) in waypoints.iter().enumerate().skip(1) {
            let what = format!("action {index}, segment {k} to ({:.3}, {:.3})", w[0], w[1]);
            q = self.line(&q, &push_pose(*w, z, action.yaw), gripper::CLOSED, &what, &mut out)?;
        }
        Ok((out, q))
    }

    /// The grasp of a target standing at `target`: to in front of it, open, in around it,
    /// close, lift, and back out of the shelf with it.
    pub fn grasp(&self, from: &Joints, target: [f64; 2], radius: f64) -> Result<Vec<Waypoint>, MotionError> {
        let o = &self.options;
        let z = self.push_z();
        let mut out = Vec::new();
        let before = [target[0] - radius - o.grasp_standoff, target[1]];
        let mut q = self.approach(from, before, gripper::CLOSED, &mut out)?;
        out.push(Waypoint { q: q.into(), gripper: gripper::OPEN, dwell: o.gripper_time });
        // Fingers centred on the target; at the edge of the arm's reach, just past its centre.
        let opened = q;
        let mut around = [target[0] + o.grasp_depth, target[1]];
        let mut reached = Vec::new();
        q = match self.line(
            &opened,
            &push_pose(around, z, 0.0),
            gripper::OPEN,
            "reaching around the target",
            &mut reached,
        ) {
            Ok(q) => q,
            Err(_) => {
                reached.clear();
                around[0] = target[0] + o.grasp_depth.min(0.005);
                self.line(
                    &opened,
                    &push_pose(around, z, 0.0),
                    gripper::OPEN,
                    "reaching around the target",
                    &mut reached,
                )?
            }
        };
        out.extend(reached);
        out.push(Waypoint { q: q.into(), gripper: gripper::CLOSED, dwell: o.gripper_time });
        let lifted = push_pose(around, z + o.lift, 0.0);
        q = self.line(&q, &lifted, gripper::CLOSED, "lifting the target", &mut out)?;
        let out_x = o.front_x - o.front_clearance - o.retract;
        self.line(&q, &push_pose([out_x, target[1]], z + o.lift, 0.0), gripper::CLOSED, "retracting", &mut out)?;
        Ok(out)
    }
}

impl MotionPlanner {
    /// The arm's ready pose: the gripper level at push height, in front of the shelf at `y`.
    pub fn ready(&self, y: f64) -> Result<Joints, MotionError> {
        let seed = Joints::from([0.3, -0.5, 0.0, 1.2, 0.0, 0.9, 0.0]);
        let x = self.options.front_x - self.options.front_clearance - self.options.retract;
        self.reach(&push_pose([x, y], self.push_z(), 0.0), &seed, "the ready pose")
    }
}
