//! The workspace's layers, read from the manifests' `[dependencies]` (not the benches'
//! and tests' dev-dependencies): the real-time executor and the perception bridge link no
//! planner; the algorithm crates link no transport and no command line.

fn dependencies(manifest: &str) -> Vec<String> {
    let text = std::fs::read_to_string(manifest).unwrap();
    let mut names = Vec::new();
    let mut inside = false;
    for line in text.lines().map(str::trim) {
        if line.starts_with('[') {
            inside = line == "[dependencies]";
        } else if inside && !line.is_empty() && !line.starts_with('#') {
            names.push(line.split(['.', '=', ' ']).next().unwrap().to_string());
        }
    }
    names
}

#[test]
fn the_executor_and_the_perception_bridge_link_no_planner() {
    for manifest in [
        concat!(env!("CARGO_MANIFEST_DIR"), "/../executor/Cargo.toml"),
        concat!(env!("CARGO_MANIFEST_DIR"), "/../perception-bridge/Cargo.toml"),
    ] {
        let deps = dependencies(manifest);
        assert!(deps.contains(&"world".to_string()), "{manifest}: {deps:?}");
        assert!(!deps.contains(&"planner".to_string()), "{manifest} links the planner: {deps:?}");
    }
}

#[test]
fn the_algorithm_crates_know_nothing_of_transport_or_the_command_line() {
    for krate in ["world", "planner", "robot", "otg", "motion", "vision"] {
        let manifest = format!("{}/../{krate}/Cargo.toml", env!("CARGO_MANIFEST_DIR"));
        let deps = dependencies(&manifest);
        for transport in ["iceoryx2", "shm-types", "clap", "indicatif"] {
            assert!(!deps.iter().any(|d| d == transport), "{krate} depends on {transport}: {deps:?}");
        }
    }
}
