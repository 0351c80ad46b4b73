//! A camera over the table and cans with tags on their tops, as the issue's example
//! files describe them: rendered frames of known truth.
#![allow(dead_code)]

use nalgebra::Isometry3;
use vision::render::{Exposure, Table};
use vision::{Camera, Detector};

pub const CAMERA_TOML: &str = r#"
width = 1280
height = 960
fx = 1000.0
fy = 1000.0
cx = 643.5
cy = 477.5
distortion = [0.0, 0.0, 0.0, 0.0, 0.0]
[robot_from_camera]
translation = [0.60, -0.27, 1.25]
rotation = [-0.699, 0.699, -0.105, 0.105]
"#;

pub const TAGS_TOML: &str = r#"
family = "tag36h11"
size = 0.045
plane_z = 0.235
target = 0
obstacles = [1, 2, 3, 4, 5, 6, 7]
calibration = [
  { id = 20, position = [0.45, -0.55, 0.0] },
  { id = 21, position = [0.95, -0.60, 0.0] },
  { id = 22, position = [0.95, 0.05, 0.0] },
  { id = 23, position = [0.45, 0.02, 0.0] },
  { id = 24, position = [0.70, -0.25, 0.0] },
]
"#;

pub fn camera() -> Camera {
    Camera::parse(CAMERA_TOML).expect("the example camera")
}

pub fn pose(camera: &Camera) -> Isometry3<f64> {
    camera.robot_from_camera.expect("placed")
}

/// A tag on a can's top: where and how it is turned.
#[derive(Clone, Copy, Debug)]
pub struct Can {
    pub id: u32,
    pub xy: [f64; 2],
    pub yaw: f64,
}

pub const CAN_RADIUS: f64 = 0.039;
pub const TOP: f64 = 0.235;

/// Cans spread over the part of the table the camera sees, each turned differently.
pub fn cans() -> Vec<Can> {
    [
        (0, [0.80, -0.30], 0.3),
        (1, [0.62, -0.42], -1.2),
        (2, [0.70, -0.12], 2.5),
        (3, [1.05, -0.45], 0.0),
        (4, [0.55, -0.20], -2.9),
        (5, [1.12, -0.10], 1.57),
        (6, [0.72, -0.55], -0.6),
        (7, [0.60, 0.00], 0.9),
    ]
    .into_iter()
    .map(|(id, xy, yaw)| Can { id, xy, yaw })
    .collect()
}

/// A table of `cans` (white tops, a tag on each) and flat calibration tags on the table.
pub fn table(detector: &Detector, cans: &[Can], calibration: &[(u32, [f64; 3], f64)]) -> Table {
    let mut table = Table::new(0.0, 110);
    for c in cans {
        table.add_can(detector.pattern(c.id).expect("a tag36h11 id"), c.xy, c.yaw, TOP, CAN_RADIUS, 0.045);
    }
    for &(id, centre, yaw) in calibration {
        table.add_tag(detector.pattern(id).expect("an id"), centre, yaw, 0.045);
    }
    table
}

pub fn sharp() -> Exposure {
    Exposure::default()
}

pub fn wrap(a: f64) -> f64 {
    let t = a.rem_euclid(std::f64::consts::TAU);
    if t > std::f64::consts::PI {
        t - std::f64::consts::TAU
    } else {
        t
    }
}
