//! The executor: push plans become Baxter joint streams.
//!
//! - [`motion`]: a sweep's tip waypoints → gripper poses → joint waypoints (IK);
//! - [`worker`]: the thread that prepares motions, so the loop never waits on IK;
//! - [`control`]: the per-cycle logic — trajectory generation between waypoints, holds,
//!   drift monitoring, replan requests, the grasp;
//! - [`options`]: its settings; `src/main.rs` is the `phim-executor` process.

pub mod cli;
pub mod control;
pub mod motion;
pub mod options;
pub mod pacing;
pub mod worker;

pub use control::{Event, Executor, ExecutorError, Output};
pub use motion::{push_pose, MotionPlanner, Waypoint};
pub use options::{ExecutorOptions, Mode};
