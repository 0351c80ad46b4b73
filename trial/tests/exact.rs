//! At the physics rate the executor's commands land on the twin's steps and the twin moves
//! the arm exactly as the planner's world did: a plan executes as it was simulated, every
//! object after every action where the plan expected it, to the last bit. (On a
//! 0.05-friction table any difference at all, a joint's last bit or a can let go a step
//! early, grows into centimetres where cans end.)

use executor::Mode;
use trial::Setup;

#[test]
fn at_the_physics_rate_a_plan_executes_exactly_as_simulated() {
    let config = trial::with_arm(&world::Config::default());
    for name in ["S3", "S5"] {
        let path = format!("{}/../scenes/paper/{name}.txt", env!("CARGO_MANIFEST_DIR"));
        let scene = world::scene::load(std::path::Path::new(&path), &config, Default::default()).unwrap().scene;
        let setup = Setup { mode: Mode::OpenLoop, max_seconds: 150.0, ..Setup::default() };
        let run = trial::run(&scene, &config, &setup).unwrap();
        let summary = run.summary();
        assert!(run.retrieved, "{name}: {:?}", run.events);
        assert!(summary.drift.len() >= 2, "{name}: a plan of several actions: {:?}", summary.drift);
        assert!(summary.drift.iter().all(|&d| d == 0.0), "{name}: drift per action (m) {:?}", summary.drift);
    }
}
