//! The camera as users run it: `phim tags`, `phim calibrate` and `phim perception
//! --source frames` on rendered frames of cans with tags at known poses.

use shm_types::services::Services;
use shm_types::TagPoses;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};
use vision::render::{render, Exposure, Table};
use vision::{Camera, Detector, DetectorOptions, Family};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn phim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_phim")).args(args).current_dir(root()).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A fresh directory of its own for each test.
fn workdir(name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let d = std::env::temp_dir().join(format!("phim-camera-{name}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn camera() -> Camera {
    Camera::load(&root().join("configs/camera.toml")).unwrap()
}

/// (id, x, y, yaw) of cans whose tops, with the tags on them, are at 0.235 m.
type Cans = [(u32, f64, f64, f64)];

/// Renders the cans (and calibration tags on the table) as the configs' camera sees them.
fn frame(cans: &Cans, calibration: &[(u32, [f64; 3])], exposure: &Exposure, path: &Path) {
    let detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).unwrap();
    let mut table = Table::new(0.0, 110);
    for &(id, x, y, yaw) in cans {
        table.add_can(detector.pattern(id).unwrap(), [x, y], yaw, 0.235, 0.039, 0.045);
    }
    for (k, &(id, centre)) in calibration.iter().enumerate() {
        table.add_tag(detector.pattern(id).unwrap(), centre, 0.5 * k as f64, 0.045);
    }
    let camera = camera();
    render(&camera, &camera.robot_from_camera.unwrap(), &table, exposure).save_png(path).unwrap();
}

const FIRST: &Cans = &[(0, 0.80, -0.30, 0.3), (1, 0.62, -0.42, -1.2), (2, 0.70, -0.12, 2.5), (3, 1.02, -0.45, 0.0)];
/// The same cans after a push: 1 and 2 moved, 3 turned.
const SECOND: &Cans = &[(0, 0.80, -0.30, 0.3), (1, 0.60, -0.47, -1.0), (2, 0.74, -0.05, 2.5), (3, 1.02, -0.45, 0.8)];

fn find<'a>(tags: &'a [serde_json::Value], id: u32) -> &'a serde_json::Value {
    tags.iter().find(|t| t["id"] == id).unwrap_or_else(|| panic!("tag {id} in {tags:?}"))
}

fn assert_located(tags: &[serde_json::Value], cans: &Cans) {
    assert_eq!(tags.len(), cans.len(), "{tags:?}");
    for &(id, x, y, yaw) in cans {
        let t = find(tags, id);
        let p: Vec<f64> = t["position"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert!((p[0] - x).abs() < 0.005 && (p[1] - y).abs() < 0.005, "tag {id} at {p:?}, truth ({x}, {y})");
        assert!((p[2] - 0.235).abs() < 1e-9);
        assert!((t["yaw"].as_f64().unwrap() - yaw).abs() < 3f64.to_radians(), "tag {id}: yaw {}", t["yaw"]);
        assert_eq!(t["role"], if id == 0 { "target" } else { "obstacle" });
        assert!(t["margin"].as_f64().unwrap() > 50.0, "a clean read: {t}");
    }
}

#[test]
fn tags_prints_each_frames_tags_in_the_robot_frame_and_names_a_bad_file() {
    let d = workdir("tags");
    frame(FIRST, &[], &Exposure::default(), &d.join("a.png"));
    frame(SECOND, &[], &Exposure { blur: 1.0, noise: 4.0, gain: 0.8, ..Exposure::default() }, &d.join("b.png"));
    frame(&[], &[], &Exposure::default(), &d.join("empty.png"));
    let frames: Vec<String> = ["a.png", "b.png", "empty.png"].iter().map(|f| d.join(f).display().to_string()).collect();
    let base = ["tags", "--camera", "configs/camera.toml", "--tags", "configs/tags.toml", "--json"];
    let args: Vec<&str> = base.iter().copied().chain(frames.iter().map(String::as_str)).collect();
    let o = phim(&args);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let out = v["frames"].as_array().unwrap();
    assert_eq!(out.len(), 3);
    assert_eq!(out[0]["file"], frames[0]);
    assert_located(out[0]["tags"].as_array().unwrap(), FIRST);
    assert_located(out[1]["tags"].as_array().unwrap(), SECOND);
    assert_eq!(out[2]["tags"].as_array().unwrap().len(), 0, "a frame with no tags is an empty list");

    // Pictures: one per frame, the frame embedded, each tag outlined and labelled; a tag
    // the tags file does not list is outlined as unknown.
    frame(&[(0, 0.80, -0.30, 0.3), (42, 0.70, -0.45, 0.0)], &[], &Exposure::default(), &d.join("stray.png"));
    let pictures = d.join("pictures");
    let stray = d.join("stray.png").display().to_string();
    let o = phim(
        &["tags", &frames[0], &stray, "--camera", "configs/camera.toml", "--tags", "configs/tags.toml"]
            .into_iter()
            .chain(["--svg", pictures.to_str().unwrap()])
            .collect::<Vec<_>>(),
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let a = std::fs::read_to_string(pictures.join("a.svg")).unwrap();
    assert!(a.contains("href=\"data:image/png;base64,iVBORw0KGgo"), "the frame is embedded as a PNG");
    assert_eq!(a.matches("<polygon").count(), FIRST.len());
    assert!(a.contains(">0 target<") && a.contains(">3 obstacle<") && a.contains("0.800, -0.300 m, 17°"), "labels");
    assert!(a.contains("4 located, 0 unknown, 0 not located"));
    let s = std::fs::read_to_string(pictures.join("stray.svg")).unwrap();
    assert!(s.contains(">42 unknown<") && s.contains("1 located, 1 unknown"), "{}", &s[s.len().saturating_sub(600)..]);

    // A truncated PNG and a text file named .png: exit 2, each named; the good frame is still printed.
    let png = std::fs::read(d.join("a.png")).unwrap();
    std::fs::write(d.join("cut.png"), &png[..png.len() / 3]).unwrap();
    std::fs::write(d.join("text.png"), "hello\n").unwrap();
    let bad = [d.join("cut.png"), d.join("a.png"), d.join("text.png")].map(|p| p.display().to_string());
    let args: Vec<&str> = base.iter().copied().chain(bad.iter().map(String::as_str)).collect();
    let o = phim(&args);
    assert_eq!(o.status.code(), Some(2));
    let err = text(&o.stderr);
    for b in [&bad[0], &bad[2]] {
        assert!(err.contains(&format!("error: {b}: not a readable PNG or JPEG image")), "{err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["frames"].as_array().unwrap().len(), 1);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn calibrate_recovers_the_camera_that_then_locates_the_tags() {
    let d = workdir("calibrate");
    let calibration =
        [(20, [0.45, -0.55, 0.0]), (21, [0.95, -0.60, 0.0]), (22, [0.95, 0.05, 0.0]), (23, [0.45, 0.02, 0.0])];
    frame(&[], &calibration, &Exposure { noise: 3.0, ..Exposure::default() }, &d.join("calibration.png"));
    frame(FIRST, &[], &Exposure::default(), &d.join("cans.png"));
    // The camera file before calibration: intrinsics only.
    let full = std::fs::read_to_string(root().join("configs/camera.toml")).unwrap();
    let intrinsics = full.split("\n[robot_from_camera]").next().unwrap();
    std::fs::write(d.join("uncalibrated.toml"), intrinsics).unwrap();
    let (uncal, out) = (d.join("uncalibrated.toml"), d.join("calibrated.toml"));
    let (uncal, out, cal_png) = (uncal.to_str().unwrap(), out.to_str().unwrap(), d.join("calibration.png"));

    // Uncalibrated, `phim tags` says what to do.
    let o = phim(&["tags", d.join("cans.png").to_str().unwrap(), "--camera", uncal, "--tags", "configs/tags.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("not calibrated (run `phim calibrate`)"), "{}", text(&o.stderr));

    let picture = d.join("calibration.svg");
    let o = phim(&[
        "calibrate",
        cal_png.to_str().unwrap(),
        "--camera",
        uncal,
        "--tags",
        "configs/tags.toml",
        "--out",
        out,
        "--svg",
        picture.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let svg = std::fs::read_to_string(&picture).unwrap();
    assert_eq!(svg.matches("<circle").count(), 4, "each tag's listed position, projected");
    for id in [20, 21, 22, 23] {
        assert!(svg.contains(&format!(">{id}: ")), "tag {id} labelled");
    }
    let report = text(&o.stdout);
    assert_eq!(report.lines().filter(|l| l.contains(" mm")).count(), 4, "a residual per tag: {report}");
    let truth = camera().robot_from_camera.unwrap();
    let solved = Camera::load(Path::new(out)).unwrap().robot_from_camera.unwrap();
    assert!((solved.translation.vector - truth.translation.vector).norm() < 0.005);
    assert!(solved.rotation.angle_to(&truth.rotation) < 0.5f64.to_radians());

    let o =
        phim(&["tags", d.join("cans.png").to_str().unwrap(), "--camera", out, "--tags", "configs/tags.toml", "--json"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_located(v["frames"][0]["tags"].as_array().unwrap(), FIRST);

    // A frame with three of the four calibration tags is refused, and writes nothing.
    frame(&[], &calibration[..3], &Exposure::default(), &d.join("three.png"));
    let refused = d.join("refused.toml");
    let o = phim(&[
        "calibrate",
        d.join("three.png").to_str().unwrap(),
        "--camera",
        uncal,
        "--tags",
        "configs/tags.toml",
        "--out",
        refused.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("3 calibration tag(s) seen (20, 21, 22), at least 4 are needed"),
        "{}",
        text(&o.stderr)
    );
    assert!(!refused.exists());
    std::fs::remove_dir_all(&d).ok();
}

/// `phim perception --source frames DIR` (with `extra`), a subscriber over iceoryx2 and
/// `--record`: what it published, checked to be what was logged, every frame once.
fn perception_on(frames: &Path, extra: &[&str], record: &Path) -> Vec<TagPoses> {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let prefix = format!("phim-test-camera-{}-{nanos}", std::process::id());
    let node = shm_types::process::node().unwrap();
    let service = shm_types::process::service::<TagPoses>(&node, &Services::with_prefix(&prefix).tag_poses).unwrap();
    let subscriber = service.subscriber_builder().buffer_size(shm_types::process::BUFFER).create().unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_phim"))
        .args(["perception", "--prefix", &prefix, "--source", "frames", frames.to_str().unwrap()])
        .args(["--camera", "configs/camera.toml", "--tags", "configs/tags.toml", "--rate", "5"])
        .args(["--record", record.to_str().unwrap()])
        .args(extra)
        .current_dir(root())
        .env("IOX2_LOG_LEVEL", "Error")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut received: Vec<TagPoses> = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        while let Some(sample) = subscriber.receive().unwrap() {
            received.push(*sample);
        }
        if child.try_wait().unwrap().is_some() || Instant::now() > deadline {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    while let Some(sample) = subscriber.receive().unwrap() {
        received.push(*sample);
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", text(&out.stderr));
    let logged = perception_bridge::log::parse(&std::fs::read_to_string(record).unwrap(), "published.log").unwrap();
    assert_eq!(logged.iter().map(|f| f.seq).collect::<Vec<_>>(), [1, 2, 3, 4, 5]);
    assert!(!received.is_empty(), "frames reached a subscriber over iceoryx2");
    for r in &received {
        assert_eq!(Some(r), logged.iter().find(|f| f.seq == r.seq), "what was sent is what was logged");
    }
    logged
}

#[test]
fn perception_on_a_frames_directory_publishes_what_tags_prints() {
    let d = workdir("perception");
    let frames = d.join("frames");
    std::fs::create_dir_all(&frames).unwrap();
    // The scene stands still over four frames (each its own noise), then the cans move.
    for k in 0..4 {
        let exposure = Exposure { noise: 2.0, seed: k + 1, ..Exposure::default() };
        frame(FIRST, &[], &exposure, &frames.join(format!("{k:02}.png")));
    }
    frame(SECOND, &[], &Exposure::default(), &frames.join("04.png"));
    let files: Vec<String> = (0..5).map(|k| frames.join(format!("{k:02}.png")).display().to_string()).collect();
    let base = ["tags", "--camera", "configs/camera.toml", "--tags", "configs/tags.toml", "--json"];
    let o = phim(&base.iter().copied().chain(files.iter().map(String::as_str)).collect::<Vec<_>>());
    assert!(o.status.success(), "{}", text(&o.stderr));
    let printed: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();

    // By default a frames directory is published frame by frame as `phim tags` prints
    // it: x, y, yaw; the objects' centres half their 0.235 m height below the tags.
    let logged = perception_on(&frames, &[], &d.join("published.log"));
    for (f, p) in logged.iter().zip(printed["frames"].as_array().unwrap()) {
        let tags = p["tags"].as_array().unwrap();
        assert_eq!(f.tags().len(), tags.len(), "frame {}", f.seq);
        for t in f.tags() {
            let p = find(tags, t.id);
            let pos: Vec<f64> = p["position"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            // Equal but for serde_json's parsing, which may be an ulp off without its
            // float_roundtrip feature.
            let same = |a: f64, b: f64| (a - b).abs() <= 1e-12;
            let yaw = p["yaw"].as_f64().unwrap();
            assert!(same(t.x, pos[0]) && same(t.y, pos[1]) && same(t.yaw, yaw), "frame {}: {t:?}, {p}", f.seq);
            assert!((t.z - (pos[2] - 0.1175)).abs() < 1e-12);
            assert_eq!(t.role, if t.id == 0 { shm_types::role::TARGET } else { shm_types::role::OBSTACLE });
            assert_eq!(t.flags, 0);
        }
    }

    // Tracked (`--tracking on`, as a live camera is): smoothed over the still frames, the
    // poses stay within a millimetre of the first; after the push the moved cans are held
    // back (a 5+ cm jump is not confirmed by one frame).
    let tracked = perception_on(&frames, &["--tracking", "on"], &d.join("tracked.log"));
    assert_eq!(tracked[0].tags(), logged[0].tags(), "the first sighting is taken as it is");
    for f in &tracked[1..4] {
        for t in f.tags() {
            let p = tracked[0].tags().iter().find(|u| u.id == t.id).unwrap();
            assert!((t.x - p.x).hypot(t.y - p.y) < 0.001, "frame {}: tag {} moved", f.seq, t.id);
        }
    }
    let last = &tracked[4];
    let tag = |id: u32| last.tags().iter().find(|t| t.id == id).unwrap();
    assert!((tag(2).x - 0.70).abs() < 0.005 && (tag(2).y + 0.12).abs() < 0.005, "held back: {:?}", tag(2));
    // Tag 1 moved 5.4 cm: beyond --jump 3 cm too.
    assert!((tag(1).y + 0.42).abs() < 0.005, "held back: {:?}", tag(1));
    std::fs::remove_dir_all(&d).ok();
}
