//! Scene files: the paper's scenes load, and every malformed input gives an error that
//! names the file, where in it, and the problem.

use std::path::PathBuf;
use world::scene::{self, LoadOptions, OriginalShapes, SceneErrorKind, Shape};
use world::{Config, SceneError};

fn paper(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper").join(name)
}

fn toml(text: &str) -> Result<world::Scene, SceneError> {
    scene::parse_toml(text, "bad.toml", "bad", &Config::default())
}

fn original(text: &str) -> Result<world::Scene, SceneError> {
    scene::parse_original(text, "bad.txt", "bad", &Config::default(), OriginalShapes::Cylinders).map(|l| l.scene)
}

const TARGET: &str = "[target]\nposition = [1.13, -0.27]\n";

#[test]
fn every_paper_scene_loads_with_one_target_and_seven_obstacles() {
    let config = Config::default();
    let names: Vec<String> =
        (1..=5).map(|i| format!("S{i}.txt")).chain((1..=10).map(|i| format!("M{i}.txt"))).collect();
    for name in &names {
        for shapes in [OriginalShapes::Cylinders, OriginalShapes::Ycb] {
            let loaded = scene::load(&paper(name), &config, LoadOptions { original_shapes: shapes })
                .unwrap_or_else(|e| panic!("{name} ({shapes:?}): {e}"));
            let s = &loaded.scene;
            assert_eq!(s.obstacles.len(), 7, "{name}");
            assert_eq!(s.target.id, 0);
            // Corrections of the recorded positions stay within the importer's bound.
            assert!(loaded.notes.len() <= 8, "{name}: {:?}", loaded.notes);
            scene::validate(s, &config, name).unwrap();
            let boxes = s.obstacles.iter().filter(|o| matches!(o.shape, Shape::Box { .. })).count();
            assert_eq!(boxes, if shapes == OriginalShapes::Ycb { 3 } else { 0 }, "{name}");
        }
    }
}

#[test]
fn s_scenes_start_the_pusher_at_the_recorded_gripper() {
    let s = scene::load(&paper("S2.txt"), &Config::default(), LoadOptions::default()).unwrap().scene;
    assert!((s.pusher.tip[0] - 0.7199374901281785).abs() < 1e-15);
    assert!((s.pusher.tip[1] + 0.29995373455091545).abs() < 1e-15);
    let m = scene::load(&paper("M1.txt"), &Config::default(), LoadOptions::default()).unwrap().scene;
    assert_eq!(m.pusher.tip, [0.72, -0.30]);
}

#[test]
fn overlapping_recorded_positions_are_separated_and_reported() {
    // S2's obstacles 3 and 6 are 6.2 cm apart: 3.9 cm cylinders overlap by 1.6 cm.
    let loaded = scene::load(&paper("S2.txt"), &Config::default(), LoadOptions::default()).unwrap();
    assert_eq!(loaded.notes.len(), 2, "{:?}", loaded.notes);
    assert!(loaded.notes[0].contains("S2.txt:6: obstacle 3: moved 8.1 mm"), "{}", loaded.notes[0]);
    let s = &loaded.scene;
    let d = s.obstacles[2].footprint().distance(&s.obstacles[5].footprint());
    assert!((0.0..1e-3).contains(&d), "{d}");
}

#[test]
fn the_native_example_loads_and_round_trips_through_toml() {
    let config = Config::default();
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/example.toml");
    let s = scene::load_toml(&path, &config).unwrap();
    assert_eq!(s.obstacles.len(), 3);
    assert_eq!(s.obstacles[2].shape, Shape::Box { size: [0.0717, 0.1638, 0.1135] });
    assert_eq!(s.obstacles[1].mass, 0.2);
    assert_eq!(s.obstacles[0].friction, config.objects.obstacle_friction);
    let text = scene::to_toml(&s).unwrap();
    let back = scene::parse_toml(&text, "roundtrip.toml", "x", &config).unwrap();
    assert_eq!(back, s);
}

#[test]
fn overlapping_objects_are_refused_naming_both_lines() {
    let e =
        toml(&format!("{TARGET}[[obstacles]]\nposition = [0.80, -0.25]\n[[obstacles]]\nposition = [0.85, -0.25]\n"))
            .unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::Overlap { depth_mm, .. } if (depth_mm - 28.0).abs() < 1e-6), "{e}");
    let text = e.to_string();
    assert!(text.starts_with("bad.toml:5: obstacles[1]"), "{text}");
    assert!(text.contains("obstacles[0] (line 3)"), "{text}");
}

#[test]
fn an_object_outside_the_shelf_is_refused() {
    let e = toml(&format!("{TARGET}[[obstacles]]\nposition = [0.70, -0.25]\n")).unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::OutsideShelf { by_mm, .. } if (by_mm - 19.0).abs() < 1e-6), "{e}");
    assert!(e.to_string().starts_with("bad.toml:3: obstacles[0]"), "{e}");
}

#[test]
fn nan_and_inf_are_refused_with_their_key() {
    let e = toml(&format!("{TARGET}[[obstacles]]\nposition = [nan, -0.25]\n")).unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::NotFinite { value } if value.is_nan()), "{e}");
    assert!(e.to_string().contains("obstacles[0].position"), "{e}");
    let e = toml("[target]\nposition = [1.0, -0.2]\nmass = inf\n").unwrap_err();
    assert!(e.to_string().contains("target.mass"), "{e}");
    let e = original("object\n1.0 -0.2\nobstacle\n0.8 inf\n").unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::NotFinite { .. }), "{e}");
    assert!(e.to_string().starts_with("bad.txt:4: obstacle 1"), "{e}");
    let e = toml("[target]\nposition = [1.0, -0.2]\n[pusher]\ntip = [0.7, nan]\n").unwrap_err();
    assert!(e.to_string().contains("pusher.tip"), "{e}");
}

#[test]
fn a_scene_without_a_target_is_refused() {
    let e = toml("[[obstacles]]\nposition = [0.80, -0.25]\n").unwrap_err();
    assert_eq!(e.kind, SceneErrorKind::NoTarget);
    let e = original("obstacle\n0.8 -0.25\n").unwrap_err();
    assert_eq!(e.kind, SceneErrorKind::NoTarget);
}

#[test]
fn duplicate_ids_are_refused() {
    let e = toml(&format!(
        "{TARGET}[[obstacles]]\nid = 4\nposition = [0.80, -0.25]\n[[obstacles]]\nid = 4\nposition = [0.95, -0.25]\n"
    ))
    .unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::DuplicateId { id: 4, .. }), "{e}");
    assert!(e.to_string().starts_with("bad.toml:6: obstacles[1]"), "{e}");
    let e = toml("[target]\nposition = [1.13, -0.27]\n[[obstacles]]\nid = 0\nposition = [0.80, -0.25]\n").unwrap_err();
    assert!(e.to_string().contains("already used by target (line 1)"), "{e}");
}

#[test]
fn unknown_keys_are_refused_with_their_line() {
    let e = toml(&format!("{TARGET}[[obstacles]]\nposition = [0.80, -0.25]\ncolour = \"red\"\n")).unwrap_err();
    assert_eq!(e.kind, SceneErrorKind::UnknownKey("colour".into()));
    assert!(e.to_string().starts_with("bad.toml:5"), "{e}");
    let e = toml("[target]\nposition = [1.13, -0.27]\nshape = { kind = \"sphere\", radius = 0.1 }\n").unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::Syntax(_)), "{e}");
    assert!(e.to_string().contains("sphere"), "{e}");
    let e = original("object\n1.0 -0.2\nobstacles\n0.8 -0.25\n").unwrap_err();
    assert_eq!(e.kind, SceneErrorKind::UnknownKey("obstacles".into()));
    assert!(e.to_string().starts_with("bad.txt:3"), "{e}");
}

#[test]
fn empty_files_are_refused() {
    assert_eq!(toml("").unwrap_err().kind, SceneErrorKind::Empty);
    assert_eq!(toml("  \n\n").unwrap_err().kind, SceneErrorKind::Empty);
    assert_eq!(original("\n").unwrap_err().kind, SceneErrorKind::Empty);
}

#[test]
fn original_format_errors_name_the_line() {
    let cases = [
        ("object\n1.0 -0.2 0.3\n", "bad.txt:2", "expected 2 numbers"),
        ("object\n1.0 abc\n", "bad.txt:2", "`abc` is not a number"),
        ("0.8 -0.2\nobject\n1.0 -0.2\n", "bad.txt:1", "numbers before"),
        ("object\n1.0 -0.2\nobject\n1.1 -0.3\n", "bad.txt:4", "a second target; the first is on line 2"),
        ("object\n1.0 -0.2\ntip_gripper\n0.7 -0.3 1.0\n", "bad.txt:4", "expected 7 numbers"),
    ];
    for (text, at, what) in cases {
        let e = original(text).unwrap_err().to_string();
        assert!(e.starts_with(at) && e.contains(what), "{text:?} gave {e}");
    }
}

#[test]
fn a_recorded_position_too_far_off_is_refused_not_corrected() {
    // Two obstacles at the same spot would have to move 3.9 cm each; one 6 cm into the
    // back wall would have to move 6 cm.
    let e = original("object\n1.10 -0.2\nobstacle\n1.23 -0.4\n").unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::CannotReconcile { shift_mm } if shift_mm > 40.0), "{e}");
    assert!(e.to_string().starts_with("bad.txt:4: obstacle 1"), "{e}");
}

#[test]
fn a_missing_file_is_an_error_naming_it() {
    let e = scene::load(&paper("nope.txt"), &Config::default(), LoadOptions::default()).unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::Io(_)));
    assert!(e.to_string().contains("nope.txt"), "{e}");
}

#[test]
fn a_config_file_overrides_defaults_and_refuses_typos() {
    let c = Config::from_toml("[physics]\ndt = 0.01\n[planner]\npersistence_nu = 0.02\n", "c.toml").unwrap();
    assert_eq!(c.physics.dt, 0.01);
    assert_eq!(c.planner.persistence_nu, 0.02);
    assert_eq!(c.shelf, Config::default().shelf);
    let e = Config::from_toml("[physics]\ndtt = 0.01\n", "c.toml").unwrap_err();
    assert_eq!(e.line, Some(2));
    assert!(e.to_string().contains("dtt"), "{e}");
    let e = Config::from_toml("[shelf]\nfront_x = nan\n", "c.toml").unwrap_err();
    assert!(e.to_string().contains("shelf.front_x"), "{e}");
}

#[test]
fn executor_limits_default_to_the_urdf_velocities_and_moveit_acceleration() {
    let urdf = [2.0, 2.0, 2.0, 2.0, 4.0, 4.0, 4.0];
    let limits = Config::default().executor.joint_limits(&urdf);
    assert_eq!(limits[0], [2.0, 2.0, 10.0]);
    assert_eq!(limits[6], [4.0, 2.0, 10.0]);
    let c = Config::from_toml("[executor]\nvelocity_scale = 0.5\njerk_limits = [5, 5, 5, 5, 5, 5, 20]\n", "c.toml")
        .unwrap();
    let limits = c.executor.joint_limits(&urdf);
    assert_eq!(limits[6], [2.0, 2.0, 20.0]);
    let c = Config::from_toml("[executor]\nvelocity_limits = [1, 1, 1, 1, 1, 1, 1.5]\n", "c.toml").unwrap();
    assert_eq!(c.executor.joint_limits(&urdf)[6][0], 1.5);
}

/// The paper's stick, which starts where the scene says.
fn stick() -> Config {
    Config::from_toml("[pusher]\nmodel = \"stick\"\n", "stick.toml").unwrap()
}

#[test]
fn an_object_under_the_stick_at_its_start_is_refused() {
    // The tip starts at (0.72, -0.30); its finger reaches back 9.5 cm at 1.25 cm half-width.
    let toml = |text: &str| scene::parse_toml(text, "bad.toml", "bad", &stick());
    let e = toml(&format!("{TARGET}[[obstacles]]\nposition = [0.72, -0.30]\n")).unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::Overlap { ref other, .. } if other == "the pusher at its start"), "{e}");
    assert!(e.to_string().starts_with("bad.toml:3: obstacles[0]"), "{e}");
    // Beside the finger is fine.
    toml(&format!("{TARGET}[[obstacles]]\nposition = [0.75, -0.36]\n")).unwrap();
}

/// The arm waits outside the shelf's front, so a can right behind the front, where the
/// stick would start, is a can in the way, not a bad scene; the stick still refuses it.
#[test]
fn a_can_where_the_stick_would_start_is_refused_only_with_the_stick() {
    let text = format!("{TARGET}[[obstacles]]\nposition = [0.72, -0.30]\n");
    let arm = Config::default();
    assert_eq!(arm.pusher.model, world::config::PusherModel::Arm);
    let s = scene::parse_toml(&text, "front.toml", "front", &arm).unwrap();
    assert_eq!(s.obstacles[0].position, [0.72, -0.30]);
    let e = scene::parse_toml(&text, "front.toml", "front", &stick()).unwrap_err();
    assert!(matches!(e.kind, SceneErrorKind::Overlap { ref other, .. } if other == "the pusher at its start"), "{e}");
}

#[test]
fn unusable_config_values_are_refused_by_key() {
    for (text, key) in [
        ("[physics]\ndt = 0.0\n", "physics.dt"),
        ("[physics]\ndt = 1.0\n", "physics.dt"),
        ("[physics]\nsolver_iterations = 0\n", "physics.solver_iterations"),
        ("[pusher]\nspeed = -0.1\n", "pusher.speed"),
        ("[feasibility]\ntopple_angle_deg = 120.0\n", "feasibility.topple_angle_deg"),
        ("[shelf]\nfront_x = 1.5\n", "shelf.back_x - shelf.front_x"),
        ("[executor]\njerk_limits = [10.0, 10.0]\n", "executor.jerk_limits has 2 values"),
        ("[executor]\nacceleration_limits = [2, 2, 2, -2, 2, 2, 2]\n", "executor.acceleration_limits[3] = -2"),
        ("[executor]\nvelocity_scale = 1.5\n", "executor.velocity_scale"),
    ] {
        let e = Config::from_toml(text, "c.toml").unwrap_err();
        assert!(e.to_string().contains(key), "{text:?}: {e}");
    }
}
