//! `phim-planner`: the planner process. Subscribes to perception's `TagPoses` and the
//! executor's `ReplanRequest`s, publishes `Plan`s; the logic is [`crate::node`].

use crate::node::PlannerNode;
use planner::baselines::Method;
use shm_types::process::{self, ipc_error};
use shm_types::services::Services;
use shm_types::{Plan, ReplanRequest, TagPoses};
use std::path::PathBuf;

use std::time::{Duration, Instant};
use world::Scene;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Service name prefix (one pipeline per prefix).
    #[arg(long, default_value = "phim")]
    pub prefix: String,
    /// The scene whose shelf, pusher start and object shapes the tags refer to; default:
    /// the original shelf with its cylinders.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,
    /// Planning method: phim, phis, phia, ooa, grtc-h.
    #[arg(long, default_value = "phim")]
    pub method: String,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// A config file (see `phim --config`).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Keep every sweep within this Baxter arm's reach (left or right; the electric
    /// gripper, level at the push height), scanned by IK at start-up, 1 cm inside it.
    #[arg(long, value_name = "ARM", value_parser = ["left", "right"])]
    pub reach: Option<String>,
    /// What the planner pushes with: `arm` (the arm that executes, moved as the executor
    /// moves it) or `stick` (the original's); default: the config's `pusher.model`.
    #[arg(long, value_name = "MODEL", value_parser = ["arm", "stick"])]
    pub pusher: Option<String>,
    /// Stop after this long (s); default: run until signalled.
    #[arg(long)]
    pub max_seconds: Option<f64>,
    /// Stop after publishing this many plans.
    #[arg(long)]
    pub exit_after: Option<usize>,
}

pub use world::config_and_scene;

pub fn run(args: &Args) -> Result<(), String> {
    let (mut config, template) = config_and_scene(args.config.as_deref(), args.scene.as_deref())?;
    eprintln!("phim-planner: {}", world::Config::source_line(args.config.as_deref()));
    let method = Method::parse(&args.method).ok_or_else(|| format!("--method: unknown method `{}`", args.method))?;
    match args.pusher.as_deref() {
        Some("arm") => config.pusher.model = world::config::PusherModel::Arm,
        Some(_) => config.pusher.model = world::config::PusherModel::Stick,
        None => {}
    }
    if let Some(arm) = &args.reach {
        config.planner.reach_x = arm_reach(arm, &template)?;
        let xs = config.planner.reach_x.iter().map(|r| r[1]);
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        eprintln!("phim-planner: sweeps kept within x {lo:.3} to {hi:.3} m across the shelf, 1 cm inside the {arm} arm's reach");
    }
    let mut node_logic = PlannerNode::new(template, config, method, args.seed);
    let services = Services::with_prefix(&args.prefix);
    let node = process::node()?;
    let tag_sub = process::control_subscriber::<TagPoses>(&node, &services.tag_poses)?;
    let replan_sub = process::control_subscriber::<ReplanRequest>(&node, &services.replan_request)?;
    let plan_pub = process::publisher::<Plan>(&node, &services.plan)?;
    let started = Instant::now();
    let mut published = 0;
    // `node.wait` sleeps between polls and is where SIGINT/SIGTERM are noticed.
    while node.wait(Duration::from_millis(5)).is_ok() {
        if args.max_seconds.is_some_and(|m| started.elapsed().as_secs_f64() >= m) {
            break;
        }
        while let Some(sample) = tag_sub.receive().map_err(ipc_error)? {
            if let Err(e) = node_logic.on_tags(&sample) {
                eprintln!("phim-planner: rejected a frame: {e}");
            }
        }
        while let Some(sample) = replan_sub.receive().map_err(ipc_error)? {
            if let Err(e) = node_logic.on_replan(&sample) {
                eprintln!("phim-planner: rejected a replan request: {e}");
            }
        }
        match node_logic.poll() {
            Some(Ok(plan)) => {
                process::send(&plan_pub, *plan)?;
                published += 1;
                eprintln!(
                    "phim-planner: plan {} ({} actions, from frame {})",
                    plan.id, plan.count, plan.perception_seq
                );
                if args.exit_after.is_some_and(|n| published >= n) {
                    // Let a subscriber that polls pick the sample up before the node goes.
                    std::thread::sleep(Duration::from_millis(200));
                    break;
                }
            }
            Some(Err(e)) => eprintln!("phim-planner: cannot plan: {e}"),
            None => {}
        }
    }
    Ok(())
}

/// Margin kept inside the arm's reach (m): straight segments that end on the edge stall.
const REACH_MARGIN: f64 = 0.01;

/// The arm's reach across the shelf, every 2 cm of y, at the push height.
pub fn arm_reach(arm: &str, scene: &Scene) -> Result<Vec<[f64; 2]>, String> {
    use robot::baxter::{self, Side};
    let side = if arm == "left" { Side::Left } else { Side::Right };
    let chain = baxter::arm(side, baxter::ELECTRIC_GRIPPER).map_err(|e| e.to_string())?;
    let [right, left] = scene.shelf.interior_y;
    let n = ((left - right) / 0.02).ceil() as usize;
    let ys: Vec<f64> = (0..=n).map(|k| right + (left - right) * k as f64 / n as f64).collect();
    let z = scene.shelf.table_top_z + scene.pusher.height;
    let reach = baxter::level_reach(&chain, z, &ys, scene.shelf.interior_x[0], scene.shelf.interior_x[1]);
    Ok(reach.into_iter().map(|[y, x]| [y, x - REACH_MARGIN]).collect())
}
