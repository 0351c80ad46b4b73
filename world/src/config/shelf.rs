//! The shelf's geometry and the objects' defaults.

use serde::{Deserialize, Serialize};

use super::check::{non_negative, positive, InvalidValue};

/// The shelf of the original simulation, in Baxter's base frame (metres).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShelfConfig {
    /// Height of the table top. The original simulator had it at 0.96 in its world frame;
    /// in the base frame the real table top sat about 1 cm below the origin, so 0 here.
    pub table_top_z: f64,
    /// Table friction (the original's 0.05: objects slide almost freely).
    pub table_friction: f64,
    /// The open front edge of the shelf, where the table ends.
    pub front_x: f64,
    /// Inner face of the back wall.
    pub back_x: f64,
    /// Inner face of the right wall (−y side).
    pub right_y: f64,
    /// Inner face of the left wall (+y side).
    pub left_y: f64,
    /// Wall thickness (the original's 0.09 m boxes).
    pub wall_thickness: f64,
    /// Wall height above the table top. The original's walls spanned 0.03 to 0.125 m above
    /// the table, held by the shelf frame; here they stand on the table up to the same top.
    pub wall_height: f64,
    /// Each wall's mass (the original's 500 kg: heavy, but movable, so that a push that
    /// shoves a wall is detected as infeasible rather than silently resisted).
    pub wall_mass: f64,
    /// Wall friction.
    pub wall_friction: f64,
}

impl Default for ShelfConfig {
    fn default() -> Self {
        ShelfConfig {
            table_top_z: 0.0,
            table_friction: 0.05,
            front_x: 0.68,
            back_x: 1.21,
            right_y: -0.555,
            left_y: 0.025,
            wall_thickness: 0.09,
            wall_height: 0.125,
            wall_mass: 500.0,
            wall_friction: 0.5,
        }
    }
}

/// Shape, mass and friction of objects a scene does not describe in full.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectDefaults {
    /// Radius of the S scenes' cylinders.
    pub radius: f64,
    /// Height of the S scenes' cylinders.
    pub height: f64,
    /// Mass of an object. The original used 330 kg, far from real cans (0.2 to 0.5 kg), to
    /// make them hard to tip. With a kinematic pusher the pusher's motion does not depend
    /// on masses at all, and tipping depends on friction and contact height, not mass; what
    /// mass changes is how objects share momentum and how they compare with the 500 kg
    /// walls. A real full can's 0.35 kg keeps object-on-object pushes realistic.
    pub mass: f64,
    /// Obstacle friction (the original's 1.4).
    pub obstacle_friction: f64,
    /// Target friction (the original's 0.2).
    pub target_friction: f64,
}

impl Default for ObjectDefaults {
    fn default() -> Self {
        ObjectDefaults { radius: 0.039, height: 0.235, mass: 0.35, obstacle_friction: 1.4, target_friction: 0.2 }
    }
}

impl ShelfConfig {
    pub fn validate(&self) -> Result<(), InvalidValue> {
        non_negative("shelf.table_friction", self.table_friction)?;
        positive("shelf.back_x - shelf.front_x", self.back_x - self.front_x)?;
        positive("shelf.left_y - shelf.right_y", self.left_y - self.right_y)?;
        positive("shelf.wall_thickness", self.wall_thickness)?;
        positive("shelf.wall_height", self.wall_height)?;
        positive("shelf.wall_mass", self.wall_mass)?;
        non_negative("shelf.wall_friction", self.wall_friction)
    }
}

impl ObjectDefaults {
    pub fn validate(&self) -> Result<(), InvalidValue> {
        positive("objects.radius", self.radius)?;
        positive("objects.height", self.height)?;
        positive("objects.mass", self.mass)?;
        non_negative("objects.obstacle_friction", self.obstacle_friction)?;
        non_negative("objects.target_friction", self.target_friction)
    }
}
