//! The camera model of `camera.toml`: pinhole intrinsics, the distortion of OpenCV's
//! five-parameter model (k1, k2, p1, p2, k3), and where the camera is
//! (`robot_from_camera`). Camera frame: x right, y down, z forward; robot frame: x into
//! the shelf, y left, z up; metres and radians.

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// `camera.toml`, as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    width: usize,
    height: usize,
    fx: f64,
    fy: f64,
    cx: f64,
    cy: f64,
    #[serde(default)]
    distortion: [f64; 5],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    robot_from_camera: Option<PoseFile>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseFile {
    translation: [f64; 3],
    /// Quaternion x, y, z, w.
    rotation: [f64; 4],
}

/// Why a camera file was refused.
#[derive(Debug, thiserror::Error)]
pub enum CameraError {
    #[error("{}: {source}", .path.display())]
    Read { path: PathBuf, source: std::io::Error },
    #[error("{}: {why}", .path.display())]
    Invalid { path: PathBuf, why: String },
}

/// A calibrated camera.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub width: usize,
    pub height: usize,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    /// k1, k2, p1, p2, k3.
    pub distortion: [f64; 5],
    /// Where the camera is; None before calibration.
    pub robot_from_camera: Option<Isometry3<f64>>,
}

impl Camera {
    /// An undistorted camera of these intrinsics, not yet placed.
    pub fn pinhole(width: usize, height: usize, f: f64) -> Camera {
        Camera {
            width,
            height,
            fx: f,
            fy: f,
            cx: (width as f64 - 1.0) / 2.0,
            cy: (height as f64 - 1.0) / 2.0,
            distortion: [0.0; 5],
            robot_from_camera: None,
        }
    }

    pub fn load(path: &Path) -> Result<Camera, CameraError> {
        let text = std::fs::read_to_string(path).map_err(|source| CameraError::Read { path: path.into(), source })?;
        Camera::parse(&text).map_err(|why| CameraError::Invalid { path: path.into(), why })
    }

    /// Parses and checks `camera.toml` text.
    pub fn parse(text: &str) -> Result<Camera, String> {
        let file: CameraFile = toml::from_str(text).map_err(|e| e.to_string())?;
        let finite =
            |name: &str, v: f64| if v.is_finite() { Ok(()) } else { Err(format!("{name} = {v} is not finite")) };
        if file.width == 0 || file.height == 0 || file.width > 32767 || file.height > 32767 {
            return Err(format!("an image of {}×{} px: width and height must be 1 to 32767", file.width, file.height));
        }
        for (name, v) in [("fx", file.fx), ("fy", file.fy)] {
            finite(name, v)?;
            if v <= 0.0 {
                return Err(format!("{name} = {v}: the focal length must be > 0 (px)"));
            }
        }
        finite("cx", file.cx)?;
        finite("cy", file.cy)?;
        for (k, v) in file.distortion.iter().enumerate() {
            finite(&format!("distortion[{k}]"), *v)?;
        }
        let robot_from_camera = file.robot_from_camera.map(pose_of).transpose()?;
        Ok(Camera {
            width: file.width,
            height: file.height,
            fx: file.fx,
            fy: file.fy,
            cx: file.cx,
            cy: file.cy,
            distortion: file.distortion,
            robot_from_camera,
        })
    }

    /// The `camera.toml` text of this camera.
    pub fn to_toml(&self) -> String {
        let file = CameraFile {
            width: self.width,
            height: self.height,
            fx: self.fx,
            fy: self.fy,
            cx: self.cx,
            cy: self.cy,
            distortion: self.distortion,
            robot_from_camera: self.robot_from_camera.map(|p| {
                let q = p.rotation.into_inner();
                PoseFile {
                    translation: [p.translation.x, p.translation.y, p.translation.z],
                    rotation: [q.i, q.j, q.k, q.w],
                }
            }),
        };
        toml::to_string(&file).expect("a camera file always serialises")
    }

    /// The pose, or an error saying how to get one.
    pub fn placed(&self) -> Result<Isometry3<f64>, String> {
        self.robot_from_camera
            .ok_or_else(|| "no [robot_from_camera]: the camera is not calibrated (run `phim calibrate`)".to_string())
    }

    /// Undistorted normalised coordinates (x/z, y/z) to pixel coordinates.
    pub fn pixel_of_normalized(&self, [x, y]: [f64; 2]) -> [f64; 2] {
        let [xd, yd] = self.distort([x, y]);
        [self.fx * xd + self.cx, self.fy * yd + self.cy]
    }

    /// Pixel coordinates to undistorted normalised coordinates.
    pub fn normalized_of_pixel(&self, [u, v]: [f64; 2]) -> [f64; 2] {
        let distorted = [(u - self.cx) / self.fx, (v - self.cy) / self.fy];
        self.undistort(distorted)
    }

    fn distort(&self, [x, y]: [f64; 2]) -> [f64; 2] {
        let [k1, k2, p1, p2, k3] = self.distortion;
        let r2 = x * x + y * y;
        let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
        [
            x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
            y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y,
        ]
    }

    /// Inverts [`Self::distort`] by fixed-point iteration (OpenCV's scheme), which
    /// converges for the mild distortion of a colour camera's lens.
    fn undistort(&self, distorted: [f64; 2]) -> [f64; 2] {
        if self.distortion == [0.0; 5] {
            return distorted;
        }
        let [k1, k2, p1, p2, k3] = self.distortion;
        let [xd, yd] = distorted;
        let (mut x, mut y) = (xd, yd);
        for _ in 0..20 {
            let r2 = x * x + y * y;
            let radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
            let dx = 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
            let dy = p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
            x = (xd - dx) / radial;
            y = (yd - dy) / radial;
        }
        [x, y]
    }

    /// The pixel a robot-frame point projects to, or None behind the camera.
    pub fn project(&self, robot_from_camera: &Isometry3<f64>, point: &Point3<f64>) -> Option<[f64; 2]> {
        let p = robot_from_camera.inverse_transform_point(point);
        (p.z > 1e-9).then(|| self.pixel_of_normalized([p.x / p.z, p.y / p.z]))
    }

    /// The robot-frame point where the ray through `pixel` meets the plane z = `z`, or
    /// None where it does not (parallel, or behind the camera).
    pub fn on_plane(&self, robot_from_camera: &Isometry3<f64>, pixel: [f64; 2], z: f64) -> Option<Point3<f64>> {
        let [x, y] = self.normalized_of_pixel(pixel);
        let direction = robot_from_camera.rotation * Vector3::new(x, y, 1.0);
        let origin = robot_from_camera.translation.vector;
        if direction.z.abs() < 1e-12 {
            return None;
        }
        let s = (z - origin.z) / direction.z;
        (s > 0.0).then(|| Point3::from(origin + direction * s))
    }
}

fn pose_of(p: PoseFile) -> Result<Isometry3<f64>, String> {
    for (k, v) in p.translation.iter().chain(&p.rotation).enumerate() {
        if !v.is_finite() {
            return Err(format!("robot_from_camera: value {k} ({v}) is not finite"));
        }
    }
    let [x, y, z, w] = p.rotation;
    let q = Quaternion::new(w, x, y, z);
    let norm = q.norm();
    // Hand-written quaternions carry 3 or 4 digits; further off is a mistake, not rounding.
    if (norm - 1.0).abs() > 0.01 {
        return Err(format!(
            "robot_from_camera.rotation [{x}, {y}, {z}, {w}] has norm {norm:.4}: a unit quaternion (x, y, z, w) is expected"
        ));
    }
    let [tx, ty, tz] = p.translation;
    Ok(Isometry3::from_parts(Translation3::new(tx, ty, tz), UnitQuaternion::from_quaternion(q)))
}
