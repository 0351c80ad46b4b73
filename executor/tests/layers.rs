//! The real-time executor links no planner, and the perception bridge none either: their
//! `[dependencies]` (not the benches' dev-dependencies) name no `planner`.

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
        concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"),
        concat!(env!("CARGO_MANIFEST_DIR"), "/../perception-bridge/Cargo.toml"),
    ] {
        let deps = dependencies(manifest);
        assert!(deps.contains(&"world".to_string()), "{manifest}: {deps:?}");
        assert!(!deps.contains(&"planner".to_string()), "{manifest} links the planner: {deps:?}");
    }
}
