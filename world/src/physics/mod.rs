//! The shelf in rapier: a fixed table, heavy dynamic walls, the objects, and the kinematic
//! pusher stick; pushes along waypoints, and whether a push was feasible.
//!
//! rapier works in f32 and glam types; the scene is in f64. Conversions happen here and
//! nowhere else. rapier's cylinders run along their local y axis, so an upright cylinder
//! is turned +90° about x and the stick's cylinders −90° about z.
//!
//! Determinism contract: the same scene, or the same [`Snapshot`] restored, followed by the
//! same pushes, gives bit-identical poses (rapier's `enhanced-determinism` feature, and no
//! iteration over unordered containers here). `tests/physics.rs` checks it byte for byte.

mod contacts;
mod feasibility;
mod push;
mod shelf_world;

pub use contacts::KinematicContact;
pub use feasibility::Infeasibility;
pub use push::{ObjectPose, PushError, PushOutcome, WallPose};
pub use shelf_world::{KinematicId, PartShape, ShelfWorld, Snapshot, WorldError};
