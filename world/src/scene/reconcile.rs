//! Making recorded positions physically consistent: the least motion that separates
//! overlapping objects and brings them inside the shelf.
//!
//! The paper's scene files are perception output: tag positions with centimetre noise, on
//! objects modelled as 3.9 cm cylinders. In S2 two centres are 6.2 cm apart, so the
//! modelled cans overlap by 1.6 cm; in S5 the target reaches 2.1 cm into the back wall. The
//! original simulator resolved such overlaps implicitly, by popping bodies apart at its
//! first step. The importer does it explicitly instead, and reports each object it moved
//! and by how much; a scene that would need more than [`MAX_SHIFT`] is refused.

use super::{Object, Scene};
use crate::footprint::Vec2;

/// The largest correction the importer makes to a recorded position (m).
pub const MAX_SHIFT: f64 = 0.04;
/// Clearance left between separated objects (m), so that the result validates strictly.
const CLEARANCE: f64 = 1e-4;
const ITERATIONS: usize = 500;

/// One object the importer moved.
#[derive(Clone, Debug, PartialEq)]
pub struct Adjustment {
    /// Index into [`Scene::objects`] (0 is the target).
    pub index: usize,
    pub from: Vec2,
    pub to: Vec2,
}

impl Adjustment {
    pub fn distance(&self) -> f64 {
        ((self.to[0] - self.from[0]).powi(2) + (self.to[1] - self.from[1]).powi(2)).sqrt()
    }
}

/// Separates the scene's objects in place; returns the adjustments made, or the index of
/// an object that would have to move more than [`MAX_SHIFT`], with its shift.
pub fn separate(scene: &mut Scene) -> Result<Vec<Adjustment>, (usize, f64)> {
    let start: Vec<Vec2> = scene.objects().map(|o| o.position).collect();
    let [x0, x1] = scene.shelf.interior_x;
    let [y0, y1] = scene.shelf.interior_y;
    for _ in 0..ITERATIONS {
        let mut moved = false;
        let n = scene.obstacles.len() + 1;
        for i in 0..n {
            for j in 0..i {
                let d = object(scene, i).footprint().distance(&object(scene, j).footprint());
                if d < 0.0 {
                    let (a, b) = (object(scene, i).position, object(scene, j).position);
                    let (mut ux, mut uy) = (a[0] - b[0], a[1] - b[1]);
                    let len = (ux * ux + uy * uy).sqrt();
                    (ux, uy) = if len > 1e-12 { (ux / len, uy / len) } else { (0.0, 1.0) };
                    let half = (-d + CLEARANCE) / 2.0;
                    shift(object_mut(scene, i), [ux * half, uy * half]);
                    shift(object_mut(scene, j), [-ux * half, -uy * half]);
                    moved = true;
                }
            }
        }
        for i in 0..n {
            let (lo, hi) = object(scene, i).footprint().aabb();
            let dx = (x0 - lo[0]).max(0.0) - (hi[0] - x1).max(0.0);
            let dy = (y0 - lo[1]).max(0.0) - (hi[1] - y1).max(0.0);
            if dx != 0.0 || dy != 0.0 {
                let sx = if dx > 0.0 {
                    dx + CLEARANCE
                } else if dx < 0.0 {
                    dx - CLEARANCE
                } else {
                    0.0
                };
                let sy = if dy > 0.0 {
                    dy + CLEARANCE
                } else if dy < 0.0 {
                    dy - CLEARANCE
                } else {
                    0.0
                };
                shift(object_mut(scene, i), [sx, sy]);
                moved = true;
            }
        }
        if !moved {
            break;
        }
    }
    let mut adjustments = Vec::new();
    for (index, (from, o)) in start.iter().zip(scene.objects()).enumerate() {
        if from != &o.position {
            let a = Adjustment { index, from: *from, to: o.position };
            if a.distance() > MAX_SHIFT {
                return Err((index, a.distance()));
            }
            adjustments.push(a);
        }
    }
    Ok(adjustments)
}

fn object(scene: &Scene, i: usize) -> &Object {
    if i == 0 {
        &scene.target
    } else {
        &scene.obstacles[i - 1]
    }
}

fn object_mut(scene: &mut Scene, i: usize) -> &mut Object {
    if i == 0 {
        &mut scene.target
    } else {
        &mut scene.obstacles[i - 1]
    }
}

fn shift(o: &mut Object, by: Vec2) {
    o.position = [o.position[0] + by[0], o.position[1] + by[1]];
}
