#![doc = include_str!("../../README.md")]

//! The world of phim: scenes of a shelf, a target and obstacles, their files, and their
//! physics in rapier.
//!
//! - [`ahead`]: what the rest of a plan comes near (which drift asks for a new plan).
//! - [`config`]: every constant, with the paper's defaults.
//! - [`scene`]: the scene model, the TOML and original formats, validation, the generator.
//! - [`footprint`]: planar outlines of upright objects and the distances between them.
//! - [`path_region`]: Π, the band the arm sweeps from the gripper to the target (the
//!   planner plans on it, the executor checks it before a grasp).
//! - [`physics`]: the shelf in rapier, pushes, feasibility, snapshots.
//! - [`rng`]: the seeded generator every random choice draws from.

pub mod ahead;
pub mod config;
pub mod footprint;
pub mod path_region;
pub mod physics;
pub mod rng;
pub mod scene;

pub use config::Config;
pub use physics::{PushOutcome, ShelfWorld, Snapshot};
pub use scene::{Scene, SceneError};

/// A process's `--config` (default: the paper's constants) and `--scene`: the scene whose
/// shelf, pusher start and object shapes the messages refer to (default: the original
/// shelf with its cylinders).
pub fn config_and_scene(
    config: Option<&std::path::Path>,
    scene: Option<&std::path::Path>,
) -> Result<(Config, Scene), String> {
    let config = Config::load_or_default(config).map_err(|e| e.to_string())?;
    let scene = match scene {
        Some(p) => scene::load(p, &config, scene::LoadOptions::default()).map_err(|e| e.to_string())?.scene,
        None => Scene::with_cylinders(&config, "shelf", [1.1, -0.27], &[]),
    };
    Ok((config, scene))
}
