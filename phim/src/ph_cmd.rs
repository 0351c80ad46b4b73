//! `phim ph`: the persistence of a scene's obstacles, the persistent radii and the clusters.

use crate::scene_cmd::ShapesArg;
use crate::Failure;
use clap::Args;
use planner::actions;
use planner::persistence::{gripper_radii, persistent_radii, Persistence};
use serde::Serialize;
use std::path::PathBuf;
use world::{scene, Config};

#[derive(Args)]
#[command(after_help = "Example:\n  phim ph scenes/paper/S2.txt --all --nu 0.015 --svg s2_diagram.svg")]
pub struct PhArgs {
    /// The scene file (.toml, or the original format).
    pub file: PathBuf,
    /// Use every obstacle, not only those in the path region Π.
    #[arg(long)]
    pub all: bool,
    /// ν (m): a death radius persists when the next death comes more than ν later.
    #[arg(long, value_name = "X")]
    pub nu: Option<f64>,
    /// h (m): keep the persistent radii greater than h (the gripper fits between).
    #[arg(long, value_name = "X")]
    pub h: Option<f64>,
    /// Shapes of an original-format scene's obstacles.
    #[arg(long, value_enum, default_value_t = ShapesArg::Cylinders)]
    pub shapes: ShapesArg,
    /// Print JSON: pairs, radii_nu, radii, clusters.
    #[arg(long)]
    pub json: bool,
    /// Draw the persistence diagram and barcode, the radii marked, into this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

#[derive(Serialize)]
struct Clusters {
    radius: f64,
    /// Obstacle ids per cluster.
    clusters: Vec<Vec<u32>>,
}

#[derive(Serialize)]
struct Report {
    scene: String,
    /// Ids of the obstacles whose centres were used.
    obstacles: Vec<u32>,
    /// (birth, death); the component that never dies has death null.
    pairs: Vec<(f64, Option<f64>)>,
    radii_nu: Vec<f64>,
    radii: Vec<f64>,
    clusters: Vec<Clusters>,
}

pub fn run(args: &PhArgs, config: &Config) -> Result<(), Failure> {
    let mut config = config.clone();
    if let Some(nu) = args.nu {
        config.planner.persistence_nu = nu;
    }
    if let Some(h) = args.h {
        config.planner.gripper_width_h = h;
    }
    config.validate().map_err(|m| Failure(format!("--nu/--h: {m}")))?;
    let scene = scene::load(&args.file, &config, args.shapes.load_options())?.scene;
    let (ids, points): (Vec<u32>, Vec<_>) = if args.all {
        scene.obstacles.iter().map(|o| (o.id, o.position)).unzip()
    } else {
        let view = actions::view(&scene, &actions::scene_poses(&scene), scene.pusher.tip, &config);
        view.in_region.iter().map(|&i| scene.obstacles[i].id).zip(view.points.iter().copied()).unzip()
    };
    let p = Persistence::of(&points);
    let deaths = p.deaths();
    let radii_nu = persistent_radii(&deaths, config.planner.persistence_nu);
    let radii = if points.is_empty() {
        Vec::new()
    } else {
        gripper_radii(&radii_nu, config.planner.gripper_width_h, config.planner.path_width)
    };
    let clusters = radii_nu
        .iter()
        .map(|&r| Clusters {
            radius: r,
            clusters: planner::cluster::clusters(&p, r).iter().map(|c| c.iter().map(|&i| ids[i]).collect()).collect(),
        })
        .collect();
    let report = Report { scene: scene.name.clone(), obstacles: ids, pairs: p.pairs(), radii_nu, radii, clusters };
    if let Some(path) = &args.svg {
        let n = report.obstacles.len();
        let title = if args.all {
            format!("{}: H0 persistence of all {n} obstacles", scene.name)
        } else {
            format!("{}: H0 persistence of the {n} obstacles in Π", scene.name)
        };
        crate::write_file(path, &crate::svg::diagram::render(&deaths, &report.radii_nu, &report.radii, &title))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("{}: {} obstacles {:?}", report.scene, report.obstacles.len(), report.obstacles);
    println!(
        "pairs (birth, death): {}",
        report
            .pairs
            .iter()
            .map(|(b, d)| format!("({b}, {})", d.map_or("inf".into(), |d| format!("{d:.4}"))))
            .collect::<Vec<_>>()
            .join(" ")
    );
    println!(
        "R_nu (nu = {}): {:?}",
        config.planner.persistence_nu,
        report.radii_nu.iter().map(|r| format!("{r:.4}")).collect::<Vec<_>>()
    );
    println!(
        "R_nu,h (h = {}): {:?}",
        config.planner.gripper_width_h,
        report.radii.iter().map(|r| format!("{r:.4}")).collect::<Vec<_>>()
    );
    for c in &report.clusters {
        println!("  clusters at {:.4}: {:?}", c.radius, c.clusters);
    }
    Ok(())
}
