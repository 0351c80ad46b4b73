//! What a push that met nothing says of where an object is, simulated in physics.

use planner::actions::{outcome_poses, scene_poses};
use planner::baselines::{self, Method};
use planner::evidence::{explain_miss, missed, UNMOVED};
use planner::pusher::{planning_scene, SimWorld};
use world::{Config, Scene};

fn paper(name: &str, config: &Config) -> Scene {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenes/paper/{name}.txt"));
    world::scene::load(&path, config, Default::default()).unwrap().scene
}

/// The objects' poses after `waypoints` pushed in `scene`.
fn pushed(scene: &Scene, a: &planner::plan::PlannedAction, config: &Config) -> Vec<([f64; 2], f64)> {
    let scene = planning_scene(scene, config);
    let mut world = SimWorld::new(&scene, config).unwrap();
    outcome_poses(&world.push(&a.action.waypoints, a.action.yaw, config.pusher.speed).unwrap())
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// S4's first push of PHIA's plan moves obstacle 7 (object 7) by centimetres; really
/// standing 3 cm off toward −y (direction 12 of 16), the can is missed. Perception
/// reports it where the plan was told, before and after: a miss, and the least shift that
/// explains it is no farther than where the can really is.
#[test]
fn a_missed_can_is_believed_no_farther_than_where_it_is_and_where_the_push_misses_it() {
    let c = Config::default();
    let s = paper("S4", &c);
    let plan = baselines::plan(Method::Phia, &s, &c, 0).unwrap();
    let first = &plan.actions[0];
    let i = 7;
    let believed = scene_poses(&s);
    assert!(distance(first.objects[i].position, believed[i].0) > 0.01, "the plan moves object {i}");

    let truth = [0.0, -0.03];
    let mut actual = s.clone();
    let p = &mut actual.obstacles[i - 1].position;
    *p = [p[0] + truth[0], p[1] + truth[1]];
    world::scene::validate(&actual, &c, "actual").unwrap();
    let after = pushed(&actual, first, &c);
    assert!(distance(after[i].0, actual.obstacles[i - 1].position) < 0.003, "the push misses it where it is");

    // Perception: every object where it is, off by the tag's offset (only object 7's).
    let seen_after: Vec<_> = after
        .iter()
        .enumerate()
        .map(|(k, &(q, yaw))| if k == i { ([q[0] - truth[0], q[1] - truth[1]], yaw) } else { (q, yaw) })
        .collect();
    assert_eq!(missed(first, &believed, &believed, &seen_after), vec![i]);

    let shift = explain_miss(&s, first, i, 0.06, &c).unwrap().expect("a place the push misses");
    assert!(distance(shift, [0.0, 0.0]) <= 0.03 + 1e-9, "no farther than the truth: {shift:?}");
    let mut there = s.clone();
    let p = &mut there.obstacles[i - 1].position;
    *p = [p[0] + shift[0], p[1] + shift[1]];
    let moved = distance(pushed(&there, first, &c)[i].0, there.obstacles[i - 1].position);
    assert!(moved < UNMOVED, "the push misses it there: moved {moved}");
    // Where the plan was told, the push meets it.
    let met = distance(pushed(&s, first, &c)[i].0, s.obstacles[i - 1].position);
    assert!(met > 0.01, "moved {met}");
}
