//! The PHIM planner: persistence-guided push actions searched by Monte-Carlo tree search
//! over physics-simulated sweeps.
//!
//! - [`persistence`]: H0 persistence diagrams and persistent radii; [`emst`] for large sets.
//! - [`path_region`]: the region Π between the gripper and the target, rotated for
//!   targets near a side wall.
//! - [`cluster`]: the obstacles in Π clustered at a radius, the closest cluster, its
//!   circumscribed rectangle.
//! - [`sweep`]: the three-segment sweep that pushes a cluster out of Π.
//! - [`pusher`]: the planning world with the stick or the arm, one way to simulate an action.
//! - [`mcts`]: the search (PHIM), and [`plan`]: what it returns; [`explain`]: the first
//!   pushes of a scene and what each did, for when there is no plan.
//! - [`execute`] and [`closed_loop`]: a plan run in a world that is not as planned, open
//!   loop or replanning on what it observes ([`evidence`]: what a push that met nothing
//!   says of where an object is); [`experiment`]: the paper's experiment.

pub mod actions;
pub mod baselines;
pub mod closed_loop;
pub mod cluster;
pub mod emst;
pub mod evidence;
pub mod execute;
pub mod experiment;
pub mod explain;
pub mod mcts;
pub mod particles;
pub mod persistence;
pub mod plan;
pub mod pusher;
pub mod sweep;

/// Π lives in `world` (the executor checks it too); here under its old path.
pub use world::path_region;
