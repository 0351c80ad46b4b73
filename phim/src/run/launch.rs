//! `phim run`'s children: what each is started with, starting them, stopping them.

use super::RunArgs;
use crate::Failure;
use indicatif::ProgressBar;
use std::io::{BufRead, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The pipeline's processes in the order they start, each `phim ROLE ARGS...`: on the
/// twin, the twin first (the executor starts from its joints); on a robot, the bridge
/// last (it enables the robot once everything else is up).
pub const TWIN_ROLES: [&str; 4] = ["sim", "perception", "planner", "executor"];
pub const BAXTER_ROLES: [&str; 4] = ["perception", "planner", "executor", "baxter"];

/// What every child is told: the service prefix, the one config file, the scene.
pub struct Shared<'a> {
    pub prefix: &'a str,
    pub config: &'a Path,
    pub scene: &'a Path,
    /// The arm's joints at the start (the twin starts there).
    pub joints: &'a [f64],
    /// The executor's control rate (cycles per second).
    pub rate: f64,
}

/// Each role and its arguments, in the order they start; an error names a bad
/// `--perception` or `--robot`.
pub fn arguments(args: &RunArgs, shared: &Shared) -> Result<Vec<(&'static str, Vec<String>)>, Failure> {
    let baxter = match args.robot.as_str() {
        "twin" => false,
        "baxter" => true,
        other => return Err(Failure(format!("--robot {other}: `twin` or `baxter`"))),
    };
    let perception: Vec<String> = match args.perception.as_slice() {
        [kind] if kind == "sim" && baxter => {
            return Err(Failure(
                "--robot baxter has no twin to see through: give --perception camera (AprilTags from --device), \
                 frames DIR (a directory of camera frames), scene FILE (a static world) or replay FILE (a \
                 recorded tag log)"
                    .into(),
            ))
        }
        [kind] if kind == "sim" => vec!["--source".into(), "sim".into()],
        [kind, file] if kind == "replay" || kind == "scene" => vec!["--source".into(), kind.clone(), file.clone()],
        [kind] if kind == "twin-camera" && baxter => {
            return Err(Failure("--perception twin-camera draws the twin: there is none with --robot baxter".into()))
        }
        [kind, ..] if kind == "camera" || kind == "frames" || kind == "twin-camera" => camera_source(args)?,
        other => {
            return Err(Failure(format!(
                "--perception {}: `sim`, `scene FILE`, `replay FILE`, `camera`, `frames DIR` or `twin-camera`",
                other.join(" ")
            )))
        }
    };
    let common = |extra: Vec<String>| -> Vec<String> {
        let mut v = vec!["--prefix".into(), shared.prefix.to_string()];
        v.extend(["--config".into(), shared.config.display().to_string()]);
        v.extend(extra);
        v
    };
    let pair = |flag: &str, value: String| [flag.to_string(), value];
    let scene = || pair("--scene", shared.scene.display().to_string());
    let scale = || pair("--time-scale", format!("{}", args.time_scale));
    let rate = || pair("--rate", format!("{}", shared.rate));
    let seed = || pair("--seed", format!("{}", args.seed));
    let joints = shared.joints.iter().map(|q| format!("{q}")).collect::<Vec<_>>().join(",");

    let perception = [
        perception,
        pair("--sigma", format!("{}", args.sigma)).to_vec(),
        pair("--rate", format!("{}", args.perception_rate)).to_vec(),
        seed().to_vec(),
        scale().to_vec(),
    ]
    .concat();
    let planner = [scene(), pair("--method", args.method.clone()), seed()].concat();
    // Joint states older than 0.1 s of real time hold the arm, whatever the time scale.
    let stale = pair("--joints-stale-after", format!("{}", 0.1 * args.time_scale));
    let mut executor = [scene(), pair("--mode", args.mode.clone()), rate(), scale(), stale].concat();
    if args.drift_anywhere {
        executor.push("--drift-anywhere".into());
    }
    if let Some(dir) = &args.record {
        executor.extend(pair("--journal", dir.join("executor.journal").display().to_string()));
    }
    if baxter {
        // The arm comes with the config (pusher.side), as it does to every process.
        let mut bridge = rate().to_vec();
        if let Some(uri) = &args.ros_master {
            bridge.extend(pair("--ros-master", uri.clone()));
        }
        if args.raw_position {
            bridge.push("--raw-position".into());
        }
        let children = [common(perception), common(planner), common(executor), common(bridge)];
        return Ok(BAXTER_ROLES.into_iter().zip(children).collect());
    }
    let mut sim = [scene(), rate(), pair("--joints", joints), scale()].concat();
    if let Some(t) = args.disturb_at {
        sim.extend(pair("--disturb-at", format!("{t}")));
        sim.extend(pair("--disturb-offset", args.disturb_offset.clone()));
    }
    let children = [common(sim), common(perception), common(planner), common(executor)];
    Ok(TWIN_ROLES.into_iter().zip(children).collect())
}

/// The perception bridge's arguments for `--perception camera` or `frames DIR`.
fn camera_source(args: &RunArgs) -> Result<Vec<String>, Failure> {
    let kind = args.perception[0].as_str();
    let (Some(camera), Some(tags)) = (&args.camera, &args.tags) else {
        return Err(Failure(format!("--perception {kind} needs --camera CAMERA.toml and --tags TAGS.toml")));
    };
    let mut v: Vec<String> = vec!["--source".into()];
    v.extend(args.perception.iter().cloned());
    if kind == "camera" {
        if args.perception.len() != 1 {
            return Err(Failure("--perception camera takes no file: the device is --device".into()));
        }
        if args.time_scale != 1.0 {
            return Err(Failure("--perception camera sees the real world: --time-scale must be 1".into()));
        }
        v.extend(["--device".into(), args.device.display().to_string()]);
    } else if kind == "frames" && args.perception.len() != 2 {
        return Err(Failure("--perception frames DIR: the directory of frames is missing".into()));
    } else if kind == "twin-camera" && args.perception.len() != 1 {
        return Err(Failure("--perception twin-camera takes no file".into()));
    }
    v.extend(["--camera".into(), camera.display().to_string(), "--tags".into(), tags.display().to_string()]);
    Ok(v)
}

/// The running children, by role; stopped when dropped.
pub struct Children {
    pub children: Vec<(&'static str, Child)>,
}

impl Children {
    /// Stops every child still running: SIGTERM, then SIGKILL after `grace`.
    pub fn stop(&mut self, grace: Duration) {
        for (_, c) in &mut self.children {
            if let Ok(None) = c.try_wait() {
                // SAFETY: kill(2) on a child's pid, which is ours until we reap it.
                unsafe { libc::kill(c.id() as libc::pid_t, libc::SIGTERM) };
            }
        }
        let until = Instant::now() + grace;
        for (_, c) in &mut self.children {
            while matches!(c.try_wait(), Ok(None)) && Instant::now() < until {
                std::thread::sleep(Duration::from_millis(10));
            }
            if let Ok(None) = c.try_wait() {
                let _ = c.kill();
                let _ = c.wait();
            }
        }
    }
}

impl Drop for Children {
    fn drop(&mut self) {
        self.stop(Duration::from_secs(3));
    }
}

/// Starts `phim ROLE ARGS...` with its stderr forwarded line by line (prefixed) to `out`.
pub fn spawn(role: &'static str, args: &[String], log: Option<&Path>, bar: &ProgressBar) -> Result<Child, Failure> {
    let exe = std::env::current_exe().map_err(|e| Failure(format!("cannot find the phim executable: {e}")))?;
    let mut command = Command::new(exe);
    command.arg(role).args(args).stdin(Stdio::null()).stdout(Stdio::null()).stderr(Stdio::piped());
    command.env("IOX2_LOG_LEVEL", "Error");
    // SAFETY: prctl is async-signal-safe; it only asks the kernel to signal the child
    // when this process dies.
    unsafe {
        use std::os::unix::process::CommandExt;
        command.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
            Ok(())
        });
    }
    let mut child = command.spawn().map_err(|e| Failure(format!("starting `phim {role}`: {e}")))?;
    let stderr = child.stderr.take().expect("piped above");
    let mut file = match log {
        Some(dir) => Some(std::fs::File::create(dir.join(format!("{role}.log")))?),
        None => None,
    };
    let bar = bar.clone();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr).lines().map_while(Result::ok) {
            match file.as_mut() {
                Some(f) => {
                    let _ = writeln!(f, "{line}");
                }
                None if bar.is_hidden() => eprintln!("  [{role}] {line}"),
                None => bar.println(format!("  [{role}] {line}")),
            }
        }
    });
    Ok(child)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arguments_of(argv: &[&str]) -> Result<Vec<(&'static str, Vec<String>)>, Failure> {
        let args = super::super::parse_args(argv);
        let shared = Shared {
            prefix: "p-1",
            config: Path::new("/tmp/p-1.config.toml"),
            scene: Path::new("scenes/paper/S3.txt"),
            joints: &[0.1, -0.2],
            rate: 60.0,
        };
        arguments(&args, &shared)
    }

    /// The value after `flag` in `argv`, if the flag is there.
    fn value<'a>(argv: &'a [String], flag: &str) -> Option<&'a str> {
        argv.iter().position(|a| a == flag).and_then(|i| argv.get(i + 1)).map(String::as_str)
    }

    #[test]
    fn every_child_gets_the_prefix_and_the_one_config_and_the_clock_where_it_keeps_time() {
        let all = arguments_of(&["--time-scale", "4", "--mode", "open-loop", "--seed", "9"]).unwrap();
        assert_eq!(all.iter().map(|(r, _)| *r).collect::<Vec<_>>(), TWIN_ROLES);
        for (role, argv) in &all {
            assert_eq!(value(argv, "--prefix"), Some("p-1"), "{role}: {argv:?}");
            assert_eq!(value(argv, "--config"), Some("/tmp/p-1.config.toml"), "{role}: {argv:?}");
        }
        let [sim, perception, planner, executor] = [&all[0].1, &all[1].1, &all[2].1, &all[3].1];
        for argv in [sim, perception, executor] {
            assert_eq!(value(argv, "--time-scale"), Some("4"), "{argv:?}");
        }
        assert_eq!(value(planner, "--time-scale"), None, "the planner keeps no clock");
        for argv in [sim, planner, executor] {
            assert_eq!(value(argv, "--scene"), Some("scenes/paper/S3.txt"));
        }
        assert_eq!(value(sim, "--joints"), Some("0.1,-0.2"));
        assert_eq!(value(executor, "--mode"), Some("open-loop"));
        assert_eq!((value(planner, "--seed"), value(perception, "--seed")), (Some("9"), Some("9")));
        assert_eq!(value(perception, "--source"), Some("sim"));
        assert_eq!(value(sim, "--disturb-at"), None, "no disturbance unless asked");
        assert_eq!(value(executor, "--joints-stale-after"), Some("0.4"), "0.1 s of real time");
    }

    #[test]
    fn a_baxter_run_has_the_bridge_and_no_twin_and_needs_a_perception_of_its_own() {
        let all = arguments_of(&[
            "--robot",
            "baxter",
            "--perception",
            "scene",
            "s.toml",
            "--ros-master",
            "http://robot:11311",
            "--side",
            "left",
        ])
        .unwrap();
        assert_eq!(all.iter().map(|(r, _)| *r).collect::<Vec<_>>(), BAXTER_ROLES);
        let bridge = &all[3].1;
        assert_eq!(value(bridge, "--ros-master"), Some("http://robot:11311"));
        assert_eq!(value(bridge, "--prefix"), Some("p-1"));
        assert!(!bridge.contains(&"--raw-position".to_string()), "RAW_POSITION_MODE only when asked");
        let perception = &all[0].1;
        let source = perception.iter().position(|a| a == "--source").unwrap();
        assert_eq!(perception[source + 1..source + 3], ["scene", "s.toml"]);
        let e = arguments_of(&["--robot", "baxter"]).err().unwrap();
        assert!(e.0.contains("--robot baxter has no twin to see through"), "{}", e.0);
    }

    #[test]
    fn a_camera_perception_takes_its_files_and_device_and_refuses_what_cannot_be() {
        let camera = ["--camera", "c.toml", "--tags", "t.toml"];
        let all = arguments_of(
            &[&["--robot", "baxter", "--perception", "camera", "--device", "/dev/video4"][..], &camera].concat(),
        )
        .unwrap();
        let perception = &all[0].1;
        assert_eq!(value(perception, "--source"), Some("camera"));
        assert_eq!(value(perception, "--device"), Some("/dev/video4"));
        assert_eq!((value(perception, "--camera"), value(perception, "--tags")), (Some("c.toml"), Some("t.toml")));
        let all = arguments_of(&[&["--perception", "frames", "shots"][..], &camera].concat()).unwrap();
        let perception = &all[1].1;
        let source = perception.iter().position(|a| a == "--source").unwrap();
        assert_eq!(perception[source + 1..source + 3], ["frames", "shots"]);
        assert_eq!(value(perception, "--device"), None);
        for (bad, why) in [
            (vec!["--perception", "camera"], "needs --camera CAMERA.toml and --tags TAGS.toml"),
            ([&["--perception", "camera", "--time-scale", "4"][..], &camera].concat(), "--time-scale must be 1"),
            ([&["--perception", "frames"][..], &camera].concat(), "the directory of frames is missing"),
        ] {
            let e = arguments_of(&bad).err().expect(why);
            assert!(e.0.contains(why), "{}", e.0);
        }
    }

    #[test]
    fn a_disturbance_goes_to_the_twin_and_a_replay_to_perception() {
        let all = arguments_of(&["--disturb-at", "6", "--disturb-offset", "0,0.04", "--perception", "replay", "t.log"])
            .unwrap();
        let (sim, perception) = (&all[0].1, &all[1].1);
        assert_eq!((value(sim, "--disturb-at"), value(sim, "--disturb-offset")), (Some("6"), Some("0,0.04")));
        let source = perception.iter().position(|a| a == "--source").unwrap();
        assert_eq!(perception[source + 1..source + 3], ["replay", "t.log"]);
        let bad = arguments_of(&["--perception", "radar"]).err().unwrap();
        assert!(
            bad.0.contains(
                "--perception radar: `sim`, `scene FILE`, `replay FILE`, `camera`, `frames DIR` or `twin-camera`"
            ),
            "{}",
            bad.0
        );
    }
}
