//! The planner process: its logic fed directly, then the real binary over real iceoryx2.

use perception_bridge::tags_of;
use planner::baselines::Method;
use planner::mcts;
use planner_node::PlannerNode;
use shm_types::process;
use shm_types::services::Services;
use shm_types::{Plan, ReplanRequest, TagPoses};
use std::path::PathBuf;
use std::time::{Duration, Instant};
use world::scene::{self, LoadOptions};
use world::Config;

fn s2(config: &Config) -> world::Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    scene::load(&path, config, LoadOptions::default()).unwrap().scene
}

fn assert_same_plan(wire: &Plan, scene: &world::Scene, config: &Config) {
    let direct = mcts::plan(scene, config, 0).unwrap();
    assert_eq!(wire.success, 1);
    assert_eq!(wire.count as usize, direct.actions.len());
    for (w, d) in wire.actions.iter().zip(&direct.actions) {
        assert_eq!(&w.waypoints[..w.waypoint_count as usize], &d.action.waypoints[..]);
        assert_eq!(w.object_count as usize, d.objects.len());
        assert_eq!(w.expected[1].x, d.objects[1].position[0]);
    }
}

/// With the arm, a replan answers from the waiting point outside the shelf, wherever the
/// gripper is: the executor's motions take it out of the shelf first.
#[test]
fn with_the_arm_a_replan_starts_outside_the_shelf() {
    let config = Config::default();
    let scene = s2(&config);
    let mut node = PlannerNode::new(scene.clone(), config.clone(), Method::Phim, 0);
    node.on_tags(&tags_of(&scene, 1, 10)).unwrap();
    node.poll().unwrap().unwrap();
    node.on_replan(&ReplanRequest { seq: 1, has_tip: 1, tip: [0.95, -0.3], ..Default::default() }).unwrap();
    let plan = node.poll().unwrap().unwrap();
    assert_eq!(plan.replan_seq, 1);
    let start = plan.actions[0].waypoints[0];
    assert!(plan.count > 0 && start[0] < scene.shelf.interior_x[0], "{start:?}");
}

#[test]
fn the_node_plans_once_then_on_request_and_drops_bad_frames() {
    // The stick, whose plans start where the gripper is (the arm's start outside the
    // shelf: see the next test).
    let mut config = Config::default();
    config.pusher.model = world::config::PusherModel::Stick;
    let scene = s2(&config);
    let mut node = PlannerNode::new(scene.clone(), config.clone(), Method::Phim, 0);
    assert!(node.poll().is_none(), "nothing to plan on yet");
    let mut bad = tags_of(&scene, 1, 10);
    bad.tags[3].x = f64::NAN;
    assert!(node.on_tags(&bad).is_err());
    assert_eq!(node.rejected, 1);
    assert!(node.poll().is_none(), "a rejected frame is not used");

    node.on_tags(&tags_of(&scene, 2, 20)).unwrap();
    let plan = node.poll().unwrap().unwrap();
    assert_eq!((plan.id, plan.perception_seq), (1, 2));
    plan.validate().unwrap();
    assert_same_plan(&plan, &scene, &config);
    node.on_tags(&tags_of(&scene, 3, 30)).unwrap();
    assert!(node.poll().is_none(), "no replanning unless asked");

    assert!(node.on_replan(&ReplanRequest { drift: f64::NAN, ..Default::default() }).is_err());
    assert!(node.poll().is_none());
    let request = ReplanRequest { seq: 1, drift: 0.03, plan_id: 1, ..Default::default() };
    node.on_replan(&request).unwrap();
    let again = node.poll().unwrap().unwrap();
    assert_eq!((again.id, again.perception_seq, again.replan_seq), (2, 3, 1), "a new id, from the latest frame");
    assert_eq!(node.rejected, 2);
    // A request re-sent (the executor repeats one until answered) is answered once.
    node.on_replan(&request).unwrap();
    assert!(node.poll().is_none(), "request 1 was answered already");
    // A request with the gripper's tip: the plan starts there.
    let tip = [0.70, -0.32];
    node.on_replan(&ReplanRequest { seq: 2, has_tip: 1, tip, ..Default::default() }).unwrap();
    let from_tip = node.poll().unwrap().unwrap();
    assert_eq!(from_tip.replan_seq, 2);
    assert!(from_tip.count > 0 && from_tip.actions[0].waypoints[0] == tip, "{:?}", from_tip.actions[0].waypoints[0]);

    // A frame without a target is refused with a reason, and the next good one is used.
    let mut no_target = tags_of(&scene, 4, 40);
    no_target.tags[0].role = shm_types::role::OBSTACLE;
    node.on_tags(&no_target).unwrap();
    node.on_replan(&ReplanRequest { seq: 3, ..Default::default() }).unwrap();
    assert!(matches!(node.poll(), Some(Err(planner_node::node::FrameError::Targets { targets: 0, .. }))));
    // Nor does it plan from a target perception has lost sight of (stale).
    let mut stale = tags_of(&scene, 5, 50);
    stale.tags[0].flags = shm_types::tag_flags::STALE;
    node.on_tags(&stale).unwrap();
    node.on_replan(&ReplanRequest { seq: 4, ..Default::default() }).unwrap();
    let refused = node.poll();
    assert!(matches!(refused, Some(Err(planner_node::node::FrameError::TargetStale { seq: 5, .. }))), "{refused:?}");
    // Seen again, it plans.
    node.on_tags(&tags_of(&scene, 6, 60)).unwrap();
    node.on_replan(&ReplanRequest { seq: 5, ..Default::default() }).unwrap();
    assert!(matches!(node.poll(), Some(Ok(_))));
}

#[test]
fn the_planner_process_answers_a_frame_with_a_plan_over_iceoryx2() {
    let config = Config::default();
    let scene = s2(&config);
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let prefix = format!("phim-test-planner-{}-{nanos}", std::process::id());
    let services = Services::with_prefix(&prefix);
    // Every party opens the services the same way (shm_types::process).
    let node = process::node().unwrap();
    let tags = process::service::<TagPoses>(&node, &services.tag_poses).unwrap();
    let plans = process::service::<Plan>(&node, &services.plan).unwrap();
    let publisher = tags.publisher_builder().create().unwrap();
    let subscriber = plans.subscriber_builder().create().unwrap();

    let s2_path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_phim-planner"))
        .args(["--prefix", &prefix, "--scene", s2_path.to_str().unwrap(), "--max-seconds", "30", "--exit-after", "1"])
        .env("IOX2_LOG_LEVEL", "Error")
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut seq = 0;
    let mut received = None;
    while Instant::now() < deadline && received.is_none() {
        // Perception at 30 Hz until the plan comes.
        seq += 1;
        publisher.loan_uninit().unwrap().write_payload(tags_of(&scene, seq, seq * 33_000_000)).send().unwrap();
        if let Some(sample) = subscriber.receive().unwrap() {
            received = Some(*sample);
        }
        std::thread::sleep(Duration::from_millis(33));
    }
    let status = child.wait().unwrap();
    let plan = received.expect("a plan within 30 s");
    assert!(status.success(), "the planner process exited with {status:?}");
    plan.validate().unwrap();
    assert_eq!(plan.id, 1);
    assert!(plan.perception_seq >= 1 && plan.perception_seq <= seq);
    assert_same_plan(&plan, &scene, &config);
}

/// A world the planner cannot place (two cans in one spot, as a toppled can reads) is not
/// waited on forever: after `UNPLANNABLE_FRAMES` such frames in a row the node answers the
/// request with "no plan", which the executor turns into a failure with a reason.
#[test]
fn frames_that_never_become_a_scene_are_answered_with_no_plan() {
    let config = Config::default();
    let scene = s2(&config);
    let mut node = PlannerNode::new(scene.clone(), config.clone(), Method::Phim, 0);
    node.on_tags(&tags_of(&scene, 1, 10)).unwrap();
    node.poll().unwrap().unwrap();
    node.on_replan(&ReplanRequest { seq: 1, ..Default::default() }).unwrap();
    let mut seq = 2;
    let bad = |seq: u64| {
        let mut f = tags_of(&scene, seq, seq * 33_000_000);
        (f.tags[2].x, f.tags[2].y) = (f.tags[1].x, f.tags[1].y);
        f
    };
    for _ in 1..planner_node::node::UNPLANNABLE_FRAMES {
        node.on_tags(&bad(seq)).unwrap();
        assert!(node.poll().unwrap().is_err(), "frame {seq}: still waiting for a frame it can place");
        seq += 1;
    }
    node.on_tags(&bad(seq)).unwrap();
    let answer = node.poll().unwrap().unwrap();
    assert_eq!((answer.success, answer.count, answer.replan_seq), (0, 0, 1));
    assert!(node.poll().is_none(), "answered once");
}

#[test]
fn a_toppled_can_is_named_not_planned_as_if_upright() {
    let config = Config::default();
    let scene = s2(&config);
    let mut frame = tags_of(&scene, 7, 0);
    // Obstacle 3 lies on its side: its centre at its radius above the table.
    let lying = frame.tags.iter().position(|t| t.id == 3).unwrap();
    frame.tags[lying].z = scene.shelf.table_top_z + 0.039;
    let e = planner_node::node::scene_from_tags(&scene, &frame, &config).unwrap_err();
    assert_eq!(e, planner_node::node::FrameError::NotUpright { seq: 7, id: 3, off: frame.tags[lying].z - 0.1175 });
    assert!(e.to_string().starts_with("frame 7: object 3 is not standing upright: its centre is -7.8 cm"), "{e}");
    // A centimetre of perception error in height is no topple.
    frame.tags[lying].z = scene.shelf.table_top_z + 0.1175 + 0.01;
    planner_node::node::scene_from_tags(&scene, &frame, &config).unwrap();
}

/// A push that leaves a can right behind the shelf's front, where the paper's stick would
/// start, leaves a world the arm plans in: the frame is a scene (it used to be refused,
/// "overlaps the pusher at its start"), and the node answers it with a plan.
#[test]
fn a_frame_with_a_can_where_the_stick_would_start_is_planned() {
    let config = Config::default();
    let scene = s2(&config);
    let mut frame = tags_of(&scene, 5, 0);
    let moved = frame.tags.iter().position(|t| t.id == 3).unwrap();
    (frame.tags[moved].x, frame.tags[moved].y) = (0.73, -0.30);
    let s = planner_node::node::scene_from_tags(&scene, &frame, &config).unwrap();
    // Where it was seen (nudged off its neighbour), under the stick's start.
    let can = s.obstacles.iter().find(|o| o.id == 3).unwrap();
    assert!((can.position[0] - 0.73).hypot(can.position[1] + 0.30) < 0.02, "{:?}", can.position);
    assert!(world::scene::validate(&s, &Config::paper(), "stick").is_err(), "not under the stick's start");
    let mut node = PlannerNode::new(scene.clone(), config.clone(), Method::Phim, 0);
    node.on_tags(&frame).unwrap();
    let plan = node.poll().unwrap().unwrap();
    assert_eq!(plan.success, 1, "no plan from the frame");
}

#[test]
fn a_start_up_request_in_an_unmoved_world_is_answered_with_the_plan_already_made() {
    let config = Config::default();
    let scene = s2(&config);
    let mut node = PlannerNode::new(scene.clone(), config.clone(), Method::Phim, 0);
    node.on_tags(&tags_of(&scene, 1, 10)).unwrap();
    let first = node.poll().unwrap().unwrap();
    // The executor's request from before the first plan reached it, with a later frame of
    // the same world.
    node.on_tags(&tags_of(&scene, 2, 20)).unwrap();
    let no_plan = ReplanRequest { seq: 1, reason: shm_types::reason::NO_PLAN, ..Default::default() };
    node.on_replan(&no_plan).unwrap();
    let answer = node.poll().unwrap().unwrap();
    // Made from frame 1: the plan already published, not a new search on frame 2.
    assert_eq!((answer.id, answer.perception_seq, answer.replan_seq), (2, 1, 1));
    assert_eq!(answer.count, first.count);
    assert_eq!(answer.actions[..first.count as usize], first.actions[..first.count as usize]);
    // Once an object has moved, the same request gets a new search from the latest frame.
    let mut moved = tags_of(&scene, 3, 30);
    moved.tags[2].y += 0.01;
    node.on_tags(&moved).unwrap();
    node.on_replan(&ReplanRequest { seq: 2, ..no_plan }).unwrap();
    let replanned = node.poll().unwrap().unwrap();
    assert_eq!((replanned.id, replanned.perception_seq, replanned.replan_seq), (3, 3, 2));
}
