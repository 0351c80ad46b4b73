//! The Baxter bridge: the pipeline's joint stream to a Rethink Baxter over ROS 1, and the
//! robot's joints and state back. The executor stays transport-agnostic; this process is
//! the one that speaks ROS ([`ros1`]).
//!
//! - [`joints`]: the arm's joints by name in the robot's joint states; the robot's state.
//! - [`stream`]: the command stream kept whole between the executor's commands, and the
//!   brake to rest when stopped.
//! - [`gripper`]: calibrate, grip, release.
//! - [`cli`]: the process (`phim baxter`).

pub mod cli;
pub mod gripper;
pub mod joints;
pub mod stream;
