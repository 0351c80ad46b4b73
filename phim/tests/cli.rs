//! The `phim` binary as a user runs it: exit codes, messages, JSON keys, determinism
//! across processes.

use std::path::PathBuf;
use std::process::{Command, Output};

fn phim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_phim")).args(args).current_dir(root()).output().unwrap()
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

const S2_SWEEP: &str = "0.72,-0.38249;0.96045,-0.38249;0.96045,-0.19438";

#[test]
fn scene_summarises_a_paper_scene_and_notes_corrections() {
    let o = phim(&["scene", "scenes/paper/S2.txt"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.starts_with("scene S2: 1 target, 7 obstacles (7 cylinders, 0 boxes), 3 walls"), "{out}");
    assert_eq!(out.lines().filter(|l| l.contains("obstacle ")).count(), 7, "{out}");
    assert!(stderr(&o).contains("note: scenes/paper/S2.txt:6: obstacle 3: moved"), "{}", stderr(&o));
}

#[test]
fn scene_json_is_the_complete_scene() {
    let o = phim(&["scene", "scenes/paper/M4.txt", "--shapes", "ycb", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["obstacles"].as_array().unwrap().len(), 7);
    assert_eq!(v["obstacles"][1]["shape"]["kind"], "box");
    assert_eq!(v["target"]["id"], 0);
    assert_eq!(v["shelf"]["walls"].as_array().unwrap().len(), 3);
}

#[test]
fn random_scenes_are_written_and_load_back() {
    let dir = std::env::temp_dir().join(format!("phim-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("dense.toml");
    let o = phim(&["scene", "--random", "--obstacles", "14", "--seed", "7", "--near-wall", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let again = phim(&["scene", out.to_str().unwrap()]);
    assert!(again.status.success(), "{}", stderr(&again));
    assert!(stdout(&again).contains("14 obstacles"), "{}", stdout(&again));
    // The summary of the generated scene equals the summary of the file it wrote.
    assert_eq!(stdout(&o), stdout(&again));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn push_json_has_the_outcome_and_is_identical_across_processes() {
    let a = phim(&["push", "scenes/paper/S2.txt", "--waypoints", S2_SWEEP, "--json"]);
    assert!(a.status.success(), "{}", stderr(&a));
    let b = phim(&["push", "scenes/paper/S2.txt", "--waypoints", S2_SWEEP, "--json"]);
    assert_eq!(a.stdout, b.stdout, "two processes, same push: same bytes");
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    assert_eq!(v["feasible"], true);
    assert_eq!(v["objects"].as_array().unwrap().len(), 8);
    let tip = v["tip"].as_array().unwrap();
    assert!((tip[0].as_f64().unwrap() - 0.96045).abs() < 1e-12);
}

#[test]
fn push_draws_the_scene_before_and_after() {
    let dir = std::env::temp_dir().join(format!("phim-svg-{}", std::process::id()));
    let svg = dir.join("s2.svg");
    let o = phim(&["push", "scenes/paper/S2.txt", "--waypoints", S2_SWEEP, "--svg", svg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    // Eight cylinders twice (dashed before, filled after), plus the tip's start dot.
    assert_eq!(text.matches("<circle").count(), 17, "{text}");
    assert_eq!(text.matches("stroke-dasharray").count(), 8);
    assert!(text.contains("<polyline"), "the tip's path is drawn");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_infeasible_push_still_exits_zero_and_says_why() {
    // Straight into the right wall from beside obstacle 7.
    let o = phim(&["push", "scenes/paper/S2.txt", "--waypoints", "0.72,-0.45;1.02,-0.45;1.02,-0.60"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.starts_with("infeasible: "), "{out}");
}

#[test]
fn bad_input_exits_non_zero_with_a_message() {
    let cases: [(&[&str], &str); 6] = [
        (&["scene", "scenes/paper/nope.txt"], "nope.txt: cannot read the file"),
        (&["push", "scenes/paper/S2.txt", "--waypoints", "0.8,abc"], "--waypoints: point 1 `0.8,abc`"),
        (&["push", "scenes/paper/S2.txt", "--waypoints", "0.8,-0.3;nan,0"], "point 2"),
        (&["push", "scenes/paper/S2.txt", "--waypoints", "0.8,-0.3", "--speed", "0"], "speed 0 m/s"),
        (&["scene", "--random", "--obstacles", "65"], "--obstacles must be 1 to 64"),
        (&["--config", "scenes/paper/S2.txt", "scene", "scenes/paper/S2.txt"], "S2.txt"),
    ];
    for (args, message) in cases {
        let o = phim(args);
        assert!(!o.status.success(), "{args:?} succeeded");
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn help_explains_the_commands() {
    let o = phim(&["--help"]);
    let out = stdout(&o);
    assert!(out.contains("scene") && out.contains("push") && out.contains("--config"), "{out}");
    let o = phim(&["push", "--help"]);
    assert!(stdout(&o).contains("Waypoints of the pusher's tip"), "{}", stdout(&o));
}
