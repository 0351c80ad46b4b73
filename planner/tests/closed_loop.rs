//! Closed-loop execution in the experiment: replanning on what is observed.

use planner::baselines::{self, Method};
use planner::closed_loop::{closed_loop, Loop, Observation, Perception, Replanning};
use planner::execute::{self, open_loop, Draw, Noise, NoiseModel};
use world::{Config, Scene};

fn paper(name: &str, config: &Config) -> Scene {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../scenes/paper/{name}.txt"));
    world::scene::load(&path, config, Default::default()).unwrap().scene
}

fn none() -> Noise {
    Noise { magnitude: 0.0, ..Noise::default() }
}

#[test]
fn without_noise_closed_loop_runs_the_plan_without_replanning() {
    let c = Config::default();
    let s = paper("S2", &c);
    let plan = baselines::plan(Method::Phia, &s, &c, 0).unwrap();
    assert!(plan.success && !plan.actions.is_empty());
    let draw = execute::draw(&s, &c, &none(), 1);
    let perception = Perception::of(&draw, Observation::Offset, &none(), 1);
    let l = Loop { method: Method::Phia, rules: Replanning::default(), perception, noise: none() };
    let e = closed_loop(&draw, &c, &plan.actions, &l, 1).unwrap();
    assert!(e.success, "{e:?}");
    assert_eq!((e.replans, e.pushes), (0, plan.actions.len()), "{e:?}");
}

#[test]
fn a_disturbed_target_makes_closed_loop_replan_and_succeed_where_open_loop_fails() {
    let c = Config::default();
    let s = paper("S4", &c);
    let plan = baselines::plan(Method::Phia, &s, &c, 0).unwrap();
    // The target really stands 5 cm further left than the plan was told: the plan clears
    // a path to where it is not.
    let mut actual = s.clone();
    actual.target.position[1] += 0.05;
    let open = open_loop(&actual, &c, &plan.actions, &none(), 1).unwrap();
    assert!(!open.success && open.infeasibility.is_none(), "{open:?}");
    // Perception sees the target where it is after the first push.
    let draw = Draw { perceived: s.clone(), actual };
    let perception = Perception::exact(&s);
    let l = Loop { method: Method::Phia, rules: Replanning::default(), perception, noise: none() };
    let closed = closed_loop(&draw, &c, &plan.actions, &l, 1).unwrap();
    assert!(closed.success, "{closed:?}");
    assert!(closed.replans >= 1, "{closed:?}");
    // With no replans allowed it gives up, and says so.
    let l = Loop { rules: Replanning { max_replans: 0, ..Replanning::default() }, ..l };
    let gave_up = closed_loop(&draw, &c, &plan.actions, &l, 1).unwrap();
    assert!(!gave_up.success && gave_up.gave_up.is_some(), "{gave_up:?}");
}

#[test]
fn the_noise_model_says_which_scene_is_moved() {
    let c = Config::default();
    let s = paper("S2", &c);
    let noise = Noise::default();
    let world = execute::draw(&s, &c, &noise, 4);
    assert_eq!(world.perceived, s);
    assert_ne!(world.actual, s);
    let tags = execute::draw(&s, &c, &Noise { model: NoiseModel::TagOffset, ..noise }, 4);
    assert_eq!(tags.actual, s);
    assert_eq!(tags.perceived, world.actual, "the same draw, on the other side");
}

#[test]
fn perception_reports_each_object_off_by_its_offset_turned_with_it() {
    let c = Config::default();
    let s = paper("S2", &c);
    let mut perceived = s.clone();
    perceived.target.position[0] += 0.03;
    let draw = Draw { perceived, actual: s.clone() };
    let mut p = Perception::of(&draw, Observation::Offset, &Noise::default(), 1);
    let mut poses: Vec<([f64; 2], f64)> = s.objects().map(|o| (o.position, o.yaw)).collect();
    let seen = p.observe(&poses);
    assert!((seen[0].0[0] - s.target.position[0] - 0.03).abs() < 1e-12);
    assert_eq!(&seen[1..], &poses[1..], "no offset, no error");
    // The target turned a quarter: its tag's offset turned with it.
    poses[0].1 += std::f64::consts::FRAC_PI_2;
    let seen = p.observe(&poses);
    assert!((seen[0].0[0] - s.target.position[0]).abs() < 1e-12);
    assert!((seen[0].0[1] - s.target.position[1] - 0.03).abs() < 1e-12);
}
