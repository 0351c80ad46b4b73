//! The native scene format: TOML, every key but the objects' positions optional.
//!
//! See `scenes/example.toml` for a commented example. Missing keys take the defaults of
//! [`Config`]; unknown keys are errors. A scene written by [`to_toml`] has every key
//! spelled out and loads back to the same scene.

use super::validate::{validate_at, SceneLocations};
use super::{Location, Object, PusherStart, Scene, SceneError, SceneErrorKind, Shape, Shelf, Wall};
use crate::config::Config;
use crate::footprint::Vec2;
use serde::Deserialize;
use std::path::Path;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: Option<String>,
    shelf: Option<ShelfFile>,
    pusher: Option<PusherFile>,
    target: Option<Spanned<ObjectFile>>,
    #[serde(default)]
    obstacles: Vec<Spanned<ObjectFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ShelfFile {
    table_top_z: Option<f64>,
    table_friction: Option<f64>,
    table_x: Option<[f64; 2]>,
    table_y: Option<[f64; 2]>,
    interior_x: Option<[f64; 2]>,
    interior_y: Option<[f64; 2]>,
    walls: Option<Vec<Wall>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PusherFile {
    tip: Option<Vec2>,
    height: Option<f64>,
    yaw: Option<f64>,
    gripper_pose: Option<[f64; 7]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectFile {
    id: Option<u32>,
    shape: Option<Shape>,
    position: Vec2,
    yaw: Option<f64>,
    mass: Option<f64>,
    friction: Option<f64>,
}

/// Reads and validates a TOML scene file.
pub fn load_toml(path: &Path, config: &Config) -> Result<Scene, SceneError> {
    super::load(path, config, Default::default()).map(|loaded| loaded.scene)
}

/// Parses and validates TOML scene text; `file` names it in errors, `default_name`
/// names the scene when the text does not.
pub fn parse_toml(text: &str, file: &str, default_name: &str, config: &Config) -> Result<Scene, SceneError> {
    if text.trim().is_empty() {
        return Err(SceneError::new(file, None, SceneErrorKind::Empty));
    }
    let parsed: SceneFile = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start));
        let message = e.message().trim().to_string();
        let kind = match unknown_field(&message) {
            Some(key) => SceneErrorKind::UnknownKey(key),
            None => SceneErrorKind::Syntax(message),
        };
        SceneError::new(file, Some(Location { line, key: String::new() }), kind)
    })?;

    let target = parsed.target.ok_or_else(|| SceneError::new(file, None, SceneErrorKind::NoTarget))?;
    let d = &config.objects;
    let resolve = |o: &ObjectFile, id: u32, friction: f64| Object {
        id: o.id.unwrap_or(id),
        shape: o.shape.unwrap_or(Shape::default_cylinder(d)),
        position: o.position,
        yaw: o.yaw.unwrap_or(0.0),
        mass: o.mass.unwrap_or(d.mass),
        friction: o.friction.unwrap_or(friction),
    };
    let mut locations = SceneLocations {
        target: Some(Location { line: Some(line_of(text, target.span().start)), key: "target".into() }),
        obstacles: Vec::with_capacity(parsed.obstacles.len()),
    };
    let mut obstacles = Vec::with_capacity(parsed.obstacles.len());
    for (i, o) in parsed.obstacles.iter().enumerate() {
        locations
            .obstacles
            .push(Location { line: Some(line_of(text, o.span().start)), key: format!("obstacles[{i}]") });
        obstacles.push(resolve(o.get_ref(), i as u32 + 1, d.obstacle_friction));
    }
    let pusher_default = PusherStart::from_config(config);
    let pusher = match parsed.pusher {
        None => pusher_default,
        Some(p) => PusherStart {
            tip: p.tip.unwrap_or(pusher_default.tip),
            height: p.height.unwrap_or(pusher_default.height),
            yaw: p.yaw.unwrap_or(0.0),
            gripper_pose: p.gripper_pose,
        },
    };
    let scene = Scene {
        name: parsed.name.unwrap_or_else(|| default_name.to_string()),
        shelf: resolve_shelf(parsed.shelf, config),
        pusher,
        target: resolve(target.get_ref(), 0, d.target_friction),
        obstacles,
    };
    validate_at(&scene, config, file, &locations)?;
    Ok(scene)
}

fn resolve_shelf(file: Option<ShelfFile>, config: &Config) -> Shelf {
    let Some(f) = file else { return Shelf::from_config(&config.shelf) };
    let mut c = config.shelf.clone();
    if let Some(z) = f.table_top_z {
        c.table_top_z = z;
    }
    if let Some(mu) = f.table_friction {
        c.table_friction = mu;
    }
    if let Some([front, back]) = f.interior_x {
        (c.front_x, c.back_x) = (front, back);
    }
    if let Some([right, left]) = f.interior_y {
        (c.right_y, c.left_y) = (right, left);
    }
    let mut shelf = Shelf::from_config(&c);
    if let Some(x) = f.table_x {
        shelf.table_x = x;
    }
    if let Some(y) = f.table_y {
        shelf.table_y = y;
    }
    if let Some(walls) = f.walls {
        shelf.walls = walls;
    }
    shelf
}

/// The scene as TOML, every key spelled out.
pub fn to_toml(scene: &Scene) -> Result<String, toml::ser::Error> {
    let body = toml::to_string_pretty(scene)?;
    Ok(format!("# phim scene (native format, every key explicit; see scenes/example.toml)\n{body}"))
}

fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())].iter().filter(|&&b| b == b'\n').count() + 1
}

fn unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    Some(rest[..rest.find('`')?].to_string())
}
