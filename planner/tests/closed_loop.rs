//! Closed-loop execution in the experiment: replanning on what is observed.

use planner::baselines::{self, Method};
use planner::closed_loop::{closed_loop, drift_ahead, drift_before, Loop, Observation, Perception, Replanning};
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
    // The target really stands 8 cm further left than the plan was told, more than Π's
    // robust margin: the plan clears a path to where it is not.
    let mut actual = s.clone();
    actual.target.position[1] += 0.08;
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

/// Closed loop looks before it pushes: a world that is not the scene the plan was made on
/// is planned again from what perception sees, and no push of the stale plan runs.
#[test]
fn closed_loop_replans_before_the_first_push_where_the_world_is_not_the_planned_scene() {
    let c = Config::default();
    let s = paper("S4", &c);
    let plan = baselines::plan(Method::Phia, &s, &c, 0).unwrap();
    let mut actual = s.clone();
    actual.target.position[1] += 0.05;
    let draw = Draw { perceived: s.clone(), actual: actual.clone() };
    let l =
        Loop { method: Method::Phia, rules: Replanning::default(), perception: Perception::exact(&s), noise: none() };
    let e = closed_loop(&draw, &c, &plan.actions, &l, 1).unwrap();
    // The replan is PHIA's plan of the world as it is: perception is exact here.
    let fresh = baselines::plan(Method::Phia, &actual, &c, 1).unwrap();
    assert!(fresh.success && fresh.actions != plan.actions, "the world as it is needs another plan");
    assert!(e.success, "{e:?}");
    assert_eq!((e.replans, e.pushes), (1, fresh.actions.len()), "{e:?}");
}

/// An object moved where no push of the plan comes near is no reason to plan again before
/// the first push (the first of some generated scenes that has one: the paper's sweeps
/// cover their shelves).
#[test]
fn closed_loop_does_not_replan_before_the_first_push_for_an_object_the_plan_never_comes_near() {
    let c = Config::default();
    let moved = |s: &Scene, i: usize| {
        let mut actual = s.clone();
        actual.obstacles[i].position[1] -= 0.01;
        actual
    };
    let found = (0..40).find_map(|seed| {
        let options = world::scene::GeneratorOptions { seed, obstacles: 10, ..Default::default() };
        let s = world::scene::generate(&options, &c).ok()?;
        let plan = baselines::plan(Method::Phia, &s, &c, 0).ok().filter(|p| p.success && !p.actions.is_empty())?;
        let planned_on = planner::actions::scene_poses(&s);
        let i = (0..s.obstacles.len()).find(|&i| {
            let actual = moved(&s, i);
            world::scene::validate(&actual, &c, "moved").is_ok()
                && drift_before(&planner::actions::scene_poses(&actual), &planned_on, &plan.actions, &s, &c) == 0.0
        })?;
        Some((s, plan, i))
    });
    let (s, plan, i) = found.expect("a generated scene with an obstacle no push of PHIA's plan comes near");
    let draw = Draw { perceived: s.clone(), actual: moved(&s, i) };
    let l =
        Loop { method: Method::Phia, rules: Replanning::default(), perception: Perception::exact(&s), noise: none() };
    let e = closed_loop(&draw, &c, &plan.actions, &l, 1).unwrap();
    assert_eq!((e.replans, e.pushes), (0, plan.actions.len()), "{}: obstacle {i}: {e:?}", s.name);
    // The target moved as far is: the plan clears a path to where it is not.
    let mut actual = s.clone();
    actual.target.position[0] -= 0.03;
    world::scene::validate(&actual, &c, "moved").expect("room in front of the target");
    let draw = Draw { perceived: s.clone(), actual };
    let e = closed_loop(&draw, &c, &plan.actions, &l, 1).unwrap();
    assert!(e.replans >= 1, "{}: the target moved: {e:?}", s.name);
}

/// A replan that finds nothing keeps the plan in hand, as the executor does: the pushes
/// after the one that drifted run as planned, and the trial ends as open loop's would
/// (it used to give up there).
#[test]
fn a_replan_that_finds_nothing_keeps_the_plan_in_hand() {
    let c = Config::default();
    let s = paper("S2", &c);
    let plan = baselines::plan(Method::Phia, &s, &c, 0).unwrap();
    assert!(plan.success && plan.actions.len() >= 2, "{} actions", plan.actions.len());
    // The target really stands 3 mm further left: every push drifts beyond a threshold of
    // a micrometre. A search given a picosecond ends before its first expansion, with no
    // plan, from wherever the first push leaves the objects.
    let mut actual = s.clone();
    actual.target.position[1] += 0.003;
    let open = open_loop(&actual, &c, &plan.actions, &none(), 1).unwrap();
    assert!(open.success, "{open:?}");
    let draw = Draw { perceived: s.clone(), actual };
    let mut hopeless = c.clone();
    hopeless.planner.time_limit = 1e-12;
    let rules = Replanning { drift_threshold: 1e-6, ..Replanning::default() };
    let perception = Perception::exact(&s);
    let l = Loop { method: Method::Phim, rules, perception, noise: none() };
    let e = closed_loop(&draw, &hopeless, &plan.actions, &l, 1).unwrap();
    assert_eq!(e.pushes, plan.actions.len(), "every push of the plan in hand ran: {e:?}");
    // One replan before the first push (the target is not where the plan was told); the
    // kept plan's drift is known and not replanned on, but a Π still blocked as
    // perception sees it at the end asks again.
    assert!((1..=2).contains(&e.replans), "{e:?}");
    assert!(e.success && e.gave_up.is_none(), "{e:?}");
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

#[test]
fn drift_of_an_object_the_rest_of_the_plan_never_comes_near_is_not_drift_ahead() {
    let c = Config::default();
    // An obstacle that the first push of PHIA's plan leaves far (3 cm more than the rule's
    // margins) from every push's arm, from the way of every object the plan moves, and
    // from Π; perception then sees it 3 cm from where the plan expected it, still that far
    // from all of them. The first of some generated scenes that has one (the paper's have
    // none: their sweeps and the arm trailing behind them cover their shelves).
    let reach = c.objects.radius;
    let far = 0.03;
    let found = (0..40).find_map(|seed| {
        let options = world::scene::GeneratorOptions { seed, obstacles: 10, ..Default::default() };
        let s = world::scene::generate(&options, &c).ok()?;
        let plan = baselines::plan(Method::Phia, &s, &c, 0).ok().filter(|p| p.success)?;
        let starts: Vec<[f64; 2]> = s.objects().map(|o| o.position).collect();
        let mut ways = Vec::new();
        for (k, a) in plan.actions.iter().enumerate() {
            for (o, e) in a.objects.iter().enumerate() {
                let from = if k == 0 { starts[o] } else { plan.actions[k - 1].objects[o].position };
                ways.push((o, from, e.position));
            }
        }
        let clear = |i: usize, p: [f64; 2]| {
            let arm = plan
                .actions
                .iter()
                .all(|a| !world::ahead::arm_comes_near(&a.action.waypoints, a.action.yaw, p, reach + far));
            let apart = ways.iter().filter(|w| w.0 != i + 1).all(|&(_, a, b)| {
                world::ahead::distance_point_segment(p, a, b) > 2.0 * reach + world::ahead::MARGIN + far
            });
            let out_of_region = (p[1] - s.target.position[1]).abs() > c.planner.path_width / 2.0 + reach + far;
            let (x, y) = (s.shelf.interior_x, s.shelf.interior_y);
            let inside = p[0] - reach > x[0] + 0.005 && p[0] + reach < x[1] - 0.005;
            let inside = inside && p[1] - reach > y[0] + 0.005 && p[1] + reach < y[1] - 0.005;
            arm && apart && out_of_region && inside
        };
        (0..s.obstacles.len()).find_map(|i| {
            let at = plan.actions[0].objects[i + 1].position;
            let moves = [[0.03, 0.0], [-0.03, 0.0], [0.0, 0.03], [0.0, -0.03]];
            let moved = moves.iter().map(|d| [at[0] + d[0], at[1] + d[1]]).find(|&m| clear(i, m))?;
            clear(i, at).then(|| (s.clone(), plan.clone(), i, moved))
        })
    });
    let (s, plan, i, moved) = found.expect("a generated scene with an obstacle clear of PHIA's pushes");
    // Perception after the first push: everything where the plan expected it, but for the
    // one obstacle.
    let expected: Vec<([f64; 2], f64)> = plan.actions[0].objects.iter().map(|o| (o.position, o.yaw)).collect();
    let mut observed = expected.clone();
    observed[i + 1].0 = moved;
    assert!(drift_ahead(&expected, &plan.actions, 0, &s, &c) == 0.0, "as expected: no drift");
    assert_eq!(drift_ahead(&observed, &plan.actions, 0, &s, &c), 0.0, "{}: obstacle {i} at {moved:?}", s.name);
    // The same drift of the target is drift of what is ahead.
    let mut observed = expected;
    observed[0].0[1] += 0.03;
    assert!((drift_ahead(&observed, &plan.actions, 0, &s, &c) - 0.03).abs() < 1e-12);
}

/// Under the paper's noise model perception reports every object off by its tag's offset,
/// and keeps doing so: a push aimed where a can is reported goes past it, the can is seen
/// unmoved, and a replan made on what perception reports aims at the same place again,
/// eight times over. Believing the can where the push would have missed it breaks the
/// loop. S2 with the bench's trial 3 (`phim bench --methods phia --execution closed-loop
/// --noise-model tag-offset`, with and without `--keep-misses`).
#[test]
fn a_push_that_missed_moves_the_belief_so_the_replan_does_not_repeat_it() {
    let c = Config::default();
    let s = paper("S2", &c);
    let noise = Noise { model: NoiseModel::TagOffset, ..Noise::default() };
    let (plan_seed, trial_seed) = (10_698_543_617_947_631_683, 14_157_644_512_740_473_617);
    let draw = execute::draw(&s, &c, &noise, trial_seed);
    let plan = baselines::plan(Method::Phia, &draw.perceived, &c, plan_seed).unwrap();
    assert!(plan.success, "{:?}", plan.stop);
    let run = |explain_misses: bool| {
        let perception = Perception::of(&draw, Observation::Offset, &noise, trial_seed);
        // The bench's threshold where observations carry the noise: 2 cm beyond it.
        let rules = Replanning { drift_threshold: 0.05, explain_misses, ..Replanning::default() };
        let l = Loop { method: Method::Phia, rules, perception, noise };
        closed_loop(&draw, &c, &plan.actions, &l, trial_seed).unwrap()
    };
    let believing = run(false);
    assert_eq!(believing.gave_up, Some(execute::GaveUp::Replans(8)), "{believing:?}");
    let explaining = run(true);
    assert!(explaining.success, "{explaining:?}");
    assert!(explaining.replans < 8, "{explaining:?}");
}
