//! Online, jerk-limited, time-optimal trajectory generation for N degrees of freedom, in the
//! manner of Ruckig (Berscheid & Kröger, RSS 2021), written for phim's executor.
//!
//! From any current state (position, velocity, acceleration per degree of freedom, even one
//! outside the limits) to any target state within them, [`Trajectory::calculate`] finds the
//! fastest motion that keeps velocity, acceleration and jerk within their limits, with all
//! degrees of freedom arriving together. [`Otg`] is the online interface: called every
//! control cycle, it returns the next state and recomputes when the target changes.
//!
//! Per degree of freedom: braking into the limits ([`brake`]), every extremal profile and the
//! durations they leave blocked ([`step1`], [`block`]), a profile of the synchronised
//! duration ([`step2`], [`phase`]). Nothing allocates.
//!
//! [`Passage`] goes through a sequence of waypoints without stopping at them ([`waypoints`]).
//!
//! ```
//! use otg::{Limits, Problem, State, Trajectory};
//!
//! let limits = [Limits::symmetric(1.0, 2.0, 10.0); 2];
//! let problem = Problem::new(
//!     [State::new(0.0, 0.0, 0.0), State::new(0.5, 0.2, 0.0)],
//!     [State::new(1.0, 0.0, 0.0), State::new(-0.5, 0.0, 0.0)],
//!     limits,
//! );
//! let trajectory = Trajectory::calculate(&problem).unwrap();
//! let end = trajectory.at_time(trajectory.duration);
//! assert!((end[0].p - 1.0).abs() < 1e-8 && (end[1].p + 0.5).abs() < 1e-8);
//! ```

pub mod block;
pub mod brake;
mod error;
pub mod halt;
pub mod online;
pub mod phase;
mod plateau;
pub mod profile;
pub mod roots;
mod state;
pub mod step1;
pub mod step2;
mod stop;
mod trajectory;
pub mod waypoints;

pub use error::OtgError;
pub use halt::Halt;
pub use online::{Otg, Status};
pub use profile::Profile;
pub use state::{Limits, State};
pub use stop::stopping_position;
pub use trajectory::{Problem, Synchronization, Trajectory};
pub use waypoints::Passage;
