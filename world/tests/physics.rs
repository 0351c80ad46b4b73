//! The shelf in rapier: pushes move what they touch, infeasible pushes are caught, and the
//! same state and push give the same bytes.

use std::path::PathBuf;
use world::physics::{Infeasibility, PushError};
use world::scene::{self, LoadOptions, Shape};
use world::{Config, Scene, ShelfWorld};

fn scene_with(config: &Config, target: [f64; 2], obstacles: &[[f64; 2]]) -> Scene {
    Scene::with_cylinders(config, "test", target, obstacles)
}

fn s2(config: &Config) -> Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    scene::load(&path, config, LoadOptions::default()).unwrap().scene
}

/// The first sweep of the original PHIM plan for S2 (scenes/paper/plans/S2_PHIM.txt).
const S2_SWEEP: [[f64; 2]; 3] = [[0.72, -0.38249], [0.96045, -0.38249], [0.96045, -0.19438]];

#[test]
fn a_pushed_cylinder_moves_in_the_push_direction() {
    let c = Config::default();
    for (dir, start, end) in [
        ("+x", [0.80, -0.30], [0.95, -0.30]),
        ("+y", [0.92, -0.40], [0.92, -0.20]),
        ("-y", [0.92, -0.20], [0.92, -0.40]),
    ] {
        let obstacle = [0.90, -0.30];
        let mut world = ShelfWorld::new(&scene_with(&c, [1.15, -0.05], &[obstacle]), &c).unwrap();
        world.place_pusher(start, 0.0);
        let out = world.push(&[end], 0.1).unwrap();
        assert!(out.feasible, "{dir}: {:?}", out.infeasibility);
        let p = out.objects[1].position;
        let moved = [p[0] - obstacle[0], p[1] - obstacle[1]];
        let push = [end[0] - start[0], end[1] - start[1]];
        let along = (moved[0] * push[0] + moved[1] * push[1]) / (push[0].hypot(push[1]));
        assert!(along > 0.03, "{dir}: moved {moved:?}");
        assert!(out.objects[1].tilt_deg < 5.0, "{dir}: tilted {}", out.objects[1].tilt_deg);
        // The target, far away, stays where it was.
        let t = out.objects[0].position;
        assert!((t[0] - 1.15).abs() < 1e-4 && (t[1] + 0.05).abs() < 1e-4, "{dir}: target at {t:?}");
    }
}

#[test]
fn a_sweep_that_drives_an_object_into_a_wall_is_infeasible() {
    let c = Config::default();
    let mut world = ShelfWorld::new(&scene_with(&c, [1.15, -0.40], &[[0.90, -0.06]]), &c).unwrap();
    world.place_pusher([0.92, -0.16], 0.0);
    let out = world.push(&[[0.92, 0.0]], 0.1).unwrap();
    assert!(!out.feasible);
    match out.infeasibility {
        Some(Infeasibility::WallMoved { ref wall, displacement }) => {
            assert_eq!(wall, "left");
            assert!(displacement > c.feasibility.wall_displacement);
        }
        Some(Infeasibility::PusherBlocked { id, .. }) => assert_eq!(id, 1),
        ref other => panic!("expected a wall moved or a blocked pusher, got {other:?}"),
    }
    // The same sweep stopping short of the wall is fine.
    let mut world = ShelfWorld::new(&scene_with(&c, [1.15, -0.40], &[[0.90, -0.06]]), &c).unwrap();
    world.place_pusher([0.92, -0.16], 0.0);
    assert!(world.push(&[[0.92, -0.11]], 0.1).unwrap().feasible);
}

#[test]
fn an_object_knocked_over_is_detected() {
    // A slender can on a grippy table, pushed at mid-height: friction holds its foot and it
    // tips (tipping comes first when r / push height < μ: 0.02 / 0.117 < 1).
    let c = Config::default();
    let mut s = scene_with(&c, [1.15, -0.05], &[[0.90, -0.30]]);
    s.obstacles[0].shape = Shape::Cylinder { radius: 0.02, height: 0.235 };
    let push = |s: &Scene| {
        let mut world = ShelfWorld::new(s, &c).unwrap();
        world.place_pusher([0.85, -0.30], 0.0);
        world.push(&[[0.98, -0.30]], 0.1).unwrap()
    };
    s.shelf.table_friction = 1.0;
    match push(&s).infeasibility {
        Some(Infeasibility::ObjectToppled { id: 1, tilt_deg }) => assert!(tilt_deg > 30.0),
        other => panic!("expected obstacle 1 toppled, got {other:?}"),
    }
    // On the original's slippery table (friction 0.05) the same can slides instead.
    s.shelf.table_friction = 0.05;
    let out = push(&s);
    assert!(out.feasible, "{:?}", out.infeasibility);
    assert!(out.objects[1].tilt_deg < 10.0);
    assert!(out.objects[1].position[0] > 0.95, "slid to {:?}", out.objects[1].position);
}

#[test]
fn an_object_pushed_off_the_table_falls() {
    // No back wall, and a table that ends 5 cm behind the object.
    let c = Config::default();
    let mut s = scene_with(&c, [1.0, -0.05], &[[1.15, -0.30]]);
    s.shelf.walls.retain(|w| w.name != "back");
    s.shelf.table_x[1] = 1.20;
    let mut world = ShelfWorld::new(&s, &c).unwrap();
    world.place_pusher([1.10, -0.30], 0.0);
    let out = world.push(&[[1.30, -0.30]], 0.2).unwrap();
    assert_eq!(out.infeasibility, Some(Infeasibility::ObjectFell { id: 1 }));
}

#[test]
fn the_same_scene_and_push_give_identical_bytes() {
    let c = Config::default();
    let s = s2(&c);
    let run = || {
        let mut world = ShelfWorld::new(&s, &c).unwrap();
        let out = world.push(&S2_SWEEP, 0.1).unwrap();
        serde_json::to_vec(&out).unwrap()
    };
    let first = run();
    assert_eq!(first, run());
    // And the push did something: it is not equal to doing nothing.
    let still = serde_json::to_vec(&ShelfWorld::new(&s, &c).unwrap().object_poses()).unwrap();
    assert_ne!(first, still);
}

#[test]
fn a_restored_snapshot_continues_exactly_as_the_original() {
    let c = Config::default();
    let s = s2(&c);
    let mut world = ShelfWorld::new(&s, &c).unwrap();
    let first = world.push(&S2_SWEEP[..1], 0.1).unwrap();
    assert!(first.feasible);
    let mid = world.snapshot();
    let rest = world.push(&S2_SWEEP[1..], 0.1).unwrap();

    // Something else in between, then back to the snapshot: the same continuation.
    world.place_pusher([0.9, -0.5], 0.0);
    world.push(&[[1.0, -0.5]], 0.1).unwrap();
    world.restore(&mid);
    let again = world.push(&S2_SWEEP[1..], 0.1).unwrap();
    assert_eq!(serde_json::to_vec(&rest).unwrap(), serde_json::to_vec(&again).unwrap());

    // An uninterrupted world agrees with the restored one at every step.
    let mut a = ShelfWorld::new(&s, &c).unwrap();
    a.push(&S2_SWEEP[..1], 0.1).unwrap();
    let snap = a.snapshot();
    let mut b = ShelfWorld::new(&s, &c).unwrap();
    b.restore(&snap);
    for step in 0..200 {
        a.step();
        b.step();
        let (pa, pb) = (a.object_poses(), b.object_poses());
        if let Some(i) = (0..pa.len()).find(|&i| pa[i] != pb[i]) {
            panic!("step {step}: object {} differs: {:?} vs {:?}", pa[i].id, pa[i], pb[i]);
        }
    }
}

/// Within 1 cm: on the 0.05-friction table where a can ends is chaotic, and the figure
/// moves with any change of the physics (6.1 mm since a world's objects settle in place
/// at the start, under 5 mm before).
#[test]
fn halving_the_time_step_moves_s2_by_less_than_a_centimetre() {
    let c = Config::default();
    let s = s2(&c);
    let mut fine = c.clone();
    fine.physics.dt /= 2.0;
    let coarse = ShelfWorld::new(&s, &c).unwrap().push(&S2_SWEEP, 0.1).unwrap();
    let detailed = ShelfWorld::new(&s, &fine).unwrap().push(&S2_SWEEP, 0.1).unwrap();
    assert!(coarse.feasible && detailed.feasible);
    let worst = coarse
        .objects
        .iter()
        .zip(&detailed.objects)
        .map(|(a, b)| (a.position[0] - b.position[0]).hypot(a.position[1] - b.position[1]))
        .fold(0.0, f64::max);
    assert!(worst < 0.01, "dt {} vs {}: objects differ by up to {:.1} mm", c.physics.dt, fine.physics.dt, worst * 1e3);
    // The sweep did move objects by more than that difference.
    let moved = coarse
        .objects
        .iter()
        .zip(s.objects())
        .map(|(a, o)| (a.position[0] - o.position[0]).hypot(a.position[1] - o.position[1]));
    assert!(moved.fold(0.0, f64::max) > 0.05);
}

#[test]
fn bad_pushes_are_errors_not_panics() {
    let c = Config::default();
    let mut world = ShelfWorld::new(&s2(&c), &c).unwrap();
    assert!(matches!(world.push(&[[f64::NAN, 0.0]], 0.1), Err(PushError::NonFiniteWaypoint { index: 0, .. })));
    assert!(matches!(
        world.push(&[[0.8, -0.3], [0.9, f64::INFINITY]], 0.1),
        Err(PushError::NonFiniteWaypoint { index: 1, .. })
    ));
    assert!(matches!(world.push(&[[0.8, -0.3]], 0.0), Err(PushError::BadSpeed(_))));
    assert!(matches!(world.push(&[[0.8, -0.3]], f64::NAN), Err(PushError::BadSpeed(_))));
    assert!(matches!(world.push(&[[100.0, -0.3]], 0.1), Err(PushError::TooLong { .. })));
    world.place_pusher([f64::NAN, -0.3], 0.0);
    assert!(matches!(world.push(&[[0.8, -0.3]], 0.1), Err(PushError::NonFiniteStart(_))));
}

#[test]
fn a_world_is_not_built_from_a_bad_scene_or_config() {
    let c = Config::default();
    let mut s = scene_with(&c, [1.15, -0.30], &[[0.90, -0.30]]);
    s.obstacles[0].position[1] = f64::NAN;
    match ShelfWorld::new(&s, &c) {
        Err(world::physics::WorldError::Scene(e)) => assert!(e.to_string().contains("obstacles[0].position"), "{e}"),
        other => panic!("expected a scene error, got {:?}", other.err()),
    }
    let mut bad = c.clone();
    bad.physics.dt = 0.0;
    let s = scene_with(&c, [1.15, -0.30], &[[0.90, -0.30]]);
    assert!(matches!(ShelfWorld::new(&s, &bad), Err(world::physics::WorldError::Config(e)) if e.key() == "physics.dt"));
}

#[test]
fn a_move_through_free_space_is_not_simulated() {
    let c = Config::default();
    let s = scene_with(&c, [1.15, -0.05], &[[0.95, -0.45]]);
    let mut world = ShelfWorld::new(&s, &c).unwrap();
    let before = world.object_poses();
    // Out in front of the shelf and back in beside nothing: 30 cm of free space.
    let out = world.push(&[[0.60, -0.30], [0.60, -0.10], [0.75, -0.10]], 0.1).unwrap();
    assert!(out.feasible);
    assert!(out.steps <= 2, "{} steps for a free move", out.steps);
    // Only the settling step ran: the cans sat down on the table by a fraction of a mm.
    for (a, b) in out.objects.iter().zip(&before) {
        assert!((a.position[0] - b.position[0]).hypot(a.position[1] - b.position[1]) < 5e-4, "{a:?} vs {b:?}");
    }
    assert_eq!(out.tip, [0.75, -0.10]);
    // A move that touches the can is simulated step by step.
    world.place_pusher([0.85, -0.45], 0.0);
    let touch = world.push(&[[0.97, -0.45]], 0.1).unwrap();
    assert!(touch.steps > 60, "{}", touch.steps);
    assert!(touch.objects[1].position[0] > 0.96);
}

/// A disturbance moves every object as far as the walls (and the arm's kinematic bodies,
/// in the twin) leave room: the whole shift where it fits, the part that fits where it does
/// not, and `shift_fits` says which beforehand.
#[test]
fn a_shift_of_every_object_stops_at_what_is_in_the_way() {
    let config = Config::default();
    // One can 3 cm from the right wall's inner face (interior y from −0.555).
    let scene = scene_with(&config, [1.10, -0.30], &[[0.90, -0.555 + 0.039 + 0.03]]);
    let mut world = ShelfWorld::new(&scene, &config).unwrap();
    assert!(world.shift_fits([0.0, 0.02]), "away from the wall: free");
    assert!(world.shift_fits([0.0, -0.02]), "2 cm toward the wall: it fits in 3");
    assert!(!world.shift_fits([0.0, -0.05]), "5 cm toward the wall: into it");
    let applied = world.displace_objects([0.0, -0.05]);
    assert!(applied[1] < -0.02 && applied[1] > -0.035, "as far as the wall: {applied:?}");
}

/// A world begins with its objects where the scene put them, sunk into the table: built
/// again from the poses it shows (what perception sees of it), it is the same world to
/// the last bit. S2's cylinders and a generated scene's. (A box turned to a yaw comes back
/// through f32 and atan2 a last bit off, and sinks differently: not exact.)
#[test]
fn a_world_built_from_the_poses_a_settled_world_shows_is_that_world() {
    let config = Config::default();
    let options = world::scene::GeneratorOptions { seed: 77, obstacles: 7, ..Default::default() };
    let generated = world::scene::generate(&options, &config).unwrap();
    for scene in [s2(&config), generated] {
        let seen = ShelfWorld::new(&scene, &config).unwrap().object_poses();
        let mut again = scene.clone();
        let moved = |o: &mut world::scene::Object| {
            let p = seen.iter().find(|p| p.id == o.id).unwrap();
            (o.position, o.yaw) = (p.position, p.yaw);
        };
        moved(&mut again.target);
        again.obstacles.iter_mut().for_each(moved);
        let shown = ShelfWorld::new(&again, &config).unwrap().object_poses();
        for (a, b) in seen.iter().zip(&shown) {
            let bits = |p: &world::physics::ObjectPose| [p.position[0], p.position[1], p.z].map(f64::to_bits);
            assert_eq!(bits(a), bits(b), "{}: object {} seen at {a:?}, rebuilt at {b:?}", scene.name, a.id);
            // A yaw comes back through f32 and atan2: within a few f32 ulps.
            assert!((a.yaw - b.yaw).abs() < 1e-6, "{}: object {} yaw {} then {}", scene.name, a.id, a.yaw, b.yaw);
        }
    }
    // Free to slide as they sink (`settle_in_place = false`), S2's cans end tens of µm from
    // where the scene put them, and a world rebuilt from those poses slides them again.
    let mut free = config.clone();
    free.physics.settle_in_place = false;
    let scene = s2(&free);
    let slid: Vec<f64> = ShelfWorld::new(&scene, &free)
        .unwrap()
        .object_poses()
        .iter()
        .zip(scene.objects())
        .map(|(p, o)| (p.position[0] - o.position[0]).hypot(p.position[1] - o.position[1]))
        .collect();
    eprintln!("free settling: S2's objects slid {:.1?} µm", slid.iter().map(|d| d * 1e6).collect::<Vec<_>>());
    assert!(slid.iter().all(|&d| d > 1e-5), "slid {slid:?} m");
}
