//! Consistency checks of a complete scene, with errors that say where.
//!
//! Run on every scene that comes from outside (a file, a generator's output, later a
//! perception message) before anything simulates it.

use super::{stick_footprints, Location, Object, Scene, SceneError, SceneErrorKind, Shape};
use crate::config::Config;

/// The most obstacles a scene may hold (the wire format carries 64 tags).
pub const MAX_OBSTACLES: usize = 64;

/// Where each part of a scene came from in its file, for error messages.
#[derive(Clone, Debug, Default)]
pub struct SceneLocations {
    pub target: Option<Location>,
    pub obstacles: Vec<Location>,
}

impl SceneLocations {
    fn object(&self, index: Option<usize>) -> Location {
        match index {
            None => self.target.clone().unwrap_or_else(|| Location { line: None, key: "target".into() }),
            Some(i) => self
                .obstacles
                .get(i)
                .cloned()
                .unwrap_or_else(|| Location { line: None, key: format!("obstacles[{i}]") }),
        }
    }
}

/// Checks a scene that carries no file locations (`file` names it in errors); `config`
/// gives the pusher's shape, which must not start inside an object (the stick's: the arm
/// starts outside the shelf).
pub fn validate(scene: &Scene, config: &Config, file: &str) -> Result<(), SceneError> {
    validate_at(scene, config, file, &SceneLocations::default())
}

/// Checks a scene, naming the file and, through `locations`, the line of each object.
pub(crate) fn validate_at(
    scene: &Scene,
    config: &Config,
    file: &str,
    locations: &SceneLocations,
) -> Result<(), SceneError> {
    let err = |loc: Location, kind| SceneError::new(file, Some(loc), kind);
    let key = |k: &str| Location { line: None, key: k.to_string() };

    if scene.obstacles.len() > MAX_OBSTACLES {
        return Err(err(
            key("obstacles"),
            SceneErrorKind::TooManyObstacles { count: scene.obstacles.len(), max: MAX_OBSTACLES },
        ));
    }
    check_shelf(scene, file)?;
    let p = &scene.pusher;
    finite(file, key("pusher.tip"), &p.tip)?;
    finite(file, key("pusher.height"), &[p.height, p.yaw])?;
    positive(file, key("pusher.height"), p.height)?;

    // Index None is the target, Some(i) obstacle i.
    let all: Vec<(Option<usize>, &Object)> = std::iter::once((None, &scene.target))
        .chain(scene.obstacles.iter().enumerate().map(|(i, o)| (Some(i), o)))
        .collect();
    for &(index, object) in &all {
        check_object(object, file, locations.object(index))?;
    }
    for (n, &(index, object)) in all.iter().enumerate() {
        if let Some(&(first, _)) = all[..n].iter().find(|(_, o)| o.id == object.id) {
            let first = describe(locations.object(first));
            return Err(err(locations.object(index), SceneErrorKind::DuplicateId { id: object.id, first }));
        }
    }
    let shelf = &scene.shelf;
    for &(index, object) in &all {
        let (lo, hi) = object.footprint().aabb();
        let by = (shelf.interior_x[0] - lo[0])
            .max(hi[0] - shelf.interior_x[1])
            .max(shelf.interior_y[0] - lo[1])
            .max(hi[1] - shelf.interior_y[1]);
        if by > 1e-9 {
            return Err(err(
                locations.object(index),
                SceneErrorKind::OutsideShelf { by_mm: by * 1e3, x_range: shelf.interior_x, y_range: shelf.interior_y },
            ));
        }
    }
    // Only the stick starts where the scene says, possibly inside the shelf; the arm waits
    // outside its front (the planner moves the start there), where no object stands.
    if config.pusher.model == crate::config::PusherModel::Stick {
        let stick = stick_footprints(&config.pusher, p.tip, p.yaw);
        for &(index, object) in &all {
            let depth = stick.iter().map(|part| -part.distance(&object.footprint())).fold(f64::NEG_INFINITY, f64::max);
            if depth > 1e-9 {
                return Err(err(
                    locations.object(index),
                    SceneErrorKind::Overlap { other: "the pusher at its start".into(), depth_mm: depth * 1e3 },
                ));
            }
        }
    }
    for (n, &(index, a)) in all.iter().enumerate() {
        for &(other, b) in &all[..n] {
            let d = a.footprint().distance(&b.footprint());
            if d < -1e-9 {
                let other = describe(locations.object(other));
                return Err(err(locations.object(index), SceneErrorKind::Overlap { other, depth_mm: -d * 1e3 }));
            }
        }
    }
    Ok(())
}

fn describe(loc: Location) -> String {
    match loc.line {
        Some(line) => format!("{} (line {line})", loc.key),
        None => loc.key,
    }
}

fn check_shelf(scene: &Scene, file: &str) -> Result<(), SceneError> {
    let s = &scene.shelf;
    let key = |k: String| Location { line: None, key: k };
    finite(file, key("shelf.table_top_z".into()), &[s.table_top_z, s.table_friction])?;
    for (name, range) in
        [("table_x", s.table_x), ("table_y", s.table_y), ("interior_x", s.interior_x), ("interior_y", s.interior_y)]
    {
        let k = format!("shelf.{name}");
        finite(file, key(k.clone()), &range)?;
        if range[0] >= range[1] {
            return Err(SceneError::new(
                file,
                Some(key(k)),
                SceneErrorKind::OutOfRange { value: range[1], must: "greater than the range's start" },
            ));
        }
    }
    non_negative(file, key("shelf.table_friction".into()), s.table_friction)?;
    for (i, w) in s.walls.iter().enumerate() {
        let k = |f: &str| key(format!("shelf.walls[{i}].{f}"));
        finite(file, k("center"), &w.center)?;
        finite(file, k("size"), &w.size)?;
        for v in w.size {
            positive(file, k("size"), v)?;
        }
        positive(file, k("mass"), w.mass)?;
        non_negative(file, k("friction"), w.friction)?;
    }
    Ok(())
}

fn check_object(o: &Object, file: &str, loc: Location) -> Result<(), SceneError> {
    let at = |field: &str| Location { line: loc.line, key: format!("{}.{field}", loc.key) };
    finite(file, at("position"), &o.position)?;
    finite(file, at("yaw"), &[o.yaw])?;
    match o.shape {
        Shape::Cylinder { radius, height } => {
            positive(file, at("shape.radius"), radius)?;
            positive(file, at("shape.height"), height)?;
        }
        Shape::Box { size } => {
            for v in size {
                positive(file, at("shape.size"), v)?;
            }
        }
    }
    positive(file, at("mass"), o.mass)?;
    non_negative(file, at("friction"), o.friction)
}

fn finite(file: &str, loc: Location, values: &[f64]) -> Result<(), SceneError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(SceneError::new(file, Some(loc), SceneErrorKind::NotFinite { value })),
        None => Ok(()),
    }
}

fn positive(file: &str, loc: Location, value: f64) -> Result<(), SceneError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SceneError::new(file, Some(loc), SceneErrorKind::OutOfRange { value, must: "positive" }))
    }
}

fn non_negative(file: &str, loc: Location, value: f64) -> Result<(), SceneError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(SceneError::new(file, Some(loc), SceneErrorKind::OutOfRange { value, must: "zero or more" }))
    }
}
