//! A detected tag's pose in the robot frame, from the rays of its corners meeting the
//! known plane it lies on.
//!
//! A tag 40 px wide seen from a metre away is too small for a perspective-n-point pose:
//! its depth and tilt come out centimetres and degrees off. Its plane is known (a can's
//! top, the table), so each corner's ray is intersected with that plane instead, and the
//! only unknowns left, x, y and yaw, are as good as the corners' pixels.

use crate::apriltag::Detection;
use crate::camera::Camera;
use nalgebra::{Isometry3, Point3};

/// A tag located on its plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Located {
    pub id: u32,
    /// The tag's centre, on its plane (robot frame, m).
    pub position: [f64; 3],
    /// The direction of the printed tag's x axis (to its right), about z (rad, (−π, π]).
    pub yaw: f64,
    pub margin: f64,
    pub hamming: u32,
    /// In [0, 1]: the decision margin (full at 100), halved per corrected bit.
    pub quality: f64,
    /// The mean of the four edges measured on the plane (m).
    pub edge: f64,
}

/// Why a detection was not located.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LocateError {
    #[error("tag {id}: a corner's ray does not meet the plane z = {z} m in front of the camera")]
    OffPlane { id: u32, z: f64 },
    /// The corners on the plane do not make the tag's square: it is not on this plane
    /// (tilted, on another object, half hidden and misread).
    #[error("tag {id}: its corners on the plane z = {z} m make edges of {min:.3} to {max:.3} m, not the tag's {size:.3} m square")]
    NotSquare { id: u32, z: f64, min: f64, max: f64, size: f64 },
}

impl LocateError {
    /// The tag it is about.
    pub fn id(&self) -> u32 {
        match self {
            LocateError::OffPlane { id, .. } | LocateError::NotSquare { id, .. } => *id,
        }
    }
}

/// Edges measured on the plane may differ from the tag's size by this fraction: a
/// corner's pixel error at 1.25 m is about a millimetre, 2 % of a 45 mm tag; a tag on a
/// plane 5 cm off measures 4 % off; a misread quad is far more.
pub const EDGE_TOLERANCE: f64 = 0.12;

/// Locates `detection`, a tag of edge `size` lying flat at height `z`.
pub fn locate_on_plane(
    camera: &Camera,
    robot_from_camera: &Isometry3<f64>,
    detection: &Detection,
    z: f64,
    size: f64,
) -> Result<Located, LocateError> {
    let id = detection.id;
    let on_plane =
        |pixel: [f64; 2]| camera.on_plane(robot_from_camera, pixel, z).ok_or(LocateError::OffPlane { id, z });
    let mut corners = [Point3::origin(); 4];
    for (c, pixel) in corners.iter_mut().zip(&detection.corners) {
        *c = on_plane(*pixel)?;
    }
    let centre = on_plane(detection.center)?;
    let edges: [f64; 4] = std::array::from_fn(|k| (corners[(k + 1) % 4] - corners[k]).norm());
    let (min, max) = edges.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &e| (lo.min(e), hi.max(e)));
    // The diagonals of a square are equal; a parallelogram's are not.
    let diagonals = [(corners[2] - corners[0]).norm(), (corners[3] - corners[1]).norm()];
    let skew = (diagonals[0] - diagonals[1]).abs() / std::f64::consts::SQRT_2;
    if (min - size).abs() > EDGE_TOLERANCE * size
        || (max - size).abs() > EDGE_TOLERANCE * size
        || skew > EDGE_TOLERANCE * size
    {
        return Err(LocateError::NotSquare { id, z, min, max, size });
    }
    // The x axis: from the left edge's midpoint to the right edge's (corners 0, 3 are
    // the left ones).
    let x_axis = (corners[1] - corners[0]) + (corners[2] - corners[3]);
    let yaw = x_axis.y.atan2(x_axis.x);
    let quality = (detection.margin / 100.0).clamp(0.0, 1.0) * 0.5f64.powi(detection.hamming as i32);
    Ok(Located {
        id,
        position: [centre.x, centre.y, centre.z],
        yaw,
        margin: detection.margin,
        hamming: detection.hamming,
        quality,
        edge: edges.iter().sum::<f64>() / 4.0,
    })
}
