//! What pushes: the arm or the original's stick, and at what speed.

use serde::{Deserialize, Serialize};

use super::check::{non_negative, positive, InvalidValue};
use super::PhysicsConfig;

/// What the planner pushes with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PusherModel {
    /// The original's stick (the paper's reproduction).
    Stick,
    /// The arm that executes: its forearm, wrist, hand and gripper, moved as the
    /// executor moves them (crate `motion`).
    #[default]
    Arm,
}

/// Which of Baxter's arms pushes and executes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ArmSide {
    Left,
    /// The paper's: its shelf stands to the robot's right.
    #[default]
    Right,
}

impl ArmSide {
    pub fn name(self) -> &'static str {
        match self {
            ArmSide::Left => "left",
            ArmSide::Right => "right",
        }
    }
}

/// The pusher: the original's kinematic stick, its axis horizontal, or the arm.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PusherConfig {
    /// `arm` (the Baxter arm that executes the plan, the default) or `stick` (the
    /// original's, for the paper's reproduction: configs/stick.toml).
    pub model: PusherModel,
    /// The arm that pushes (the planner's model of it) and executes (the executor, the
    /// twin, the robot bridge): `right` (default) or `left`.
    pub side: ArmSide,
    /// Where the tip starts when a scene does not say (the original's (0.72, −0.30)).
    pub start: [f64; 2],
    /// Height of the stick's axis above the table top: the S objects' mid-height (0.117 m).
    pub height: f64,
    /// Distance from the stick's origin to its tip, along its axis.
    pub tip_offset: f64,
    /// Wide back cylinder: radius, and its extent [from, to] along the axis from the origin.
    pub back_radius: f64,
    pub back_extent: [f64; 2],
    /// Narrow middle cylinder.
    pub middle_radius: f64,
    pub middle_extent: [f64; 2],
    /// The finger box at the tip: width (y) and height (z); it spans [middle_extent[1], tip_offset].
    pub finger_width: f64,
    pub finger_height: f64,
    /// Pusher friction (the original engine's default of 0.5).
    pub friction: f64,
    /// Pushing speed of the tip.
    pub speed: f64,
    /// The arm: the tool's speed along each of its paths set stretch by stretch, each as
    /// fast as its own joints allow up to the path's speed (`motion::path_speed`). Off:
    /// one speed over the whole path, its slowest place's, so a 2 cm corner slows a whole
    /// sweep (to 0.03–0.06 m/s of its 0.1 m/s).
    pub zoned_speed: bool,
    /// The arm: at the end of a sweep the tool backs off this far (m) along the reverse of
    /// its last motion, at push height, before it rises out of the shelf. Rising while the
    /// wrist and the gripper's body still press a can against its neighbours, friction
    /// lifts that can (S4's first sweep carries one up 4.7 cm, trial/tests/release.rs).
    /// 0 (the default): rise where the sweep ends. 0.015 retrieved S5 in both modes when
    /// it was measured but lost more generated scenes open loop than it saved: a pile
    /// the finger holds against a wall follows it back (docs/BENCHMARKS.md, "Letting go
    /// before rising").
    pub release: f64,
    /// The arm: each push action ends with the arm out of the shelf (risen above the
    /// objects and backed out), not at the end of its sweep, so that what leaving does to
    /// the cans is the push's own outcome: the planner's particles see it (a rise that
    /// may carry a pressed can up makes its sweep fragile, not the next one), the executor
    /// measures drift with the arm out of the shelf (and out of a camera's view). On by
    /// default; off, the arm leaves at the start of the next action (docs/BENCHMARKS.md,
    /// "Leaving the shelf as part of the push").
    pub leave_after_sweep: bool,
}

impl Default for PusherConfig {
    fn default() -> Self {
        PusherConfig {
            model: PusherModel::Arm,
            side: ArmSide::Right,
            start: [0.72, -0.30],
            height: 0.117,
            tip_offset: 0.3575,
            back_radius: 0.06,
            back_extent: [-0.05, 0.18],
            middle_radius: 0.04,
            middle_extent: [0.18, 0.262],
            finger_width: 0.025,
            finger_height: 0.04,
            friction: 0.5,
            speed: PhysicsConfig::DEFAULT_PUSH_SPEED,
            zoned_speed: true,
            release: 0.0,
            leave_after_sweep: true,
        }
    }
}

impl PusherConfig {
    pub fn validate(&self) -> Result<(), InvalidValue> {
        positive("pusher.height", self.height)?;
        positive("pusher.back_radius", self.back_radius)?;
        positive("pusher.middle_radius", self.middle_radius)?;
        positive("pusher.finger_width", self.finger_width)?;
        positive("pusher.finger_height", self.finger_height)?;
        positive("pusher.back_extent length", self.back_extent[1] - self.back_extent[0])?;
        positive("pusher.middle_extent length", self.middle_extent[1] - self.middle_extent[0])?;
        positive("pusher.tip_offset beyond middle_extent", self.tip_offset - self.middle_extent[1])?;
        non_negative("pusher.friction", self.friction)?;
        non_negative("pusher.release", self.release)?;
        super::check::at_most("pusher.release", self.release, 0.1)?;
        positive("pusher.speed", self.speed)
    }
}
