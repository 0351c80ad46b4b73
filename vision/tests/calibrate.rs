//! Calibration from rendered calibration tags recovers the camera's pose within 5 mm and
//! 0.5°, and refuses a set that cannot fix it.

mod common;

use vision::calibrate::{calibrate, sightings, CalibrationError};
use vision::render::{look_at, render, Exposure};
use vision::{Camera, Detector, DetectorOptions, Family, Tags};

fn uncalibrated() -> Camera {
    Camera { robot_from_camera: None, ..common::camera() }
}

fn frame_of(
    truth: &nalgebra::Isometry3<f64>,
    calibration: &[(u32, [f64; 3], f64)],
    exposure: &Exposure,
) -> Vec<vision::Detection> {
    let mut detector = Detector::new(Family::Tag36h11, DetectorOptions::default()).expect("detector");
    let table = common::table(&detector, &[], calibration);
    let image = render(&uncalibrated(), truth, &table, exposure);
    detector.detect(&image).expect("detect")
}

fn check(truth: &nalgebra::Isometry3<f64>, calibration: &[(u32, [f64; 3], f64)], tags: &Tags, exposure: &Exposure) {
    let seen = sightings(&frame_of(truth, calibration, exposure), tags);
    assert_eq!(seen.len(), calibration.len(), "every calibration tag is seen: {seen:?}");
    let solved = calibrate(&uncalibrated(), &seen).expect("a calibration");
    let moved = (solved.robot_from_camera.translation.vector - truth.translation.vector).norm();
    let turned = solved.robot_from_camera.rotation.angle_to(&truth.rotation);
    assert!(solved.robot_from_camera.rotation.w >= 0.0, "written with w ≥ 0");
    assert!(moved < 0.005, "the camera is placed {moved} m off");
    assert!(turned < 0.5f64.to_radians(), "the camera is turned {}° off", turned.to_degrees());
    for r in &solved.residuals {
        assert!(r.pixels < 1.0 && r.metres < 0.002, "tag {}: {} px, {} m", r.id, r.pixels, r.metres);
    }
}

fn listed(tags: &Tags) -> Vec<(u32, [f64; 3], f64)> {
    tags.calibration.iter().enumerate().map(|(k, c)| (c.id, c.position, 0.7 * k as f64)).collect()
}

#[test]
fn tags_on_the_table_recover_the_example_camera() {
    let tags = Tags::parse(common::TAGS_TOML).expect("tags");
    check(&common::pose(&common::camera()), &listed(&tags), &tags, &Exposure::default());
    let noisy = Exposure { blur: 0.8, noise: 5.0, gain: 0.7, seed: 3, ..Exposure::default() };
    check(&common::pose(&common::camera()), &listed(&tags), &tags, &noisy);
}

#[test]
fn other_cameras_and_tags_off_the_table_are_recovered_too() {
    // A camera straight over the table, turned; calibration tags on the table and on a
    // 12 cm block.
    let truth = look_at([0.75, -0.2, 1.1], [0.78, -0.25, 0.0], [0.3, 1.0, 0.0]);
    let text = r#"
size = 0.045
target = 0
calibration = [
  { id = 10, position = [0.55, -0.45, 0.0] },
  { id = 11, position = [0.98, -0.42, 0.12] },
  { id = 12, position = [0.95, 0.05, 0.0] },
  { id = 13, position = [0.52, 0.02, 0.12] },
]
"#;
    let tags = Tags::parse(text).expect("tags");
    check(&truth, &listed(&tags), &tags, &Exposure::default());
}

#[test]
fn too_few_or_collinear_tags_are_refused() {
    let tags = Tags::parse(common::TAGS_TOML).expect("tags");
    let truth = common::pose(&common::camera());
    let three = &listed(&tags)[..3];
    let seen = sightings(&frame_of(&truth, three, &Exposure::default()), &tags);
    let e = calibrate(&uncalibrated(), &seen).expect_err("three tags");
    assert_eq!(e, CalibrationError::TooFew { seen: 3, ids: vec![20, 21, 22] });
    assert_eq!(e.to_string(), "3 calibration tag(s) seen (20, 21, 22), at least 4 are needed");

    let line: Vec<_> =
        [20, 21, 22, 23].iter().enumerate().map(|(k, &id)| (id, [0.5 + 0.15 * k as f64, -0.3, 0.0], 0.0)).collect();
    let on_line = Tags::parse(&format!(
        "size = 0.045\ntarget = 0\ncalibration = [{}]\n",
        line.iter()
            .map(|(id, p, _)| format!("{{ id = {id}, position = [{}, {}, {}] }}", p[0], p[1], p[2]))
            .collect::<Vec<_>>()
            .join(", ")
    ))
    .expect("tags");
    let seen = sightings(&frame_of(&truth, &line, &Exposure::default()), &on_line);
    assert_eq!(seen.len(), 4);
    let e = calibrate(&uncalibrated(), &seen).expect_err("collinear");
    assert!(matches!(e, CalibrationError::Collinear { .. }), "{e}");
    assert!(e.to_string().contains("lie (nearly) on one line"), "{e}");
}

#[test]
fn a_wrong_position_in_the_tags_file_shows_in_its_residual() {
    let tags = Tags::parse(common::TAGS_TOML).expect("tags");
    let truth = common::pose(&common::camera());
    let mut seen = sightings(&frame_of(&truth, &listed(&tags), &Exposure::default()), &tags);
    // Tag 24 listed 6 cm from where it is.
    seen.iter_mut().find(|s| s.id == 24).expect("24").position[0] += 0.06;
    let solved = calibrate(&uncalibrated(), &seen).expect("still a pose");
    let worst = solved.residuals.iter().max_by(|a, b| a.pixels.total_cmp(&b.pixels)).expect("residuals");
    assert_eq!(worst.id, 24, "{:?}", solved.residuals);
    assert!(worst.metres > 0.02, "{:?}", solved.residuals);
}
