//! Imperfect perception (noise, dropouts, latency), the tag log, and the bridge process
//! publishing over real iceoryx2.

use perception_bridge::tags_of;
use perception_bridge::{log, Degrade, Imperfection};
use shm_types::services::Services;
use shm_types::TagPoses;
use std::path::PathBuf;
use std::time::{Duration, Instant};
use world::scene::{self, LoadOptions};
use world::Config;

fn s2() -> world::Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    scene::load(&path, &Config::default(), LoadOptions::default()).unwrap().scene
}

#[test]
fn noise_dropouts_and_latency_are_what_was_asked() {
    let truth = tags_of(&s2(), 1, 0);
    let mut d = Degrade::new(Imperfection { sigma: [0.01, 0.02, 0.0, 0.0], dropout: 0.25, latency: 0.1 }, 3);
    let (mut frames, mut sx, mut sy, mut n) = (0, 0.0, 0.0, 0.0);
    let mut first_due = None;
    for k in 0..4000 {
        let now = k as f64 / 30.0;
        for f in d.step(&truth, now) {
            frames += 1;
            first_due.get_or_insert(now);
            for (a, b) in f.tags().iter().zip(truth.tags()) {
                sx += (a.x - b.x).powi(2);
                sy += (a.y - b.y).powi(2);
                assert_eq!(a.z, b.z, "no z noise was asked");
                n += 1.0;
            }
        }
    }
    let (sigma_x, sigma_y) = ((sx / n).sqrt(), (sy / n).sqrt());
    assert!((sigma_x - 0.01).abs() < 0.0005 && (sigma_y - 0.02).abs() < 0.001, "σ {sigma_x} {sigma_y}");
    let kept = frames as f64 / 4000.0;
    assert!((kept - 0.75).abs() < 0.03, "kept {kept}");
    // Nothing is published before the latency has passed (frame 0 captured at t = 0).
    assert!(first_due.unwrap() >= 0.1 - 1e-9, "{first_due:?}");
    // Perfect perception is the truth, on time.
    let mut perfect = Degrade::new(Imperfection::default(), 0);
    assert_eq!(perfect.step(&truth, 0.0), vec![truth]);
}

#[test]
fn a_log_round_trips_and_a_bad_one_says_where() {
    let scene = s2();
    let mut frames: Vec<TagPoses> =
        (1..=3).map(|s| tags_of(&scene, s, s * 33_000_000)).chain([TagPoses::empty(4, 132_000_000)]).collect();
    frames[1].tags[1].flags = shm_types::tag_flags::STALE;
    let text =
        std::iter::once(format!("{}\n", log::HEADER)).chain(frames.iter().map(log::format_frame)).collect::<String>();
    assert_eq!(log::parse(&text, "run.log").unwrap(), frames);
    let bad = text.replacen(" 0.1175 ", " nan ", 1);
    let e = log::parse(&bad, "run.log").unwrap_err();
    assert!(e.to_string().starts_with("run.log:2: TagPoses.tags[0]: NaN is not finite"), "{e}");
    let e = log::parse("1 0 0 0 1.0 x 0 0 1\n", "run.log").unwrap_err();
    assert_eq!(e.to_string(), "run.log:1: `x` is not a number");
    let e = log::parse("2 0 -\n1 0 -\n", "run.log").unwrap_err();
    assert!(e.to_string().contains("out of order"), "{e}");
    // An id that does not fit the wire's 32 bits is refused, not cut to another tag's.
    let e = log::parse("1 0 4294967296 0 1.0 -0.3 0.1 0 1\n", "run.log").unwrap_err();
    assert_eq!(e.to_string(), "run.log:1: tag id 4294967296 does not fit 32 bits");
    // A v1 log (no flags) still replays; a flag no one defined is refused.
    let v1 = log::parse("# phim tag log v1\n1 0 0 0 1.0 -0.3 0.1 0 1\n", "old.log").unwrap();
    assert_eq!((v1[0].count, v1[0].tags[0].flags), (1, 0));
    let e = log::parse("1 0 0 0 1.0 -0.3 0.1 0 1 8\n", "run.log").unwrap_err();
    assert!(e.to_string().contains("flags"), "{e}");
}

#[test]
fn the_bridge_publishes_a_scene_at_its_rate_and_records_what_it_sent() {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let prefix = format!("phim-test-bridge-{}-{nanos}", std::process::id());
    let node = shm_types::process::node().unwrap();
    let name = Services::with_prefix(&prefix).tag_poses;
    let service = shm_types::process::service::<TagPoses>(&node, &name).unwrap();
    let subscriber = service.subscriber_builder().buffer_size(shm_types::process::BUFFER).create().unwrap();
    let record = std::env::temp_dir().join(format!("{prefix}.log"));
    let s2_path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_phim-perception"))
        .args([
            "--prefix",
            &prefix,
            "--source",
            "scene",
            s2_path.to_str().unwrap(),
            "--rate",
            "30",
            "--max-seconds",
            "2",
            "--record",
            record.to_str().unwrap(),
        ])
        .env("IOX2_LOG_LEVEL", "Error")
        .spawn()
        .unwrap();
    let mut received: Vec<TagPoses> = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline {
        while let Some(sample) = subscriber.receive().unwrap() {
            received.push(*sample);
        }
        if child.try_wait().unwrap().is_some() {
            while let Some(sample) = subscriber.receive().unwrap() {
                received.push(*sample);
            }
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(child.wait().unwrap().success());
    // 2 s at 30 Hz is 60 frames; the first few may go before the connection is made.
    assert!(received.len() >= 45 && received.len() <= 61, "{} frames", received.len());
    let truth = tags_of(&s2(), 1, 0);
    for f in &received {
        f.validate().unwrap();
        assert_eq!(f.tags(), truth.tags(), "perfect perception publishes the scene");
    }
    // The stamps step by the period (33.3 ms), give or take the scheduler.
    for w in received.windows(2) {
        let dt = (w[1].stamp_ns - w[0].stamp_ns) as f64 / 1e9 / (w[1].seq - w[0].seq) as f64;
        assert!((dt - 1.0 / 30.0).abs() < 0.02, "{dt}");
    }
    let logged = log::parse(&std::fs::read_to_string(&record).unwrap(), "record").unwrap();
    assert!(logged.len() >= received.len());
    let last = received.last().unwrap();
    assert_eq!(logged.iter().find(|f| f.seq == last.seq), Some(last), "the log holds what was sent");
    std::fs::remove_file(&record).unwrap();
}
