//! `phim-planner`: the planner process. Subscribes to perception's `TagPoses` and the
//! executor's `ReplanRequest`s, publishes `Plan`s; the logic is `planner::node`.

use clap::Parser;
use iceoryx2::prelude::*;
use planner::baselines::Method;
use planner::node::PlannerNode;
use shm_types::services::Services;
use shm_types::{Plan, ReplanRequest, TagPoses};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};
use world::scene::{self, LoadOptions};
use world::{Config, Scene};

#[derive(Parser)]
#[command(name = "phim-planner", about = "The planner process: TagPoses in, Plans out, over iceoryx2.")]
struct Args {
    /// Service name prefix (one pipeline per prefix).
    #[arg(long, default_value = "phim")]
    prefix: String,
    /// The scene whose shelf, pusher start and object shapes the tags refer to; default:
    /// the original shelf with its cylinders.
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Planning method: phim, phis, phia, ooa, grtc-h.
    #[arg(long, default_value = "phim")]
    method: String,
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// A config file (see `phim --config`).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Stop after this long (s); default: run until signalled.
    #[arg(long)]
    max_seconds: Option<f64>,
    /// Stop after publishing this many plans.
    #[arg(long)]
    exit_after: Option<usize>,
}

fn run(args: &Args) -> Result<(), String> {
    let config = match &args.config {
        Some(p) => Config::load(p).map_err(|e| e.to_string())?,
        None => Config::default(),
    };
    let method = Method::parse(&args.method).ok_or_else(|| format!("--method: unknown method `{}`", args.method))?;
    let template = match &args.scene {
        Some(p) => scene::load(p, &config, LoadOptions::default()).map_err(|e| e.to_string())?.scene,
        None => Scene::with_cylinders(&config, "shelf", [1.1, -0.27], &[]),
    };
    let mut node_logic = PlannerNode::new(template, config, method, args.seed);
    let services = Services::with_prefix(&args.prefix);
    let err = |e: &dyn std::fmt::Debug| format!("iceoryx2: {e:?}");
    let node = NodeBuilder::new().create::<ipc::Service>().map_err(|e| err(&e))?;
    let name = |s: &str| -> Result<ServiceName, String> { s.try_into().map_err(|e| err(&e)) };
    let tags = node
        .service_builder(&name(&services.tag_poses)?)
        .publish_subscribe::<TagPoses>()
        .subscriber_max_buffer_size(16)
        .open_or_create()
        .map_err(|e| err(&e))?;
    let replans = node
        .service_builder(&name(&services.replan_request)?)
        .publish_subscribe::<ReplanRequest>()
        .open_or_create()
        .map_err(|e| err(&e))?;
    let plans = node
        .service_builder(&name(&services.plan)?)
        .publish_subscribe::<Plan>()
        .open_or_create()
        .map_err(|e| err(&e))?;
    let tag_sub = tags.subscriber_builder().buffer_size(16).create().map_err(|e| err(&e))?;
    let replan_sub = replans.subscriber_builder().create().map_err(|e| err(&e))?;
    let plan_pub = plans.publisher_builder().create().map_err(|e| err(&e))?;
    let started = Instant::now();
    let mut published = 0;
    // `node.wait` sleeps between polls and is where SIGINT/SIGTERM are noticed.
    while node.wait(Duration::from_millis(5)).is_ok() {
        if args.max_seconds.is_some_and(|m| started.elapsed().as_secs_f64() >= m) {
            break;
        }
        while let Some(sample) = tag_sub.receive().map_err(|e| err(&e))? {
            if let Err(e) = node_logic.on_tags(&sample) {
                eprintln!("phim-planner: rejected a frame: {e}");
            }
        }
        while let Some(sample) = replan_sub.receive().map_err(|e| err(&e))? {
            if let Err(e) = node_logic.on_replan(&sample) {
                eprintln!("phim-planner: rejected a replan request: {e}");
            }
        }
        match node_logic.poll() {
            Some(Ok(plan)) => {
                let sample = plan_pub.loan_uninit().map_err(|e| err(&e))?;
                sample.write_payload(*plan).send().map_err(|e| err(&e))?;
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

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("phim-planner: error: {e}");
            ExitCode::from(2)
        }
    }
}
