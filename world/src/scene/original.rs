//! Importer for the original code's `config.txt` scenes (`scenes/paper/S*.txt`, `M*.txt`).
//!
//! ```text
//! object            the target, one line "X Y"
//! obstacle          then one line "X Y" per obstacle
//! tip_gripper       optional: the real gripper pose "X Y Z QX QY QZ QW"
//! ```
//! Positions are in Baxter's base frame. Where the file gives a gripper pose, the pusher's
//! tip starts at its (x, y); elsewhere at the config's start, the original's (0.72, −0.30).

use super::reconcile::separate;
use super::validate::{validate_at, SceneLocations};
use super::{Loaded, Location, Object, PusherStart, Scene, SceneError, SceneErrorKind, Shape, Shelf};
use crate::config::Config;

/// Which shapes the original format's obstacles get (the file itself has only positions).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum OriginalShapes {
    /// The S scenes' cylinders (r 0.039 m, h 0.235 m) for every object.
    #[default]
    Cylinders,
    /// The M scenes' mixed YCB-like shapes, assigned to the obstacles by line order.
    Ycb,
}

/// The original runs' M-scene obstacles by line order (scenes/paper/README.md); the two
/// meshes are approximated by cylinders of a 500 ml bottle and a 330 ml can.
pub const YCB_SHAPES: [Shape; 7] = [
    Shape::Cylinder { radius: 0.0513, height: 0.140 },
    Shape::Box { size: [0.0717, 0.1638, 0.1135] },
    Shape::Cylinder { radius: 0.0342, height: 0.152 },
    Shape::Cylinder { radius: 0.033, height: 0.21 },
    Shape::Box { size: [0.0383, 0.0897, 0.1127] },
    Shape::Box { size: [0.1117, 0.1638, 0.0735] },
    Shape::Cylinder { radius: 0.033, height: 0.122 },
];
/// Mass and friction of the YCB-like objects in the original runs.
pub const YCB_MASS: f64 = 1.0;
pub const YCB_FRICTION: f64 = 0.8;
/// The pusher's axis height for YCB scenes: the lowest object is 7.35 cm tall, and the
/// finger (4 cm high) must meet it below its top.
pub const YCB_PUSHER_HEIGHT: f64 = 0.05;

#[derive(Clone, Copy, PartialEq)]
enum Section {
    None,
    Target,
    Obstacles,
    Gripper,
}

/// What the file says: the target's and the obstacles' positions with their lines, and
/// the gripper's pose if given.
struct Recorded {
    target: ([f64; 2], usize),
    obstacles: Vec<([f64; 2], usize)>,
    gripper: Option<[f64; 7]>,
}

/// Parses a scene in the original format, separates objects whose recorded positions
/// overlap or leave the shelf (see [`super::reconcile`]; each move becomes a note), and
/// validates the result.
pub fn parse_original(
    text: &str,
    file: &str,
    name: &str,
    config: &Config,
    shapes: OriginalShapes,
) -> Result<Loaded, SceneError> {
    let recorded = read(text, file)?;
    let mut scene = scene_of(&recorded, name, config, shapes);
    let locations = SceneLocations {
        target: Some(Location { line: Some(recorded.target.1), key: "target".into() }),
        obstacles: recorded
            .obstacles
            .iter()
            .enumerate()
            .map(|(i, &(_, line))| Location { line: Some(line), key: format!("obstacle {}", i + 1) })
            .collect(),
    };
    let describe =
        |index: usize| if index == 0 { locations.target.clone() } else { locations.obstacles.get(index - 1).cloned() };
    let adjustments = separate(&mut scene).map_err(|(index, shift)| {
        SceneError::new(file, describe(index), SceneErrorKind::CannotReconcile { shift_mm: shift * 1e3 })
    })?;
    validate_at(&scene, config, file, &locations)?;
    let notes = adjustments
        .iter()
        .map(|a| {
            let loc = describe(a.index).unwrap_or_default();
            format!(
                "{file}:{}: {}: moved {:.1} mm, from ({:.4}, {:.4}) to ({:.4}, {:.4}), to clear an overlap or a wall",
                loc.line.unwrap_or(0),
                loc.key,
                a.distance() * 1e3,
                a.from[0],
                a.from[1],
                a.to[0],
                a.to[1]
            )
        })
        .collect();
    Ok(Loaded { scene, notes })
}

/// The file's sections, line by line.
fn read(text: &str, file: &str) -> Result<Recorded, SceneError> {
    if text.trim().is_empty() {
        return Err(SceneError::new(file, None, SceneErrorKind::Empty));
    }
    let mut section = Section::None;
    let mut target: Option<([f64; 2], usize)> = None;
    let mut obstacles: Vec<([f64; 2], usize)> = Vec::new();
    let mut gripper: Option<[f64; 7]> = None;

    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let words: Vec<&str> = raw.split_whitespace().collect();
        let syntax = |message: String| SceneError::at(file, Some(line), "", SceneErrorKind::Syntax(message));
        match words.as_slice() {
            [] => continue,
            ["object"] => section = Section::Target,
            ["obstacle"] => section = Section::Obstacles,
            ["tip_gripper"] => section = Section::Gripper,
            [word] if word.parse::<f64>().is_err() => {
                return Err(SceneError::at(file, Some(line), "", SceneErrorKind::UnknownKey(word.to_string())));
            }
            _ => {
                let numbers = words
                    .iter()
                    .map(|w| w.parse::<f64>().map_err(|_| syntax(format!("`{w}` is not a number"))))
                    .collect::<Result<Vec<f64>, _>>()?;
                match section {
                    Section::None => {
                        return Err(syntax("numbers before any `object`, `obstacle` or `tip_gripper` line".into()));
                    }
                    Section::Target | Section::Obstacles => {
                        let [x, y] = numbers[..] else {
                            return Err(syntax(format!("expected 2 numbers `X Y`, found {}", numbers.len())));
                        };
                        if section == Section::Obstacles {
                            obstacles.push(([x, y], line));
                        } else if let Some((_, first)) = target {
                            return Err(syntax(format!("a second target; the first is on line {first}")));
                        } else {
                            target = Some(([x, y], line));
                        }
                    }
                    Section::Gripper => {
                        let pose: [f64; 7] = numbers[..].try_into().map_err(|_| {
                            syntax(format!("expected 7 numbers `X Y Z QX QY QZ QW`, found {}", numbers.len()))
                        })?;
                        gripper = Some(pose);
                    }
                }
            }
        }
    }
    let Some(target) = target else {
        return Err(SceneError::new(file, None, SceneErrorKind::NoTarget));
    };
    Ok(Recorded { target, obstacles, gripper })
}

/// The scene the file describes, objects as recorded (before any is separated).
fn scene_of(recorded: &Recorded, name: &str, config: &Config, shapes: OriginalShapes) -> Scene {
    let d = &config.objects;
    let mut pusher = PusherStart::from_config(config);
    if let Some(g) = recorded.gripper {
        pusher.tip = [g[0], g[1]];
        pusher.gripper_pose = Some(g);
    }
    if shapes == OriginalShapes::Ycb {
        pusher.height = YCB_PUSHER_HEIGHT;
    }
    let obstacle = |i: usize, position: [f64; 2]| match shapes {
        OriginalShapes::Cylinders => Object {
            id: i as u32 + 1,
            shape: Shape::default_cylinder(d),
            position,
            yaw: 0.0,
            mass: d.mass,
            friction: d.obstacle_friction,
        },
        OriginalShapes::Ycb => Object {
            id: i as u32 + 1,
            shape: YCB_SHAPES[i % YCB_SHAPES.len()],
            position,
            yaw: 0.0,
            mass: YCB_MASS,
            friction: YCB_FRICTION,
        },
    };
    Scene {
        name: name.to_string(),
        shelf: Shelf::from_config(&config.shelf),
        pusher,
        target: Object {
            id: 0,
            shape: Shape::default_cylinder(d),
            position: recorded.target.0,
            yaw: 0.0,
            mass: d.mass,
            friction: d.target_friction,
        },
        obstacles: recorded.obstacles.iter().enumerate().map(|(i, &(p, _))| obstacle(i, p)).collect(),
    }
}
