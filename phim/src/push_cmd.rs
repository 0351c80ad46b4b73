//! `phim push`: one push in physics from a scene's start.

use crate::scene_cmd::ShapesArg;
use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use world::footprint::Vec2;
use world::{scene, Config, ShelfWorld};

#[derive(Args)]
#[command(after_help = "Example (the first sweep of the original PHIM plan for S2):\n  \
    phim push scenes/paper/S2.txt --waypoints \"0.72,-0.3825;0.9605,-0.3825;0.9605,-0.1944\"")]
pub struct PushArgs {
    /// The scene file (.toml, or the original format).
    pub file: PathBuf,
    /// Waypoints of the pusher's tip in the base frame, "x,y;x,y;...": the tip moves from
    /// the scene's start through each in a straight line.
    #[arg(long, value_name = "X,Y;X,Y;...")]
    pub waypoints: String,
    /// Speed of the tip (m/s); default: the config's pusher speed.
    #[arg(long, value_name = "M_PER_S")]
    pub speed: Option<f64>,
    /// Shapes of an original-format scene's obstacles.
    #[arg(long, value_enum, default_value_t = ShapesArg::Cylinders)]
    pub shapes: ShapesArg,
    /// Draw the scene before and after the push, with the tip's path, into this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Print the outcome as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &PushArgs, config: &Config) -> Result<(), Failure> {
    // The command pushes the stick, from where the scene says it starts: the scene is
    // checked for it (a can under its start is refused), whatever the config's pusher.
    let mut stick = config.clone();
    stick.pusher.model = world::config::PusherModel::Stick;
    let config = &stick;
    let scene = scene::load(&args.file, config, args.shapes.load_options())?.scene;
    let waypoints = parse_waypoints(&args.waypoints)?;
    let speed = args.speed.unwrap_or(config.pusher.speed);
    let mut world = ShelfWorld::new(&scene, config)?;
    let outcome = world.push(&waypoints, speed)?;
    if let Some(path) = &args.svg {
        crate::write_file(path, &crate::svg::push_picture(&scene, &config.pusher, &waypoints, Some(&outcome.objects)))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&outcome)?);
        return Ok(());
    }
    print_outcome(&scene, &outcome);
    Ok(())
}

/// The outcome as a table: feasibility, then each object's end pose and displacement.
pub fn print_outcome(scene: &world::Scene, outcome: &world::PushOutcome) {
    match &outcome.infeasibility {
        None => println!("feasible"),
        Some(reason) => println!("infeasible: {reason}"),
    }
    println!("{} steps, {:.2} s simulated", outcome.steps, outcome.simulated_seconds);
    println!("  id  x        y        moved (mm)  tilt (deg)");
    for (pose, start) in outcome.objects.iter().zip(scene.objects()) {
        let moved =
            ((pose.position[0] - start.position[0]).powi(2) + (pose.position[1] - start.position[1]).powi(2)).sqrt();
        println!(
            "  {:<3} {:>8.4} {:>8.4} {:>10.1} {:>10.1}",
            pose.id,
            pose.position[0],
            pose.position[1],
            moved * 1e3,
            pose.tilt_deg
        );
    }
}

/// Parses "x,y;x,y;..." into points, naming the bad item.
pub fn parse_waypoints(text: &str) -> Result<Vec<Vec2>, Failure> {
    let mut points = Vec::new();
    for (i, item) in text.split(';').map(str::trim).enumerate() {
        if item.is_empty() {
            continue;
        }
        let numbers: Vec<&str> = item.split(',').map(str::trim).collect();
        let bad = |why: &str| Failure(format!("--waypoints: point {} `{item}`: {why}", i + 1));
        let [x, y] = numbers[..] else { return Err(bad("expected `x,y`")) };
        let parse = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
        match (parse(x), parse(y)) {
            (Some(x), Some(y)) => points.push([x, y]),
            _ => return Err(bad("coordinates must be finite numbers")),
        }
    }
    if points.is_empty() {
        return Err(Failure("--waypoints: no points given".into()));
    }
    Ok(points)
}
