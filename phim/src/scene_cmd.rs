//! `phim scene`: load, check and summarise a scene, or generate one.

use crate::Failure;
use clap::{Args, ValueEnum};
use std::path::PathBuf;
use world::scene::{self, GeneratorOptions, LoadOptions, OriginalShapes, Scene, Shape, ShapeMix};
use world::Config;

#[derive(Args)]
#[command(
    after_help = "Examples:\n  phim scene scenes/paper/S2.txt\n  phim scene scenes/paper/M4.txt --shapes ycb --json\n  \
    phim scene --random --obstacles 14 --seed 7 --out dense.toml"
)]
pub struct SceneArgs {
    /// The scene file: .toml (native) or the original config.txt format (any other name).
    #[arg(required_unless_present = "random", conflicts_with = "random")]
    pub file: Option<PathBuf>,
    /// Shapes of an original-format scene's obstacles: the S scenes' cylinders, or the
    /// M scenes' mixed YCB-like shapes by line order.
    #[arg(long, value_enum, default_value_t = ShapesArg::Cylinders)]
    pub shapes: ShapesArg,
    /// Print the complete, normalised scene as JSON instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Generate a random scene instead of loading one.
    #[arg(long)]
    pub random: bool,
    /// Number of obstacles of a random scene (1 to 64).
    #[arg(long, default_value_t = 7, requires = "random")]
    pub obstacles: usize,
    /// Seed of a random scene: the same seed gives the same scene on every machine.
    #[arg(long, default_value_t = 0, requires = "random")]
    pub seed: u64,
    /// Random scene: put the target within 3 cm of a side wall.
    #[arg(long, requires = "random")]
    pub near_wall: bool,
    /// Random scene: smallest gap between objects (m).
    #[arg(long, default_value_t = 0.005, requires = "random")]
    pub min_gap: f64,
    /// Random scene: at least this many obstacles in the target's path band.
    #[arg(long, default_value_t = 2, requires = "random")]
    pub in_path: usize,
    /// Random scene: `cylinders` only or `ycb` mixed shapes.
    #[arg(long, value_enum, default_value_t = ShapesArg::Cylinders, requires = "random")]
    pub mix: ShapesArg,
    /// Draw the scene from above into this SVG file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Write the generated scene to this TOML file.
    #[arg(long, value_name = "FILE", requires = "random")]
    pub out: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
pub enum ShapesArg {
    Cylinders,
    Ycb,
}

impl ShapesArg {
    pub fn load_options(self) -> LoadOptions {
        LoadOptions {
            original_shapes: match self {
                ShapesArg::Cylinders => OriginalShapes::Cylinders,
                ShapesArg::Ycb => OriginalShapes::Ycb,
            },
        }
    }
}

pub fn run(args: &SceneArgs, config: &Config) -> Result<(), Failure> {
    let scene = match &args.file {
        Some(path) => {
            let loaded = scene::load(path, config, args.shapes.load_options())?;
            for note in &loaded.notes {
                eprintln!("note: {note}");
            }
            loaded.scene
        }
        None => {
            let options = GeneratorOptions {
                seed: args.seed,
                obstacles: args.obstacles,
                shapes: match args.mix {
                    ShapesArg::Cylinders => ShapeMix::Cylinders,
                    ShapesArg::Ycb => ShapeMix::Mixed,
                },
                min_gap: args.min_gap,
                near_wall: args.near_wall,
                min_in_path: args.in_path,
            };
            let scene = scene::generate(&options, config)?;
            if let Some(out) = &args.out {
                crate::write_file(out, &scene::to_toml(&scene)?)?;
            }
            scene
        }
    };
    if let Some(path) = &args.svg {
        crate::write_file(path, &crate::svg::push_picture(&scene, &config.pusher, &[], None))?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&scene)?);
    } else {
        print!("{}", summary(&scene));
    }
    Ok(())
}

/// A human-readable summary of a scene.
pub fn summary(scene: &Scene) -> String {
    let mut out = String::new();
    let cylinders = scene.obstacles.iter().filter(|o| matches!(o.shape, Shape::Cylinder { .. })).count();
    let s = &scene.shelf;
    out += &format!(
        "scene {}: 1 target, {} obstacles ({} cylinders, {} boxes), {} walls\n",
        scene.name,
        scene.obstacles.len(),
        cylinders,
        scene.obstacles.len() - cylinders,
        s.walls.len()
    );
    out += &format!(
        "shelf: interior x {:.3}..{:.3}, y {:.3}..{:.3}, table top z {:.3}, friction {}\n",
        s.interior_x[0], s.interior_x[1], s.interior_y[0], s.interior_y[1], s.table_top_z, s.table_friction
    );
    out += &format!(
        "pusher: tip at ({:.4}, {:.4}), axis {:.3} m above the table\n",
        scene.pusher.tip[0], scene.pusher.tip[1], scene.pusher.height
    );
    out += "  id  role      x        y        shape\n";
    for (i, o) in scene.objects().enumerate() {
        let shape = match o.shape {
            Shape::Cylinder { radius, height } => format!("cylinder r {radius:.4} h {height:.3}"),
            Shape::Box { size } => format!("box {:.4} x {:.4} x {:.4} yaw {:.2}", size[0], size[1], size[2], o.yaw),
        };
        let role = if i == 0 { "target" } else { "obstacle" };
        out += &format!("  {:<3} {:<8} {:>8.4} {:>8.4}  {shape}\n", o.id, role, o.position[0], o.position[1]);
    }
    out
}
