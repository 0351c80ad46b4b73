//! The scene: a shelf, a target, the obstacles in front of it, and where the pusher starts.
//!
//! Units are metres and radians, in Baxter's base frame: x into the shelf, y to the
//! robot's left, z up. Objects stand upright on the table, so a pose is a position in the
//! table plane and a yaw. A [`Scene`] is always complete (every default already applied)
//! and, once it has come through [`validate`], consistent.

mod error;
mod generate;
mod native;
mod original;
pub mod reconcile;
mod validate;

pub use error::{Location, SceneError, SceneErrorKind};
pub use generate::{generate, GenerateError, GeneratorOptions, ShapeMix};
pub use native::{load_toml, parse_toml, to_toml};
pub use original::{parse_original, OriginalShapes};
pub use validate::{validate, MAX_OBSTACLES};

use crate::config::{Config, ObjectDefaults, PusherConfig, ShelfConfig};
use crate::footprint::{Footprint, Vec2};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A complete scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub name: String,
    pub shelf: Shelf,
    pub pusher: PusherStart,
    pub target: Object,
    pub obstacles: Vec<Object>,
}

/// The table and the walls around the shelf's interior.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shelf {
    /// Height of the table top.
    pub table_top_z: f64,
    pub table_friction: f64,
    /// The table's extent in x and y, as [min, max]: an object whose centre leaves it falls.
    pub table_x: [f64; 2],
    pub table_y: [f64; 2],
    /// The free interior between the walls and the open front, as [min, max].
    pub interior_x: [f64; 2],
    pub interior_y: [f64; 2],
    pub walls: Vec<Wall>,
}

/// A wall: an axis-aligned box, dynamic and heavy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    pub name: String,
    pub center: [f64; 3],
    pub size: [f64; 3],
    pub mass: f64,
    pub friction: f64,
}

/// An upright object on the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Object {
    pub id: u32,
    pub shape: Shape,
    /// Centre in the table plane.
    pub position: Vec2,
    /// Rotation about z (rad); irrelevant for a cylinder.
    pub yaw: f64,
    pub mass: f64,
    pub friction: f64,
}

/// An object's shape, standing on the table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum Shape {
    Cylinder {
        radius: f64,
        height: f64,
    },
    /// A box of full size x × y × z in its own frame (turned by the object's yaw).
    Box {
        size: [f64; 3],
    },
}

/// Where the pusher's tip starts, and the height at which its axis runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PusherStart {
    /// The tip in the table plane.
    pub tip: Vec2,
    /// Height of the stick's axis above the table top.
    pub height: f64,
    /// Direction of the stick's axis (rad about z; 0 points into the shelf, +x).
    pub yaw: f64,
    /// The real gripper pose recorded at perception time, if the scene came with one
    /// (x, y, z, qx, qy, qz, qw), kept for the record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper_pose: Option<[f64; 7]>,
}

impl Shape {
    /// The outline seen from above of this shape standing at `center`, turned by `yaw`.
    pub fn footprint_at(&self, center: Vec2, yaw: f64) -> Footprint {
        match *self {
            Shape::Cylinder { radius, .. } => Footprint::Circle { center, radius },
            Shape::Box { size } => Footprint::Rect { center, half: [size[0] / 2.0, size[1] / 2.0], yaw },
        }
    }

    pub fn height(&self) -> f64 {
        match *self {
            Shape::Cylinder { height, .. } => height,
            Shape::Box { size } => size[2],
        }
    }

    /// The area of the footprint (m²).
    pub fn floor_area(&self) -> f64 {
        match *self {
            Shape::Cylinder { radius, .. } => std::f64::consts::PI * radius * radius,
            Shape::Box { size } => size[0] * size[1],
        }
    }

    /// The radius of the smallest circle around the centre that holds the footprint.
    pub fn reach(&self) -> f64 {
        match *self {
            Shape::Cylinder { radius, .. } => radius,
            Shape::Box { size } => size[0].hypot(size[1]) / 2.0,
        }
    }

    /// Half the width a gripper closes across: a cylinder's radius, a box's larger half side.
    pub fn grip_radius(&self) -> f64 {
        match *self {
            Shape::Cylinder { radius, .. } => radius,
            Shape::Box { size } => size[0].max(size[1]) / 2.0,
        }
    }

    /// The default cylinder of the S scenes.
    pub fn default_cylinder(d: &ObjectDefaults) -> Shape {
        Shape::Cylinder { radius: d.radius, height: d.height }
    }
}

impl Wall {
    /// The outline seen from above.
    pub fn footprint(&self) -> Footprint {
        Footprint::Rect {
            center: [self.center[0], self.center[1]],
            half: [self.size[0] / 2.0, self.size[1] / 2.0],
            yaw: 0.0,
        }
    }
}

impl Object {
    /// The outline seen from above.
    pub fn footprint(&self) -> Footprint {
        self.shape.footprint_at(self.position, self.yaw)
    }
}

impl Shelf {
    /// The original simulation's shelf, as the config describes it.
    pub fn from_config(c: &ShelfConfig) -> Shelf {
        let t = c.wall_thickness;
        let z = c.table_top_z + c.wall_height / 2.0;
        let depth = c.back_x - c.front_x;
        let width = c.left_y - c.right_y;
        let mid_y = (c.left_y + c.right_y) / 2.0;
        let wall = |name: &str, center: [f64; 3], size: [f64; 3]| Wall {
            name: name.to_string(),
            center,
            size,
            mass: c.wall_mass,
            friction: c.wall_friction,
        };
        // The side walls start at the open front and run 6 cm past the back wall's inner
        // face, beside the back wall, as in the original (0.59 m long, 0.53 m deep interior).
        let side_len = depth + 0.06;
        let side_x = c.front_x + side_len / 2.0;
        Shelf {
            table_top_z: c.table_top_z,
            table_friction: c.table_friction,
            table_x: [c.front_x, c.back_x + t],
            table_y: [c.right_y - t, c.left_y + t],
            interior_x: [c.front_x, c.back_x],
            interior_y: [c.right_y, c.left_y],
            walls: vec![
                wall("back", [c.back_x + t / 2.0, mid_y, z], [t, width, c.wall_height]),
                wall("left", [side_x, c.left_y + t / 2.0, z], [side_len, t, c.wall_height]),
                wall("right", [side_x, c.right_y - t / 2.0, z], [side_len, t, c.wall_height]),
            ],
        }
    }
}

impl Scene {
    /// Every object, the target first.
    pub fn objects(&self) -> impl Iterator<Item = &Object> {
        std::iter::once(&self.target).chain(self.obstacles.iter())
    }

    /// The share of the shelf's floor (between its walls) that the objects' footprints
    /// cover: how full the shelf is.
    pub fn coverage(&self) -> f64 {
        let [x, y] = [self.shelf.interior_x, self.shelf.interior_y];
        let floor = (x[1] - x[0]) * (y[1] - y[0]);
        self.objects().map(|o| o.shape.floor_area()).sum::<f64>() / floor
    }

    /// A scene on the default shelf with default cylinders at the given positions.
    pub fn with_cylinders(config: &Config, name: &str, target: Vec2, obstacles: &[Vec2]) -> Scene {
        let d = &config.objects;
        let object = |id: u32, position: Vec2, friction: f64| Object {
            id,
            shape: Shape::default_cylinder(d),
            position,
            yaw: 0.0,
            mass: d.mass,
            friction,
        };
        Scene {
            name: name.to_string(),
            shelf: Shelf::from_config(&config.shelf),
            pusher: PusherStart::from_config(config),
            target: object(0, target, d.target_friction),
            obstacles: obstacles
                .iter()
                .enumerate()
                .map(|(i, &p)| object(i as u32 + 1, p, d.obstacle_friction))
                .collect(),
        }
    }
}

impl PusherStart {
    pub fn from_config(config: &Config) -> PusherStart {
        PusherStart { tip: config.pusher.start, height: config.pusher.height, yaw: 0.0, gripper_pose: None }
    }
}

/// The stick seen from above with its tip at `tip`, heading `yaw`: the back cylinder, the
/// middle cylinder and the finger, each a rectangle (a lying cylinder's outline).
pub fn stick_footprints(pusher: &PusherConfig, tip: Vec2, yaw: f64) -> [Footprint; 3] {
    let (s, c) = (libm::sin(yaw), libm::cos(yaw));
    let part = |from: f64, to: f64, half_width: f64| {
        // Distances along the axis are from the stick's origin, tip_offset behind the tip.
        let mid = (from + to) / 2.0 - pusher.tip_offset;
        Footprint::Rect { center: [tip[0] + mid * c, tip[1] + mid * s], half: [(to - from) / 2.0, half_width], yaw }
    };
    [
        part(pusher.back_extent[0], pusher.back_extent[1], pusher.back_radius),
        part(pusher.middle_extent[0], pusher.middle_extent[1], pusher.middle_radius),
        part(pusher.middle_extent[1], pusher.tip_offset, pusher.finger_width / 2.0),
    ]
}

/// How to read a scene file.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Shapes for the original format's obstacles.
    pub original_shapes: OriginalShapes,
}

/// A scene as loaded, with notes on anything the loader corrected.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    pub scene: Scene,
    /// One line per correction, naming the file, line and object.
    pub notes: Vec<String>,
}

/// Loads and validates a scene: TOML (`.toml`) or the original `config.txt` format (any
/// other extension).
pub fn load(path: &Path, config: &Config, options: LoadOptions) -> Result<Loaded, SceneError> {
    let file = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| SceneError::new(&file, None, SceneErrorKind::Io(e.to_string())))?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    if path.extension().is_some_and(|e| e == "toml") {
        parse_toml(&text, &file, &stem, config).map(|scene| Loaded { scene, notes: Vec::new() })
    } else {
        parse_original(&text, &file, &stem, config, options.original_shapes)
    }
}
