//! The camera as a perception source: each frame's tags located in the robot frame
//! ([`vision::locator`]), tracked over frames ([`vision::tracker`]), and made a
//! `TagPoses` of the objects, their centres below the tags on their tops.
//!
//! What a person watching needs to know is returned as notices, each said once when it
//! becomes true: an id the tags file does not list, the target lost and found again.

use shm_types::{role, tag_flags, Tag, TagPoses, MAX_TAGS};
use vision::locator::{FrameTags, Locator, LocatorError, ObjectTops};
use vision::tracker::{Sighting, Track, Tracker, TrackerOptions};
use vision::{Camera, DetectorOptions, GrayImage, Role, Tags};
use world::Config;

/// Where each role's tags lie and how tall the objects under them are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Heights {
    pub table_top_z: f64,
    pub target: f64,
    pub obstacle: f64,
}

impl Heights {
    /// The config's objects on the config's table.
    pub fn of(config: &Config) -> Heights {
        let h = config.objects.height;
        Heights { table_top_z: config.shelf.table_top_z, target: h, obstacle: h }
    }

    pub fn tops(&self) -> ObjectTops {
        ObjectTops { target: self.table_top_z + self.target, obstacle: self.table_top_z + self.obstacle }
    }
}

/// Frames in, `TagPoses` out.
pub struct CameraPerception {
    locator: Locator,
    /// None: each frame stands alone (what `phim tags` prints of it).
    tracker: Option<Tracker>,
    heights: Heights,
    /// Unknown ids already reported.
    reported_unknown: Vec<u32>,
    /// Whether the target was seen (fresh) in the last frame; None before the first.
    target_seen: Option<bool>,
}

impl CameraPerception {
    /// `quad_decimate`: None to choose it from the camera and the tags' size. `tracking`:
    /// None publishes each frame's tags as they are (no smoothing, no memory).
    pub fn new(
        camera: Camera,
        tags: Tags,
        heights: Heights,
        detector: DetectorOptions,
        quad_decimate: Option<f32>,
        tracking: Option<TrackerOptions>,
    ) -> Result<CameraPerception, LocatorError> {
        Ok(CameraPerception {
            locator: Locator::new(camera, tags, heights.tops(), detector, quad_decimate)?,
            tracker: tracking.map(Tracker::new),
            heights,
            reported_unknown: Vec::new(),
            target_seen: None,
        })
    }

    pub fn locator(&self) -> &Locator {
        &self.locator
    }

    /// Frame `seq`, captured at `now` (s; `stamp_ns` on the wire): what it publishes and
    /// the notices it raises.
    pub fn frame(
        &mut self,
        image: &GrayImage,
        name: &str,
        now: f64,
        seq: u64,
        stamp_ns: u64,
    ) -> Result<(TagPoses, FrameTags, Vec<String>), LocatorError> {
        let seen = self.locator.see(image, name)?;
        let mut notices = Vec::new();
        for id in &seen.unknown {
            if !self.reported_unknown.contains(id) {
                self.reported_unknown.push(*id);
                notices.push(format!("{name}: tag {id} is not in the tags file: ignored (said once)"));
            }
        }
        let sightings: Vec<Sighting> = seen
            .tags
            .iter()
            .filter(|t| t.role != Role::Calibration)
            .map(|t| Sighting { id: t.id, position: t.position, yaw: t.yaw, quality: t.quality })
            .collect();
        let tracks: Vec<Track> = match &mut self.tracker {
            Some(tracker) => tracker.update(now, &sightings),
            None => sightings.iter().map(|s| Track::first(s, now)).collect(),
        };
        let tags = self.locator.tags();
        let mut frame = TagPoses::empty(seq, stamp_ns);
        for track in tracks.iter().take(MAX_TAGS) {
            let (code, height) = match tags.role_of(track.id) {
                Some(Role::Target) => (role::TARGET, self.heights.target),
                Some(Role::Obstacle) => (role::OBSTACLE, self.heights.obstacle),
                _ => continue,
            };
            let [x, y, z] = track.position;
            frame.tags[frame.count as usize] = Tag {
                id: track.id,
                role: code,
                x,
                y,
                z: z - height / 2.0,
                yaw: track.yaw,
                quality: track.quality.clamp(0.0, 1.0),
                flags: if track.stale { tag_flags::STALE } else { 0 },
                _reserved: 0,
            };
            frame.count += 1;
        }
        let target = tags.target;
        let fresh = tracks.iter().any(|t| t.id == target && !t.stale);
        match (self.target_seen, fresh) {
            (None | Some(true), false) if tracks.iter().all(|t| t.id != target) => notices.push(format!(
                "{name}: the target (tag {target}) is not seen: the planner holds until it is"
            )),
            (Some(true), false) => notices.push(format!(
                "{name}: the target (tag {target}) has not been seen for {:.1} s: its last pose is kept, flagged stale; the planner holds",
                self.tracker.as_ref().map_or(0.0, |t| t.options.stale_after)
            )),
            (Some(false), true) => notices.push(format!("{name}: the target (tag {target}) is seen again")),
            _ => {}
        }
        self.target_seen = Some(fresh);
        Ok((frame, seen, notices))
    }
}

/// The twin seen through a camera: its ground truth drawn as a camera frame (a light disc
/// for each object's top, its tag on it, the table around), with sensor noise, for the
/// camera path to run whole without a camera. The arm is not drawn: it hides no tag.
pub struct TwinCamera {
    /// Placed (checked by `new`).
    camera: Camera,
    patterns: vision::Detector,
    tags: Tags,
    heights: Heights,
    radius: f64,
    frames: u64,
}

impl TwinCamera {
    pub fn new(camera: Camera, tags: Tags, heights: Heights, radius: f64) -> Result<TwinCamera, String> {
        camera.placed()?;
        let patterns = vision::Detector::new(tags.family, DetectorOptions::default()).map_err(|e| e.to_string())?;
        Ok(TwinCamera { camera, patterns, tags, heights, radius, frames: 0 })
    }

    /// The frame the camera would take of `truth` (objects' centres, as the twin gives).
    pub fn render(&mut self, truth: &TagPoses) -> vision::frames::Frame {
        let captured = std::time::Instant::now();
        let mut table = vision::render::Table::new(self.heights.table_top_z, 110);
        for t in truth.tags().iter().filter(|t| t.role != role::WALL) {
            let height = if t.role == role::TARGET { self.heights.target } else { self.heights.obstacle };
            // Only ids the family has can be printed.
            let Ok(pattern) = self.patterns.pattern(t.id) else { continue };
            table.add_can(pattern, [t.x, t.y], t.yaw, t.z + height / 2.0, self.radius, self.tags.size);
        }
        self.frames += 1;
        // One ray a pixel: the tags are 35 px wide, the corners still sub-pixel.
        let exposure = vision::render::Exposure { supersample: 1, noise: 2.0, seed: self.frames, ..Default::default() };
        let pose = self.camera.robot_from_camera.as_ref().expect("placed: checked by TwinCamera::new");
        let image = vision::render::render(&self.camera, pose, &table, &exposure);
        vision::frames::Frame { image, name: format!("twin camera #{}", self.frames), captured }
    }
}
