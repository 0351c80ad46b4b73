//! `phim-perception`: the perception bridge process. Publishes `TagPoses` at a fixed rate
//! from a source — the twin's ground truth, a scene file (a static world) or a recorded
//! log — as imperfect as asked, and optionally records what it published.

use crate::{log, Degrade, Imperfection};
use shm_types::process::{self, ipc_error};
use shm_types::services::Services;
use shm_types::TagPoses;
use std::io::Write;
use std::path::PathBuf;

use std::time::{Duration, Instant};
use world::scene::{self, LoadOptions};
use world::Config;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Service name prefix (one pipeline per prefix).
    #[arg(long, default_value = "phim")]
    pub prefix: String,
    /// The source: `sim` (the twin's ground truth, on the same prefix), `scene FILE` (a
    /// static world from a scene file) or `replay FILE` (a tag log written by --record).
    #[arg(long, num_args = 1..=2, value_names = ["KIND", "FILE"], required = true)]
    pub source: Vec<String>,
    /// A config file (see `phim --config`): the shelf and objects a `scene FILE` source
    /// fills in.
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    pub rate: f64,
    /// Noise σ on x and y (m).
    #[arg(long, default_value_t = 0.0)]
    pub sigma: f64,
    /// Noise σ on yaw (rad).
    #[arg(long, default_value_t = 0.0)]
    pub sigma_yaw: f64,
    /// Probability that a frame is dropped.
    #[arg(long, default_value_t = 0.0)]
    pub dropout: f64,
    /// Latency between capture and publication (s).
    #[arg(long, default_value_t = 0.0)]
    pub latency: f64,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write every published frame to this tag log.
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Stop after this long (s); default: run until signalled (a replay stops at its end).
    #[arg(long)]
    pub max_seconds: Option<f64>,
    /// Run this many times faster than real time (tests): every period and timeout is
    /// divided by it, the pipeline's own clock runs that much faster.
    #[arg(long, default_value_t = 1.0)]
    pub time_scale: f64,
}

enum Source {
    Sim,
    Scene(Box<world::Scene>),
    Replay(Vec<TagPoses>),
}

impl Source {
    /// `--source KIND [FILE]`, its file read (a scene filled in from `config`).
    fn from_args(source: &[String], config: &Config) -> Result<Source, String> {
        match (source[0].as_str(), source.get(1).map(PathBuf::from)) {
            ("sim", None) => Ok(Source::Sim),
            ("scene", Some(path)) => Ok(Source::Scene(Box::new(
                scene::load(&path, config, LoadOptions::default()).map_err(|e| e.to_string())?.scene,
            ))),
            ("replay", Some(path)) => {
                let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
                Ok(Source::Replay(log::parse(&text, &path.display().to_string()).map_err(|e| e.to_string())?))
            }
            (kind, _) => Err(format!("--source {kind}: expected `sim`, `scene FILE` or `replay FILE`")),
        }
    }

    /// What the source shows at frame `tick` (numbered `seq`, stamped `now`): None at the
    /// end of a replay, Some(None) when there is nothing to see yet (no twin).
    fn frame(&self, tick: u32, seq: u64, now: Duration, latest_truth: Option<TagPoses>) -> Option<Option<TagPoses>> {
        let stamp_ns = now.as_nanos() as u64;
        match self {
            Source::Sim => Some(latest_truth.map(|t| TagPoses { seq, stamp_ns, ..t })),
            Source::Scene(s) => Some(Some(crate::tags_of(s, seq, stamp_ns))),
            Source::Replay(frames) => frames.get(tick as usize).map(|f| Some(*f)),
        }
    }
}

/// The imperfections asked for, checked.
fn imperfection(args: &Args) -> Result<Imperfection, String> {
    if !(args.rate.is_finite() && args.rate > 0.0 && args.rate <= 1000.0) {
        return Err("--rate must be 0 to 1000 frames per second".into());
    }
    let ok = |v: f64| v.is_finite() && v >= 0.0;
    if !(ok(args.sigma) && ok(args.sigma_yaw) && ok(args.latency) && (0.0..=1.0).contains(&args.dropout)) {
        return Err("--sigma, --sigma-yaw and --latency must be finite and ≥ 0, --dropout in [0, 1]".into());
    }
    process::check_time_scale(args.time_scale)?;
    Ok(Imperfection {
        sigma: [args.sigma, args.sigma, 0.0, args.sigma_yaw],
        dropout: args.dropout,
        latency: args.latency,
    })
}

/// The `--record` log, its header written.
fn open_record(path: Option<&std::path::Path>) -> Result<Option<std::fs::File>, String> {
    let Some(p) = path else { return Ok(None) };
    let mut f = std::fs::File::create(p).map_err(|e| format!("{}: {e}", p.display()))?;
    writeln!(f, "{}", log::HEADER).map_err(|e| e.to_string())?;
    Ok(Some(f))
}

pub fn run(args: &Args) -> Result<(), String> {
    let mut degrade = Degrade::new(imperfection(args)?, args.seed);
    let config = Config::load_or_default(args.config.as_deref()).map_err(|e| e.to_string())?;
    eprintln!("phim-perception: {}", Config::source_line(args.config.as_deref()));
    let source = Source::from_args(&args.source, &config)?;
    let mut record = open_record(args.record.as_deref())?;

    let services = Services::with_prefix(&args.prefix);
    let node = process::node()?;
    let publisher = process::publisher::<TagPoses>(&node, &services.tag_poses)?;
    let truth = match source {
        Source::Sim => Some(process::control_subscriber::<TagPoses>(&node, &services.ground_truth)?),
        _ => None,
    };
    let mut latest_truth: Option<TagPoses> = None;

    let period = Duration::from_secs_f64(1.0 / (args.rate * args.time_scale));
    let started = Instant::now();
    let mut tick: u32 = 0;
    loop {
        // The pipeline's clock: real time times the scale.
        let now = started.elapsed().mul_f64(args.time_scale);
        if args.max_seconds.is_some_and(|m| now.as_secs_f64() >= m) {
            break;
        }
        if let Some(sub) = &truth {
            while let Some(sample) = sub.receive().map_err(ipc_error)? {
                // The twin's truth is checked like any message; a bad one is skipped.
                if sample.validate().is_ok() {
                    latest_truth = Some(*sample);
                }
            }
        }
        let Some(seen) = source.frame(tick, tick as u64 + 1, now, latest_truth) else { break };
        for frame in seen.iter().flat_map(|t| degrade.step(t, now.as_secs_f64())) {
            process::send(&publisher, frame)?;
            if let Some(f) = record.as_mut() {
                f.write_all(log::format_frame(&frame).as_bytes()).map_err(|e| e.to_string())?;
            }
        }
        tick += 1;
        // Absolute deadlines: the k-th frame at k periods, whatever the last one cost.
        let next = period * tick;
        let wait = next.saturating_sub(started.elapsed());
        if node.wait(wait).is_err() {
            break;
        }
    }
    Ok(())
}
