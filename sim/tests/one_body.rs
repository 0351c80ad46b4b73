//! One body: the planner's world and the twin hold the same arm at the same poses for the
//! same joints, and a plan made with the arm executes in the twin as it was simulated.

use motion::{Policy, Sampler};
use robot::baxter::Side;
use shm_types::{arm, gripper, mode, JointCommand};
use sim::{Twin, TwinOptions};
use world::config::PusherModel;
use world::scene::{self, LoadOptions};
use world::{Config, Scene};

fn arm_config() -> Config {
    let mut config = Config::default();
    config.pusher.model = PusherModel::Arm;
    config
}

fn load(name: &str, config: &Config) -> Scene {
    let path = format!("{}/../scenes/paper/{name}.txt", env!("CARGO_MANIFEST_DIR"));
    scene::load(std::path::Path::new(&path), config, LoadOptions::default()).unwrap().scene
}

/// Plans `name` with the arm, executes the plan's motions in the twin at its time step
/// (commands straight from the motion's samples), and returns, per action, the largest
/// distance of an object from where the plan expected it.
fn drift_per_action(name: &str) -> Option<Vec<f64>> {
    let config = arm_config();
    let scene = load(name, &config);
    let plan = planner::mcts::plan(&scene, &config, 0).unwrap();
    if !plan.success || plan.actions.is_empty() {
        return None;
    }
    let policy = Policy::baxter(Side::Right, &scene, &config).unwrap();
    let start = policy.ready(scene.pusher.tip[1]).unwrap();
    let mut twin = Twin::new(&scene, &config, policy.chain.clone(), arm::RIGHT, start, TwinOptions::default()).unwrap();
    let mut q = start;
    let mut seq = 0;
    let mut drifts = Vec::new();
    for a in &plan.actions {
        let (segments, end) = policy.push(&q, &a.action.waypoints, a.action.yaw).unwrap();
        let mut sampler = Sampler::new(&segments, policy.otg_limits(), config.physics.dt);
        let mut last = (q, false);
        while let Some(sample) = sampler.next_sample().unwrap() {
            last = (sample.q, sample.open);
            seq += 1;
            let c = JointCommand {
                seq,
                arm: arm::RIGHT,
                mode: mode::POSITION,
                gripper: if sample.open { gripper::OPEN } else { gripper::CLOSED },
                positions: sample.q.into(),
                ..Default::default()
            };
            twin.command(&c).unwrap();
            twin.step();
        }
        q = end;
        // Settle as the planner does (its longest settling time), holding the arm still.
        for _ in 0..(config.physics.max_settle_time / config.physics.dt) as usize {
            seq += 1;
            let c = JointCommand {
                seq,
                arm: arm::RIGHT,
                mode: mode::POSITION,
                gripper: if last.1 { gripper::OPEN } else { gripper::CLOSED },
                positions: last.0.into(),
                ..Default::default()
            };
            twin.command(&c).unwrap();
            twin.step();
        }
        let truth = twin.ground_truth(0);
        let drift = a
            .objects
            .iter()
            .filter_map(|e| {
                let t = truth.tags().iter().find(|t| t.id == e.id)?;
                Some((t.x - e.position[0]).hypot(t.y - e.position[1]))
            })
            .fold(0.0, f64::max);
        drifts.push(drift);
    }
    Some(drifts)
}

#[test]
fn planner_and_twin_hold_the_same_body_for_the_same_joints() {
    let config = arm_config();
    let scene = load("S2", &config);
    let policy = Policy::baxter(Side::Right, &scene, &config).unwrap();
    let q = policy.canonical([0.9, -0.3], policy.push_z(), 0.1, "test").unwrap();
    // The planner's world with the arm there ...
    let mut world = world::ShelfWorld::new(&scene, &config).unwrap();
    world.park_pusher();
    let body = robot::body::ArmBody::baxter(&policy.chain).unwrap();
    let arm_in_world = motion::ArmInWorld::add(&mut world, policy.chain.clone(), body, &q, false);
    let planned: Vec<_> = arm_in_world.ids().iter().map(|&id| world.kinematic_pose(id).unwrap()).collect();
    // ... and the twin, commanded there.
    let mut twin = Twin::new(&scene, &config, policy.chain.clone(), arm::RIGHT, q, TwinOptions::default()).unwrap();
    twin.command(&JointCommand {
        seq: 1,
        arm: arm::RIGHT,
        mode: mode::POSITION,
        positions: q.into(),
        ..Default::default()
    })
    .unwrap();
    twin.step();
    let twinned = twin.body_poses();
    assert!(planned.len() >= 7, "forearm, wrist, hand, gripper, fingers: {}", planned.len());
    assert_eq!(planned.len(), twinned.len());
    for (k, (a, b)) in planned.iter().zip(&twinned).enumerate() {
        let dp = (0..3).map(|i| (a.0[i] - b.0[i]).abs()).fold(0.0, f64::max);
        let dq = (0..4).map(|i| (a.1[i] - b.1[i]).abs()).fold(0.0, f64::max);
        assert!(dp < 1e-6 && dq < 1e-6, "part {k}: {a:?} vs {b:?}");
    }
}

/// Every action of S1–S5's plans ends in the twin within 1 mm of where the plan expected
/// every object (today exactly: the planner's world and the twin step the same bodies the
/// same way, and pushes on the 0.05-friction table are chaotic enough that any difference
/// at all, a joint's last bit, would have grown into millimetres).
#[test]
fn a_plan_made_with_the_arm_executes_in_the_twin_as_simulated() {
    let mut planned = 0;
    for name in ["S1", "S2", "S3", "S4", "S5"] {
        let Some(drifts) = drift_per_action(name) else { continue };
        planned += 1;
        eprintln!("{name}: drift per action {drifts:?}");
        assert!(drifts.iter().all(|&d| d <= 1e-3), "{name}: drift per action (m) {drifts:?}");
    }
    assert_eq!(planned, 5, "S1–S5 all planned with the arm");
}

/// The planner's expectation is what its world does: a plan replayed in a fresh planning
/// world (the arm moved by the same motions) ends every action exactly where the search
/// expected, bit for bit.
#[test]
fn a_plan_replays_bit_for_bit_in_a_fresh_planning_world() {
    let config = arm_config();
    for name in ["S1", "S2", "S5"] {
        let scene = load(name, &config);
        let plan = planner::mcts::plan(&scene, &config, 0).unwrap();
        assert!(plan.success, "{name}");
        let outcomes = planner::mcts::replay(&scene, &config, &plan.actions).unwrap();
        for (a, o) in plan.actions.iter().zip(&outcomes) {
            assert_eq!(a.objects, o.objects, "{name}");
        }
    }
}
