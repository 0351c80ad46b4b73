//! One frame's tags in the robot frame: detection, roles from the tags file, each tag
//! located on its plane (an object's top, a calibration tag's known height).

use crate::apriltag::{Detection, Detector, DetectorError, DetectorOptions};
use crate::camera::Camera;
use crate::gray::GrayImage;
use crate::locate::{locate_on_plane, LocateError};
use crate::tags_file::{Role, Tags};
use nalgebra::Isometry3;

/// A tag seen and located.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeenTag {
    pub id: u32,
    pub role: Role,
    /// The tag's centre (robot frame, m): on the object's top for an object.
    pub position: [f64; 3],
    pub yaw: f64,
    pub margin: f64,
    pub hamming: u32,
    pub quality: f64,
}

/// What one frame shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FrameTags {
    /// Located tags, by id.
    pub tags: Vec<SeenTag>,
    /// Ids the tags file does not list (not located).
    pub unknown: Vec<u32>,
    /// Tags detected but not located, and why.
    pub rejected: Vec<LocateError>,
    /// Every detection, as the library made it (for pictures of the frame).
    pub detections: Vec<Detection>,
}

/// Where object tags lie when the tags file gives no `plane_z`: each role's top.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectTops {
    pub target: f64,
    pub obstacle: f64,
}

/// Tags narrower than this in the decimated frame start to be lost (px): the benchmark's
/// 35 px tags are all found at decimation 3 (12 px).
const MIN_DECIMATED_WIDTH: f64 = 12.0;

/// The width in pixels of the smallest tag of edge `size` lying at height `z` the camera
/// can see: at the farthest point of the plane in view (its image corners' and edges'
/// rays; a ray above the horizon counts as 3 m away).
pub fn smallest_tag_pixels(camera: &Camera, robot_from_camera: &Isometry3<f64>, z: f64, size: f64) -> f64 {
    let (w, h) = (camera.width as f64 - 1.0, camera.height as f64 - 1.0);
    let far = [[0.0, 0.0], [w, 0.0], [0.0, h], [w, h], [w / 2.0, 0.0], [w / 2.0, h], [0.0, h / 2.0], [w, h / 2.0]]
        .iter()
        .map(|&pixel| {
            camera
                .on_plane(robot_from_camera, pixel, z)
                .map_or(3.0, |p| robot_from_camera.inverse_transform_point(&p).z.min(3.0))
        })
        .fold(0.0f64, f64::max);
    camera.fx.min(camera.fy) * size / far.max(1e-3)
}

/// The coarsest decimation the library can do (2, 1.5 or 1; 2 is the measured default)
/// that keeps the smallest tag in view at least 12 px wide in the decimated frame.
pub fn decimation_for(smallest_pixels: f64) -> f32 {
    [2.0f32, 1.5].into_iter().find(|&d| smallest_pixels / d as f64 >= MIN_DECIMATED_WIDTH).unwrap_or(1.0)
}

/// Detector, camera and tags file together.
pub struct Locator {
    detector: Detector,
    camera: Camera,
    robot_from_camera: Isometry3<f64>,
    tags: Tags,
    tops: ObjectTops,
}

#[derive(Debug, thiserror::Error)]
pub enum LocatorError {
    #[error(transparent)]
    Detector(#[from] DetectorError),
    #[error("{0}")]
    Camera(String),
    #[error("{name}: the frame is {width}×{height} px, the camera file says {camera_width}×{camera_height}")]
    Size { name: String, width: usize, height: usize, camera_width: usize, camera_height: usize },
}

impl Locator {
    /// Needs a placed camera (`robot_from_camera`). A `quad_decimate` of None is chosen
    /// from the camera and the tags ([`decimation_for`] the smallest object tag in view).
    pub fn new(
        camera: Camera,
        tags: Tags,
        tops: ObjectTops,
        options: DetectorOptions,
        quad_decimate: Option<f32>,
    ) -> Result<Locator, LocatorError> {
        let robot_from_camera = camera.placed().map_err(LocatorError::Camera)?;
        // The lower top is the farther from the camera: its tags are the smaller.
        let top = tags.plane_z.unwrap_or(tops.target.min(tops.obstacle));
        let quad_decimate = quad_decimate
            .unwrap_or_else(|| decimation_for(smallest_tag_pixels(&camera, &robot_from_camera, top, tags.size)));
        let detector = Detector::new(tags.family, DetectorOptions { quad_decimate, ..options })?;
        Ok(Locator { detector, camera, robot_from_camera, tags, tops })
    }

    pub fn tags(&self) -> &Tags {
        &self.tags
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    /// The decimation the detector runs at.
    pub fn decimation(&self) -> f32 {
        self.detector.options().quad_decimate
    }

    /// The height tag `id` of `role` lies at.
    pub fn plane_of(&self, id: u32, role: Role) -> f64 {
        match role {
            Role::Calibration => self.tags.calibration_tag(id).map_or(0.0, |c| c.position[2]),
            Role::Target => self.tags.plane_z.unwrap_or(self.tops.target),
            Role::Obstacle => self.tags.plane_z.unwrap_or(self.tops.obstacle),
        }
    }

    /// The tags of `image` (named `name` in errors).
    pub fn see(&mut self, image: &GrayImage, name: &str) -> Result<FrameTags, LocatorError> {
        if (image.width(), image.height()) != (self.camera.width, self.camera.height) {
            return Err(LocatorError::Size {
                name: name.into(),
                width: image.width(),
                height: image.height(),
                camera_width: self.camera.width,
                camera_height: self.camera.height,
            });
        }
        let mut frame = FrameTags::default();
        let mut detections = self.detector.detect(image)?;
        detections.sort_by(|a, b| a.id.cmp(&b.id).then(b.margin.total_cmp(&a.margin)));
        frame.detections = detections.clone();
        for d in &detections {
            // Two reads of one id: the library found the tag twice or the scene has a
            // duplicate; neither can be trusted, so the weaker is dropped.
            if frame.tags.iter().any(|t| t.id == d.id) {
                continue;
            }
            let Some(role) = self.tags.role_of(d.id) else {
                if !frame.unknown.contains(&d.id) {
                    frame.unknown.push(d.id);
                }
                continue;
            };
            let z = self.plane_of(d.id, role);
            match locate_on_plane(&self.camera, &self.robot_from_camera, d, z, self.tags.size) {
                Ok(l) => frame.tags.push(SeenTag {
                    id: d.id,
                    role,
                    position: l.position,
                    yaw: l.yaw,
                    margin: l.margin,
                    hamming: l.hamming,
                    quality: l.quality,
                }),
                Err(e) => frame.rejected.push(e),
            }
        }
        Ok(frame)
    }
}
