#![doc = include_str!("../../README.md")]

//! The world of phim: scenes of a shelf, a target and obstacles, their files, and their
//! physics in rapier.
//!
//! - [`config`]: every constant, with the paper's defaults.
//! - [`scene`]: the scene model, the TOML and original formats, validation, the generator.
//! - [`footprint`]: planar outlines of upright objects and the distances between them.
//! - [`physics`]: the shelf in rapier, pushes, feasibility, snapshots.
//! - [`rng`]: the seeded generator every random choice draws from.

pub mod config;
pub mod footprint;
pub mod physics;
pub mod rng;
pub mod scene;

pub use config::Config;
pub use physics::{PushOutcome, ShelfWorld, Snapshot};
pub use scene::{Scene, SceneError};
