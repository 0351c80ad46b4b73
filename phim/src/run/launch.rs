//! `phim run`'s children: what each is started with, starting them, stopping them.

use super::RunArgs;
use crate::Failure;
use indicatif::ProgressBar;
use std::io::{BufRead, Write};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The pipeline's processes in the order they start, each `phim ROLE ARGS...`.
pub const ROLES: [&str; 4] = ["sim", "perception", "planner", "executor"];

/// What every child is told: the service prefix, the one config file, the scene.
pub struct Shared<'a> {
    pub prefix: &'a str,
    pub config: &'a Path,
    pub scene: &'a Path,
    /// The arm's joints at the start (the twin starts there).
    pub joints: &'a [f64],
}

/// The arguments of each role of [`ROLES`], in that order; an error names a bad
/// `--perception`.
pub fn arguments(args: &RunArgs, shared: &Shared) -> Result<[Vec<String>; 4], Failure> {
    let perception: Vec<String> = match args.perception.as_slice() {
        [kind] if kind == "sim" => vec!["--source".into(), "sim".into()],
        [kind, file] if kind == "replay" => vec!["--source".into(), "replay".into(), file.clone()],
        other => return Err(Failure(format!("--perception {}: `sim` or `replay FILE`", other.join(" ")))),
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
    let rate = || pair("--rate", format!("{}", args.rate));
    let seed = || pair("--seed", format!("{}", args.seed));
    let joints = shared.joints.iter().map(|q| format!("{q}")).collect::<Vec<_>>().join(",");

    let mut sim = [scene(), rate(), pair("--joints", joints), scale()].concat();
    if let Some(t) = args.disturb_at {
        sim.extend(pair("--disturb-at", format!("{t}")));
        sim.extend(pair("--disturb-offset", args.disturb_offset.clone()));
    }
    let perception =
        [perception, pair("--sigma", format!("{}", args.sigma)).to_vec(), seed().to_vec(), scale().to_vec()].concat();
    let planner = [scene(), pair("--method", args.method.clone()), seed()].concat();
    let executor = [scene(), pair("--mode", args.mode.clone()), rate(), scale()].concat();
    Ok([common(sim), common(perception), common(planner), common(executor)])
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
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        run: RunArgs,
    }

    fn arguments_of(argv: &[&str]) -> Result<[Vec<String>; 4], Failure> {
        let args = Cli::try_parse_from(std::iter::once("run").chain(argv.iter().copied())).unwrap().run;
        let shared = Shared {
            prefix: "p-1",
            config: Path::new("/tmp/p-1.config.toml"),
            scene: Path::new("scenes/paper/S3.txt"),
            joints: &[0.1, -0.2],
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
        for (role, argv) in ROLES.iter().zip(&all) {
            assert_eq!(value(argv, "--prefix"), Some("p-1"), "{role}: {argv:?}");
            assert_eq!(value(argv, "--config"), Some("/tmp/p-1.config.toml"), "{role}: {argv:?}");
        }
        let [sim, perception, planner, executor] = &all;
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
    }

    #[test]
    fn a_disturbance_goes_to_the_twin_and_a_replay_to_perception() {
        let [sim, perception, ..] =
            arguments_of(&["--disturb-at", "6", "--disturb-offset", "0,0.04", "--perception", "replay", "t.log"])
                .unwrap();
        assert_eq!((value(&sim, "--disturb-at"), value(&sim, "--disturb-offset")), (Some("6"), Some("0,0.04")));
        let source = perception.iter().position(|a| a == "--source").unwrap();
        assert_eq!(perception[source + 1..source + 3], ["replay", "t.log"]);
        let bad = arguments_of(&["--perception", "camera"]).err().unwrap();
        assert!(bad.0.contains("--perception camera: `sim` or `replay FILE`"), "{}", bad.0);
    }
}
