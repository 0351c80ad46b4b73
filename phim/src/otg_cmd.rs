//! `phim otg`: the jerk-limited, time-optimal trajectory between two states (crate `otg`).

use crate::Failure;
use clap::{Args, ValueEnum};
use otg::{Limits, Passage, Problem, State, Synchronization, Trajectory};
use std::path::PathBuf;
use world::Config;

#[derive(Clone, Copy, ValueEnum)]
pub enum Sync {
    /// All degrees of freedom arrive together.
    Time,
    /// As time, and straight lines in joint space stay straight where the problem allows.
    Phase,
    /// Each runs its own fastest profile.
    None,
}

#[derive(Args)]
#[command(after_help = "States are `p,v,a` per degree of freedom, separated by `;` (v and a may be left \
    out: zero). Limits are `v,a,j` per degree of freedom, or one triple for all; asymmetric limits \
    as `v_max,a_max,j,v_min,a_min`. With --baxter SIDE the limits are Baxter's for the 7 joints: \
    velocity from the URDF, acceleration and jerk from the config's [executor] section.\n\n\
    With --via (repeated: one per waypoint, positions only, \"p;p;...\") the trajectory passes \
    every waypoint in order without stopping where the path goes on, and the rest-to-rest chain \
    through the same waypoints is printed beside it.\n\n\
    The first line printed is `duration: SECONDS`.\n\n\
    Examples:\n  phim otg --from \"0;0\" --to \"1;-0.5,0.2\" --limits \"1,2,10\"\n  \
    phim otg --from \"0,0.5,0\" --to \"1\" --limits \"1,2,10\" --csv --dt 0.01\n  \
    phim otg --baxter right --from \"0;0;0;0;0;0;0\" --to \"0.5;-0.3;0;0.7;0;0.4;0\" --svg otg.svg\n  \
    phim otg --from \"0;0\" --via \"0.5;0.25\" --via \"1;0.5\" --to \"1.5;0.75\" --limits \"1,2,10\" --svg via.svg")]
pub struct OtgArgs {
    /// Current state of each degree of freedom: "p,v,a;p,v,a;...".
    #[arg(long, value_name = "STATES", allow_hyphen_values = true)]
    pub from: String,
    /// Target state of each degree of freedom, same form.
    #[arg(long, value_name = "STATES", allow_hyphen_values = true)]
    pub to: String,
    /// A waypoint to pass on the way, positions "p;p;..." (repeat for more, in order).
    #[arg(long, value_name = "POSITIONS", allow_hyphen_values = true)]
    pub via: Vec<String>,
    /// Limits "v,a,j;v,a,j;..." (one triple: the same for all).
    #[arg(long, value_name = "LIMITS", required_unless_present = "baxter")]
    pub limits: Option<String>,
    /// Use Baxter's joint limits for this arm (left or right) instead of --limits.
    #[arg(long, value_name = "SIDE", conflicts_with = "limits")]
    pub baxter: Option<String>,
    /// Sampling period of --csv and --svg (s).
    #[arg(long, default_value_t = 0.001, value_name = "S")]
    pub dt: f64,
    /// Print the sampled trajectory as CSV after the duration: t, then p,v,a per DoF.
    #[arg(long)]
    pub csv: bool,
    /// How the degrees of freedom are synchronised.
    #[arg(long, value_enum, default_value = "time")]
    pub sync: Sync,
    /// Draw position, velocity and acceleration over time to this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

fn numbers(text: &str, what: &str, dof: usize) -> Result<Vec<f64>, Failure> {
    text.split(',')
        .map(|t| {
            let t = t.trim();
            t.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| Failure(format!("{what}: degree of freedom {dof}: {t:?} is not a finite number")))
        })
        .collect()
}

fn states(text: &str, what: &str) -> Result<Vec<State>, Failure> {
    text.split(';')
        .enumerate()
        .map(|(dof, part)| {
            let x = numbers(part, what, dof)?;
            match x.as_slice() {
                [p] => Ok(State::new(*p, 0.0, 0.0)),
                [p, v] => Ok(State::new(*p, *v, 0.0)),
                [p, v, a] => Ok(State::new(*p, *v, *a)),
                _ => Err(Failure(format!("{what}: degree of freedom {dof}: {part:?} is not p,v,a"))),
            }
        })
        .collect()
}

fn limits(text: &str, n: usize) -> Result<Vec<Limits>, Failure> {
    let parts: Vec<&str> = text.split(';').collect();
    if parts.len() != 1 && parts.len() != n {
        return Err(Failure(format!("--limits: {} sets for {n} degrees of freedom (give 1 or {n})", parts.len())));
    }
    let mut out = Vec::with_capacity(n);
    for dof in 0..n {
        let part = parts[if parts.len() == 1 { 0 } else { dof }];
        let x = numbers(part, "--limits", dof)?;
        let lim = match x.as_slice() {
            [v, a, j] => Limits::symmetric(*v, *a, *j),
            [v, a, j, v_min, a_min] => Limits { v_max: *v, a_max: *a, j_max: *j, v_min: *v_min, a_min: *a_min },
            _ => return Err(Failure(format!("--limits: degree of freedom {dof}: {part:?} is not v,a,j"))),
        };
        out.push(lim);
    }
    Ok(out)
}

fn baxter_limits(side: &str, config: &Config) -> Result<Vec<Limits>, Failure> {
    let side = match side {
        "left" => robot::baxter::Side::Left,
        "right" => robot::baxter::Side::Right,
        other => return Err(Failure(format!("--baxter: {other:?} is not left or right"))),
    };
    let chain = robot::baxter::arm(side, robot::baxter::ELECTRIC_GRIPPER)?;
    let urdf: [f64; 7] = std::array::from_fn(|k| chain.joints[k].velocity);
    Ok(config.executor.joint_limits(&urdf).iter().map(|[v, a, j]| Limits::symmetric(*v, *a, *j)).collect())
}

pub fn run(args: &OtgArgs, config: &Config) -> Result<(), Failure> {
    let from = states(&args.from, "--from")?;
    let to = states(&args.to, "--to")?;
    if from.len() != to.len() {
        return Err(Failure(format!("--from has {} degrees of freedom, --to {}", from.len(), to.len())));
    }
    let lims = match (&args.limits, &args.baxter) {
        (_, Some(side)) => {
            if from.len() != 7 {
                return Err(Failure(format!("--baxter needs 7 joints; --from has {}", from.len())));
            }
            baxter_limits(side, config)?
        }
        (Some(text), None) => limits(text, from.len())?,
        (None, None) => return Err(Failure("give --limits or --baxter".into())),
    };
    if !(args.dt.is_finite() && args.dt > 0.0) {
        return Err(Failure(format!("--dt {} must be a positive number of seconds", args.dt)));
    }
    let mut via = Vec::with_capacity(args.via.len());
    for (i, text) in args.via.iter().enumerate() {
        let what = format!("--via {}", i + 1);
        let positions: Vec<f64> = text
            .split(';')
            .enumerate()
            .map(|(dof, part)| numbers(part, &what, dof).map(|x| x[0]))
            .collect::<Result<_, _>>()?;
        if positions.len() != from.len() || text.split(';').any(|part| part.contains(',')) {
            return Err(Failure(format!(
                "{what}: {text:?} is not {} positions separated by `;` (a waypoint has no velocity)",
                from.len()
            )));
        }
        via.push(positions);
    }
    if !via.is_empty() && !matches!(args.sync, Sync::Time) {
        return Err(Failure("--via passes the waypoints time-synchronised: leave --sync at time".into()));
    }
    let sync = match args.sync {
        Sync::Time => Synchronization::Time,
        Sync::Phase => Synchronization::Phase,
        Sync::None => Synchronization::None,
    };
    macro_rules! dispatch {
        ($($n:literal)*) => {
            match from.len() {
                $($n => solve::<$n>(args, &from, &to, &via, &lims, sync),)*
                n => Err(Failure(format!("{n} degrees of freedom; 1 to 8 are supported"))),
            }
        };
    }
    dispatch!(1 2 3 4 5 6 7 8)
}

/// What `--csv` and `--svg` sample: one trajectory, or one through waypoints.
enum Motion<const N: usize> {
    Direct(Trajectory<N>),
    Through(Passage<N>),
}

impl<const N: usize> Motion<N> {
    fn duration(&self) -> f64 {
        match self {
            Motion::Direct(t) => t.duration,
            Motion::Through(p) => p.duration,
        }
    }

    fn waypoint_times(&self) -> Vec<f64> {
        match self {
            Motion::Direct(_) => Vec::new(),
            Motion::Through(p) => (0..p.pieces.len() - 1).filter_map(|i| p.waypoint_time(i)).collect(),
        }
    }

    fn at_time(&self, t: f64) -> [State; N] {
        match self {
            Motion::Direct(trajectory) => trajectory.at_time(t),
            Motion::Through(passage) => passage.at_time(t),
        }
    }
}

fn solve<const N: usize>(
    args: &OtgArgs,
    from: &[State],
    to: &[State],
    via: &[Vec<f64>],
    lims: &[Limits],
    sync: Synchronization,
) -> Result<(), Failure> {
    let current: [State; N] = std::array::from_fn(|k| from[k]);
    let target: [State; N] = std::array::from_fn(|k| to[k]);
    let limits: [Limits; N] = std::array::from_fn(|k| lims[k]);
    let motion = if via.is_empty() {
        let mut problem = Problem::<N>::new(current, target, limits);
        problem.synchronization = sync;
        let trajectory = Trajectory::calculate(&problem)?;
        println!("duration: {}", trajectory.duration);
        if !args.csv {
            for k in 0..N {
                let (lo, hi) = trajectory.profiles[k].position_extremes();
                println!("dof {k}: {:.6} → {:.6}, position range [{lo:.6}, {hi:.6}]", from[k].p, to[k].p);
            }
        }
        Motion::Direct(trajectory)
    } else {
        let waypoints: Vec<[f64; N]> = via.iter().map(|w| std::array::from_fn(|k| w[k])).collect();
        let passage = Passage::calculate(current, &waypoints, target, limits)?;
        let chain = Passage::rest_to_rest(current, &waypoints, target, limits)?;
        println!("duration: {}", passage.duration);
        if !args.csv {
            println!(
                "rest to rest through the same waypoints: {} s (this passage takes {:.1} % of it)",
                chain.duration,
                100.0 * passage.duration / chain.duration
            );
            for i in 0..waypoints.len() {
                let t = passage.waypoint_time(i).unwrap_or(passage.duration);
                let velocity: Vec<String> = passage.at_time(t).iter().map(|s| format!("{:.4}", s.v)).collect();
                println!("waypoint {}: at {t:.4} s, velocity {}", i + 1, velocity.join(", "));
            }
        }
        Motion::Through(passage)
    };
    if !args.csv && args.svg.is_none() {
        return Ok(());
    }
    let samples = (motion.duration() / args.dt).ceil() as usize;
    if samples > 10_000_000 {
        return Err(Failure(format!("{samples} samples at --dt {}: use a larger --dt", args.dt)));
    }
    // Sampled once, for the CSV and the picture alike.
    let times: Vec<f64> = (0..=samples).map(|i| (i as f64 * args.dt).min(motion.duration())).collect();
    let states: Vec<[State; N]> = times.iter().map(|&t| motion.at_time(t)).collect();
    if args.csv {
        let header: Vec<String> = (0..N).map(|k| format!("p{k},v{k},a{k}")).collect();
        println!("t,{}", header.join(","));
        for (t, s) in times.iter().zip(&states) {
            let row: Vec<String> = s.iter().map(|s| format!("{},{},{}", s.p, s.v, s.a)).collect();
            println!("{t},{}", row.join(","));
        }
    }
    if let Some(path) = &args.svg {
        let series: Vec<[Vec<f64>; 3]> =
            (0..N).map(|k| [0, 1, 2].map(|q| states.iter().map(|s| [s[k].p, s[k].v, s[k].a][q]).collect())).collect();
        let svg = crate::svg::lines::kinematics(&times, &series, lims, motion.duration(), &motion.waypoint_times());
        crate::write_file(path, &svg)?;
    }
    Ok(())
}
