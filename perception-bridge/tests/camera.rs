//! Camera frames to TagPoses: objects' centres under their tags, a tag out of sight
//! flagged stale, the target's loss and return said once each, unknown ids said once.

use perception_bridge::camera::{CameraPerception, Heights};
use shm_types::{role, tag_flags};
use vision::render::{render, Exposure, Table};
use vision::tracker::TrackerOptions;
use vision::{Camera, Detector, DetectorOptions, Family, GrayImage, Tags};

fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn camera() -> Camera {
    Camera::load(&root().join("configs/camera.toml")).unwrap()
}

/// A frame of cans (id, x, y) with tags on their 0.235 m tops.
fn frame(cans: &[(u32, f64, f64)]) -> GrayImage {
    let detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).unwrap();
    let mut table = Table::new(0.0, 110);
    for &(id, x, y) in cans {
        table.add_can(detector.pattern(id).unwrap(), [x, y], 0.1 * id as f64, 0.235, 0.039, 0.045);
    }
    let camera = camera();
    render(&camera, &camera.robot_from_camera.unwrap(), &table, &Exposure::default())
}

fn perception() -> CameraPerception {
    let tags = Tags::load(&root().join("configs/tags.toml")).unwrap();
    let heights = Heights { table_top_z: 0.0, target: 0.235, obstacle: 0.235 };
    let tracking = TrackerOptions { stale_after: 0.5, ..TrackerOptions::default() };
    CameraPerception::new(camera(), tags, heights, DetectorOptions::default(), None, Some(tracking)).unwrap()
}

#[test]
fn the_target_lost_and_found_and_stale_tags_are_said_and_flagged() {
    let mut p = perception();
    let all = frame(&[(0, 0.80, -0.30), (1, 0.62, -0.42), (2, 0.70, -0.12)]);
    let without_target = frame(&[(1, 0.62, -0.42), (2, 0.70, -0.12), (30, 0.9, -0.2)]);

    // No target yet: published without one, said once.
    let (poses, _, notices) = p.frame(&without_target, "f1", 0.0, 1, 0).unwrap();
    assert_eq!(poses.tags().len(), 2);
    assert!(poses.tags().iter().all(|t| t.role == role::OBSTACLE));
    assert_eq!(notices.len(), 2, "{notices:?}");
    assert!(notices.iter().any(|n| n == "f1: tag 30 is not in the tags file: ignored (said once)"), "{notices:?}");
    assert!(notices.iter().any(|n| n.contains("the target (tag 0) is not seen: the planner holds")), "{notices:?}");
    let (_, _, notices) = p.frame(&without_target, "f2", 0.1, 2, 0).unwrap();
    assert!(notices.is_empty(), "said once: {notices:?}");

    // The target appears: said, published with its centre half its height below the tag.
    let (poses, _, notices) = p.frame(&all, "f3", 0.2, 3, 0).unwrap();
    assert_eq!(notices, ["f3: the target (tag 0) is seen again"]);
    let target = poses.tags().iter().find(|t| t.role == role::TARGET).expect("the target");
    assert!((target.x - 0.80).abs() < 0.002 && (target.y + 0.30).abs() < 0.002, "{target:?}");
    assert!((target.z - 0.1175).abs() < 1e-9);
    assert_eq!(target.flags, 0);

    // Hidden (under the arm) for 0.3 s: still fresh; for 0.6 s: stale, its last pose kept.
    let (poses, _, notices) = p.frame(&without_target, "f4", 0.5, 4, 0).unwrap();
    assert!(notices.is_empty(), "{notices:?}");
    assert_eq!(poses.tags().iter().find(|t| t.id == 0).unwrap().flags, 0);
    let (poses, _, notices) = p.frame(&without_target, "f5", 0.8, 5, 0).unwrap();
    let stale = poses.tags().iter().find(|t| t.id == 0).unwrap();
    assert_eq!(stale.flags, tag_flags::STALE);
    assert_eq!((stale.x, stale.y), (target.x, target.y));
    assert_eq!(notices.len(), 1);
    assert!(notices[0].contains("has not been seen for 0.5 s: its last pose is kept, flagged stale"), "{notices:?}");
    for t in poses.tags().iter().filter(|t| t.id != 0) {
        assert_eq!(t.flags, 0, "the cans in view are fresh");
    }
    // Back in view.
    let (poses, _, notices) = p.frame(&all, "f6", 0.9, 6, 0).unwrap();
    assert_eq!(notices, ["f6: the target (tag 0) is seen again"]);
    assert_eq!(poses.tags().iter().find(|t| t.id == 0).unwrap().flags, 0);
    poses.validate().unwrap();
}
