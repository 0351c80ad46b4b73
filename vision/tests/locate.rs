//! Tags rendered at known poses on can tops, found again: every visible tag within 5 mm
//! in x and y and 3° in yaw, under changed light, blur, noise and lens distortion.

mod common;

use common::{camera, cans, pose, table, wrap, Can};
use vision::locator::{Locator, ObjectTops};
use vision::render::{render, Exposure, Patch, PatchShape};
use vision::{Camera, Detector, DetectorOptions, Family, Tags};

const TOPS: ObjectTops = ObjectTops { target: 0.235, obstacle: 0.235 };

fn locator(camera: Camera) -> Locator {
    let tags = Tags::parse(common::TAGS_TOML).expect("the example tags");
    Locator::new(camera, tags, TOPS, DetectorOptions::default(), None).expect("a locator")
}

fn detector() -> Detector {
    Detector::new(Family::Tag36h11, DetectorOptions::default()).expect("a detector")
}

/// Asserts every can's tag is found within the tolerances; returns the worst errors.
fn check_all_found(camera: Camera, exposure: &Exposure, what: &str) -> (f64, f64) {
    let placed = pose(&camera);
    let cans = cans();
    let image = render(&camera, &placed, &table(&detector(), &cans, &[]), exposure);
    let seen = locator(camera).see(&image, what).expect("a frame of the camera's size");
    let (mut worst_xy, mut worst_yaw) = (0.0f64, 0.0f64);
    for can in &cans {
        let Some(t) = seen.tags.iter().find(|t| t.id == can.id) else {
            panic!("{what}: tag {} not found; seen {:?}, rejected {:?}", can.id, seen.tags, seen.rejected)
        };
        let (dx, dy) = (t.position[0] - can.xy[0], t.position[1] - can.xy[1]);
        let dyaw = wrap(t.yaw - can.yaw).abs();
        assert!(dx.abs() < 0.005 && dy.abs() < 0.005, "{what}: tag {} off by ({dx:.4}, {dy:.4}) m", can.id);
        assert!(dyaw < 3f64.to_radians(), "{what}: tag {} turned {:.2}° off", can.id, dyaw.to_degrees());
        assert!((t.position[2] - common::TOP).abs() < 1e-9, "{what}: on its plane");
        worst_xy = worst_xy.max(dx.abs()).max(dy.abs());
        worst_yaw = worst_yaw.max(dyaw);
    }
    assert_eq!(seen.tags.len(), cans.len(), "{what}: nothing else reported");
    (worst_xy, worst_yaw)
}

#[test]
fn every_tag_is_found_within_5_mm_and_3_degrees_in_a_sharp_frame() {
    let (xy, yaw) = check_all_found(camera(), &common::sharp(), "sharp");
    // Sharp and noiseless, the corners are sub-pixel: far inside the tolerances.
    assert!(xy < 0.001 && yaw < 0.5f64.to_radians(), "sharp: {xy} m, {yaw} rad");
}

#[test]
fn dim_uneven_light_is_no_obstacle() {
    let dim = Exposure { gain: 0.45, offset: 12.0, falloff: 0.5, ..Exposure::default() };
    check_all_found(camera(), &dim, "dim, falling off to the right");
    let bright = Exposure { gain: 1.15, offset: 20.0, ..Exposure::default() };
    check_all_found(camera(), &bright, "bright, near saturation");
}

#[test]
fn blur_and_sensor_noise_keep_the_tags_within_tolerance() {
    let blurred = Exposure { blur: 1.2, noise: 4.0, seed: 7, ..Exposure::default() };
    check_all_found(camera(), &blurred, "blurred 1.2 px, noise σ 4");
    let noisy = Exposure { noise: 10.0, seed: 11, ..Exposure::default() };
    check_all_found(camera(), &noisy, "noise σ 10");
}

#[test]
fn a_distorted_lens_is_undone() {
    let mut distorted = camera();
    distorted.distortion = [-0.12, 0.05, 0.001, -0.0008, -0.01];
    check_all_found(distorted.clone(), &common::sharp(), "distorted");
    // The model itself: a pixel's normalised ray projects back to the pixel.
    for (u, v) in [(0.0, 0.0), (1279.0, 959.0), (200.0, 800.0), (643.5, 477.5)] {
        let back = distorted.pixel_of_normalized(distorted.normalized_of_pixel([u, v]));
        assert!((back[0] - u).abs() < 1e-6 && (back[1] - v).abs() < 1e-6, "({u}, {v}) came back as {back:?}");
    }
}

#[test]
fn a_half_covered_tag_is_not_reported_with_a_wrong_pose() {
    let camera = camera();
    let placed = pose(&camera);
    let cans = cans();
    let mut scene = table(&detector(), &cans, &[]);
    // A dark sheet (an arm's shadow, a hand) over one half of tag 2, and over the left
    // third of tag 4, a little above the cans' tops.
    for (id, cover) in [(2, 0.5), (4, 0.33)] {
        let can: &Can = cans.iter().find(|c| c.id == id).expect("can");
        let (s, c) = can.yaw.sin_cos();
        let shift = 0.0225 - cover * 0.045 / 2.0;
        let centre = [can.xy[0] - c * shift, can.xy[1] - s * shift, common::TOP + 0.01];
        let sheet = Patch {
            centre,
            shape: PatchShape::Rectangle { half: [cover * 0.045 / 2.0 + 0.0005, 0.04], yaw: can.yaw },
            level: 60,
        };
        scene.patches.push(sheet);
    }
    let image = render(&camera, &placed, &scene, &common::sharp());
    let seen = locator(camera).see(&image, "half covered").expect("frame");
    for t in &seen.tags {
        let can = cans.iter().find(|c| c.id == t.id).expect("only known cans are reported");
        let off = ((t.position[0] - can.xy[0]).powi(2) + (t.position[1] - can.xy[1]).powi(2)).sqrt();
        assert!(off < 0.005 && wrap(t.yaw - can.yaw).abs() < 3f64.to_radians(), "tag {} reported {off} m off", t.id);
    }
    for hidden in [2, 4] {
        assert!(seen.tags.iter().all(|t| t.id != hidden), "covered tag {hidden} was decoded: {:?}", seen.tags);
    }
    assert_eq!(seen.tags.len(), cans.len() - 2, "the uncovered tags are all found");
}

#[test]
fn a_frame_without_tags_is_an_empty_list() {
    let camera = camera();
    let placed = pose(&camera);
    let mut scene = table(&detector(), &[], &[]);
    scene.patches.push(Patch { centre: [0.8, -0.3, 0.235], shape: PatchShape::Disc { radius: 0.039 }, level: 200 });
    let image = render(&camera, &placed, &scene, &Exposure { noise: 3.0, ..Exposure::default() });
    let seen = locator(camera).see(&image, "empty").expect("frame");
    assert!(seen.tags.is_empty() && seen.unknown.is_empty() && seen.rejected.is_empty(), "{seen:?}");
}

#[test]
fn ids_the_tags_file_does_not_list_are_reported_as_unknown() {
    let camera = camera();
    let placed = pose(&camera);
    let strays = [Can { id: 30, xy: [0.8, -0.3], yaw: 0.0 }, Can { id: 31, xy: [0.7, -0.45], yaw: 1.0 }];
    let image = render(&camera, &placed, &table(&detector(), &strays, &[]), &common::sharp());
    let seen = locator(camera).see(&image, "strays").expect("frame");
    assert!(seen.tags.is_empty());
    assert_eq!(seen.unknown, vec![30, 31]);
}

#[test]
fn a_tag_on_another_plane_than_its_role_says_is_rejected_not_misplaced() {
    // Tag 1 (an obstacle, said to be on a can's top) lies on the table instead: its
    // corners on the top's plane make a square 19 % too small.
    let camera = camera();
    let placed = pose(&camera);
    let mut scene = table(&detector(), &cans()[..1], &[]);
    scene.tags.push(vision::render::PrintedTag {
        pattern: detector().pattern(1).expect("id"),
        centre: [0.65, -0.40, 0.0],
        yaw: 0.4,
        size: 0.045,
    });
    let image = render(&camera, &placed, &scene, &common::sharp());
    let seen = locator(camera).see(&image, "tag on the table").expect("frame");
    assert_eq!(seen.tags.iter().map(|t| t.id).collect::<Vec<_>>(), vec![0]);
    assert!(
        matches!(seen.rejected.as_slice(), [vision::locate::LocateError::NotSquare { id: 1, .. }]),
        "{:?}",
        seen.rejected
    );
}

#[test]
fn a_frame_of_another_size_than_the_camera_file_is_refused_by_name() {
    let image = vision::GrayImage::filled(640, 480, 128);
    let e = locator(camera()).see(&image, "small.png").expect_err("wrong size");
    assert_eq!(e.to_string(), "small.png: the frame is 640×480 px, the camera file says 1280×960");
}

#[test]
fn detection_leaves_the_image_as_it_was_whatever_the_filtering() {
    // Undecimated with a blur σ, the C library blurs its input in place: the wrapper
    // must hand it a copy, never the caller's (shared) pixels.
    let camera = camera();
    let image = render(
        &camera,
        &pose(&camera),
        &table(&detector(), &cans(), &[]),
        &Exposure { noise: 3.0, ..Exposure::default() },
    );
    let before = image.clone();
    for (quad_decimate, quad_sigma) in [(1.0, 0.8), (1.0, -0.8), (2.0, 0.8), (1.0, 0.0)] {
        let mut d = Detector::new(
            Family::Tag36h11,
            DetectorOptions { quad_decimate, quad_sigma, ..DetectorOptions::default() },
        )
        .unwrap();
        assert_eq!(d.detect(&image).unwrap().len(), cans().len());
        assert!(image == before, "decimate {quad_decimate}, σ {quad_sigma}: the image was changed");
    }
}

#[test]
fn other_families_are_found_by_their_own_patterns() {
    let camera = camera();
    let placed = pose(&camera);
    let cans = cans();
    for family in [Family::Tag25h9, Family::TagStandard41h12, Family::Tag16h5] {
        let text = common::TAGS_TOML.replace("family = \"tag36h11\"", &format!("family = \"{}\"", family.name()));
        let tags = Tags::parse(&text).expect("tags");
        let patterns = Detector::new(family, DetectorOptions::default()).expect("detector");
        let image =
            render(&camera, &placed, &table(&patterns, &cans, &[]), &Exposure { noise: 2.0, ..Exposure::default() });
        let seen = Locator::new(camera.clone(), tags, TOPS, DetectorOptions::default(), None)
            .expect("locator")
            .see(&image, family.name())
            .expect("frame");
        for can in &cans {
            let t = seen
                .tags
                .iter()
                .find(|t| t.id == can.id)
                .unwrap_or_else(|| panic!("{}: tag {} not found", family.name(), can.id));
            let off = (t.position[0] - can.xy[0]).hypot(t.position[1] - can.xy[1]);
            assert!(
                off < 0.005 && wrap(t.yaw - can.yaw).abs() < 3f64.to_radians(),
                "{}: tag {} {off} m off",
                family.name(),
                can.id
            );
        }
    }
}

#[test]
fn a_jpeg_frame_is_read_and_located_like_a_png() {
    let camera = camera();
    let image = render(
        &camera,
        &pose(&camera),
        &table(&detector(), &cans(), &[]),
        &Exposure { noise: 2.0, ..Exposure::default() },
    );
    let mut bytes = Vec::new();
    let mut encoder = image::codecs::jpeg::JpegEncoder::new_with_quality(&mut bytes, 80);
    encoder
        .encode(image.pixels(), camera.width as u32, camera.height as u32, image::ExtendedColorType::L8)
        .expect("jpeg");
    let decoded = vision::GrayImage::decode(&bytes, std::path::Path::new("frame.jpg")).expect("a JPEG");
    let seen = locator(camera).see(&decoded, "frame.jpg").expect("frame");
    assert_eq!(seen.tags.len(), cans().len(), "{:?}", seen.rejected);
    for can in cans() {
        let t = seen.tags.iter().find(|t| t.id == can.id).expect("found");
        assert!((t.position[0] - can.xy[0]).hypot(t.position[1] - can.xy[1]) < 0.005);
    }
}

#[test]
fn a_low_resolution_camera_straight_down_sees_small_tags_at_a_finer_decimation() {
    // 640×480, f = 400 px, 0.92 m above the cans' tops: tags 20 px wide. Decimated by 2
    // they would be 10 px, and with noise half of them are lost; the locator chooses 1.5.
    let mut camera = Camera::pinhole(640, 480, 400.0);
    let placed = vision::render::look_at([0.78, -0.28, 1.155], [0.78, -0.28, 0.0], [1.0, 0.0, 0.0]);
    camera.robot_from_camera = Some(placed);
    let small = vision::locator::smallest_tag_pixels(&camera, &placed, 0.235, 0.045);
    assert!((small - 19.6).abs() < 0.2, "{small}");
    let cans: Vec<Can> =
        [(0, [0.70, -0.35], 0.2), (1, [0.86, -0.20], 1.4), (2, [0.62, -0.12], -2.0), (3, [0.95, -0.45], 3.0)]
            .into_iter()
            .map(|(id, xy, yaw)| Can { id, xy, yaw })
            .collect();
    let image =
        render(&camera, &placed, &table(&detector(), &cans, &[]), &Exposure { noise: 2.0, ..Exposure::default() });
    let mut locator = locator(camera);
    assert_eq!(locator.decimation(), 1.5);
    let seen = locator.see(&image, "low resolution").expect("frame");
    for can in &cans {
        let t = seen.tags.iter().find(|t| t.id == can.id).unwrap_or_else(|| panic!("tag {} not found", can.id));
        assert!((t.position[0] - can.xy[0]).hypot(t.position[1] - can.xy[1]) < 0.005, "tag {}", can.id);
        assert!(wrap(t.yaw - can.yaw).abs() < 3f64.to_radians(), "tag {}", can.id);
    }
}

#[test]
fn a_decimation_the_library_cannot_do_is_refused() {
    // It decimates by 1.5 or a whole factor; 1.63 would be done as 1 and the quads then
    // scaled by 1.63: nothing found, silently.
    for bad in [1.63f32, 0.5, 2.5, f32::NAN] {
        let e = Detector::new(Family::Tag36h11, DetectorOptions { quad_decimate: bad, ..DetectorOptions::default() });
        assert!(matches!(e, Err(vision::apriltag::DetectorError::Decimation(_))), "{bad}");
    }
    for good in [1.0f32, 1.5, 2.0, 3.0] {
        assert!(Detector::new(Family::Tag36h11, DetectorOptions { quad_decimate: good, ..DetectorOptions::default() })
            .is_ok());
    }
    assert_eq!(vision::locator::decimation_for(40.0), 2.0);
    assert_eq!(vision::locator::decimation_for(19.6), 1.5);
    assert_eq!(vision::locator::decimation_for(15.0), 1.0);
}
