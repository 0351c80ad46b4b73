//! Seeded random scenes: a target deep in the shelf and obstacles in front of it.
//!
//! Placement is rejection sampling on the footprints: a candidate is kept when it lies
//! inside the shelf, at least `min_gap` from every placed object and from the pusher's
//! stick at its start. The first `min_in_path` obstacles are drawn inside the target's path band (the
//! strip of width `path_width` from the open front to the target), the rest anywhere.
//! Dense scenes would not fit with full-size objects (64 of the 7.8 cm cans cover more
//! than the shelf), so objects shrink until their footprints cover at most a third of the
//! free floor, well below where random sequential placement jams (about 55 %).
//! Only integer arithmetic, +, −, ×, ÷, √ and `libm` go into a decision, so a seed gives
//! the same scene on every machine.

use super::original::{YCB_FRICTION, YCB_MASS, YCB_PUSHER_HEIGHT, YCB_SHAPES};
use super::validate::MAX_OBSTACLES;
use super::{stick_footprints, validate, Object, PusherStart, Scene, Shape, Shelf};
use crate::config::Config;
use crate::footprint::Footprint;
use crate::rng::Rng;

/// Which shapes a generated scene holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ShapeMix {
    /// The S scenes' cylinders only.
    #[default]
    Cylinders,
    /// The M scenes' YCB-like cans, bottles and boxes, boxes at random yaws.
    Mixed,
}

#[derive(Clone, Debug, PartialEq)]
pub struct GeneratorOptions {
    pub seed: u64,
    /// 1 to 64.
    pub obstacles: usize,
    pub shapes: ShapeMix,
    /// Smallest gap between any two objects (m).
    pub min_gap: f64,
    /// Put the target within 3 cm of a side wall (either side, drawn from the seed).
    pub near_wall: bool,
    /// At least this many obstacles in the target's path band.
    pub min_in_path: usize,
}

impl Default for GeneratorOptions {
    fn default() -> Self {
        GeneratorOptions {
            seed: 0,
            obstacles: 7,
            shapes: ShapeMix::Cylinders,
            min_gap: 0.005,
            near_wall: false,
            min_in_path: 2,
        }
    }
}

/// Why no scene came out.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenerateError {
    #[error("--obstacles must be 1 to {MAX_OBSTACLES}, got {0}")]
    ObstacleCount(usize),
    #[error("min_in_path {min_in_path} exceeds the {obstacles} obstacles")]
    InPathCount { min_in_path: usize, obstacles: usize },
    #[error("min_gap must be a finite distance of 0 to 0.1 m, got {0}")]
    Gap(f64),
    #[error("could not place {wanted} obstacles without overlap after {restarts} attempts (seed {seed}); lower the count or the gap")]
    Crowded { wanted: usize, restarts: usize, seed: u64 },
}

const RESTARTS: usize = 64;
const TRIES_PER_OBJECT: usize = 4000;
/// Largest share of the free floor the obstacles' footprints may cover.
const MAX_COVER: f64 = 1.0 / 3.0;
/// How close to a side wall a `near_wall` target stands (m).
const NEAR_WALL_GAP: f64 = 0.03;

/// A new random scene, validated.
pub fn generate(options: &GeneratorOptions, config: &Config) -> Result<Scene, GenerateError> {
    let n = options.obstacles;
    if n == 0 || n > MAX_OBSTACLES {
        return Err(GenerateError::ObstacleCount(n));
    }
    if options.min_in_path > n {
        return Err(GenerateError::InPathCount { min_in_path: options.min_in_path, obstacles: n });
    }
    if !(options.min_gap.is_finite() && (0.0..=0.1).contains(&options.min_gap)) {
        return Err(GenerateError::Gap(options.min_gap));
    }
    let mut rng = Rng::new(options.seed);
    for _ in 0..RESTARTS {
        if let Some(scene) = attempt(options, config, &mut rng) {
            // The generator's own checks imply validity; a failure here is a bug, not bad
            // input, but it still reports rather than panics.
            if validate(&scene, config, "<generated>").is_ok() {
                return Ok(scene);
            }
        }
    }
    Err(GenerateError::Crowded { wanted: n, restarts: RESTARTS, seed: options.seed })
}

fn attempt(o: &GeneratorOptions, config: &Config, rng: &mut Rng) -> Option<Scene> {
    let shelf = Shelf::from_config(&config.shelf);
    let d = &config.objects;
    let [x0, x1] = shelf.interior_x;
    let [y0, y1] = shelf.interior_y;
    let gap = o.min_gap;

    let mut pusher = PusherStart::from_config(config);
    let palette: Vec<Shape> = match o.shapes {
        ShapeMix::Cylinders => vec![Shape::default_cylinder(d)],
        ShapeMix::Mixed => {
            pusher.height = YCB_PUSHER_HEIGHT;
            YCB_SHAPES.to_vec()
        }
    };
    let mean_area = palette.iter().map(area).sum::<f64>() / palette.len() as f64;
    let free_area = (x1 - x0) * (y1 - y0);
    let scale = (MAX_COVER * free_area / (o.obstacles as f64 * mean_area)).sqrt().min(1.0);

    // The target: in the back third, away from the walls or close to one of them.
    let rt = d.radius;
    let tx = rng.range(x1 - 0.18, x1 - rt - gap);
    let ty = if o.near_wall {
        if rng.below(2) == 0 {
            y0 + rt + NEAR_WALL_GAP
        } else {
            y1 - rt - NEAR_WALL_GAP
        }
    } else {
        rng.range(y0 + rt + 0.06, y1 - rt - 0.06)
    };
    let target = Object {
        id: 0,
        shape: Shape::default_cylinder(d),
        position: [tx, ty],
        yaw: 0.0,
        mass: d.mass,
        friction: d.target_friction,
    };
    // The stick at its start, which no obstacle may touch.
    let stick = stick_footprints(&config.pusher, pusher.tip, pusher.yaw);

    let half_w = config.planner.path_width / 2.0;
    let mut placed: Vec<Footprint> = vec![target.footprint()];
    let mut obstacles = Vec::with_capacity(o.obstacles);
    for i in 0..o.obstacles {
        let in_path = i < o.min_in_path;
        let mut found = None;
        for _ in 0..TRIES_PER_OBJECT {
            let base = palette[rng.below(palette.len())];
            let shape = scaled(base, scale);
            let yaw = match shape {
                Shape::Box { .. } => rng.range(0.0, std::f64::consts::PI),
                Shape::Cylinder { .. } => 0.0,
            };
            let position = if in_path {
                [rng.range(x0, tx), rng.range((ty - half_w).max(y0), (ty + half_w).min(y1))]
            } else {
                [rng.range(x0, x1), rng.range(y0, y1)]
            };
            let (mass, friction) = match o.shapes {
                ShapeMix::Cylinders => (d.mass, d.obstacle_friction),
                ShapeMix::Mixed => (YCB_MASS, YCB_FRICTION),
            };
            let candidate = Object { id: i as u32 + 1, shape, position, yaw, mass, friction };
            let f = candidate.footprint();
            let (lo, hi) = f.aabb();
            let inside = lo[0] >= x0 && hi[0] <= x1 && lo[1] >= y0 && hi[1] <= y1;
            let clear_of_stick = stick.iter().all(|part| part.distance(&f) >= gap);
            if inside && clear_of_stick && placed.iter().all(|p| p.distance(&f) >= gap) {
                found = Some(candidate);
                break;
            }
        }
        let object = found?;
        placed.push(object.footprint());
        obstacles.push(object);
    }
    Some(Scene { name: format!("random-n{}-s{}", o.obstacles, o.seed), shelf, pusher, target, obstacles })
}

fn area(shape: &Shape) -> f64 {
    match *shape {
        Shape::Cylinder { radius, .. } => std::f64::consts::PI * radius * radius,
        Shape::Box { size } => size[0] * size[1],
    }
}

/// The shape shrunk in plan by `s` (heights kept, so the pusher still meets it).
fn scaled(shape: Shape, s: f64) -> Shape {
    match shape {
        Shape::Cylinder { radius, height } => Shape::Cylinder { radius: radius * s, height },
        Shape::Box { size } => Shape::Box { size: [size[0] * s, size[1] * s, size[2]] },
    }
}
