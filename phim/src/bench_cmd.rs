//! `phim bench`: the paper's experiment, rerunnable — every scene × method planned on the
//! nominal scene, each plan executed open-loop in noisy worlds; results.csv, summary.md
//! and the figures written to `--out`.

use crate::scene_cmd::ShapesArg;
use crate::scene_set::RandomArgs;
use crate::svg::chart::grouped_bars;
use crate::Failure;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use planner::baselines::Method;
use planner::execute::{Distribution, Noise};
use planner::experiment::{self, Row, Spec};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use world::{Config, Scene};

#[derive(Args)]
#[command(
    after_help = "Examples:\n  phim bench                                   # S1–S5 and M1–M10, all methods, 20 trials\n  \
    phim bench --random 100 --obstacles 7 --seed 1 --out target/bench/random7\n  \
    phim bench --scenes scenes/paper/S1.txt scenes/paper/S2.txt --methods phim,ooa --trials 2"
)]
pub struct BenchArgs {
    /// Scene files, or directories whose .txt and .toml files are all used. Default:
    /// scenes/paper (unless --random is given alone).
    #[arg(long, num_args = 1.., value_name = "DIR|FILE")]
    pub scenes: Vec<PathBuf>,
    #[command(flatten)]
    pub generated: RandomArgs,
    /// Seed of the experiment: random scenes, plans and noise all follow from it.
    #[arg(long, default_value_t = 0, value_name = "S")]
    pub seed: u64,
    /// Methods, comma-separated: phim, phis, phia, ooa, grtc-h.
    #[arg(long, default_value = "phim,phis,phia,ooa,grtc-h", value_name = "LIST")]
    pub methods: String,
    /// Noisy executions per scene and method.
    #[arg(long, default_value_t = 20, value_name = "T")]
    pub trials: usize,
    /// Object displacement of the executions (m).
    #[arg(long, default_value_t = 0.03, value_name = "M", allow_negative_numbers = true)]
    pub noise: f64,
    /// How displacements are drawn: exactly --noise in a random direction (ring), uniform
    /// in the disk (disk), or normal with σ = --noise per axis (gaussian).
    #[arg(long, value_enum, default_value_t = DistributionArg::Ring)]
    pub noise_distribution: DistributionArg,
    /// Standard deviation of the pusher's waypoints during execution (m), e.g. 0.005.
    #[arg(long, default_value_t = 0.0, value_name = "SIGMA", allow_negative_numbers = true)]
    pub path_noise: f64,
    /// Parallel jobs (scenes at a time); results do not depend on it.
    #[arg(long, default_value_t = 2, value_name = "J")]
    pub jobs: usize,
    /// Shapes of original-format scenes' obstacles.
    #[arg(long, value_enum, default_value_t = ShapesArg::Cylinders)]
    pub shapes: ShapesArg,
    /// Where to write results.csv, summary.md and the figures.
    #[arg(long, default_value = "target/bench", value_name = "DIR")]
    pub out: PathBuf,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum DistributionArg {
    Ring,
    Disk,
    Gaussian,
}

pub fn run(args: &BenchArgs, config: &Config) -> Result<(), Failure> {
    let methods = args
        .methods
        .split(',')
        .filter(|m| !m.trim().is_empty())
        .map(|m| {
            Method::parse(m).ok_or_else(|| {
                Failure(format!("--methods: unknown method `{}` (known: phim, phis, phia, ooa, grtc-h)", m.trim()))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if methods.is_empty() {
        return Err(Failure("--methods: no method given".into()));
    }
    if args.trials == 0 {
        return Err(Failure("--trials must be at least 1".into()));
    }
    if args.jobs == 0 {
        return Err(Failure("--jobs must be at least 1".into()));
    }
    if !(args.noise.is_finite() && args.noise >= 0.0 && args.noise <= 0.2) {
        return Err(Failure(format!("--noise {} must be 0 to 0.2 m", args.noise)));
    }
    if !(args.path_noise.is_finite() && args.path_noise >= 0.0 && args.path_noise <= 0.05) {
        return Err(Failure(format!("--path-noise {} must be 0 to 0.05 m", args.path_noise)));
    }
    let scenes = args.generated.with(&args.scenes, args.seed, args.shapes).collect(config)?;
    let noise = Noise {
        magnitude: args.noise,
        distribution: match args.noise_distribution {
            DistributionArg::Ring => Distribution::Ring,
            DistributionArg::Disk => Distribution::Disk,
            DistributionArg::Gaussian => Distribution::Gaussian,
        },
        path_sigma: args.path_noise,
    };
    let spec =
        Spec { scenes, methods, trials: args.trials, noise, seed: args.seed, jobs: args.jobs, config: config.clone() };
    let bar = ProgressBar::new((spec.scenes.len() * spec.methods.len()) as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} scene×method, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_message("planning and executing");
    let started = std::time::Instant::now();
    let rows = experiment::run(&spec, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();

    std::fs::create_dir_all(&args.out).map_err(|e| Failure(format!("--out {}: {e}", args.out.display())))?;
    write(&args.out.join("results.csv"), &csv(&rows))?;
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    write(&args.out.join("summary.md"), &summary(&spec, &rows, &command, elapsed))?;
    for (name, svg) in figures(&spec, &rows) {
        write(&args.out.join(name), &svg)?;
    }
    eprintln!(
        "{} rows in {:.0} s; wrote results.csv, summary.md and figures to {}",
        rows.len(),
        elapsed,
        args.out.display()
    );
    print!("{}", method_table(&spec, &rows));
    Ok(())
}

fn write(path: &Path, text: &str) -> Result<(), Failure> {
    std::fs::write(path, text).map_err(|e| Failure(format!("{}: {e}", path.display())))
}

/// One row per scene × method × trial.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "scene,method,trial,plan_seed,trial_seed,planning_time_s,actions,planning_success,execution_success,failure_kind,failure\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{:.6},{},{},{},{},\"{}\"",
            r.scene,
            r.method,
            r.trial,
            r.plan_seed,
            r.trial_seed,
            r.planning_time_s,
            r.actions,
            r.planning_success,
            r.execution_success,
            r.failure_kind,
            r.failure.replace('"', "'")
        );
    }
    out
}

/// Mean and sample standard deviation.
fn mean_sd(v: &[f64]) -> Option<(f64, f64)> {
    if v.is_empty() {
        return None;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = if v.len() > 1 { v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64 } else { 0.0 };
    Some((m, var.sqrt()))
}

/// Per method: (plans made, plans, actions of successful plans, planning times, executions ok, executions).
struct Tally {
    planned: usize,
    plans: usize,
    actions: Vec<f64>,
    times: Vec<f64>,
    executed: usize,
    trials: usize,
}

fn tally<'a>(rows: impl Iterator<Item = &'a Row>) -> Tally {
    let mut t = Tally { planned: 0, plans: 0, actions: Vec::new(), times: Vec::new(), executed: 0, trials: 0 };
    for r in rows {
        // Plan-level facts are the same on every trial row: count them once, at trial 0.
        if r.trial == 0 {
            t.plans += 1;
            t.times.push(r.planning_time_s);
            if r.planning_success {
                t.planned += 1;
                t.actions.push(r.actions as f64);
            }
        }
        t.trials += 1;
        t.executed += r.execution_success as usize;
    }
    t
}

fn pm(v: &[f64], digits: usize) -> String {
    match mean_sd(v) {
        Some((m, s)) => format!("{m:.digits$} ± {s:.digits$}"),
        None => "–".into(),
    }
}

fn method_table(spec: &Spec, rows: &[Row]) -> String {
    let mut out = String::from("| method | planning success | actions (mean ± sd) | planning time s (mean ± sd) | execution success |\n|---|---|---|---|---|\n");
    for m in &spec.methods {
        let t = tally(rows.iter().filter(|r| r.method == m.name()));
        let _ = writeln!(
            out,
            "| {} | {}/{} ({:.0} %) | {} | {} | {}/{} ({:.1} %) |",
            m.name().to_uppercase(),
            t.planned,
            t.plans,
            100.0 * t.planned as f64 / t.plans.max(1) as f64,
            pm(&t.actions, 2),
            pm(&t.times, 3),
            t.executed,
            t.trials,
            100.0 * t.executed as f64 / t.trials.max(1) as f64
        );
    }
    out
}

fn summary(spec: &Spec, rows: &[Row], command: &str, elapsed: f64) -> String {
    let mut out = String::from("# phim bench\n\n");
    let _ = writeln!(out, "`{command}`\n");
    let _ = writeln!(
        out,
        "{} scenes × {} methods × {} trials; noise {} m ({:?}), path noise {} m; seed {}; {} jobs; {:.0} s on {} cores.\n",
        spec.scenes.len(),
        spec.methods.len(),
        spec.trials,
        spec.noise.magnitude,
        spec.noise.distribution,
        spec.noise.path_sigma,
        spec.seed,
        spec.jobs,
        elapsed,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    out += "Execution success counts every trial: a scene a method could not plan counts as failed executions.\n\n## Per method\n\n";
    out += &method_table(spec, rows);
    out += "\n## Per scene\n\nPer method: actions / planning time (s) / execution success.\n\n| scene |";
    for m in &spec.methods {
        let _ = write!(out, " {} |", m.name().to_uppercase());
    }
    out += "\n|---|";
    out += &"---|".repeat(spec.methods.len());
    out += "\n";
    for s in &spec.scenes {
        let _ = write!(out, "| {} |", s.name);
        for m in &spec.methods {
            let t = tally(rows.iter().filter(|r| r.scene == s.name && r.method == m.name()));
            let actions = t.actions.first().map_or("fail".to_string(), |a| format!("{a:.0}"));
            let _ = write!(
                out,
                " {actions} / {:.3} / {}/{} |",
                t.times.first().copied().unwrap_or(0.0),
                t.executed,
                t.trials
            );
        }
        out += "\n";
    }
    let mut reasons: BTreeMap<(String, String), usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| !r.execution_success) {
        *reasons.entry((r.method.clone(), r.failure_kind.clone())).or_default() += 1;
    }
    out += "\n## Why executions failed\n\n| method | reason | trials |\n|---|---|---|\n";
    for ((m, why), n) in reasons {
        let _ = writeln!(out, "| {m} | {why} | {n} |");
    }
    out
}

fn figures(spec: &Spec, rows: &[Row]) -> Vec<(&'static str, String)> {
    let series: Vec<String> = spec.methods.iter().map(|m| m.name().to_uppercase()).collect();
    let mut figs = Vec::new();
    let per_method: Vec<Tally> =
        spec.methods.iter().map(|m| tally(rows.iter().filter(|r| r.method == m.name()))).collect();
    let groups = vec!["planning success".to_string(), "execution success".to_string()];
    let values = vec![
        per_method.iter().map(|t| Some(100.0 * t.planned as f64 / t.plans.max(1) as f64)).collect(),
        per_method.iter().map(|t| Some(100.0 * t.executed as f64 / t.trials.max(1) as f64)).collect(),
    ];
    figs.push(("success.svg", grouped_bars("Success rates per method", "%", &groups, &series, &values, false)));
    // Per scene (readable up to a few dozen scenes), else per method only.
    let scenes: Vec<&Scene> = spec.scenes.iter().collect();
    let (groups, per): (Vec<String>, Vec<Vec<Tally>>) = if scenes.len() <= 40 {
        (
            scenes.iter().map(|s| s.name.clone()).collect(),
            scenes
                .iter()
                .map(|s| {
                    spec.methods
                        .iter()
                        .map(|m| tally(rows.iter().filter(|r| r.scene == s.name && r.method == m.name())))
                        .collect()
                })
                .collect(),
        )
    } else {
        (vec![format!("all {} scenes", scenes.len())], vec![per_method])
    };
    let actions: Vec<Vec<Option<f64>>> =
        per.iter().map(|ts| ts.iter().map(|t| mean_sd(&t.actions).map(|(m, _)| m)).collect()).collect();
    let times: Vec<Vec<Option<f64>>> =
        per.iter().map(|ts| ts.iter().map(|t| mean_sd(&t.times).map(|(m, _)| m)).collect()).collect();
    figs.push((
        "actions.svg",
        grouped_bars("Actions per plan (no bar: no plan)", "actions", &groups, &series, &actions, false),
    ));
    figs.push(("planning_time.svg", grouped_bars("Planning time", "seconds (log)", &groups, &series, &times, true)));
    figs
}
