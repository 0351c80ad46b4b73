//! Noise injection and open-loop execution.

use planner::execute::{self, Distribution, Noise};
use planner::mcts;
use world::Config;

fn sparse(config: &Config) -> world::Scene {
    world::Scene::with_cylinders(
        config,
        "sparse",
        [1.12, -0.27],
        &[[0.80, -0.45], [0.85, -0.12], [0.98, -0.30], [0.95, -0.48]],
    )
}

#[test]
fn displacement_is_seeded_and_has_the_configured_magnitude() {
    let c = Config::default();
    let s = sparse(&c);
    let noise = Noise { magnitude: 0.03, ..Noise::default() };
    let a = execute::displace(&s, &c, &noise, 7);
    assert_eq!(a, execute::displace(&s, &c, &noise, 7), "same seed, same world");
    assert_ne!(a, execute::displace(&s, &c, &noise, 8));
    // Far apart, nothing needs separating: every object moved exactly 3 cm.
    for (o, d) in s.objects().zip(a.objects()) {
        let moved = (o.position[0] - d.position[0]).hypot(o.position[1] - d.position[1]);
        assert!((moved - 0.03).abs() < 1e-12, "object {} moved {moved}", o.id);
    }
    // The disk stays within it, the Gaussian's spread matches its σ.
    let disk = Noise { distribution: Distribution::Disk, ..noise };
    let mut squares = 0.0;
    let mut n = 0.0;
    for seed in 0..200 {
        let d = execute::displace(&s, &c, &disk, seed);
        for (o, p) in s.objects().zip(d.objects()) {
            assert!((o.position[0] - p.position[0]).hypot(o.position[1] - p.position[1]) <= 0.03 + 1e-12);
        }
        let g =
            execute::displace(&s, &c, &Noise { magnitude: 0.01, distribution: Distribution::Gaussian, ..noise }, seed);
        for (o, p) in s.objects().zip(g.objects()) {
            squares += (o.position[0] - p.position[0]).powi(2);
            n += 1.0;
        }
    }
    let sigma = (squares / n).sqrt();
    assert!((sigma - 0.01).abs() < 0.001, "σ {sigma}");
}

#[test]
fn without_noise_execution_reproduces_the_plan_and_succeeds() {
    let c = Config::default();
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    let s = world::scene::load(&path, &c, Default::default()).unwrap().scene;
    let plan = mcts::plan(&s, &c, 0).unwrap();
    let none = Noise { magnitude: 0.0, ..Noise::default() };
    let same = execute::displace(&s, &c, &none, 3);
    assert_eq!(same, s);
    let e = execute::open_loop(&same, &c, &plan.actions, &none, 3).unwrap();
    assert!(e.success && e.left_in_region == 0, "{e:?}");
}
