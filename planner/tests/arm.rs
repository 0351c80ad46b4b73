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
    assert!(world::ShelfWorld::new(&scene, &Config::default()).is_err(), "the stick starts inside the front can");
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
