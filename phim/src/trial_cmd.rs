//! `phim trial`: plans executed by the executor in the twin, in one process on the twin's
//! clock (crate `trial`): per run whether the target was retrieved, the plans and
//! replans, the drift of every action between the plan's expectation and the twin, the
//! time; a summary per mode, and with `--out` the runs as JSON and a chart.

use crate::scene_cmd::ShapesArg;
use crate::scene_set::RandomArgs;
use crate::svg::chart::grouped_bars;
use crate::Failure;
use clap::{Args, ValueEnum};
use executor::{Event, Mode};
use indicatif::{ProgressBar, ProgressStyle};
use planner::baselines::Method;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use trial::{Setup, Summary};
use world::config::PusherModel;
use world::{Config, Scene};

#[derive(Args)]
#[command(
    after_help = "Examples:\n  phim trial scenes/paper                      # the 15 paper scenes, both modes\n  \
    phim trial --random 100 --obstacles 7 --seed 1 --mode open-loop --jobs 2\n  \
    phim trial scenes/paper/S2.txt --noise 0.03 --trials 5 --out target/trial"
)]
pub struct TrialArgs {
    /// Scene files, or directories of them (default: scenes/paper unless --random).
    #[arg(value_name = "SCENE")]
    pub scenes: Vec<PathBuf>,
    #[command(flatten)]
    pub generated: RandomArgs,
    /// Seed of the random scenes, the plans and the noise.
    #[arg(long, default_value_t = 0, value_name = "S")]
    pub seed: u64,
    /// closed-loop (replan on drift), open-loop (execute as planned), or both.
    #[arg(long, value_enum, default_value_t = ModeArg::Both)]
    pub mode: ModeArg,
    /// Runs per scene and mode (each with its own noise draw).
    #[arg(long, default_value_t = 1, value_name = "T")]
    pub trials: usize,
    /// Objects of the twin's world moved this far (m) in a random direction from the
    /// scene the first plan is made on: the paper's 3 cm test is 0.03.
    #[arg(long, default_value_t = 0.0, value_name = "M", allow_negative_numbers = true)]
    pub noise: f64,
    /// Runs at a time; the results do not depend on it.
    #[arg(long, default_value_t = 2, value_name = "J")]
    pub jobs: usize,
    /// What the planner pushes with: the arm that executes (as the pipeline), or the
    /// original's stick (to see what planning with another body does).
    #[arg(long, value_enum, default_value_t = PusherArg::Arm)]
    pub pusher: PusherArg,
    /// The planning method: phim, phis, phia, ooa, grtc-h.
    #[arg(long, default_value = "phim", value_name = "METHOD")]
    pub method: String,
    /// The executor's rate (cycles per second of twin time); default: the physics rate
    /// (60), at which every command lands on a twin step and the twin moves the arm
    /// exactly as the planner's world did.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Closed loop replans on any object's drift, not only on that of the objects the
    /// rest of the plan depends on (the executor's `--drift-anywhere`).
    #[arg(long)]
    pub drift_anywhere: bool,
    /// Log which part of the arm touched which object, when: each run's contact episodes
    /// (part, object, plan and action, twin time, deepest overlap, how far the object rose),
    /// listed under its line and in the JSON (`contacts`). To read why a push drifted.
    #[arg(long)]
    pub contacts: bool,
    /// Twin seconds before a run is given up.
    #[arg(long, default_value_t = 300.0)]
    pub max_seconds: f64,
    /// Shapes of original-format scenes' obstacles.
    #[arg(long, value_enum, default_value_t = ShapesArg::Cylinders)]
    pub shapes: ShapesArg,
    /// Print the runs and the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write trial.json and trial.svg here.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Write each run as an MCAP view (Foxglove) into this directory:
    /// SCENE-MODE-TRIAL.mcap, on the twin's clock.
    #[arg(long, value_name = "DIR")]
    pub view_dir: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
pub enum ModeArg {
    ClosedLoop,
    OpenLoop,
    Both,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum PusherArg {
    Arm,
    Stick,
}

/// One run's row.
#[derive(Serialize)]
struct Row {
    scene: String,
    mode: &'static str,
    trial: usize,
    /// The first plan was found.
    planned: bool,
    #[serde(flatten)]
    summary: Summary,
}

/// A mode's figures.
#[derive(Serialize)]
struct ModeSummary {
    mode: &'static str,
    runs: usize,
    planned: usize,
    /// Retrieved among the planned runs.
    retrieved: usize,
    replans_mean: f64,
    drift_p50: f64,
    drift_p95: f64,
    drift_max: f64,
    seconds_mean: f64,
}

#[derive(Serialize)]
struct Report {
    command: String,
    runs: Vec<Row>,
    summary: Vec<ModeSummary>,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((p * (sorted.len() - 1) as f64).round() as usize).min(sorted.len() - 1)]
}

fn summarise(mode: Mode, rows: &[Row]) -> ModeSummary {
    let rows: Vec<&Row> = rows.iter().filter(|r| r.mode == mode.name()).collect();
    let planned: Vec<&&Row> = rows.iter().filter(|r| r.planned).collect();
    let mut drift: Vec<f64> = planned.iter().flat_map(|r| r.summary.drift.iter().copied()).collect();
    drift.sort_by(f64::total_cmp);
    let n = planned.len().max(1) as f64;
    ModeSummary {
        mode: mode.name(),
        runs: rows.len(),
        planned: planned.len(),
        retrieved: planned.iter().filter(|r| r.summary.retrieved).count(),
        replans_mean: planned.iter().map(|r| r.summary.replans as f64).sum::<f64>() / n,
        drift_p50: percentile(&drift, 0.5),
        drift_p95: percentile(&drift, 0.95),
        drift_max: drift.last().copied().unwrap_or(0.0),
        seconds_mean: planned.iter().map(|r| r.summary.seconds).sum::<f64>() / n,
    }
}

fn line(r: &Row) -> String {
    let s = &r.summary;
    let outcome = if !r.planned {
        "not planned".to_string()
    } else if s.retrieved {
        "retrieved".to_string()
    } else {
        format!("NOT retrieved{}", s.error.as_deref().map(|e| format!(" ({e})")).unwrap_or_default())
    };
    let drift: Vec<String> = s.drift.iter().map(|d| format!("{:.1}", d * 1e3)).collect();
    let why = if s.replan_reasons.is_empty() { String::new() } else { format!(" ({})", s.replan_reasons.join(", ")) };
    format!(
        "{} {} #{}: {outcome}; {} plan(s), {} replan(s){why}; drift per action [{}] mm; {:.1} s",
        r.scene,
        r.mode,
        r.trial,
        s.plans,
        s.replans,
        drift.join(", "),
        s.seconds
    )
}

/// One contact episode under its run's line.
fn contact_line(c: &trial::ContactEpisode) -> String {
    let rose = if c.rise > 0.005 { format!(", object rose {:.1} cm", c.rise * 100.0) } else { String::new() };
    format!(
        "    {:.2}–{:.2} s  plan {} action {}: {} touches object {}, {:.1} mm deep{rose}",
        c.from,
        c.to,
        c.plan,
        c.action + 1,
        c.part,
        c.object,
        c.depth * 1e3
    )
}

pub fn run(args: &TrialArgs, config: &Config) -> Result<bool, Failure> {
    if args.trials == 0 {
        return Err(Failure("--trials must be at least 1".into()));
    }
    if args.jobs == 0 {
        return Err(Failure("--jobs must be at least 1".into()));
    }
    if !(args.noise.is_finite() && (0.0..=0.2).contains(&args.noise)) {
        return Err(Failure(format!("--noise {} must be 0 to 0.2 m", args.noise)));
    }
    if let Some(rate) = args.rate.filter(|r| !(r.is_finite() && (10.0..=1000.0).contains(r))) {
        return Err(Failure(format!("--rate {rate}: 10 to 1000 cycles per second")));
    }
    if let Some(dir) = &args.view_dir {
        std::fs::create_dir_all(dir).map_err(|e| Failure(format!("{}: {e}", dir.display())))?;
    }
    if !(args.max_seconds.is_finite() && args.max_seconds > 0.0 && args.max_seconds <= 86_400.0) {
        return Err(Failure(format!("--max-seconds {}: a positive time up to a day", args.max_seconds)));
    }
    let method = Method::parse(&args.method).ok_or_else(|| Failure(format!("--method: unknown `{}`", args.method)))?;
    let mut config = config.clone();
    config.pusher.model = match args.pusher {
        PusherArg::Arm => PusherModel::Arm,
        PusherArg::Stick => PusherModel::Stick,
    };
    let scenes = args.generated.with(&args.scenes, args.seed, args.shapes).collect(&config)?;
    let modes: &[Mode] = match args.mode {
        ModeArg::ClosedLoop => &[Mode::ClosedLoop],
        ModeArg::OpenLoop => &[Mode::OpenLoop],
        ModeArg::Both => &[Mode::ClosedLoop, Mode::OpenLoop],
    };
    let jobs: Vec<(usize, Mode, usize)> = (0..scenes.len())
        .flat_map(|s| modes.iter().flat_map(move |&m| (0..args.trials).map(move |t| (s, m, t))))
        .collect();
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("trials [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let one = |&(s, mode, t): &(usize, Mode, usize)| -> Row {
        let scene: &Scene = &scenes[s];
        let seed = planner::experiment::mix(&[args.seed, s as u64, t as u64]);
        let setup = Setup {
            mode,
            rate: args.rate,
            drift_anywhere: args.drift_anywhere,
            max_seconds: args.max_seconds,
            method,
            seed: if args.noise > 0.0 { seed } else { args.seed },
            noise: args.noise,
            contacts: args.contacts,
            ..Setup::default()
        };
        let viewed = args.view_dir.as_ref().map(|dir| {
            let name: String =
                scene.name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
            let path = dir.join(format!("{name}-{}-{t}.mcap", mode.name()));
            let chain = robot::baxter::arm(motion::policy::side_of(&config), robot::baxter::ELECTRIC_GRIPPER)
                .map_err(|e| e.to_string());
            let view = chain.and_then(|c| {
                let to = crate::view::Outputs { file: Some(path.as_path()), live: None };
                crate::view::View::create(to, scene, &config, c, 0).map_err(|e| e.to_string())
            });
            (path, view)
        });
        let result = match viewed {
            Some((path, Ok(mut view))) => {
                let mut failed = None;
                let mut show = |seen: trial::Seen, now: f64| {
                    let ns = (now * 1e9) as u64;
                    let written = match seen {
                        trial::Seen::Joints(js) => view.joints(js, ns),
                        trial::Seen::Objects(t) => view.frame(t, false, ns),
                        trial::Seen::Plan(p) => view.plan(p, ns),
                        trial::Seen::Command(c) => view.command(c, ns),
                        trial::Seen::Status(s) => view.status(s, ns),
                    };
                    if let Err(e) = written {
                        failed.get_or_insert(e);
                    }
                };
                let r = trial::run_observed(scene, &config, &setup, &mut show);
                match failed.map_or_else(|| view.finish(), Err) {
                    Ok(()) => r,
                    Err(e) => Err(format!("{}: {e}", path.display())),
                }
            }
            Some((path, Err(e))) => Err(format!("{}: {e}", path.display())),
            None => trial::run(scene, &config, &setup),
        };
        let (planned, summary) = match result {
            Ok(r) => (!matches!(r.events.first(), Some(Event::PlanFailed { .. }) | None), r.summary()),
            Err(e) => (
                false,
                Summary {
                    retrieved: false,
                    plans: 0,
                    replans: 0,
                    replan_reasons: Vec::new(),
                    drift: Vec::new(),
                    seconds: 0.0,
                    error: Some(e),
                    contacts: Vec::new(),
                },
            ),
        };
        bar.inc(1);
        Row { scene: scene.name.clone(), mode: mode.name(), trial: t, planned, summary }
    };
    let rows = parallel_map(&jobs, args.jobs, &one);
    bar.finish_and_clear();

    let summary: Vec<ModeSummary> = modes.iter().map(|&m| summarise(m, &rows)).collect();
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let report = Report { command, runs: rows, summary };
    let json = serde_json::to_string_pretty(&report).map_err(|e| Failure(e.to_string()))?;
    if args.json {
        println!("{json}");
    } else {
        for r in &report.runs {
            println!("{}", line(r));
            for c in &r.summary.contacts {
                println!("{}", contact_line(c));
            }
        }
        print!("{}", table(&report.summary));
    }
    if let Some(dir) = &args.out {
        crate::write_file(&dir.join("trial.json"), &json)?;
        crate::write_file(&dir.join("trial.svg"), &chart(&report.summary))?;
        crate::scene_set::write_generated(&scenes, args.generated.random.unwrap_or(0), dir)?;
    }
    Ok(report.summary.iter().all(|m| m.retrieved == m.planned))
}

fn table(summary: &[ModeSummary]) -> String {
    let mut out = String::from(
        "| mode | runs | planned | retrieved (of planned) | replans / run | drift p50 (mm) | drift p95 (mm) | drift max (mm) | twin s / run |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for m in summary {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} ({:.1} %) | {:.2} | {:.1} | {:.1} | {:.1} | {:.1} |",
            m.mode,
            m.runs,
            m.planned,
            m.retrieved,
            100.0 * m.retrieved as f64 / m.planned.max(1) as f64,
            m.replans_mean,
            m.drift_p50 * 1e3,
            m.drift_p95 * 1e3,
            m.drift_max * 1e3,
            m.seconds_mean
        );
    }
    out
}

fn chart(summary: &[ModeSummary]) -> String {
    let groups: Vec<String> = summary.iter().map(|m| m.mode.to_string()).collect();
    let series = vec![
        "retrieved (% of planned)".to_string(),
        "drift p50 (mm)".to_string(),
        "drift p95 (mm)".to_string(),
        "replans per run ×10".to_string(),
    ];
    let values: Vec<Vec<Option<f64>>> = summary
        .iter()
        .map(|m| {
            vec![
                Some(100.0 * m.retrieved as f64 / m.planned.max(1) as f64),
                Some(m.drift_p50 * 1e3),
                Some(m.drift_p95 * 1e3),
                Some(m.replans_mean * 10.0),
            ]
        })
        .collect();
    grouped_bars("phim trial: the executor in the twin", "", &groups, &series, &values, false)
}

/// `f` over `items` on `jobs` threads; the results in the items' order.
fn parallel_map<T: Sync, R: Send>(items: &[T], jobs: usize, f: &(dyn Fn(&T) -> R + Sync)) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let mut slots: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
    std::thread::scope(|scope| {
        let handles: Vec<_> = (0..jobs.min(items.len()).max(1))
            .map(|_| {
                scope.spawn(|| {
                    let mut done = Vec::new();
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some(item) = items.get(i) else { break };
                        done.push((i, f(item)));
                    }
                    done
                })
            })
            .collect();
        for h in handles {
            for (i, r) in h.join().unwrap_or_default() {
                slots[i] = Some(r);
            }
        }
    });
    slots.into_iter().flatten().collect()
}
