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
    let o =
        phim(&["scene", "--random", "--obstacles", "14", "--seed", "7", "--near-wall", "--out", out.to_str().unwrap()]);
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

#[test]
fn ph_reports_the_diagram_radii_and_clusters() {
    let o = phim(&["ph", "scenes/paper/S2.txt", "--all", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let pairs = v["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 7);
    assert!(pairs[6][1].is_null(), "the infinite pair has death null");
    assert_eq!(pairs[0][0], 0.0);
    assert!(!v["radii_nu"].as_array().unwrap().is_empty());
    assert!(!v["radii"].as_array().unwrap().is_empty());
    let clusters = v["clusters"].as_array().unwrap();
    assert_eq!(clusters.len(), v["radii_nu"].as_array().unwrap().len());
    // At the last persistent radius every obstacle is in one cluster.
    assert_eq!(clusters.last().unwrap()["clusters"].as_array().unwrap().len(), 1);
    // --nu larger than every gap leaves only the last death.
    let o = phim(&["ph", "scenes/paper/S2.txt", "--all", "--nu", "1", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["radii_nu"].as_array().unwrap().len(), 1);
}

#[test]
fn plan_exits_0_with_a_plan_and_writes_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("phim-plan-{}", std::process::id()));
    let (out, svg) = (dir.join("s2.json"), dir.join("s2.svg"));
    let o = phim(&[
        "plan",
        "scenes/paper/S2.txt",
        "--seed",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["success"], true);
    let actions = v["actions"].as_array().unwrap();
    assert!(!actions.is_empty());
    for a in actions {
        for key in ["radius", "direction", "rectangle", "waypoints", "objects", "reward"] {
            assert!(!a[key].is_null(), "action key {key}");
        }
        assert!(a["waypoints"].as_array().unwrap().len() >= 4, "a start and three segments at least");
        assert_eq!(a["objects"].as_array().unwrap().len(), 8);
    }
    for key in ["planning_time_s", "iterations", "nodes"] {
        assert!(v[key].is_number(), "plan key {key}");
    }
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(picture.matches("font-weight=\"bold\"").count(), actions.len(), "one numbered marker per action");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn plan_exits_1_without_a_plan_and_2_on_bad_input() {
    let o = phim(&["plan", "scenes/paper/S1.txt", "--time-limit", "0.000000001"]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(stdout(&o).contains("no plan found"));
    let o = phim(&["plan", "scenes/paper/nope.txt"]);
    assert_eq!(o.status.code(), Some(2));
    let o = phim(&["plan", "scenes/paper/S1.txt", "--iterations", "0"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("planner.iterations"), "{}", stderr(&o));
}

#[test]
fn bench_writes_results_summary_and_figures_and_jobs_do_not_change_them() {
    let dir = std::env::temp_dir().join(format!("phim-bench-{}", std::process::id()));
    let run = |jobs: &str, out: &std::path::Path| {
        phim(&[
            "bench",
            "--scenes",
            "scenes/paper/S1.txt",
            "scenes/paper/S2.txt",
            "--methods",
            "phim,ooa",
            "--trials",
            "2",
            "--jobs",
            jobs,
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let (one, two) = (dir.join("one"), dir.join("two"));
    let o = run("1", &one);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(one.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 2 * 2 * 2, "header + scenes × methods × trials:\n{csv}");
    assert!(lines[0].starts_with(
        "scene,method,trial,plan_seed,trial_seed,planning_time_s,actions,planning_success,execution_success"
    ));
    let summary = std::fs::read_to_string(one.join("summary.md")).unwrap();
    assert!(summary.contains("| PHIM |") && summary.contains("| OOA |"), "{summary}");
    assert_eq!(summary.lines().filter(|l| l.starts_with("| S1 |") || l.starts_with("| S2 |")).count(), 2, "{summary}");
    for figure in ["success.svg", "actions.svg", "planning_time.svg"] {
        let svg = std::fs::read_to_string(one.join(figure)).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("<rect x="), "{figure}");
    }
    // Two jobs: the same rows but for the wall-clock planning times.
    assert!(run("2", &two).status.success());
    let strip = |text: &str| {
        text.lines()
            .map(|l| l.split(',').enumerate().filter(|(i, _)| *i != 5).map(|(_, f)| f).collect::<Vec<_>>().join(","))
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&csv), strip(&std::fs::read_to_string(two.join("results.csv")).unwrap()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bench_runs_open_and_closed_loop_side_by_side_under_tag_offsets() {
    let out = std::env::temp_dir().join(format!("phim-bench-modes-{}", std::process::id()));
    let o = phim(&[
        "bench",
        "--scenes",
        "scenes/paper/S4.txt",
        "--methods",
        "phia",
        "--trials",
        "3",
        "--execution",
        "both",
        "--noise-model",
        "tag-offset",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column =
        |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no {name} in {header:?}"));
    let (execution, replans, pushes, actions) =
        (column("execution"), column("replans"), column("pushes"), column("actions"));
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2 * 3, "both modes × trials:\n{csv}");
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row[execution], if k < 3 { "open-loop" } else { "closed-loop" }, "{csv}");
        let (replans, pushes, actions): (usize, usize, usize) =
            (row[replans].parse().unwrap(), row[pushes].parse().unwrap(), row[actions].parse().unwrap());
        if k < 3 {
            // Open loop runs its plan and nothing else.
            assert_eq!(replans, 0, "{csv}");
            assert!(pushes <= actions, "{csv}");
        } else {
            assert!(replans <= 8, "{csv}");
            assert!(replans == 0 || pushes >= 1, "a replan follows a push: {csv}");
        }
    }
    // Each trial planned on its own tags: the same trial's plan in both modes.
    for k in 0..3 {
        assert_eq!(rows[k][actions], rows[k + 3][actions], "{csv}");
    }
    let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
    assert!(
        summary.contains("execution success, open loop | execution success, closed loop | replans / trial"),
        "{summary}"
    );
    assert!(summary.contains("the tags offset"), "{summary}");
    assert!(summary.contains("an object a push missed is believed where the push would have missed it"), "{summary}");
    let svg = std::fs::read_to_string(out.join("success.svg")).unwrap();
    assert!(svg.contains("execution success, closed loop"), "{svg}");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bench_refuses_bad_arguments_clearly() {
    let cases: [(&[&str], &str); 7] = [
        (&["bench", "--methods", "phim,rrt", "--trials", "1"], "unknown method `rrt`"),
        (&["bench", "--execution", "sideways"], "invalid value 'sideways' for '--execution"),
        (&["bench", "--noise-model", "fog"], "invalid value 'fog' for '--noise-model"),
        (&["bench", "--drift-threshold", "0"], "--drift-threshold 0 must be a positive distance"),
        (&["bench", "--scenes", "no/such/dir"], "no/such/dir: no such file or directory"),
        (&["bench", "--trials", "0"], "--trials must be at least 1"),
        (&["bench", "--scenes", "scenes/paper/S1.txt", "--noise", "-1"], "--noise -1 must be 0 to 0.2 m"),
    ];
    for (args, message) in cases {
        let o = phim(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
    let empty = std::env::temp_dir().join(format!("phim-empty-{}", std::process::id()));
    std::fs::create_dir_all(&empty).unwrap();
    let o = phim(&["bench", "--scenes", empty.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no scenes"), "{}", stderr(&o));
    std::fs::remove_dir_all(&empty).unwrap();
}

#[test]
fn fk_and_ik_round_trip_through_the_command_line() {
    let o =
        phim(&["fk", "--tip", "right_hand", "--tool", "0.1577", "--joints", "0.2,-0.5,0.1,1.2,-0.1,0.9,0.3", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p: Vec<f64> = v["position"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    let q: Vec<f64> = v["quaternion"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!((p.len(), q.len()), (3, 4));
    assert!((q.iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-9);
    let pose = p.iter().chain(&q).map(|x| x.to_string()).collect::<Vec<_>>().join(",");
    let o = phim(&[
        "ik",
        "--tip",
        "right_hand",
        "--tool",
        "0.1577",
        "--pose",
        &pose,
        "--seed",
        "0,-0.5,0,1,0,1,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(s["joints"].as_array().unwrap().len(), 7);
    assert!(s["position_error"].as_f64().unwrap() <= 1e-5);
    // The joints found give the same pose again.
    let joints =
        s["joints"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap().to_string()).collect::<Vec<_>>().join(",");
    let again = phim(&["fk", "--tip", "right_hand", "--tool", "0.1577", "--joints", &joints, "--json"]);
    let w: serde_json::Value = serde_json::from_slice(&again.stdout).unwrap();
    for k in 0..3 {
        assert!((w["position"][k].as_f64().unwrap() - p[k]).abs() < 2e-5);
    }
}

#[test]
fn ik_exits_1_when_unreachable_and_2_on_bad_input() {
    let o = phim(&["ik", "--tip", "left_gripper", "--pose", "3,0,0.5,0,0,0,1", "--budget", "2"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("unreachable"), "{}", stderr(&o));
    let cases: [(&[&str], &str); 4] = [
        (&["ik", "--tip", "left_gripper", "--pose", "1,2,3"], "--pose: 3 numbers given, 7 expected"),
        (&["fk", "--tip", "left_gripper", "--joints", "0,0,nan,0,0,0,0"], "--joints"),
        (&["fk", "--tip", "no_such_link", "--joints", "0,0,0,0,0,0,0"], "no link named `no_such_link`"),
        (&["fk", "--urdf", "scenes/paper/S1.txt", "--tip", "x", "--joints", "0,0,0,0,0,0,0"], "not a URDF"),
    ];
    for (args, message) in cases {
        let o = phim(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(stderr(&o).contains(message), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn otg_prints_the_duration_first_and_samples_as_csv() {
    let out = phim(&["otg", "--from", "0,0.5,0", "--to", "1", "--limits", "1,2,10", "--csv", "--dt", "0.25"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let duration: f64 = lines.next().unwrap().strip_prefix("duration: ").unwrap().parse().unwrap();
    assert!((duration - 1.4625).abs() < 1e-9, "{duration}");
    assert_eq!(lines.next().unwrap(), "t,p0,v0,a0");
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 7, "t = 0, 0.25, …, 1.25 and the end");
    assert_eq!(rows[0], vec![0.0, 0.0, 0.5, 0.0]);
    let last = rows.last().unwrap();
    assert_eq!(last[0], duration);
    assert!((last[1] - 1.0).abs() < 1e-8 && last[2].abs() < 1e-8 && last[3].abs() < 1e-10, "{last:?}");
    for row in &rows {
        assert!(row[2].abs() <= 1.0 + 1e-9 && row[3].abs() <= 2.0 + 1e-9, "limits broken at {row:?}");
    }
}

#[test]
fn otg_through_waypoints_passes_them_moving_and_beats_the_rest_to_rest_chain() {
    let via = ["--via", "0.5;0.25", "--via", "1;0.5"];
    let out = phim(&[&["otg", "--from", "0;0", "--to", "1.5;0.75", "--limits", "1,2,10"][..], &via[..]].concat());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut lines = text.lines();
    let duration: f64 = lines.next().unwrap().strip_prefix("duration: ").unwrap().parse().unwrap();
    let chain: f64 = lines.next().unwrap().split(": ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    // On a line at v_max the waypoints are passed cruising: as fast as without them (2.2 s).
    assert!((duration - 2.2).abs() < 1e-6 && chain > 3.5, "{duration} s, chain {chain} s");
    for (i, line) in lines.enumerate() {
        assert!(
            line.starts_with(&format!("waypoint {}: at ", i + 1)) && line.ends_with("velocity 1.0000, 0.5000"),
            "{line}"
        );
    }
    let csv = phim(
        &[&["otg", "--from", "0;0", "--to", "1.5;0.75", "--limits", "1,2,10", "--csv", "--dt", "0.01"][..], &via[..]]
            .concat(),
    );
    let text = String::from_utf8(csv.stdout).unwrap();
    let rows: Vec<Vec<f64>> =
        text.lines().skip(2).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    let last = rows.last().unwrap();
    assert!(
        (last[0] - duration).abs() < 1e-12 && (last[1] - 1.5).abs() < 1e-8 && (last[4] - 0.75).abs() < 1e-8,
        "{last:?}"
    );
    for (args, message) in [
        (vec!["--via", "0.5"], "--via 1: \"0.5\" is not 2 positions"),
        (vec!["--via", "0.5;0.2,1"], "a waypoint has no velocity"),
        (vec!["--via", "0.5;0.2", "--via", "1;inf"], "--via 2: degree of freedom 1: \"inf\" is not a finite number"),
        (vec!["--via", "0.5;0.2", "--sync", "phase"], "leave --sync at time"),
    ] {
        let out = phim(&[&["otg", "--from", "0;0", "--to", "1.5;0.75", "--limits", "1,2,10"][..], &args[..]].concat());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{args:?}: {err}");
    }
}

#[test]
fn otg_with_baxter_limits_and_bad_input() {
    let out = phim(&["otg", "--baxter", "right", "--from", "0;0;0;0;0;0;0", "--to", "0.5;-0.3;0;0.7;0;0.4;0"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    // 0.7 rad at 2 rad/s² and 10 rad/s³ (the URDF's 2 rad/s is not reached): 1.4 s.
    assert_eq!(text.lines().next().unwrap(), "duration: 1.4");
    for (args, message) in [
        (vec!["otg", "--from", "0;x", "--to", "1;1", "--limits", "1,2,10"], "--from: degree of freedom 1: \"x\""),
        (vec!["otg", "--from", "0", "--to", "1;2", "--limits", "1,2,10"], "--from has 1 degrees of freedom, --to 2"),
        (vec!["otg", "--from", "0", "--to", "1", "--limits", "1,2,0"], "limit j_max is 0"),
        (vec!["otg", "--from", "0", "--to", "1,3", "--limits", "1,2,10"], "target velocity 3 is outside"),
        (
            vec!["otg", "--baxter", "up", "--from", "0;0;0;0;0;0;0", "--to", "0;0;0;0;0;0;0"],
            "\"up\" is not left or right",
        ),
    ] {
        let out = phim(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(message), "{args:?}: {err}");
    }
}

#[test]
fn trial_gives_identical_output_for_a_seed_and_jobs_do_not_change_it() {
    let dir = std::env::temp_dir().join(format!("phim-trial-{}", std::process::id()));
    let args = ["trial", "scenes/paper/S2.txt", "--random", "1", "--seed", "11", "--json"];
    let a = phim(&[&args[..], &["--jobs", "1"]].concat());
    assert!(a.status.code().is_some_and(|c| c == 0 || c == 1), "{}", stderr(&a));
    let out = dir.to_string_lossy().to_string();
    let b = phim(&[&args[..], &["--jobs", "2", "--out", &out]].concat());
    let v: serde_json::Value = serde_json::from_slice(&a.stdout).unwrap();
    let w: serde_json::Value = serde_json::from_slice(&b.stdout).unwrap();
    // The same runs to the last bit; only the command line recorded differs.
    assert_eq!(v["runs"], w["runs"]);
    assert_eq!(v["summary"], w["summary"]);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4, "two scenes × two modes");
    let s2: Vec<&serde_json::Value> = runs.iter().filter(|r| r["scene"] == "S2").collect();
    assert!(s2.iter().all(|r| r["retrieved"] == true && r["planned"] == true), "{s2:?}");
    assert!(s2.iter().all(|r| !r["drift"].as_array().unwrap().is_empty()), "{s2:?}");
    for key in ["plans", "replans", "seconds", "mode", "trial"] {
        assert!(runs[0].get(key).is_some(), "{key} missing");
    }
    // Each replan with its reason.
    for r in runs {
        let reasons = r["replan_reasons"].as_array().unwrap();
        assert_eq!(reasons.len() as u64, r["replans"].as_u64().unwrap(), "{r:?}");
        assert!(
            reasons.iter().all(|x| ["drift", "path-not-clear", "world-changed"].contains(&x.as_str().unwrap())),
            "{r:?}"
        );
    }
    let summary = v["summary"].as_array().unwrap();
    assert_eq!(summary.len(), 2);
    for key in ["planned", "retrieved", "drift_p95", "replans_mean"] {
        assert!(summary[0].get(key).is_some(), "{key} missing");
    }
    assert!(std::fs::read_to_string(dir.join("trial.svg")).unwrap().starts_with("<svg"));
    assert!(std::fs::read_to_string(dir.join("trial.json")).unwrap().contains("\"runs\""));
    // The generated scene is written beside them, and is the scene that ran: run alone
    // from its file, it gives the same runs. Logging the arm's contacts (`--contacts`)
    // changes nothing else in them.
    let written = dir.join("scenes/random7-000.toml");
    let alone = phim(&["trial", written.to_str().unwrap(), "--seed", "11", "--json", "--contacts"]);
    let mut alone: serde_json::Value = serde_json::from_slice(&alone.stdout).unwrap();
    let generated: Vec<&serde_json::Value> = runs.iter().filter(|r| r["scene"] == "random7-000").collect();
    assert_eq!(generated.len(), 2, "{runs:?}");
    for r in alone["runs"].as_array_mut().unwrap() {
        let contacts = r.as_object_mut().unwrap().remove("contacts").expect("contacts logged");
        let contacts = contacts.as_array().unwrap();
        // The first sweep is pushed with the gripper's fingers or body.
        let pushed = |c: &&serde_json::Value| c["action"] == 0 && c["part"].as_str().unwrap().starts_with(['f', 'g']);
        assert!(contacts.iter().any(|c| pushed(&c)), "{contacts:?}");
        for c in contacts {
            assert!(c["from"].as_f64().unwrap() <= c["to"].as_f64().unwrap(), "{c:?}");
            assert!(c["depth"].as_f64().unwrap() >= 0.0 && c["object"].as_u64().is_some(), "{c:?}");
        }
    }
    assert_eq!(alone["runs"].as_array().unwrap().iter().collect::<Vec<_>>(), generated);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn trial_refuses_bad_arguments_clearly() {
    for (args, expected) in [
        (vec!["trial", "--trials", "0"], "--trials"),
        (vec!["trial", "--noise", "nan"], "--noise"),
        (vec!["trial", "--rate", "5"], "--rate"),
        (vec!["trial", "no/such/scene.toml"], "no/such/scene.toml"),
        (vec!["trial", "--mode", "sideways"], "sideways"),
        (vec!["trial", "--method", "magic"], "magic"),
    ] {
        let o = phim(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expected), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn every_process_names_a_bad_config_and_exits_2() {
    let bad = std::env::temp_dir().join(format!("phim-bad-config-{}.toml", std::process::id()));
    std::fs::write(&bad, "[physics]\nbogus = 1\n").unwrap();
    let b = bad.display().to_string();
    let prefix = format!("phim-test-bad-config-{}", std::process::id());
    let runs: [&[&str]; 4] = [
        &["sim", "--prefix", &prefix, "--scene", "scenes/paper/S2.txt", "--config", &b],
        &["perception", "--prefix", &prefix, "--source", "sim", "--config", &b],
        &["planner", "--prefix", &prefix, "--scene", "scenes/paper/S2.txt", "--config", &b],
        &["executor", "--prefix", &prefix, "--scene", "scenes/paper/S2.txt", "--config", &b],
    ];
    for args in runs {
        let o = phim(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(&format!("{b}:2: unknown field `bogus`")), "{args:?}: {}", stderr(&o));
    }
    let _ = std::fs::remove_file(&bad);
}

#[test]
fn a_time_scale_out_of_range_is_refused_not_a_panic() {
    let prefix = format!("phim-test-time-scale-{}", std::process::id());
    let runs: [&[&str]; 4] = [
        &["sim", "--prefix", &prefix, "--scene", "scenes/paper/S2.txt", "--time-scale", "1e-300"],
        &["perception", "--prefix", &prefix, "--source", "sim", "--time-scale", "1e-300"],
        &["executor", "--prefix", &prefix, "--scene", "scenes/paper/S2.txt", "--time-scale", "1e-300"],
        &["run", "--headless", "--prefix", &prefix, "--time-scale", "1e-300"],
    ];
    for args in runs {
        let o = phim(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains("--time-scale 1e-300: must be from 0.01 to 100"), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn an_executor_stopped_by_max_seconds_says_where_it_was() {
    let prefix = format!("phim-test-max-seconds-{}", std::process::id());
    let o = phim(&["executor", "--prefix", &prefix, "--scene", "scenes/paper/S2.txt", "--max-seconds", "0.5"]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("stopping after --max-seconds 0.5: idle, plan 0"), "{}", stderr(&o));
}

#[test]
fn an_ik_budget_too_large_for_a_timer_is_refused() {
    let o = phim(&["ik", "--tip", "right_hand", "--pose", "0.7,-0.4,0.1,0,1,0,0", "--budget", "1e25"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--budget 1e25 must be a positive number of ms"), "{}", stderr(&o));
}

/// Every numeric option of the quick commands, given each number that breaks parsers and
/// arithmetic: exit 0 (a value that is fine), 1 (a result that is no: unreachable) or 2
/// with a message naming the option or the value — never a panic (101), never silence.
#[test]
fn nasty_numbers_in_any_numeric_option_exit_cleanly_with_a_message() {
    const NUMBERS: [&str; fuzz_input::NASTY.len()] = fuzz_input::NASTY;
    let pose = "0.7,-0.4,0.1,0,1,0,0";
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["scene", "--random", "--obstacles"], "obstacles"),
        (vec!["scene", "--random", "--seed"], "seed"),
        (vec!["scene", "--random", "--min-gap"], "min-gap"),
        (vec!["scene", "--random", "--in-path"], "in-path"),
        (vec!["ph", "scenes/paper/S2.txt", "--nu"], "nu"),
        (vec!["ph", "scenes/paper/S2.txt", "--h"], "h"),
        (vec!["ik", "--tip", "right_hand", "--pose", pose, "--budget"], "budget"),
        (vec!["ik", "--tip", "right_hand", "--pose", pose, "--tool"], "tool"),
        (vec!["otg", "--from", "0,0,0", "--to", "1,0,0", "--limits", "1,1,1", "--dt"], "dt"),
    ];
    for (argv, option) in &cases {
        for n in NUMBERS {
            // `--flag=value`, as a negative value must be written.
            let mut args = argv.clone();
            let flag = args.pop().unwrap();
            let value = format!("{flag}={n}");
            args.push(&value);
            let o = phim(&args);
            let code = o.status.code();
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert!(matches!(code, Some(0..=2)), "phim {}: exit {code:?}\n{stderr}", args.join(" "));
            if code == Some(2) {
                assert!(
                    stderr.contains(option)
                        || stderr.contains(&option.replace('-', "_"))
                        || (!n.is_empty() && stderr.contains(n)),
                    "phim {}: the message names --{option} or {n:?}:\n{stderr}",
                    args.join(" ")
                );
            }
        }
    }
    // Components of a list option too: a pose, joints, states.
    for n in NUMBERS {
        for args in [
            vec![
                "ik".to_string(),
                "--tip".into(),
                "right_hand".into(),
                "--pose".into(),
                format!("0.7,{n},0.1,0,1,0,0"),
            ],
            vec!["fk".to_string(), "--tip".into(), "right_hand".into(), "--joints".into(), format!("0,0,{n},0,0,0,0")],
            vec![
                "otg".to_string(),
                "--from".into(),
                format!("0,{n},0"),
                "--to".into(),
                "1,0,0".into(),
                "--limits".into(),
                "1,1,1".into(),
            ],
            vec![
                "otg".to_string(),
                "--from".into(),
                "0,0,0".into(),
                "--to".into(),
                "1,0,0".into(),
                "--limits".into(),
                format!("1,{n},1"),
            ],
        ] {
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let o = phim(&args);
            let code = o.status.code();
            let stderr = String::from_utf8_lossy(&o.stderr);
            assert!(matches!(code, Some(0..=2)), "phim {}: exit {code:?}\n{stderr}", args.join(" "));
            assert!(code != Some(2) || !stderr.trim().is_empty(), "phim {}: exit 2 says why", args.join(" "));
        }
    }
}

/// `phim plan --view-file`: read with Foxglove's mcap package, the scene at 0 s, the plan
/// with a sweep per action, and the objects after each action a second apart.
#[test]
fn plan_view_file_holds_the_scene_the_sweeps_and_each_actions_outcome() {
    let view = std::env::temp_dir().join(format!("phim-plan-view-{}.mcap", std::process::id()));
    let o = phim(&["plan", "scenes/paper/S2.txt", "--json", "--view-file", view.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let plan: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let actions = plan["actions"].as_array().unwrap().len();
    let script = r#"
import json, sys
from mcap.reader import make_reader
out = []
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages():
        out.append([channel.topic, message.log_time, json.loads(message.data)])
print(json.dumps(out))
"#;
    let read = Command::new("python3").arg("-c").arg(script).arg(&view).output().unwrap();
    assert!(read.status.success(), "python3 with the mcap package: {}", stderr(&read));
    let messages: Vec<serde_json::Value> = serde_json::from_slice(&read.stdout).unwrap();
    let on = |topic: &str| messages.iter().filter(|m| m[0] == topic).collect::<Vec<_>>();
    let frames = on("/objects/perceived");
    assert_eq!(frames.len(), actions + 1, "the start and each action");
    let times: Vec<u64> = frames.iter().map(|m| m[1].as_u64().unwrap()).collect();
    assert_eq!(times, (0..=actions as u64).map(|k| k * 1_000_000_000).collect::<Vec<_>>());
    let sweeps = on("/plan")[0][2]["entities"][0]["lines"].as_array().unwrap().len();
    assert_eq!(sweeps, actions);
    assert_eq!(on("/shelf").len(), 1);
    let _ = std::fs::remove_file(&view);
}

/// `phim trial --view-dir`: one MCAP view per run, on the twin's clock, read with
/// Foxglove's mcap package: the twin's objects and arm through the run, the plan, and
/// the executor's status to the end.
#[test]
fn trial_view_dir_holds_a_view_per_run() {
    let dir = std::env::temp_dir().join(format!("phim-trial-views-{}", std::process::id()));
    let o = phim(&["trial", "phim/tests/data/clear.toml", "--view-dir", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let script = r#"
import json, sys
from mcap.reader import make_reader
topics, status, end = {}, None, 0
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages():
        topics[channel.topic] = topics.get(channel.topic, 0) + 1
        end = max(end, message.log_time)
        if channel.topic == "/executor/status":
            status = json.loads(message.data)
print(json.dumps({"topics": topics, "status": status, "end": end}))
"#;
    for mode in ["closed-loop", "open-loop"] {
        let file = dir.join(format!("clear-{mode}-0.mcap"));
        let read = Command::new("python3").arg("-c").arg(script).arg(&file).output().unwrap();
        assert!(read.status.success(), "{}: {}", file.display(), stderr(&read));
        let v: serde_json::Value = serde_json::from_slice(&read.stdout).unwrap();
        for topic in ["/objects/perceived", "/arm/commanded", "/arm/measured"] {
            assert!(v["topics"][topic].as_u64().unwrap_or(0) > 50, "{mode} {topic}: {v}");
        }
        assert_eq!(v["topics"]["/plan"], 1, "{v}");
        assert_eq!(v["status"]["state"], "done", "{v}");
        // The twin's clock: about the 10 s the grasp takes.
        let end = v["end"].as_f64().unwrap() / 1e9;
        assert!((5.0..30.0).contains(&end), "{mode}: ends at {end} s");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn plan_says_why_there_is_no_plan() {
    // One simulated push of budget: the search stops before any plan; what each first push
    // did is listed.
    let out = phim(&["plan", "scenes/paper/S2.txt", "--iterations", "1"]);
    assert_eq!(out.status.code(), Some(1), "no plan: exit 1");
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("no plan found"), "{text}");
    assert!(text.contains("why: the search spent its"), "{text}");
    let pushes: Vec<&str> = text.lines().filter(|l| l.starts_with("    r = ")).collect();
    assert!(pushes.len() >= 4, "{text}");
    for line in pushes {
        let told = line.contains(": infeasible: ") || line.contains("obstacle(s) left in the path region");
        assert!(told && line.contains("sweep "), "{line}");
    }
    // A plan found says nothing of the kind.
    let out = phim(&["plan", "scenes/paper/S4.txt"]);
    assert!(out.status.success());
    assert!(!String::from_utf8(out.stdout).unwrap().contains("why:"));
}
