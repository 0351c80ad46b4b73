//! The Baxter robot's URDF as shipped in `robot/urdf/` (Rethink Robotics, BSD 3-Clause;
//! see robot/urdf/README.md), and its two 7-joint arms.

use crate::chain::Chain;
use crate::error::ModelError;
use nalgebra::{Isometry3, Translation3, UnitQuaternion};

/// The URDF text, built into the binary.
pub const URDF: &str = include_str!("../urdf/baxter.urdf");

/// Tool offsets beyond `{side}_hand` along its z axis: the shipped URDF's placeholder
/// gripper frame, and the electric gripper with its extended narrow fingers.
pub const SHIPPED_GRIPPER: f64 = 0.025;
pub const ELECTRIC_GRIPPER: f64 = 0.1577;

/// Which arm.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    Left,
    Right,
}

impl Side {
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// The arm `base` → `{side}_hand`, with the tool `offset` metres further along the hand's
/// z axis (`SHIPPED_GRIPPER` gives the URDF's `{side}_gripper` frame).
pub fn arm(side: Side, offset: f64) -> Result<Chain<7>, ModelError> {
    let tool = Isometry3::from_parts(Translation3::new(0.0, 0.0, offset), UnitQuaternion::identity());
    Chain::from_urdf_str(URDF, "robot/urdf/baxter.urdf", "base", &format!("{}_hand", side.name()), tool)
}
