//! `phim bench`: the paper's experiment, rerunnable — every scene × method planned on
//! what perception reports, each plan executed in noisy worlds open loop (the paper's) or
//! closed loop (replanning on what it observes), or both side by side; results.csv,
//! summary.md and the figures written to `--out`.

use crate::scene_cmd::ShapesArg;
use crate::scene_set::RandomArgs;
use crate::svg::chart::grouped_bars;
use crate::Failure;
use clap::{Args, ValueEnum};
use indicatif::{ProgressBar, ProgressStyle};
use planner::baselines::Method;
use planner::closed_loop::{Observation, Replanning};
use planner::execute::{Distribution, Noise, NoiseModel};
use planner::experiment::{self, Mode, Row, Spec};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use world::{Config, Scene};

#[derive(Args)]
#[command(
    after_help = "Examples:\n  phim bench                                   # S1–S5 and M1–M10, all methods, 20 trials\n  \
    phim bench --random 100 --obstacles 7 --seed 1 --out target/bench/random7\n  \
    phim bench --execution both --noise-model tag-offset    # the paper's noise, open and closed loop
  \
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
    /// Where the noise is: the world's objects displaced from the scene the planner is
    /// given (displaced: one plan per scene), or the planner given tag positions offset
    /// from the world as it is (tag-offset, the paper's case: one plan per trial).
    #[arg(long, value_enum, default_value_t = NoiseModelArg::Displaced)]
    pub noise_model: NoiseModelArg,
    /// How each plan is executed: the whole plan as planned (open-loop, the paper's),
    /// observing before the first push and after every push and replanning on drift or a
    /// blocked path (closed-loop), or both, side by side in the results.
    #[arg(long, value_enum, default_value_t = ExecutionArg::OpenLoop)]
    pub execution: ExecutionArg,
    /// Closed loop: an object this far from where the plan expected it is drift (m).
    /// Default: 2 cm (the executor's), and 2 cm beyond --noise where observations carry
    /// the noise: a can pushed exactly as planned is then still seen --noise from where
    /// the plan put it, and a threshold below that replans after every push.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub drift_threshold: Option<f64>,
    /// Closed loop: replan on any object's drift, not only on that of the objects the rest
    /// of the plan depends on (the target, those in Π, those the remaining pushes come
    /// near), as the executor's `--drift-anywhere`.
    #[arg(long)]
    pub drift_anywhere: bool,
    /// Closed loop: believe perception where a push the plan expected to move an object
    /// left it seen unmoved (replan on the same positions) rather than moving the belief
    /// of that object to the nearest place the push would have missed.
    #[arg(long)]
    pub keep_misses: bool,
    /// Closed loop: what perception gets wrong after the first plan — each object stays
    /// off by its trial's offset, turning with it (offset: a tag stuck off-centre), the
    /// error drawn afresh from the noise at every observation (fresh), or nothing (exact).
    /// Default: as the noise model says where the error is — exact with the world
    /// displaced (perception sees the world as it is), offset with the tags offset.
    #[arg(long, value_enum, value_name = "OBSERVATION")]
    pub observation: Option<ObservationArg>,
    /// Closed loop: plans made after the first one, at most.
    #[arg(long, default_value_t = 8, value_name = "N")]
    pub max_replans: usize,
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
pub enum NoiseModelArg {
    Displaced,
    TagOffset,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ObservationArg {
    Offset,
    Fresh,
    Exact,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
pub enum ExecutionArg {
    OpenLoop,
    ClosedLoop,
    Both,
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
    let observation = match (args.observation, args.noise_model) {
        (Some(ObservationArg::Offset), _) | (None, NoiseModelArg::TagOffset) => Observation::Offset,
        (Some(ObservationArg::Fresh), _) => Observation::Fresh,
        (Some(ObservationArg::Exact), _) | (None, NoiseModelArg::Displaced) => Observation::Exact,
    };
    // With an error that stays, a can pushed exactly as planned is still seen that far off.
    let carries_noise = observation != Observation::Exact;
    let drift_threshold = args.drift_threshold.unwrap_or(if carries_noise { args.noise + 0.02 } else { 0.02 });
    if !(drift_threshold.is_finite() && drift_threshold > 0.0) {
        return Err(Failure(format!("--drift-threshold {drift_threshold} must be a positive distance (m)")));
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
        model: match args.noise_model {
            NoiseModelArg::Displaced => NoiseModel::Displaced,
            NoiseModelArg::TagOffset => NoiseModel::TagOffset,
        },
    };
    let modes = match args.execution {
        ExecutionArg::OpenLoop => vec![Mode::OpenLoop],
        ExecutionArg::ClosedLoop => vec![Mode::ClosedLoop],
        ExecutionArg::Both => vec![Mode::OpenLoop, Mode::ClosedLoop],
    };
    let spec = Spec {
        scenes,
        methods,
        trials: args.trials,
        noise,
        modes,
        replanning: Replanning {
            drift_threshold,
            max_replans: args.max_replans,
            drift_anywhere: args.drift_anywhere,
            explain_misses: !args.keep_misses,
        },
        observation,
        seed: args.seed,
        jobs: args.jobs,
        config: config.clone(),
    };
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
    crate::scene_set::write_generated(&spec.scenes, args.generated.random.unwrap_or(0), &args.out)?;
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
        "scene,method,trial,plan_seed,trial_seed,planning_time_s,actions,planning_success,execution_success,failure_kind,failure,execution,replans,pushes\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{:.6},{},{},{},{},\"{}\",{},{},{}",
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
            r.failure.replace('"', "'"),
            r.execution,
            r.replans,
            r.pushes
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

/// One execution mode's trials.
#[derive(Default)]
struct Runs {
    succeeded: usize,
    trials: usize,
    replans: usize,
}

impl Runs {
    fn percent(&self) -> f64 {
        100.0 * self.succeeded as f64 / self.trials.max(1) as f64
    }
}

/// A set of rows counted: plans made and planned, the actions of the plans that succeeded
/// and the planning times, then per execution mode of the spec its trials.
struct Tally {
    planned: usize,
    plans: usize,
    actions: Vec<f64>,
    times: Vec<f64>,
    runs: Vec<Runs>,
}

fn tally<'a>(spec: &Spec, rows: impl Iterator<Item = &'a Row>) -> Tally {
    let mut t = Tally {
        planned: 0,
        plans: 0,
        actions: Vec::new(),
        times: Vec::new(),
        runs: spec.modes.iter().map(|_| Runs::default()).collect(),
    };
    let per_trial = spec.noise.model == NoiseModel::TagOffset;
    for r in rows {
        let Some(mode) = spec.modes.iter().position(|m| m.name() == r.execution) else { continue };
        // A plan's facts repeat on every row executing it: count them once, on the first
        // mode's rows, at trial 0 unless every trial planned on its own.
        if mode == 0 && (per_trial || r.trial == 0) {
            t.plans += 1;
            t.times.push(r.planning_time_s);
            if r.planning_success {
                t.planned += 1;
                t.actions.push(r.actions as f64);
            }
        }
        let runs = &mut t.runs[mode];
        runs.trials += 1;
        runs.succeeded += r.execution_success as usize;
        runs.replans += r.replans;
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
    let mut out = String::from("| method | planning success | actions (mean ± sd) | planning time s (mean ± sd) |");
    for m in &spec.modes {
        let _ = write!(out, " execution success, {} |", m.name().replace('-', " "));
        if *m == Mode::ClosedLoop {
            out += " replans / trial |";
        }
    }
    out += "\n|---|---|---|---|";
    for m in &spec.modes {
        out += if *m == Mode::ClosedLoop { "---|---|" } else { "---|" };
    }
    out += "\n";
    for m in &spec.methods {
        let t = tally(spec, rows.iter().filter(|r| r.method == m.name()));
        let _ = write!(
            out,
            "| {} | {}/{} ({:.0} %) | {} | {} |",
            m.name().to_uppercase(),
            t.planned,
            t.plans,
            100.0 * t.planned as f64 / t.plans.max(1) as f64,
            pm(&t.actions, 2),
            pm(&t.times, 3),
        );
        for (mode, runs) in spec.modes.iter().zip(&t.runs) {
            let _ = write!(out, " {}/{} ({:.1} %) |", runs.succeeded, runs.trials, runs.percent());
            if *mode == Mode::ClosedLoop {
                let _ = write!(out, " {:.2} |", runs.replans as f64 / runs.trials.max(1) as f64);
            }
        }
        out += "\n";
    }
    out
}

fn summary(spec: &Spec, rows: &[Row], command: &str, elapsed: f64) -> String {
    let mut out = String::from("# phim bench\n\n");
    let _ = writeln!(out, "`{command}`\n");
    let _ = writeln!(
        out,
        "{} scenes × {} methods × {} trials, executed {}; noise {} m ({:?}, {}), path noise {} m; seed {}; {} jobs; {:.0} s on {} cores.\n",
        spec.scenes.len(),
        spec.methods.len(),
        spec.trials,
        spec.modes.iter().map(|m| m.name()).collect::<Vec<_>>().join(" and "),
        spec.noise.magnitude,
        spec.noise.distribution,
        match spec.noise.model {
            NoiseModel::Displaced => "the world displaced",
            NoiseModel::TagOffset => "the tags offset",
        },
        spec.noise.path_sigma,
        spec.seed,
        spec.jobs,
        elapsed,
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    if spec.modes.contains(&Mode::ClosedLoop) {
        let _ = writeln!(
            out,
            "Closed loop: replans when {} lies more than {} m from where the plan expected it, or Π is still blocked once a plan is done; at most {} replans; observations {:?}; {}.\n",
            if spec.replanning.drift_anywhere { "an object" } else { "an object the rest of the plan depends on" },
            spec.replanning.drift_threshold,
            spec.replanning.max_replans,
            spec.observation,
            if spec.replanning.explain_misses {
                "an object a push missed is believed where the push would have missed it"
            } else {
                "an object a push missed is believed where perception reports it"
            }
        );
    }
    out += "Execution success counts every trial: a scene a method could not plan counts as failed executions.\n\n## Per method\n\n";
    out += &method_table(spec, rows);
    let modes = spec.modes.iter().map(|m| m.name().replace('-', " ")).collect::<Vec<_>>().join(" / ");
    let _ = write!(
        out,
        "\n## Per scene\n\nPer method: actions / planning time (s) / execution success ({modes}); means over the trials' plans where each trial planned.\n\n| scene |"
    );
    for m in &spec.methods {
        let _ = write!(out, " {} |", m.name().to_uppercase());
    }
    out += "\n|---|";
    out += &"---|".repeat(spec.methods.len());
    out += "\n";
    for s in &spec.scenes {
        let _ = write!(out, "| {} |", s.name);
        for m in &spec.methods {
            let t = tally(spec, rows.iter().filter(|r| r.scene == s.name && r.method == m.name()));
            let actions = mean_sd(&t.actions).map_or("fail".to_string(), |(a, _)| format!("{a:.3}"));
            let actions = actions.trim_end_matches('0').trim_end_matches('.');
            let time = mean_sd(&t.times).map_or(0.0, |(m, _)| m);
            let runs: Vec<String> = t.runs.iter().map(|r| format!("{}/{}", r.succeeded, r.trials)).collect();
            let _ = write!(out, " {actions} / {time:.3} / {} |", runs.join(" / "));
        }
        out += "\n";
    }
    let mut reasons: BTreeMap<(String, String, String), usize> = BTreeMap::new();
    for r in rows.iter().filter(|r| !r.execution_success) {
        *reasons.entry((r.method.clone(), r.execution.clone(), r.failure_kind.clone())).or_default() += 1;
    }
    out += "\n## Why executions failed\n\n| method | execution | reason | trials |\n|---|---|---|---|\n";
    for ((m, execution, why), n) in reasons {
        let _ = writeln!(out, "| {m} | {execution} | {why} | {n} |");
    }
    out
}

fn figures(spec: &Spec, rows: &[Row]) -> Vec<(&'static str, String)> {
    let series: Vec<String> = spec.methods.iter().map(|m| m.name().to_uppercase()).collect();
    let mut figs = Vec::new();
    let per_method: Vec<Tally> =
        spec.methods.iter().map(|m| tally(spec, rows.iter().filter(|r| r.method == m.name()))).collect();
    let mut groups = vec!["planning success".to_string()];
    let mut values = vec![per_method.iter().map(|t| Some(100.0 * t.planned as f64 / t.plans.max(1) as f64)).collect()];
    for (k, mode) in spec.modes.iter().enumerate() {
        groups.push(format!("execution success, {}", mode.name().replace('-', " ")));
        values.push(per_method.iter().map(|t| Some(t.runs[k].percent())).collect());
    }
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
                        .map(|m| tally(spec, rows.iter().filter(|r| r.scene == s.name && r.method == m.name())))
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
