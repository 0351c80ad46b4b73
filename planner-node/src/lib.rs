//! The planner as a process: perception frames and replan requests in, wire plans out.
//!
//! - [`node`]: the logic, free of any transport: when to plan, on which frame, what to
//!   answer; scenes from frames and plans to the wire.
//! - [`cli`]: the process, iceoryx2 in and out (`phim planner`, `phim-planner`).
//!
//! The algorithm (crate `planner`) knows nothing of either.

pub mod cli;
pub mod node;

pub use node::PlannerNode;
