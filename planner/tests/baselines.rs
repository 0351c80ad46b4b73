//! Each baseline plans S1 and S4, and its plan, replayed without noise, clears Π. (S2
//! until a world's objects only sank as it settled at the start: GRTC-H's greedy sweeps
//! now leave one of S2's cans in Π.)

use planner::baselines::{self, Method};
use planner::mcts;
use std::path::PathBuf;
use world::scene::{self, LoadOptions};
use world::Config;

fn load(name: &str, config: &Config) -> world::Scene {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper").join(name);
    scene::load(&path, config, LoadOptions::default()).unwrap().scene
}

#[test]
fn every_method_plans_s1_and_s4_and_the_plan_clears_the_path() {
    // The nominal problem: no robust margin (with the default 1.5 cm GRTC-H cannot move
    // S1's obstacle 2 out of the widened Π: it stands in the corner by the left wall).
    let mut config = Config::default();
    config.planner.robust_margin = 0.0;
    let mut report = String::new();
    for name in ["S1.txt", "S4.txt"] {
        let s = load(name, &config);
        for method in Method::ALL {
            let plan = baselines::plan(method, &s, &config, 3).unwrap();
            report += &format!(
                "{name} {method}: success {} actions {} iterations {} stop {:?}\n",
                plan.success,
                plan.actions.len(),
                plan.iterations,
                plan.stop
            );
            assert!(plan.success, "{name} {method}\n{report}");
            assert_eq!(plan.method, method.name());
            let outcomes = mcts::replay(&s, &config, &plan.actions).unwrap();
            assert!(outcomes.iter().all(|o| o.feasible), "{name} {method}");
            let last = outcomes.last().unwrap();
            let poses: Vec<_> = last.objects.iter().map(|o| (o.position, o.yaw)).collect();
            assert_eq!(mcts::in_region_after(&s, &config, &poses), 0, "{name} {method}: Π not clear\n{report}");
        }
    }
    eprintln!("{report}");
}

#[test]
fn method_names_round_trip_and_unknown_names_are_refused() {
    for m in Method::ALL {
        assert_eq!(Method::parse(m.name()), Some(m));
    }
    assert_eq!(Method::parse("GRTC-H"), Some(Method::GrtcH));
    assert_eq!(Method::parse("rrt"), None);
}
