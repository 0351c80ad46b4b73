//! Forward kinematics and the geometric Jacobian, allocation-free.

use crate::chain::{Chain, JointKind};
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3};

impl<const N: usize> Chain<N> {
    /// Each joint's frame in the base frame, after its motion by `q`.
    pub fn frames(&self, q: &SVector<f64, N>) -> [Isometry3<f64>; N] {
        let mut frames = [Isometry3::identity(); N];
        let mut at = Isometry3::identity();
        for (k, j) in self.joints.iter().enumerate() {
            let motion = match j.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&j.axis, q[k]))
                }
                JointKind::Prismatic => {
                    Isometry3::from_parts(Translation3::from(j.axis.into_inner() * q[k]), UnitQuaternion::identity())
                }
            };
            at = at * j.origin * motion;
            frames[k] = at;
        }
        frames
    }

    /// The tip frame's pose in the base frame.
    pub fn pose(&self, q: &SVector<f64, N>) -> Isometry3<f64> {
        let frames = self.frames(q);
        match frames.last() {
            Some(last) => last * self.tip_offset,
            None => self.tip_offset,
        }
    }

    /// The tip's pose and the geometric Jacobian at it (rows: linear velocity, then
    /// angular velocity, in the base frame).
    pub fn pose_and_jacobian(&self, q: &SVector<f64, N>) -> (Isometry3<f64>, SMatrix<f64, 6, N>) {
        let frames = self.frames(q);
        let tip = match frames.last() {
            Some(last) => last * self.tip_offset,
            None => self.tip_offset,
        };
        let p = tip.translation.vector;
        let mut jac = SMatrix::<f64, 6, N>::zeros();
        for (k, (j, frame)) in self.joints.iter().zip(frames.iter()).enumerate() {
            let z: Vector3<f64> = frame.rotation * j.axis.into_inner();
            let (linear, angular) = match j.kind {
                JointKind::Revolute | JointKind::Continuous => (z.cross(&(p - frame.translation.vector)), z),
                JointKind::Prismatic => (z, Vector3::zeros()),
            };
            jac.fixed_view_mut::<3, 1>(0, k).copy_from(&linear);
            jac.fixed_view_mut::<3, 1>(3, k).copy_from(&angular);
        }
        (tip, jac)
    }

    /// The geometric Jacobian at `q`.
    pub fn jacobian(&self, q: &SVector<f64, N>) -> SMatrix<f64, 6, N> {
        self.pose_and_jacobian(q).1
    }
}
