//! Camera frame → `TagPoses` published: `phim perception --source frames` on 60 rendered
//! 1280×960 PNG frames of 8 tagged cans (configs/camera.toml, configs/tags.toml), a
//! subscriber in this process over iceoryx2. The perception process reports, per frame,
//! the time to locate the tags and the time from the frame's capture (here: the start of
//! reading its file, PNG decoding included) to the sample's publication.
//!
//! `cargo bench -p phim --bench camera_latency`

use shm_types::services::Services;
use shm_types::TagPoses;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};
use vision::render::{render, Exposure, Table};
use vision::{Camera, Detector, DetectorOptions, Family};

const FRAMES: usize = 60;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let camera = Camera::load(&root.join("configs/camera.toml")).expect("configs/camera.toml");
    let placed = camera.robot_from_camera.expect("placed");
    let detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).expect("detector");
    let dir = std::env::temp_dir().join(format!("phim-camera-latency-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    eprintln!("rendering {FRAMES} frames into {}", dir.display());
    for k in 0..FRAMES {
        let mut table = Table::new(0.0, 110);
        for id in 0..8u32 {
            let (row, col) = ((id / 4) as f64, (id % 4) as f64);
            // The cans creep 1 mm a frame, as a push moves them.
            let x = 0.58 + 0.16 * row + 0.001 * k as f64;
            let y = -0.50 + 0.15 * col;
            table.add_can(detector.pattern(id).expect("id"), [x, y], 0.4 * id as f64, 0.235, 0.039, 0.045);
        }
        let exposure = Exposure { noise: 3.0, blur: 0.7, seed: k as u64 + 1, ..Exposure::default() };
        render(&camera, &placed, &table, &exposure).save_png(&dir.join(format!("{k:03}.png"))).expect("png");
    }

    let prefix = format!("phim-bench-camera-{}", std::process::id());
    let node = shm_types::process::node().expect("node");
    let service =
        shm_types::process::service::<TagPoses>(&node, &Services::with_prefix(&prefix).tag_poses).expect("service");
    let subscriber = service.subscriber_builder().buffer_size(shm_types::process::BUFFER).create().expect("subscriber");
    let mut child = Command::new(env!("CARGO_BIN_EXE_phim"))
        .args(["perception", "--prefix", &prefix, "--source", "frames", dir.to_str().expect("utf-8")])
        .args(["--camera", "configs/camera.toml", "--tags", "configs/tags.toml", "--rate", "30"])
        .current_dir(&root)
        .env("IOX2_LOG_LEVEL", "Error")
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("phim perception");
    let mut received = 0;
    let deadline = Instant::now() + Duration::from_secs(60);
    while child.try_wait().expect("perception's state").is_none() {
        while let Ok(Some(sample)) = subscriber.receive() {
            received += sample.count.min(1) as usize;
        }
        assert!(Instant::now() < deadline, "perception did not finish in 60 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    while let Ok(Some(sample)) = subscriber.receive() {
        received += sample.count.min(1) as usize;
    }
    let output = child.wait_with_output().expect("perception's output");
    let stderr = String::from_utf8_lossy(&output.stderr);
    for line in stderr.lines().filter(|l| l.contains("frames:")) {
        println!("{line}");
    }
    println!("{received} frames with tags received by the subscriber");
    if std::env::var_os("PHIM_KEEP_FRAMES").is_none() {
        std::fs::remove_dir_all(&dir).ok();
    }
}
