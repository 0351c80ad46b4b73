//! `phim-perception`: the perception bridge process. Publishes `TagPoses` from a source —
//! the twin's ground truth, a scene file (a static world), a recorded log (each at a fixed
//! rate), a camera or a directory of its frames (AprilTags located in the robot frame) —
//! as imperfect as asked, and optionally records what it published.

use crate::{log, Degrade, Imperfection};
use shm_types::process::{self, ipc_error};
use shm_types::services::Services;
use shm_types::TagPoses;
use std::io::Write;
use std::path::PathBuf;

use crate::camera::{CameraPerception, Heights, TwinCamera};
use std::path::Path;
use std::time::{Duration, Instant};
use vision::frames::{Files, FrameSource};
use vision::tracker::TrackerOptions;
use world::scene::{self, LoadOptions};
use world::Config;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Service name prefix (one pipeline per prefix).
    #[arg(long, default_value = "phim")]
    pub prefix: String,
    /// The source: `sim` (the twin's ground truth, on the same prefix), `scene FILE` (a
    /// static world from a scene file), `replay FILE` (a tag log written by --record),
    /// `camera` (AprilTags from the V4L2 device --device), `frames DIR` (AprilTags in
    /// the directory's .png/.jpg images, by name, one per period) or `twin-camera` (the
    /// twin's ground truth drawn as the camera would see it, then detected: the camera
    /// path without a camera). The last three need --camera and --tags.
    #[arg(long, num_args = 1..=2, value_names = ["KIND", "FILE"], required = true)]
    pub source: Vec<String>,
    /// The camera model (camera.toml: intrinsics, distortion, robot_from_camera; see
    /// `phim calibrate`), for `--source camera`, `frames` and `twin-camera`.
    #[arg(long, value_name = "FILE")]
    pub camera: Option<PathBuf>,
    /// The tags file (tags.toml: family, size, plane, target, obstacles, calibration).
    #[arg(long, value_name = "FILE")]
    pub tags: Option<PathBuf>,
    /// The V4L2 device of `--source camera`.
    #[arg(long, value_name = "PATH", default_value = "/dev/video0")]
    pub device: PathBuf,
    /// The AprilTag detector's worker threads.
    #[arg(long, default_value_t = 1)]
    pub detector_threads: usize,
    /// The AprilTag detector finds quads on the frame decimated by this (1: full
    /// resolution, slowest; the corners are refined at full resolution either way).
    /// 1.5 or a whole number. Default: 2, or 1.5 or 1 where the smallest tag in view would
    /// be under 12 px wide decimated (a low-resolution camera, small tags, a far table).
    #[arg(long)]
    pub decimate: Option<f32>,
    /// Camera tags tracked over frames (smoothing, jumps held back, staleness: the three
    /// options below) or each frame published as it is, as `phim tags` prints it. `auto`:
    /// on for `camera` and `twin-camera`, off for `frames` (a directory of frames that
    /// need not be a sequence).
    #[arg(long, default_value = "auto", value_parser = ["auto", "on", "off"])]
    pub tracking: String,
    /// Camera tags: the weight of a new sighting in a tag's smoothed pose, in (0, 1] (1:
    /// no smoothing).
    #[arg(long, default_value_t = TrackerOptions::default().smoothing)]
    pub smoothing: f64,
    /// Camera tags: a sighting this far (m) from the tag's pose is held back until 3 in a
    /// row agree (a misread is never taken; a can moved under the arm is, a little late).
    #[arg(long, default_value_t = TrackerOptions::default().jump)]
    pub jump: f64,
    /// Camera tags: a tag not seen this long (s) is flagged stale, its last pose kept; a
    /// stale target holds the planner.
    #[arg(long, default_value_t = TrackerOptions::default().stale_after)]
    pub stale_after: f64,
    /// A config file (see `phim --config`): the shelf and objects a `scene FILE` source
    /// fills in.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    pub rate: f64,
    /// Noise σ on x and y (m).
    #[arg(long, default_value_t = 0.0)]
    pub sigma: f64,
    /// Noise σ on yaw (rad).
    #[arg(long, default_value_t = 0.0)]
    pub sigma_yaw: f64,
    /// Probability that a frame is dropped.
    #[arg(long, default_value_t = 0.0)]
    pub dropout: f64,
    /// Latency between capture and publication (s).
    #[arg(long, default_value_t = 0.0)]
    pub latency: f64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write every published frame to this tag log.
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Stop after this long (s); default: run until signalled (a replay stops at its end).
    #[arg(long)]
    pub max_seconds: Option<f64>,
    /// Run this many times faster than real time (tests): every period and timeout is
    /// divided by it, the pipeline's own clock runs that much faster.
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
}

/// Where the camera path's frames come from.
enum Frames {
    Source(Box<dyn FrameSource>),
    /// The twin's ground truth drawn as the camera would see it.
    Twin(Box<TwinCamera>),
}

enum Source {
    Sim,
    Scene(Box<world::Scene>),
    Replay(Vec<TagPoses>),
    /// Frames from a camera, files or the twin drawn, and what sees their tags.
    Images {
        frames: Frames,
        perception: Box<CameraPerception>,
        device: bool,
    },
}

impl Source {
    /// `--source KIND [FILE]`, its file read (a scene filled in from `config`).
    fn from_args(args: &Args, config: &Config) -> Result<Source, String> {
        let source = &args.source;
        match (source[0].as_str(), source.get(1).map(PathBuf::from)) {
            ("camera", None) | ("frames", Some(_)) => {
                let perception = camera_perception(args, config)?;
                let camera = perception.locator().camera();
                let (frames, device): (Box<dyn FrameSource>, bool) = match source.get(1) {
                    None => (
                        Box::new(
                            vision::frames::v4l2::Camera::open(&args.device, camera.width as u32, camera.height as u32)
                                .map_err(|e| e.to_string())?,
                        ),
                        true,
                    ),
                    Some(dir) => (Box::new(Files::directory(Path::new(dir)).map_err(|e| e.to_string())?), false),
                };
                Ok(Source::Images { frames: Frames::Source(frames), perception: Box::new(perception), device })
            }
            ("twin-camera", None) => {
                let perception = camera_perception(args, config)?;
                let locator = perception.locator();
                let twin = TwinCamera::new(
                    locator.camera().clone(),
                    locator.tags().clone(),
                    Heights::of(config),
                    config.objects.radius,
                )?;
                Ok(Source::Images {
                    frames: Frames::Twin(Box::new(twin)),
                    perception: Box::new(perception),
                    device: false,
                })
            }
            ("sim", None) => Ok(Source::Sim),
            ("scene", Some(path)) => Ok(Source::Scene(Box::new(
                scene::load(&path, config, LoadOptions::default()).map_err(|e| e.to_string())?.scene,
            ))),
            ("replay", Some(path)) => {
                let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
                Ok(Source::Replay(log::parse(&text, &path.display().to_string()).map_err(|e| e.to_string())?))
            }
            (kind, _) => Err(format!(
                "--source {kind}: expected `sim`, `scene FILE`, `replay FILE`, `camera`, `frames DIR` or `twin-camera`"
            )),
        }
    }

    /// What the source shows at frame `tick` (numbered `seq`, stamped `now`): None at the
    /// end of a replay, Some(None) when there is nothing to see yet (no twin).
    fn frame(
        &mut self,
        tick: u32,
        seq: u64,
        now: Duration,
        latest_truth: Option<TagPoses>,
    ) -> Option<Option<TagPoses>> {
        let stamp_ns = now.as_nanos() as u64;
        match self {
            Source::Sim => Some(latest_truth.map(|t| TagPoses { seq, stamp_ns, ..t })),
            Source::Scene(s) => Some(Some(crate::tags_of(s, seq, stamp_ns))),
            Source::Replay(frames) => frames.get(tick as usize).map(|f| Some(*f)),
            Source::Images { .. } => unreachable!("image frames come through `image_frame`"),
        }
    }

    /// The next image's tags, stamped when it arrived (`clock`, the pipeline's); None at
    /// the end of the files, Some(None) for a frame that could not be read (said, skipped).
    fn image_frame(
        &mut self,
        seq: u64,
        clock: &dyn Fn() -> Duration,
        timing: &mut Timing,
        latest_truth: Option<TagPoses>,
    ) -> Option<Option<TagPoses>> {
        let Source::Images { frames, perception, .. } = self else { return None };
        let frame = match frames {
            Frames::Source(source) => source.next_frame()?,
            Frames::Twin(twin) => match latest_truth {
                Some(truth) => Ok(twin.render(&truth)),
                // Nothing to see before the twin's first ground truth.
                None => return Some(None),
            },
        };
        let located = Instant::now();
        // Stamped with the moment it was captured, on the pipeline's clock.
        let now = clock().saturating_sub(frame.as_ref().map_or(Duration::ZERO, |f| f.captured.elapsed()));
        let seen = frame.map_err(|e| e.to_string()).and_then(|f| {
            let seen = perception.frame(&f.image, &f.name, now.as_secs_f64(), seq, now.as_nanos() as u64);
            seen.map(|s| (s, f.captured)).map_err(|e| e.to_string())
        });
        match seen {
            Ok(((poses, _, notices), captured)) => {
                for n in notices {
                    eprintln!("phim-perception: {n}");
                }
                timing.arrived = Some(captured);
                if timing.detection.len() < Timing::KEPT {
                    timing.detection.push(located.elapsed().as_secs_f64());
                }
                Some(Some(poses))
            }
            // A frame that cannot be read is skipped, said; the next may be fine.
            Err(e) => {
                eprintln!("phim-perception: {e}: frame skipped");
                Some(None)
            }
        }
    }
}

/// Image frames' costs: decoding and locating their tags, and arrival to publication.
#[derive(Default)]
struct Timing {
    arrived: Option<Instant>,
    /// Per frame (s), of the first `Timing::KEPT` frames.
    detection: Vec<f64>,
    published: Vec<f64>,
}

impl Timing {
    /// Frames whose costs are kept: 9 hours at 30 Hz, 8 MB a series at most.
    const KEPT: usize = 1_000_000;

    fn summary(&self) -> Option<String> {
        let stats = |v: &[f64]| {
            let mut s = v.to_vec();
            s.sort_by(f64::total_cmp);
            let at = |p: f64| s[((s.len() - 1) as f64 * p).round() as usize] * 1e3;
            format!("median {:.1} ms, p99 {:.1} ms", at(0.5), at(0.99))
        };
        (!self.published.is_empty()).then(|| {
            format!(
                "{} frames: tags located in {}; frame to TagPoses published in {}",
                self.published.len(),
                stats(&self.detection),
                stats(&self.published)
            )
        })
    }
}

/// The camera and tags files of `--source camera`, `frames` or `twin-camera`, read and
/// checked, and the tracking asked for.
pub fn camera_perception(args: &Args, config: &Config) -> Result<CameraPerception, String> {
    let need = |p: &Option<PathBuf>, what: &str| {
        p.clone().ok_or_else(|| format!("--source {} needs --{what} FILE", args.source[0]))
    };
    let camera = vision::Camera::load(&need(&args.camera, "camera")?).map_err(|e| e.to_string())?;
    let tags = vision::Tags::load(&need(&args.tags, "tags")?).map_err(|e| e.to_string())?;
    if let Some(d) = args.decimate.filter(|d| !(d.is_finite() && (1.0..=8.0).contains(d))) {
        return Err(format!("--decimate {d}: from 1 (full resolution) to 8"));
    }
    let detector = vision::DetectorOptions { threads: args.detector_threads, ..Default::default() };
    if !(args.smoothing > 0.0 && args.smoothing <= 1.0) {
        return Err(format!("--smoothing {}: the weight of a new sighting must be in (0, 1]", args.smoothing));
    }
    if !(args.jump.is_finite() && args.jump > 0.0 && args.stale_after.is_finite() && args.stale_after > 0.0) {
        return Err("--jump and --stale-after must be finite and > 0".into());
    }
    // The tracker's clock is the pipeline's: --stale-after is in its seconds.
    let tracked = match args.tracking.as_str() {
        "on" => true,
        "off" => false,
        _ => args.source[0] != "frames",
    };
    let tracking = tracked.then_some(TrackerOptions {
        smoothing: args.smoothing,
        jump: args.jump,
        stale_after: args.stale_after,
        ..TrackerOptions::default()
    });
    CameraPerception::new(camera, tags, Heights::of(config), detector, args.decimate, tracking).map_err(|e| {
        let path = args.camera.as_deref().map_or(String::new(), |p| format!("{}: ", p.display()));
        format!("{path}{e}")
    })
}

/// The imperfections asked for, checked.
fn imperfection(args: &Args) -> Result<Imperfection, String> {
    if !(args.rate.is_finite() && args.rate > 0.0 && args.rate <= 1000.0) {
        return Err("--rate must be 0 to 1000 frames per second".into());
    }
    let ok = |v: f64| v.is_finite() && v >= 0.0;
    if !(ok(args.sigma) && ok(args.sigma_yaw) && ok(args.latency) && (0.0..=1.0).contains(&args.dropout)) {
        return Err("--sigma, --sigma-yaw and --latency must be finite and ≥ 0, --dropout in [0, 1]".into());
    }
    process::check_time_scale(args.time_scale)?;
    Ok(Imperfection {
        sigma: [args.sigma, args.sigma, 0.0, args.sigma_yaw],
        dropout: args.dropout,
        latency: args.latency,
    })
}

/// The `--record` log, its header written.
fn open_record(path: Option<&std::path::Path>) -> Result<Option<std::fs::File>, String> {
    let Some(p) = path else { return Ok(None) };
    let mut f = std::fs::File::create(p).map_err(|e| format!("{}: {e}", p.display()))?;
    writeln!(f, "{}", log::HEADER).map_err(|e| e.to_string())?;
    Ok(Some(f))
}

pub fn run(args: &Args) -> Result<(), String> {
    let mut degrade = Degrade::new(imperfection(args)?, args.seed);
    let config = Config::load_or_default(args.config.as_deref()).map_err(|e| e.to_string())?;
    eprintln!("phim-perception: {}", Config::source_line(args.config.as_deref()));
    let mut source = Source::from_args(args, &config)?;
    let mut record = open_record(args.record.as_deref())?;

    let services = Services::with_prefix(&args.prefix);
    let node = process::node()?;
    let publisher = process::publisher::<TagPoses>(&node, &services.tag_poses)?;
    let truth = match source {
        Source::Sim | Source::Images { frames: Frames::Twin(_), .. } => {
            Some(process::control_subscriber::<TagPoses>(&node, &services.ground_truth)?)
        }
        _ => None,
    };
    let mut latest_truth: Option<TagPoses> = None;

    let period = Duration::from_secs_f64(1.0 / (args.rate * args.time_scale));
    let started = Instant::now();
    let mut tick: u32 = 0;
    // Frames published so far + 1: a camera's unreadable frame takes no number.
    let mut seq: u64 = 1;
    // A camera paces itself (capture waits for the next frame); the others run at --rate.
    let paced = !matches!(source, Source::Images { device: true, .. });
    let clock = || started.elapsed().mul_f64(args.time_scale);
    let mut timing = Timing::default();
    loop {
        // The pipeline's clock: real time times the scale.
        let now = started.elapsed().mul_f64(args.time_scale);
        if args.max_seconds.is_some_and(|m| now.as_secs_f64() >= m) {
            break;
        }
        if let Some(sub) = &truth {
            while let Some(sample) = sub.receive().map_err(ipc_error)? {
                // The twin's truth is checked like any message; a bad one is skipped.
                if sample.validate().is_ok() {
                    latest_truth = Some(*sample);
                }
            }
        }
        let seen = if matches!(source, Source::Images { .. }) {
            source.image_frame(seq, &clock, &mut timing, latest_truth)
        } else {
            source.frame(tick, seq, now, latest_truth)
        };
        let Some(seen) = seen else { break };
        seq += seen.is_some() as u64;
        for frame in seen.iter().flat_map(|t| degrade.step(t, now.as_secs_f64())) {
            process::send(&publisher, frame)?;
            if let Some(arrived) = timing.arrived.take().filter(|_| timing.published.len() < Timing::KEPT) {
                timing.published.push(arrived.elapsed().as_secs_f64());
            }
            if let Some(f) = record.as_mut() {
                f.write_all(log::format_frame(&frame).as_bytes()).map_err(|e| e.to_string())?;
            }
        }
        tick += 1;
        // Absolute deadlines: the k-th frame at k periods, whatever the last one cost.
        let next = period * tick;
        let wait = if paced { next.saturating_sub(started.elapsed()) } else { Duration::ZERO };
        if node.wait(wait).is_err() {
            break;
        }
    }
    if let Some(summary) = timing.summary() {
        eprintln!("phim-perception: {summary}");
    }
    Ok(())
}
