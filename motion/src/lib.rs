//! How the arm moves: push sweeps, the way out of the shelf and the grasp as timed joint
//! motions, and the arm's body placed in a shelf world — one model for the planner, which
//! simulates these motions, and the executor, which commands them.
//!
//! - [`tool_path`]: tool positions along lines with rounded corners;
//! - [`spline`]: a C² joint path through knots;
//! - [`joint_path`]: IK along a tool path;
//! - [`path_speed`]: the speed along it, zone by zone, that keeps the joint limits;
//! - [`segment`]: a motion's segments and their jerk-limited timing;
//! - [`policy`]: the moves around a shelf (push, retreat, grasp);
//! - [`arm_world`]: the arm's body in a [`world::ShelfWorld`], a motion run in physics.

pub mod arm_world;
pub mod joint_path;
pub mod path_speed;
pub mod policy;
pub mod segment;
pub mod spline;
pub mod tool_path;

pub use arm_world::ArmInWorld;
pub use joint_path::{JointPath, Joints, Limits3, PathError, PathOptions};
pub use path_speed::Zone;
pub use policy::{MotionError, MotionOptions, Policy};
pub use segment::{JointLimits, Sample, Sampler, Segment};
