//! Bad input named, never a panic: images, camera files, tags files.

use std::path::Path;
use vision::frames::{Files, FrameSource};
use vision::{Camera, GrayImage, Tags};

fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("phim-vision-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

#[test]
fn a_truncated_png_and_a_text_file_named_png_are_errors_naming_the_file() {
    let d = dir("bad-images");
    let good = GrayImage::filled(64, 48, 90);
    let whole = d.join("whole.png");
    good.save_png(&whole).expect("write");
    let bytes = std::fs::read(&whole).expect("read");
    let truncated = d.join("truncated.png");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).expect("write");
    let text = d.join("notes.png");
    std::fs::write(&text, "these are not pixels\n").expect("write");

    assert_eq!(GrayImage::load(&whole).expect("a whole PNG"), good);
    for bad in [&truncated, &text] {
        let e = GrayImage::load(bad).expect_err("a bad image");
        let message = e.to_string();
        assert!(message.starts_with(&format!("{}: ", bad.display())), "{message}");
        assert!(message.contains("not a readable PNG or JPEG"), "{message}");
    }
    let missing = GrayImage::load(&d.join("gone.png")).expect_err("no file");
    assert!(missing.to_string().contains("gone.png: No such file"), "{missing}");

    // A directory source reads them in name order and reports the bad one where it is.
    let mut files = Files::directory(&d).expect("images");
    let names: Vec<_> = files.paths().iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["notes.png", "truncated.png", "whole.png"]);
    assert!(files.next_frame().expect("first").is_err());
    assert!(files.next_frame().expect("second").is_err());
    assert_eq!(files.next_frame().expect("third").expect("whole").image, good);
    assert!(files.next_frame().is_none());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_directory_without_images_is_refused() {
    let d = dir("no-images");
    std::fs::write(d.join("readme.txt"), "x").expect("write");
    let e = Files::directory(&d).err().expect("no images");
    assert_eq!(e.to_string(), format!("{}: no .png, .jpg or .jpeg files", d.display()));
    let e = Files::directory(Path::new("/nonexistent-frames")).err().expect("no dir");
    assert!(e.to_string().starts_with("/nonexistent-frames: "), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn camera_files_are_checked() {
    let base = "width = 1280\nheight = 960\nfx = 1000.0\nfy = 1000.0\ncx = 643.5\ncy = 477.5\n";
    let camera = Camera::parse(base).expect("intrinsics only");
    assert!(camera.robot_from_camera.is_none());
    assert!(camera.placed().unwrap_err().contains("phim calibrate"));
    for (bad, why) in [
        (base.replace("fx = 1000.0", "fx = -5.0"), "fx = -5: the focal length must be > 0"),
        (base.replace("cx = 643.5", "cx = nan"), "cx = NaN is not finite"),
        (base.replace("width = 1280", "width = 0"), "width and height must be 1 to 32767"),
        (format!("{base}[robot_from_camera]\ntranslation = [0, 0, 1]\nrotation = [0, 0, 0, 2]\n"), "has norm 2.0000"),
        (format!("{base}zoom = 2\n"), "unknown field `zoom`"),
    ] {
        let e = Camera::parse(&bad).expect_err(why);
        assert!(e.contains(why), "{e} should say {why}");
    }
    // What `phim calibrate` writes reads back the same.
    let mut placed = camera.clone();
    placed.robot_from_camera = Some(vision::render::look_at([0.6, -0.27, 1.25], [0.9, -0.27, 0.2], [1.0, 0.0, 0.0]));
    placed.distortion = [-0.1, 0.01, 0.0, 0.001, 0.0];
    let back = Camera::parse(&placed.to_toml()).expect("written camera");
    assert_eq!(back.distortion, placed.distortion);
    let (a, b) = (back.robot_from_camera.unwrap(), placed.robot_from_camera.unwrap());
    assert!((a.translation.vector - b.translation.vector).norm() < 1e-12 && a.rotation.angle_to(&b.rotation) < 1e-12);
}

#[test]
fn tags_files_are_checked() {
    let tags = Tags::parse("size = 0.045\ntarget = 0\nobstacles = [1, 2]\n").expect("the least file");
    assert_eq!(tags.family, vision::Family::Tag36h11);
    assert_eq!(tags.role_of(0), Some(vision::Role::Target));
    assert_eq!(tags.role_of(2), Some(vision::Role::Obstacle));
    assert_eq!(tags.role_of(9), None);
    for (bad, why) in [
        ("size = 0.045\ntarget = 0\nobstacles = [1, 0]\n", "tag 0 is listed twice (in target and in obstacles)"),
        ("family = \"tag99\"\nsize = 0.045\ntarget = 0\n", "family `tag99` is not one of tag16h5"),
        ("size = -1\ntarget = 0\n", "size = -1: the tag's edge must be between 0 and 2 m"),
        ("size = 0.045\n", "missing field `target`"),
        (
            "size = 0.045\ntarget = 0\ncalibration = [{ id = 5, position = [0.1, nan, 0] }]\n",
            "calibration tag 5: position",
        ),
    ] {
        let e = Tags::parse(bad).expect_err(why);
        assert!(e.contains(why), "{e} should say {why}");
    }
}
