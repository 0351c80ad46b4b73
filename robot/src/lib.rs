//! The robot model: a kinematic chain from a URDF, forward kinematics, Jacobians, and an
//! in-house inverse kinematics solver, for the Baxter arm or any serial arm.
//!
//! - [`chain`]: the chain between two links of a URDF, fixed joints folded in.
//! - [`fk`]: poses and Jacobians, fixed-size and allocation-free.
//! - [`ik`]: damped least squares with joint limits, restarts within a time budget.
//! - [`cartesian`]: straight gripper motions as joint paths.
//! - [`baxter`]: the Baxter URDF shipped here and its arms.
//! - [`body`]: the arm's pushing body (forearm, wrist, hand, gripper) as convex parts.

pub mod baxter;
pub mod body;
pub mod cartesian;
pub mod chain;
pub mod error;
pub mod fk;
pub mod ik;

pub use chain::{Chain, Joint, JointKind};
pub use error::ModelError;
