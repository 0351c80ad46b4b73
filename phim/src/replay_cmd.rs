//! `phim replay DIR`: a recording of `phim run --record DIR` run again, the planner and
//! the executor on the inputs they had, on the recording's clock, compared bit for bit
//! with what they gave.
//!
//! - The executor: its journal (`executor.journal`) holds every message each cycle took,
//!   in order, the cycle's time, and the cycles in which a prepared motion was taken from
//!   its worker; the replay builds the same executor (the journal's options, the
//!   recording's config and scene), feeds it the same way, its worker inline but handing
//!   each motion over in the cycle the run did, and compares each command and replan
//!   request.
//! - The planner: each plan the executor received is made again from the perception frame
//!   it names (`tags.log`) with the recording's method and seed, and compared.
//!
//! `--check` exits 1 naming the first difference.

use crate::Failure;
use executor::journal::{self, Input, Raw};
use executor::Executor;
use planner::baselines::{self, Method};
use std::path::{Path, PathBuf};
use world::scene::{self, LoadOptions};
use world::Config;

/// The recording format `phim run --record` writes (recording.json's `format`).
pub const FORMAT: u64 = 1;

#[derive(clap::Args, Debug)]
pub struct ReplayArgs {
    /// A directory written by `phim run --record`.
    pub dir: PathBuf,
    /// Exit 1 at the first difference, naming it.
    #[arg(long)]
    pub check: bool,
}

fn read(dir: &Path, name: &str) -> Result<Vec<u8>, Failure> {
    let path = dir.join(name);
    std::fs::read(&path).map_err(|e| {
        Failure(format!("{}: {e} (is {} a recording of `phim run --record`?)", path.display(), dir.display()))
    })
}

/// The first field in which two wire messages differ, by their bytes' 8-byte words.
fn first_difference<T: Raw>(replayed: &T, recorded: &T) -> Option<usize> {
    let (a, b) = (replayed.bytes(), recorded.bytes());
    (0..a.len()).step_by(8).find(|&i| a[i..(i + 8).min(a.len())] != b[i..(i + 8).min(b.len())])
}

struct Recording {
    config: Config,
    scene: world::Scene,
    method: Method,
    seed: u64,
    journal: journal::Recorded,
    frames: Vec<shm_types::TagPoses>,
}

fn open(dir: &Path) -> Result<Recording, Failure> {
    let meta: serde_json::Value = serde_json::from_slice(&read(dir, "recording.json")?)
        .map_err(|e| Failure(format!("{}: {e}", dir.join("recording.json").display())))?;
    match meta["format"].as_u64() {
        Some(FORMAT) => {}
        Some(other) => {
            return Err(Failure(format!(
                "{}: recording format {other}; this phim replays format {FORMAT}",
                dir.display()
            )))
        }
        None => return Err(Failure(format!("{}: recording.json has no format", dir.display()))),
    }
    let text =
        |key: &str| meta[key].as_str().map(String::from).ok_or_else(|| Failure(format!("recording.json: no {key}")));
    let config = Config::load(&dir.join("config.toml"))?;
    let scene = scene::load(&dir.join(text("scene")?), &config, LoadOptions::default())?.scene;
    let method = Method::parse(&text("method")?).ok_or_else(|| Failure("recording.json: an unknown method".into()))?;
    let seed = meta["seed"].as_u64().ok_or_else(|| Failure("recording.json: no seed".into()))?;
    let journal = journal::read(&read(dir, "executor.journal")?)
        .map_err(|e| Failure(format!("{}: {e}", dir.join("executor.journal").display())))?;
    let tags = String::from_utf8(read(dir, "tags.log")?).map_err(|_| Failure("tags.log: not text".into()))?;
    let frames = perception_bridge::log::parse(&tags, &dir.join("tags.log").display().to_string())?;
    Ok(Recording { config, scene, method, seed, journal, frames })
}

/// Runs the executor again on the journal; the first difference, if any.
fn replay_executor(r: &Recording) -> Result<(usize, Option<String>), Failure> {
    let (options, side) = journal::options(&r.journal).map_err(Failure)?;
    let policy = motion::Policy::configured(&r.scene, &r.config)?;
    let mut executor = Executor::new(policy, options, side, &r.scene, &r.config)?;
    for (k, c) in r.journal.cycles.iter().enumerate() {
        // What the run's loop did with each message; a rejection counts as it did then.
        for input in &c.inputs {
            let _ = match input {
                Input::Joints(js) => executor.on_joint_state(c.now, js),
                Input::Tags(t) => executor.on_tags(c.now, t),
                Input::Plan(p) => executor.on_plan(c.now, p).map(|_| ()),
            };
        }
        executor.release_worker(c.worker_result);
        let out = executor.cycle(c.now);
        let at = format!("cycle {k} (t = {:.3} s)", c.now);
        match (&out.command, &c.command) {
            (Some(a), Some(b)) => {
                if let Some(i) = first_difference(a, b) {
                    return Ok((
                        k,
                        Some(format!("{at}: the command differs at byte {i}: replayed {a:?}, recorded {b:?}")),
                    ));
                }
            }
            (None, None) => {}
            (a, b) => return Ok((k, Some(format!("{at}: replayed command {a:?}, recorded {b:?}")))),
        }
        match (&out.replan, &c.replan) {
            (Some(a), Some(b)) if first_difference(a, b).is_none() => {}
            (None, None) => {}
            (a, b) => return Ok((k, Some(format!("{at}: replayed replan request {a:?}, recorded {b:?}")))),
        }
    }
    Ok((r.journal.cycles.len(), None))
}

/// Makes every plan the executor received again; (plans compared, the first difference).
fn replay_planner(r: &Recording) -> Result<(usize, Option<String>), Failure> {
    let mut seen: Vec<&shm_types::Plan> = Vec::new();
    for c in &r.journal.cycles {
        for input in &c.inputs {
            if let Input::Plan(p) = input {
                if !seen.iter().any(|s| s.id == p.id) {
                    seen.push(p);
                }
            }
        }
    }
    for recorded in &seen {
        let frame = r.frames.iter().find(|f| f.seq == recorded.perception_seq).ok_or_else(|| {
            Failure(format!("plan {}: its frame {} is not in tags.log", recorded.id, recorded.perception_seq))
        })?;
        let made = match planner_node::node::scene_from_tags(&r.scene, frame, &r.config) {
            Ok(scene) => baselines::plan(r.method, &scene, &r.config, r.seed)?,
            Err(_) if recorded.success == 0 => continue,
            Err(e) => return Ok((seen.len(), Some(format!("plan {}: frame {}: {e}", recorded.id, frame.seq)))),
        };
        let mut replayed = planner_node::node::to_wire(&made, frame, recorded.id);
        replayed.replan_seq = recorded.replan_seq;
        if let Some(i) = first_difference(&*replayed, *recorded) {
            return Ok((
                seen.len(),
                Some(format!(
                    "plan {} (from frame {}) differs at byte {i}: replayed {} actions, recorded {}",
                    recorded.id, recorded.perception_seq, replayed.count, recorded.count
                )),
            ));
        }
    }
    Ok((seen.len(), None))
}

pub fn run(args: &ReplayArgs) -> Result<bool, Failure> {
    let r = open(&args.dir)?;
    let (plans, plan_diff) = replay_planner(&r)?;
    let (cycles, exec_diff) = replay_executor(&r)?;
    match (&plan_diff, &exec_diff) {
        (None, None) => {
            println!(
                "{}: {plans} plans and {cycles} executor cycles replayed: identical, bit for bit",
                args.dir.display()
            );
            Ok(true)
        }
        _ => {
            for d in plan_diff.iter().chain(exec_diff.iter()) {
                println!("{}: {d}", args.dir.display());
            }
            Ok(!args.check)
        }
    }
}
