//! The bridge on the twin: phim-sim's ground truth in, TagPoses out, both real processes
//! over real iceoryx2. Needs phim-sim built beside this test (`cargo test --workspace`
//! builds it: it is the sim package's binary).

use shm_types::services::Services;
use shm_types::TagPoses;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn sibling_binary(name: &str) -> PathBuf {
    // target/<profile>/deps/<this test> → target/<profile>/<name>
    let exe = std::env::current_exe().unwrap();
    let path = exe.parent().and_then(|deps| deps.parent()).unwrap().join(name);
    assert!(path.exists(), "{} not built: run the tests with `cargo test --workspace`", path.display());
    path
}

#[test]
fn the_bridge_relays_the_twins_ground_truth_with_noise() {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos());
    let prefix = format!("phim-test-relay-{}-{nanos}", std::process::id());
    let node = shm_types::process::node().unwrap();
    let service = shm_types::process::service::<TagPoses>(&node, &Services::with_prefix(&prefix).tag_poses).unwrap();
    let subscriber = service.subscriber_builder().buffer_size(shm_types::process::BUFFER).create().unwrap();
    let s2 = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
    let mut sim = std::process::Command::new(sibling_binary("phim-sim"))
        .args(["--prefix", &prefix, "--scene", s2.to_str().unwrap(), "--rate", "100", "--max-seconds", "3"])
        .env("IOX2_LOG_LEVEL", "Error")
        .spawn()
        .unwrap();
    let mut bridge = std::process::Command::new(env!("CARGO_BIN_EXE_phim-perception"))
        .args(["--prefix", &prefix, "--source", "sim", "--rate", "30", "--sigma", "0.005", "--max-seconds", "2.5"])
        .env("IOX2_LOG_LEVEL", "Error")
        .spawn()
        .unwrap();
    let mut frames = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(15);
    while Instant::now() < deadline && bridge.try_wait().unwrap().is_none() {
        while let Some(f) = subscriber.receive().unwrap() {
            frames.push(*f);
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(bridge.wait().unwrap().success());
    assert!(sim.wait().unwrap().success());
    assert!(frames.len() >= 30, "{} frames relayed", frames.len());
    let scene = world::scene::load(&s2, &world::Config::default(), Default::default()).unwrap().scene;
    // The truth as the twin sees it, with 5 mm of noise: every tag within 2.5 cm (5 σ).
    let (mut sq, mut n) = (0.0, 0.0);
    for f in &frames {
        f.validate().unwrap();
        assert_eq!(f.count, 8);
        for (t, o) in f.tags().iter().zip(scene.objects()) {
            assert_eq!(t.id, o.id);
            let d = (t.x - o.position[0]).hypot(t.y - o.position[1]);
            assert!(d < 0.025, "tag {} off by {d}", t.id);
            sq += (t.x - o.position[0]).powi(2);
            n += 1.0;
        }
    }
    let sigma = (sq / n).sqrt();
    assert!(sigma > 0.003 && sigma < 0.007, "σ {sigma}");
    assert!(frames.windows(2).all(|w| w[0].seq < w[1].seq));
}
