//! AprilTags seen by a calibrated camera, located in the robot's frame.
//!
//! - [`apriltag`]: the detector, a thin safe wrapper of the AprilTag C library.
//! - [`gray`]: the grey images it reads, from PNG or JPEG files.
//! - [`camera`]: the camera model of `camera.toml` (intrinsics, distortion, pose).
//! - [`tags_file`]: `tags.toml`, which id is the target, the obstacles, the calibration tags.
//! - [`locate`]: a tag's x, y, yaw from its corners' rays meeting its known plane.
//! - [`locator`]: one frame's tags, with their roles, in the robot frame.
//! - [`calibrate`]: the camera's pose from calibration tags of known position.
//! - [`tracker`]: smoothing, outlier rejection and staleness over frames.
//! - [`frames`]: where frames come from: image files, a V4L2 camera.
//! - [`render`]: synthetic frames of tags at known poses, for tests and benchmarks.
//!
//! Knows nothing of the pipeline's transport: the perception process wires it.
//!
//! A tag on a can's top, drawn as a camera 1.25 m above the table sees it, found and
//! located in the robot frame:
//!
//! ```
//! use vision::locator::{Locator, ObjectTops};
//! use vision::render::{render, look_at, Exposure, Table};
//! use vision::{Camera, DetectorOptions, Tags};
//!
//! let mut camera = Camera::pinhole(1280, 960, 1000.0);
//! camera.robot_from_camera = Some(look_at([0.8, -0.3, 1.25], [0.8, -0.3, 0.0], [1.0, 0.0, 0.0]));
//! let tags = Tags::parse("size = 0.045\ntarget = 0\nobstacles = [1, 2]\n").unwrap();
//! let tops = ObjectTops { target: 0.235, obstacle: 0.235 };
//! let mut locator = Locator::new(camera.clone(), tags, tops, DetectorOptions::default(), None).unwrap();
//!
//! // The frame: tag 0 on a can at (0.75, −0.25), turned 30°.
//! let pattern = vision::Detector::new(vision::Family::Tag36h11, DetectorOptions::default()).unwrap().pattern(0).unwrap();
//! let mut table = Table::new(0.0, 110);
//! table.add_can(pattern, [0.75, -0.25], 30f64.to_radians(), 0.235, 0.039, 0.045);
//! let frame = render(&camera, camera.robot_from_camera.as_ref().unwrap(), &table, &Exposure::default());
//!
//! let seen = locator.see(&frame, "frame").unwrap();
//! let t = &seen.tags[0];
//! assert_eq!((t.id, t.role), (0, vision::Role::Target));
//! assert!((t.position[0] - 0.75).abs() < 0.002 && (t.position[1] + 0.25).abs() < 0.002);
//! assert!((t.yaw.to_degrees() - 30.0).abs() < 1.0);
//! ```

pub mod apriltag;
pub mod calibrate;
pub mod camera;
pub mod frames;
pub mod gray;
pub mod locate;
pub mod locator;
pub mod render;
pub mod tags_file;
pub mod tracker;

pub use apriltag::{Detection, Detector, DetectorOptions, Family};
pub use camera::Camera;
pub use gray::GrayImage;
pub use locate::{locate_on_plane, Located};
pub use tags_file::{Role, Tags};
