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
