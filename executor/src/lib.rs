//! The executor: push plans become Baxter joint streams.
//!
//! - [`worker`]: the thread that turns plans into motions (crate `motion`: the same
//!   motions the planner simulated), so the loop never waits on IK;
//! - [`control`]: the per-cycle logic — following the motions (a sweep continuously at
//!   push speed, braking along the path on a hold), holds, drift monitoring, replan
//!   requests, the grasp;
//! - [`phase`]: where it is in its work, and the sequencing from segment to segment;
//! - [`requests`]: the plan exchange (the request outstanding, its timer, the replans);
//! - [`events`] and [`hold`]: what it reports and why it holds;
//! - [`options`]: its settings; `src/main.rs` is the `phim-executor` process.

pub mod cli;
pub mod control;
pub mod drift;
pub mod events;
pub mod hold;
pub mod journal;
pub mod options;
pub mod pacing;
pub mod phase;
pub mod requests;
pub mod worker;

pub use control::{Executor, ExecutorError, Output};
pub use events::{Event, Events, ReplanReason};
pub use hold::Hold;
pub use options::{ExecutorOptions, Mode};
