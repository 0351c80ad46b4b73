//! The physics engine's tuning and the rules that make a push infeasible.

use serde::{Deserialize, Serialize};

use super::check::{at_most, count_in, non_negative, positive, InvalidValue};

/// Physics tuning. The values are chosen for speed at a stable outcome; see
/// docs/BENCHMARKS.md for the measurements behind them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PhysicsConfig {
    /// Time step (s).
    pub dt: f64,
    /// Solver iterations per step.
    pub solver_iterations: usize,
    /// rapier's length unit: the size of a typical object, which scales its allowed
    /// penetration and prediction distance (the default 1 m is too coarse for 4 cm cans).
    pub length_unit: f64,
    /// A scene has settled when every object moves slower than this (m/s)...
    pub settle_linear_speed: f64,
    /// ... and turns slower than this (rad/s).
    pub settle_angular_speed: f64,
    /// Longest settling after the pusher stops (s).
    pub max_settle_time: f64,
    /// Gravity (m/s², pointing −z).
    pub gravity: f64,
    /// As a world settles at the start, its objects only sink: translation along the
    /// table and rotations locked, so that each stays where the scene put it and a world
    /// built from the poses of a settled world is that world. False lets them slide as
    /// they sink (25–55 µm on S2): the behaviour some test fixtures were found under.
    pub settle_in_place: bool,
}

impl PhysicsConfig {
    pub const DEFAULT_PUSH_SPEED: f64 = 0.1;
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        PhysicsConfig {
            dt: 1.0 / 60.0,
            solver_iterations: 4,
            length_unit: 0.1,
            settle_linear_speed: 2e-3,
            settle_angular_speed: 2e-2,
            max_settle_time: 2.0,
            gravity: 9.81,
            settle_in_place: true,
        }
    }
}

/// When a push is infeasible.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeasibilityConfig {
    /// A wall moved by more than this (m) during a push.
    pub wall_displacement: f64,
    /// An object whose axis tilts more than this (degrees) has toppled.
    pub topple_angle_deg: f64,
    /// An object whose centre sinks this far (m) below its resting height has fallen.
    pub fall_depth: f64,
    /// The pusher overlaps an object by more than this (m): the object is jammed and the
    /// stick cannot go on, so the push is blocked.
    pub blocked_penetration: f64,
}

impl Default for FeasibilityConfig {
    fn default() -> Self {
        FeasibilityConfig {
            wall_displacement: 0.01,
            topple_angle_deg: 30.0,
            fall_depth: 0.05,
            blocked_penetration: 0.01,
        }
    }
}

impl PhysicsConfig {
    pub fn validate(&self) -> Result<(), InvalidValue> {
        positive("physics.dt", self.dt)?;
        at_most("physics.dt", self.dt, 0.1)?;
        count_in("physics.solver_iterations", self.solver_iterations, 1, 64)?;
        positive("physics.length_unit", self.length_unit)?;
        positive("physics.settle_linear_speed", self.settle_linear_speed)?;
        positive("physics.settle_angular_speed", self.settle_angular_speed)?;
        positive("physics.max_settle_time", self.max_settle_time)?;
        at_most("physics.max_settle_time", self.max_settle_time, 60.0)?;
        non_negative("physics.gravity", self.gravity)
    }
}

impl FeasibilityConfig {
    pub fn validate(&self) -> Result<(), InvalidValue> {
        positive("feasibility.wall_displacement", self.wall_displacement)?;
        positive("feasibility.topple_angle_deg", self.topple_angle_deg)?;
        at_most("feasibility.topple_angle_deg", self.topple_angle_deg, 90.0)?;
        positive("feasibility.fall_depth", self.fall_depth)?;
        positive("feasibility.blocked_penetration", self.blocked_penetration)
    }
}
