//! `phim tags` (the tags of camera frames, in the robot frame) and `phim calibrate` (the
//! camera's pose from calibration tags).

use crate::{write_file, Failure};
use perception_bridge::camera::Heights;
use serde_json::json;
use std::path::PathBuf;
use vision::calibrate::{calibrate, sightings};
use vision::locator::{FrameTags, Locator};
use vision::{Camera, Detector, DetectorOptions, GrayImage, Tags};
use world::Config;

#[derive(clap::Args)]
#[command(after_help = "Each tag is located where the rays of its corners meet its plane: the tags file's \
    plane_z, else the top of the config's objects (table_top_z + objects.height); a calibration tag at \
    its listed height. position is the tag's centre in the robot frame (m), yaw its printed x axis \
    about z (rad). A frame with no tags is an empty list. An unreadable image is named on stderr, the \
    other frames still printed, and the exit status is 2.")]
pub struct TagsArgs {
    /// Images (PNG or JPEG), in the order given.
    #[arg(required = true, value_name = "FRAME")]
    frames: Vec<PathBuf>,
    /// The camera model (camera.toml), calibrated (with robot_from_camera).
    #[arg(long, value_name = "CAMERA.toml")]
    camera: PathBuf,
    /// The tags file (tags.toml).
    #[arg(long, value_name = "TAGS.toml")]
    tags: PathBuf,
    /// JSON: {"frames": [{"file", "tags": [{"id", "role", "position", "yaw", "margin", …}], …}]}.
    #[arg(long)]
    json: bool,
    /// Write a picture of each frame with its tags outlined and labelled into this
    /// directory (FRAME's name, .svg; the frame embedded).
    #[arg(long, value_name = "DIR")]
    svg: Option<PathBuf>,
}

pub fn tags(args: &TagsArgs, config: &Config) -> Result<bool, Failure> {
    let camera = Camera::load(&args.camera)?;
    let tags = Tags::load(&args.tags)?;
    let mut locator = Locator::new(camera, tags, Heights::of(config).tops(), DetectorOptions::default(), None)
        .map_err(|e| Failure(format!("{}: {e}", args.camera.display())))?;
    let mut frames = Vec::new();
    let mut failed = Vec::new();
    for path in &args.frames {
        let name = path.display().to_string();
        let seen = GrayImage::load(path)
            .map_err(|e| e.to_string())
            .and_then(|image| locator.see(&image, &name).map(|seen| (image, seen)).map_err(|e| e.to_string()));
        match seen {
            Ok((image, seen)) => {
                if let Some(dir) = &args.svg {
                    let stem = path.file_stem().map_or("frame".into(), |s| s.to_string_lossy().into_owned());
                    write_file(
                        &dir.join(format!("{stem}.svg")),
                        &crate::svg::frame::tags_picture(&name, &image, &seen),
                    )?;
                }
                frames.push((name, seen));
            }
            Err(e) => {
                eprintln!("error: {e}");
                failed.push(name);
            }
        }
    }
    if args.json {
        let frames: Vec<_> = frames.iter().map(|(name, seen)| frame_json(name, seen)).collect();
        println!("{}", serde_json::to_string_pretty(&json!({ "frames": frames }))?);
    } else {
        for (name, seen) in &frames {
            print_frame(name, seen);
        }
    }
    if !failed.is_empty() {
        return Err(Failure(format!(
            "{} of {} frames could not be read: {}",
            failed.len(),
            args.frames.len(),
            failed.join(", ")
        )));
    }
    Ok(true)
}

/// A frame as `phim tags --json` writes it (and the perception test reads it).
pub fn frame_json(name: &str, seen: &FrameTags) -> serde_json::Value {
    let tags: Vec<_> = seen
        .tags
        .iter()
        .map(|t| {
            json!({
                "id": t.id,
                "role": t.role.name(),
                "position": t.position,
                "yaw": t.yaw,
                "margin": t.margin,
                "hamming": t.hamming,
                "quality": t.quality,
            })
        })
        .collect();
    let rejected: Vec<_> = seen.rejected.iter().map(|e| e.to_string()).collect();
    json!({ "file": name, "tags": tags, "unknown": seen.unknown, "rejected": rejected })
}

fn print_frame(name: &str, seen: &FrameTags) {
    println!("{name}: {} tag(s)", seen.tags.len());
    if !seen.tags.is_empty() {
        println!(
            "  {:>4}  {:<12} {:>8} {:>8} {:>7} {:>8} {:>7}",
            "id", "role", "x (m)", "y (m)", "z (m)", "yaw (°)", "margin"
        );
    }
    for t in &seen.tags {
        println!(
            "  {:>4}  {:<12} {:>8.4} {:>8.4} {:>7.3} {:>8.1} {:>7.1}",
            t.id,
            t.role.name(),
            t.position[0],
            t.position[1],
            t.position[2],
            t.yaw.to_degrees(),
            t.margin
        );
    }
    if !seen.unknown.is_empty() {
        let ids: Vec<_> = seen.unknown.iter().map(|i| i.to_string()).collect();
        println!("  not in the tags file: {}", ids.join(", "));
    }
    for e in &seen.rejected {
        println!("  not located: {e}");
    }
}

#[derive(clap::Args)]
#[command(after_help = "The calibration tags (the tags file's `calibration = [{ id, position }]`, \
    position being the tag's centre in the robot frame) must be ≥ 4, not on one line, all in FRAME. \
    The camera file's intrinsics and distortion are kept; its robot_from_camera, if any, is replaced. \
    Each tag's residual is printed: the reprojection error (px) and the distance on its plane (mm).")]
pub struct CalibrateArgs {
    /// An image (PNG or JPEG) showing the calibration tags.
    #[arg(value_name = "FRAME")]
    frame: PathBuf,
    /// The camera model: its intrinsics are used, its pose is what is solved.
    #[arg(long, value_name = "CAMERA.toml")]
    camera: PathBuf,
    /// The tags file, with the calibration tags' positions.
    #[arg(long, value_name = "TAGS.toml")]
    tags: PathBuf,
    /// Where to write the calibrated camera file (may be the --camera file itself).
    #[arg(long, value_name = "CAMERA.toml")]
    out: PathBuf,
    /// Also a picture of the frame: each calibration tag as detected, where the solved
    /// camera puts its listed position, the residual (×10).
    #[arg(long, value_name = "FILE.svg")]
    svg: Option<PathBuf>,
}

/// A residual above which a calibration tag's listed position is probably wrong (px).
const SUSPECT_PIXELS: f64 = 2.0;

pub fn calibrate_cmd(args: &CalibrateArgs) -> Result<bool, Failure> {
    let mut camera = Camera::load(&args.camera)?;
    let tags = Tags::load(&args.tags)?;
    if tags.calibration.is_empty() {
        return Err(Failure(format!(
            "{}: no calibration tags listed (calibration = [{{ id, position }}, …])",
            args.tags.display()
        )));
    }
    let image = GrayImage::load(&args.frame)?;
    if (image.width(), image.height()) != (camera.width, camera.height) {
        return Err(Failure(format!(
            "{}: the frame is {}×{} px, {} says {}×{}",
            args.frame.display(),
            image.width(),
            image.height(),
            args.camera.display(),
            camera.width,
            camera.height
        )));
    }
    // One frame, once: full resolution, so no calibration tag is too small to be found.
    let mut detector =
        Detector::new(tags.family, DetectorOptions { quad_decimate: 1.0, ..DetectorOptions::default() })?;
    let detections = detector.detect(&image)?;
    let seen = sightings(&detections, &tags);
    let missing: Vec<_> =
        tags.calibration.iter().filter(|c| seen.iter().all(|s| s.id != c.id)).map(|c| c.id.to_string()).collect();
    if !missing.is_empty() {
        eprintln!("{}: calibration tag(s) {} not seen", args.frame.display(), missing.join(", "));
    }
    let solved = calibrate(&camera, &seen).map_err(|e| Failure(format!("{}: {e}", args.frame.display())))?;
    println!("{:>4} {:>8} {:>8} {:>7}   {:>11} {:>9}", "tag", "x (m)", "y (m)", "z (m)", "residual px", "on plane");
    for (s, r) in seen.iter().zip(&solved.residuals) {
        let flag = if r.pixels > SUSPECT_PIXELS { "   ← check its position" } else { "" };
        println!(
            "{:>4} {:>8.3} {:>8.3} {:>7.3}   {:>11.2} {:>6.1} mm{flag}",
            s.id,
            s.position[0],
            s.position[1],
            s.position[2],
            r.pixels,
            r.metres * 1000.0
        );
    }
    let pose = solved.robot_from_camera;
    let q = pose.rotation.into_inner();
    println!(
        "robot_from_camera: translation [{:.4}, {:.4}, {:.4}] m, rotation [{:.5}, {:.5}, {:.5}, {:.5}] (x, y, z, w); rms {:.2} px over {} tags",
        pose.translation.x, pose.translation.y, pose.translation.z, q.i, q.j, q.k, q.w, solved.rms_pixels(), seen.len()
    );
    if let Some(before) = camera.robot_from_camera {
        println!(
            "  moved {:.1} mm and turned {:.2}° from {}'s",
            (pose.translation.vector - before.translation.vector).norm() * 1000.0,
            pose.rotation.angle_to(&before.rotation).to_degrees(),
            args.camera.display()
        );
    }
    if let Some(path) = &args.svg {
        let name = args.frame.display().to_string();
        write_file(path, &crate::svg::frame::calibration_picture(&name, &image, &camera, &seen, &solved))?;
    }
    camera.robot_from_camera = Some(pose);
    let text = format!(
        "# Calibrated by `phim calibrate {}` from {} tags, rms {:.2} px.\n{}",
        args.frame.display(),
        seen.len(),
        solved.rms_pixels(),
        camera.to_toml()
    );
    write_file(&args.out, &text)?;
    Ok(true)
}
