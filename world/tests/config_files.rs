//! The config files the repository ships parse to what their comments say.

use world::Config;

#[test]
fn configs_stick_toml_is_the_papers_planner() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/stick.toml");
    let text = std::fs::read_to_string(path).unwrap();
    assert_eq!(Config::from_toml(&text, path).unwrap(), Config::paper());
    assert_ne!(Config::paper(), Config::default());
}

#[test]
fn a_particle_count_out_of_range_is_named() {
    let e = Config::from_toml("[planner]\nparticles = 100\n", "p.toml").unwrap_err();
    assert!(e.to_string().contains("planner.particles"), "{e}");
    let e = Config::from_toml("[planner]\nparticle_noise = -0.001\n", "p.toml").unwrap_err();
    assert!(e.to_string().contains("planner.particle_noise"), "{e}");
}

#[test]
fn a_wall_turn_beyond_the_originals_is_named() {
    for value in ["1.5", "-0.1"] {
        let e = Config::from_toml(&format!("[planner]\nwall_turn = {value}\n"), "w.toml").unwrap_err();
        assert!(e.to_string().contains("planner.wall_turn"), "{value}: {e}");
    }
    let c = Config::from_toml("[planner]\nwall_turn = 0.25\n", "w.toml").unwrap();
    assert_eq!(c.planner.wall_turn, 0.25);
}

#[test]
fn a_slant_or_a_coverage_out_of_range_is_named() {
    for (key, value) in
        [("sweep_slant", "-0.5"), ("sweep_slant", "3.0"), ("slant_coverage", "1.5"), ("slant_coverage", "-0.1")]
    {
        let e = Config::from_toml(&format!("[planner]\n{key} = {value}\n"), "s.toml").unwrap_err();
        assert!(e.to_string().contains(&format!("planner.{key}")), "{key} = {value}: {e}");
    }
    let c = Config::from_toml("[planner]\nsweep_slant = 0.25\nslant_coverage = 0.2\n", "s.toml").unwrap();
    assert_eq!((c.planner.sweep_slant, c.planner.slant_coverage), (0.25, 0.2));
    // The paper's reproduction pushes straight across, as configs/stick.toml does.
    assert_eq!(Config::paper().planner.sweep_slant, 0.0);
}
