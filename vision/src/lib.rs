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
