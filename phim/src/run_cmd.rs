//! `phim run`: the whole pipeline as child processes — the twin (`phim sim`), the
//! perception bridge (`phim perception`), the planner (`phim planner`) and the executor
//! (`phim executor`) — on one service prefix of their own, watched over iceoryx2.
//!
//! It shows what happens (plans, action k of n, drift, replans, holds), records the
//! streams when asked, and stops every child at the end, on Ctrl-C, or when one of them
//! dies: SIGTERM first (each child leaves iceoryx2 cleanly on it), SIGKILL after 3 s. The
//! children are also told to die with it (PR_SET_PDEATHSIG), so a killed `phim run`
//! leaves no orphans. It succeeds only when the twin shows the target grasped and lifted.
//! Every child reads the one config this command was given (`phim --config FILE run`),
//! written whole to a file it passes them as `--config` (with `--record`, `config.toml`
//! of the recording).

use crate::Failure;
use indicatif::{ProgressBar, ProgressStyle};
use perception_bridge::log;
use robot::baxter::Side;
use serde_json::json;
use shm_types::process::{self, ipc_error};
use shm_types::services::Services;
use shm_types::{state, ExecutorStatus, JointCommand, Plan, TagPoses};
use std::io::{BufRead, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use world::scene::{self, LoadOptions};
use world::Config;

/// The scene `phim run` uses without --scene: the paper's S2, from this repository.
pub const DEFAULT_SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/paper/S2.txt");

#[derive(clap::Args, Debug)]
pub struct RunArgs {
    /// The scene the twin simulates and the planner plans in (default: the paper's S2).
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// closed-loop: replan when objects drift from the plan (> 2 cm) or the path is not
    /// clear; open-loop: execute the whole plan as planned.
    #[arg(long, default_value = "closed-loop", value_parser = ["closed-loop", "open-loop"])]
    pub mode: String,
    /// Perception: `sim` (the twin's ground truth, with --sigma noise) or `replay FILE` (a
    /// tag log, e.g. the tags.log of an earlier --record).
    #[arg(long, num_args = 1..=2, value_names = ["KIND", "FILE"], default_value = "sim")]
    pub perception: Vec<String>,
    /// Planning method: phim, phis, phia, ooa, grtc-h.
    #[arg(long, default_value = "phim")]
    pub method: String,
    /// Control rate of the executor and the twin (cycles per second, 10 to 1000).
    #[arg(long, default_value_t = 100.0)]
    pub rate: f64,
    /// Write tags.log, plans.json, joints.csv, status.csv, summary.json, config.toml and the
    /// processes' logs into this directory.
    #[arg(long, value_name = "DIR")]
    pub record: Option<PathBuf>,
    /// No progress bar: one plain line per event (for logs and CI).
    #[arg(long)]
    pub headless: bool,
    /// Perception noise σ on x and y (m).
    #[arg(long, default_value_t = 0.0)]
    pub sigma: f64,
    /// Run this many times faster than real time (every process's clock scaled).
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
    /// Give up after this much pipeline time (s).
    #[arg(long, default_value_t = 300.0)]
    pub max_seconds: f64,
    /// Service name prefix; default: one of its own per run (phim-run-PID).
    #[arg(long)]
    pub prefix: Option<String>,
    /// At this pipeline time (s), the twin moves every object by --disturb-offset (tests).
    #[arg(long)]
    pub disturb_at: Option<f64>,
    #[arg(long, default_value = "0,-0.06", value_name = "DX,DY", allow_hyphen_values = true)]
    pub disturb_offset: String,
    /// Seed of the planner and of the perception noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

struct Children {
    children: Vec<(&'static str, Child)>,
}

impl Children {
    /// Stops every child still running: SIGTERM, then SIGKILL after `grace`.
    fn stop(&mut self, grace: Duration) {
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
fn spawn(role: &'static str, args: &[String], log: Option<&Path>, bar: &ProgressBar) -> Result<Child, Failure> {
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

/// The record's files.
struct Record {
    tags: BufWriter<std::fs::File>,
    joints: BufWriter<std::fs::File>,
    status: BufWriter<std::fs::File>,
    plans: Vec<serde_json::Value>,
    dir: PathBuf,
}

impl Record {
    fn create(dir: &Path) -> Result<Record, Failure> {
        std::fs::create_dir_all(dir).map_err(|e| Failure(format!("{}: {e}", dir.display())))?;
        let file = |name: &str| -> Result<BufWriter<std::fs::File>, Failure> {
            let p = dir.join(name);
            Ok(BufWriter::new(std::fs::File::create(&p).map_err(|e| Failure(format!("{}: {e}", p.display())))?))
        };
        let mut r = Record {
            tags: file("tags.log")?,
            joints: file("joints.csv")?,
            status: file("status.csv")?,
            plans: vec![],
            dir: dir.into(),
        };
        writeln!(r.tags, "{}", log::HEADER)?;
        let names = |p: &str| (0..7).map(|k| format!("{p}{k}")).collect::<Vec<_>>().join(",");
        writeln!(r.joints, "seq,t,mode,gripper,{},{},{}", names("p"), names("v"), names("a"))?;
        writeln!(r.status, "t,state,plan_id,action_index,action_count,hold,replans,rejected,max_drift")?;
        Ok(r)
    }

    fn command(&mut self, c: &JointCommand) -> std::io::Result<()> {
        let list = |v: &[f64; 7]| v.iter().map(|x| format!("{x:.17e}")).collect::<Vec<_>>().join(",");
        let t = c.stamp_ns as f64 * 1e-9;
        writeln!(
            self.joints,
            "{},{t:.6},{},{},{},{},{}",
            c.seq,
            c.mode,
            c.gripper,
            list(&c.positions),
            list(&c.velocities),
            list(&c.accelerations)
        )
    }

    fn status(&mut self, s: &ExecutorStatus) -> std::io::Result<()> {
        writeln!(
            self.status,
            "{:.6},{},{},{},{},{},{},{},{:.6}",
            s.stamp_ns as f64 * 1e-9,
            state::name(s.state),
            s.plan_id,
            s.action_index,
            s.action_count,
            s.hold,
            s.replans,
            s.rejected,
            s.max_drift
        )
    }

    fn plan(&mut self, p: &Plan) {
        let actions: Vec<_> = p.actions[..p.count as usize]
            .iter()
            .map(|a| {
                json!({
                    "yaw": a.yaw,
                    "waypoints": &a.waypoints[..a.waypoint_count as usize],
                    "expected": a.expected[..a.object_count as usize]
                        .iter()
                        .map(|e| json!({"id": e.id, "x": e.x, "y": e.y, "yaw": e.yaw}))
                        .collect::<Vec<_>>(),
                })
            })
            .collect();
        self.plans.push(json!({
            "id": p.id, "perception_seq": p.perception_seq, "replan_seq": p.replan_seq,
            "success": p.success == 1, "actions": actions,
        }));
    }

    fn finish(mut self, summary: &serde_json::Value) -> Result<(), Failure> {
        self.tags.flush()?;
        self.joints.flush()?;
        self.status.flush()?;
        std::fs::write(self.dir.join("plans.json"), serde_json::to_string_pretty(&self.plans)?)?;
        std::fs::write(self.dir.join("summary.json"), serde_json::to_string_pretty(summary)?)?;
        Ok(())
    }
}

/// The lift (m) that counts as retrieved: the target's centre this far above its rest.
const RETRIEVED_LIFT: f64 = 0.03;

/// Removes a file when dropped.
struct RemoveOnDrop(PathBuf);

impl Drop for RemoveOnDrop {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

pub fn run(args: &RunArgs, config: &Config) -> Result<bool, Failure> {
    process::check_time_scale(args.time_scale).map_err(Failure)?;
    if !(args.max_seconds.is_finite() && args.max_seconds > 0.0) {
        return Err(Failure("--max-seconds must be positive".into()));
    }
    let scene_path = args.scene.clone().unwrap_or_else(|| PathBuf::from(DEFAULT_SCENE));
    if !scene_path.exists() {
        return Err(Failure(format!("{}: no such scene file (give one with --scene)", scene_path.display())));
    }
    let scene = scene::load(&scene_path, config, LoadOptions::default())?.scene;
    let scene_arg = scene_path.display().to_string();
    let perception: Vec<String> = match args.perception.as_slice() {
        [kind] if kind == "sim" => vec!["--source".into(), "sim".into()],
        [kind, file] if kind == "replay" => vec!["--source".into(), "replay".into(), file.clone()],
        other => return Err(Failure(format!("--perception {}: `sim` or `replay FILE`", other.join(" ")))),
    };
    let prefix = args.prefix.clone().unwrap_or_else(|| format!("phim-run-{}", std::process::id()));
    // The arm starts level in front of the shelf, across from the pusher's start.
    let ready = motion::Policy::baxter(Side::Right, &scene, config)?.ready(scene.pusher.tip[1])?;
    let joints = ready.iter().map(|q| format!("{q}")).collect::<Vec<_>>().join(",");

    let bar = if args.headless { ProgressBar::hidden() } else { ProgressBar::new_spinner() };
    bar.set_style(ProgressStyle::with_template("{spinner} {elapsed:>4} {msg}").expect("a valid template"));
    // Without a terminal the bar is hidden, and so would be what it prints: plain lines then.
    let plain = args.headless || bar.is_hidden();
    let say = |line: String| {
        if plain {
            eprintln!("{line}");
        } else {
            bar.println(line);
        }
    };
    let record = args.record.as_deref().map(Record::create).transpose()?;
    let logs = args.record.as_ref().map(|d| d.join("logs"));
    if let Some(l) = &logs {
        std::fs::create_dir_all(l)?;
    }
    // One config for every process: the one this command was given, written whole into
    // the recording (or beside the shared memory, removed at the end).
    let config_path = match &args.record {
        Some(dir) => dir.join("config.toml"),
        None => std::env::temp_dir().join(format!("{prefix}.config.toml")),
    };
    std::fs::write(&config_path, config.to_toml())?;
    let _remove_config = args.record.is_none().then(|| RemoveOnDrop(config_path.clone()));
    let common = |extra: &[String]| -> Vec<String> {
        let mut v = vec!["--prefix".to_string(), prefix.clone()];
        v.extend(["--config".to_string(), config_path.display().to_string()]);
        v.extend_from_slice(extra);
        v
    };
    let s = |x: &str| x.to_string();
    let scale = format!("{}", args.time_scale);
    let rate = format!("{}", args.rate);
    let mut sim_args = common(&[s("--scene"), scene_arg.clone(), s("--rate"), rate.clone(), s("--joints"), joints]);
    sim_args.extend([s("--time-scale"), scale.clone()]);
    if let Some(t) = args.disturb_at {
        sim_args.extend([s("--disturb-at"), format!("{t}"), s("--disturb-offset"), args.disturb_offset.clone()]);
    }
    let mut perception_args = common(&perception);
    perception_args.extend([s("--sigma"), format!("{}", args.sigma), s("--seed"), format!("{}", args.seed)]);
    perception_args.extend([s("--time-scale"), scale.clone()]);
    let planner_args = common(&[
        s("--scene"),
        scene_arg.clone(),
        s("--method"),
        args.method.clone(),
        s("--seed"),
        format!("{}", args.seed),
    ]);
    let executor_args = common(&[
        s("--scene"),
        scene_arg.clone(),
        s("--mode"),
        args.mode.clone(),
        s("--rate"),
        rate,
        s("--time-scale"),
        scale,
    ]);

    let node = process::node()?;
    let services = Services::with_prefix(&prefix);
    let status_sub = process::service::<ExecutorStatus>(&node, &services.executor_status)?
        .subscriber_builder()
        .buffer_size(<ExecutorStatus as process::Message>::MAX_BUFFER)
        .create()
        .map_err(ipc_error)?;
    let plan_sub = process::service::<Plan>(&node, &services.plan)?.subscriber_builder().create().map_err(ipc_error)?;
    let tag_sub = process::service::<TagPoses>(&node, &services.tag_poses)?
        .subscriber_builder()
        .buffer_size(<TagPoses as process::Message>::MAX_BUFFER)
        .create()
        .map_err(ipc_error)?;
    let truth_sub = process::service::<TagPoses>(&node, &services.ground_truth)?
        .subscriber_builder()
        .buffer_size(<TagPoses as process::Message>::MAX_BUFFER)
        .create()
        .map_err(ipc_error)?;
    let command_sub = process::service::<JointCommand>(&node, &services.joint_command)?
        .subscriber_builder()
        .buffer_size(<JointCommand as process::Message>::MAX_BUFFER)
        .create()
        .map_err(ipc_error)?;

    say(format!(
        "phim run: {} on {}, {}, perception {}, {} Hz{} (services {prefix}/…)",
        args.method,
        scene.name,
        args.mode,
        args.perception.join(" "),
        args.rate,
        if args.time_scale != 1.0 { format!(", {}× real time", args.time_scale) } else { String::new() }
    ));
    let log_dir = logs.as_deref();
    let mut children = Children { children: Vec::new() };
    for (role, role_args) in
        [("sim", &sim_args), ("perception", &perception_args), ("planner", &planner_args), ("executor", &executor_args)]
    {
        children.children.push((role, spawn(role, role_args, log_dir, &bar)?));
    }
    bar.enable_steady_tick(Duration::from_millis(120));

    let mut record = record;
    let started = Instant::now();
    let mut last: Option<ExecutorStatus> = None;
    let mut plans = 0usize;
    let mut rest_z: Option<f64> = None;
    let mut lift: f64 = 0.0;
    let mut holds = 0usize;
    let mut executor_exit = None;
    let mut interrupted = false;
    let mut died = None;
    loop {
        if node.wait(Duration::from_millis(5)).is_err() {
            interrupted = true;
            break;
        }
        while let Some(p) = plan_sub.receive().map_err(ipc_error)? {
            if p.validate().is_err() {
                continue;
            }
            plans += 1;
            say(format!(
                "plan {} received: {} actions (from frame {}{})",
                p.id,
                p.count,
                p.perception_seq,
                if p.replan_seq > 0 { format!(", answering replan request {}", p.replan_seq) } else { String::new() }
            ));
            if let Some(r) = record.as_mut() {
                r.plan(&p);
            }
        }
        while let Some(t) = tag_sub.receive().map_err(ipc_error)? {
            if let Some(r) = record.as_mut() {
                r.tags.write_all(log::format_frame(&t).as_bytes())?;
            }
        }
        while let Some(t) = truth_sub.receive().map_err(ipc_error)? {
            if let Some(target) = t.tags().iter().find(|x| x.role == shm_types::role::TARGET) {
                let z0 = *rest_z.get_or_insert(target.z);
                lift = lift.max(target.z - z0);
            }
        }
        while let Some(c) = command_sub.receive().map_err(ipc_error)? {
            if let Some(r) = record.as_mut() {
                r.command(&c)?;
            }
        }
        while let Some(s) = status_sub.receive().map_err(ipc_error)? {
            if let Some(r) = record.as_mut() {
                r.status(&s)?;
            }
            let before = last.unwrap_or_default();
            if s.plan_id != before.plan_id
                || s.action_index != before.action_index
                || s.state != before.state
                || s.replans != before.replans
                || s.hold != before.hold
            {
                if s.replans > before.replans {
                    say(format!("replan requested (drift {:.1} cm)", s.max_drift * 100.0));
                }
                if s.state == state::HOLDING && s.hold != before.hold && s.hold != shm_types::hold::NO_PLAN {
                    holds += 1;
                    say(format!("holding: {}", shm_types::hold::name(s.hold)));
                }
                if s.action_index > before.action_index && s.plan_id == before.plan_id {
                    say(format!(
                        "action {} of {} done, drift {:.1} cm",
                        s.action_index,
                        s.action_count,
                        s.max_drift * 100.0
                    ));
                }
            }
            let what = match s.state {
                state::EXECUTING if s.action_index < s.action_count => {
                    format!("plan {} · action {} of {}", s.plan_id, s.action_index + 1, s.action_count)
                }
                state::EXECUTING => format!("plan {} · grasping", s.plan_id),
                state::HOLDING => format!("holding: {}", shm_types::hold::name(s.hold)),
                other => state::name(other).to_string(),
            };
            bar.set_message(format!(
                "{what} · drift {:.1} cm · replans {} · rejected {}",
                s.max_drift * 100.0,
                s.replans,
                s.rejected
            ));
            last = Some(*s);
        }
        for (role, child) in &mut children.children {
            if let Ok(Some(code)) = child.try_wait() {
                if *role == "executor" {
                    executor_exit = Some(code);
                } else if died.is_none() {
                    died = Some((*role, code));
                }
            }
        }
        if executor_exit.is_some() || died.is_some() {
            break;
        }
        if started.elapsed().as_secs_f64() * args.time_scale > args.max_seconds {
            say(format!("phim run: no result after {} s of pipeline time; stopping", args.max_seconds));
            break;
        }
    }
    // Let the last ground truth in before the twin stops.
    std::thread::sleep(Duration::from_millis(50));
    while let Ok(Some(t)) = truth_sub.receive() {
        if let (Some(target), Some(z0)) = (t.tags().iter().find(|x| x.role == shm_types::role::TARGET), rest_z) {
            lift = lift.max(target.z - z0);
        }
    }
    children.stop(Duration::from_secs(3));
    // A child that had to be killed left its iceoryx2 resources behind: clean them.
    if let Ok(n) = process::remove_dead_nodes().map_err(|e| say(format!("cleaning up: {e}"))) {
        if n > 0 {
            say(format!("removed what {n} killed processes left in shared memory"));
        }
    }
    bar.finish_and_clear();
    let seconds = started.elapsed().as_secs_f64() * args.time_scale;
    let last = last.unwrap_or_default();
    let done = executor_exit.is_some_and(|c| c.success()) && last.state == state::DONE;
    let retrieved = done && lift > RETRIEVED_LIFT;
    let outcome = if interrupted {
        "interrupted".to_string()
    } else if let Some((role, code)) = died {
        format!("`phim {role}` exited early ({code})")
    } else if retrieved {
        "target retrieved".to_string()
    } else if done {
        format!("grasp done but the target was not lifted (lift {:.1} cm)", lift * 100.0)
    } else if let Some(code) = executor_exit {
        format!("executor failed ({code})")
    } else {
        "timed out".to_string()
    };
    say(format!(
        "{outcome}: {seconds:.1} s, {plans} plans, {} replans, last drift {:.1} cm, {holds} holds, {} messages rejected",
        last.replans,
        last.max_drift * 100.0,
        last.rejected
    ));
    let summary = json!({
        "retrieved": retrieved, "outcome": outcome, "seconds": seconds, "mode": args.mode,
        "method": args.method, "scene": scene.name, "plans": plans, "replans": last.replans,
        "max_drift": last.max_drift, "rejected": last.rejected, "holds": holds,
        "target_lift": lift, "rate": args.rate, "time_scale": args.time_scale, "prefix": prefix,
    });
    if let Some(r) = record {
        r.finish(&summary)?;
        say(format!("recorded into {}", args.record.as_ref().map_or(String::new(), |d| d.display().to_string())));
    }
    if interrupted {
        return Err(Failure("interrupted".into()));
    }
    Ok(retrieved)
}
