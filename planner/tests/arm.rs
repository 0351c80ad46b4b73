//! Planning with the arm that executes (`pusher.model = "arm"`).

use planner::mcts;
use world::config::PusherModel;
use world::{Config, Scene};

fn arm() -> Config {
    let mut config = Config::default();
    config.pusher.model = PusherModel::Arm;
    config
}

/// A can 1 cm inside the shelf's front, in the path: under the stick's default start
/// (refused), in the way of the arm that waits outside the shelf (planned).
#[test]
fn a_scene_with_a_can_at_the_front_is_planned() {
    let config = arm();
    let front = config.shelf.front_x;
    let r = config.objects.radius;
    let scene = Scene::with_cylinders(&config, "front", [1.1, -0.3], &[[front + r + 0.01, -0.3], [0.9, -0.26]]);
    assert!(world::ShelfWorld::new(&scene, &Config::paper()).is_err(), "the stick starts inside the front can");
    // A file holding it loads with the arm.
    let file = std::env::temp_dir().join(format!("phim-front-{}.toml", std::process::id()));
    std::fs::write(&file, world::scene::to_toml(&scene).unwrap()).unwrap();
    let loaded = world::scene::load(&file, &config, Default::default());
    let _ = std::fs::remove_file(&file);
    assert_eq!(loaded.unwrap().scene.obstacles[0].position, scene.obstacles[0].position);
    let plan = mcts::plan(&scene, &config, 0).unwrap();
    assert!(plan.success, "{:?}", plan.stop);
    assert_eq!(plan.initial_in_region, 2, "both cans, the front one included, are in the way");
    let last = plan.actions.last().unwrap();
    assert_eq!(
        mcts::in_region_after(&scene, &config, &last.objects.iter().map(|o| (o.position, o.yaw)).collect::<Vec<_>>()),
        0
    );
}

/// The arm's sweeps start outside the shelf, and every plan's sweeps are motions the
/// executor can make (the planner kept only those the arm follows).
#[test]
fn arm_plans_enter_from_outside_and_the_executor_can_follow_them() {
    let config = arm();
    let chain_policy = |scene: &Scene| motion::Policy::baxter(robot::baxter::Side::Right, scene, &config).unwrap();
    for name in ["S1", "S5", "M9"] {
        let path = format!("{}/../scenes/paper/{name}.txt", env!("CARGO_MANIFEST_DIR"));
        let scene = world::scene::load(std::path::Path::new(&path), &config, Default::default()).unwrap().scene;
        let plan = mcts::plan(&scene, &config, 0).unwrap();
        assert!(plan.success, "{name}");
        let policy = chain_policy(&scene);
        let mut q = policy.ready(scene.pusher.tip[1]).unwrap();
        for a in &plan.actions {
            assert!(a.action.waypoints[0][0] < scene.shelf.interior_x[0], "{name}: starts inside");
            let (_, end) = policy.push(&q, &a.action.waypoints, a.action.yaw).unwrap();
            q = end;
        }
        let target = plan.actions.last().unwrap().objects[0].position;
        policy.grasp(&q, policy.home(scene.pusher.tip[1]), target, scene.target.shape.grip_radius()).unwrap();
    }
}

/// The M scenes with their YCB-like shapes push at 5 cm, below the shortest object's top;
/// the target, a 23.5 cm can, is grasped at its centre, not at the push height (there the
/// fingers closed under it and no plan of those scenes was a plan). Checked by the
/// planning world's own grasp, in physics, with the obstacles out of the way.
#[test]
fn a_target_taller_than_the_push_height_is_grasped_at_its_centre() {
    let config = arm();
    let path = format!("{}/../scenes/paper/M1.txt", env!("CARGO_MANIFEST_DIR"));
    let options = world::scene::LoadOptions { original_shapes: world::scene::OriginalShapes::Ycb };
    let ycb = world::scene::load(std::path::Path::new(&path), &config, options).unwrap().scene;
    assert!(ycb.pusher.height < 0.06, "YCB scenes push low: {}", ycb.pusher.height);
    let mut alone = Scene::with_cylinders(&config, "M1's target alone", ycb.target.position, &[[0.75, -0.05]]);
    alone.pusher = ycb.pusher.clone();
    alone.target = ycb.target.clone();
    let scene = planner::pusher::planning_scene(&alone, &config).into_owned();
    let policy = motion::Policy::configured(&scene, &config).unwrap();
    let centre = ycb.target.shape.height() / 2.0;
    assert!((policy.options.grasp_height - centre).abs() < 1e-12, "{}", policy.options.grasp_height);
    let mut world = planner::pusher::SimWorld::new(&scene, &config).unwrap();
    let start = world.snapshot();
    let failure = world.grasp_fails(&start, scene.target.position, scene.target.shape.grip_radius());
    assert!(failure.is_none(), "{failure:?}");
    // The S scenes' push height holds their cans' centres: they are grasped there, as before.
    let s2 = world::scene::load(
        std::path::Path::new(&format!("{}/../scenes/paper/S2.txt", env!("CARGO_MANIFEST_DIR"))),
        &config,
        Default::default(),
    )
    .unwrap()
    .scene;
    let s2_policy = motion::Policy::configured(&s2, &config).unwrap();
    assert_eq!(s2_policy.options.grasp_height, s2.pusher.height);
}

/// The state a generated scene (seed 67's random7-013) was left in by its plan: the target
/// deep at (1.17, −0.15), three cans in a row at y ≈ −0.30 and two more behind them that
/// the forearm sweeps through on the grasp's approach (it trails toward −y behind the
/// right arm's gripper). That grasp held in the plan and missed in the twin of closed
/// loop, 4 mm off: the cans the approach shoved 7–37 cm pushed the target out of the
/// fingers. It is refused now, with the cans as what the next push must move; with only
/// the can beside the target (+y, off the forearm's side), the same grasp holds.
#[test]
fn a_grasp_whose_approach_shoves_obstacles_far_is_refused_with_them_in_the_way() {
    let config = arm();
    let row = [[0.9159, -0.2978], [0.8269, -0.2984], [1.0724, -0.3001]];
    let beside = [1.1661, -0.0216];
    let others = [[0.8765, -0.4753], [1.0113, -0.3728], [0.7852, -0.4279]];
    let target = [1.170, -0.1523];
    let grasp = |obstacles: &[[f64; 2]]| {
        let scene = Scene::with_cylinders(&config, "after random7-013's plan", target, obstacles);
        let scene = planner::pusher::planning_scene(&scene, &config).into_owned();
        let mut world = planner::pusher::SimWorld::new(&scene, &config).unwrap();
        let start = world.snapshot();
        world.grasp_fails(&start, scene.target.position, scene.target.shape.grip_radius())
    };
    let all: Vec<[f64; 2]> = row.iter().chain([&beside]).chain(&others).copied().collect();
    let failure = grasp(&all).expect("the approach shoves the row");
    // Shoved far, or so far that one leaves the table: the approach is what fails.
    assert!(failure.why.starts_with("the grasp's approach") && !failure.why.contains("reach"), "{}", failure.why);
    // Ids follow the obstacles' order from 1: the row is 1, 2 and 3, the can beside 4.
    for id in 1..=3 {
        assert!(failure.in_the_way.contains(&id), "{failure:?}");
    }
    assert!(!failure.in_the_way.contains(&4), "{failure:?}");
    assert!(grasp(&[beside]).is_none(), "{:?}", grasp(&[beside]));
}
