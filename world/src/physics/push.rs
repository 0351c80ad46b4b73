//! A push: the pusher's tip along straight segments at a speed, then settling.

use super::feasibility::Infeasibility;
use super::shelf_world::ShelfWorld;
use crate::footprint::Vec2;
use rapier3d::parry::bounding_volume::{Aabb, BoundingVolume};
use serde::Serialize;

/// An object's pose after a push.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ObjectPose {
    pub id: u32,
    pub position: Vec2,
    pub z: f64,
    pub yaw: f64,
    /// Angle between the object's axis and the vertical (degrees).
    pub tilt_deg: f64,
}

/// How far a wall moved during a push.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WallPose {
    pub name: String,
    /// Largest corner displacement since the push began (m).
    pub displacement: f64,
}

/// What a push did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PushOutcome {
    pub feasible: bool,
    /// The first reason the push failed, when it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub infeasibility: Option<Infeasibility>,
    /// The target first, then the obstacles.
    pub objects: Vec<ObjectPose>,
    pub walls: Vec<WallPose>,
    /// The pusher's tip at the end.
    pub tip: Vec2,
    pub steps: usize,
    pub simulated_seconds: f64,
}

/// A push that cannot be simulated.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PushError {
    #[error("waypoint {index} ({point:?}) is not finite")]
    NonFiniteWaypoint { index: usize, point: Vec2 },
    #[error("the pusher's tip {0:?} is not finite (placed at a non-finite point)")]
    NonFiniteStart(Vec2),
    #[error("speed {0} m/s must be finite and positive")]
    BadSpeed(f64),
    #[error("the push is {length:.2} m long, more than the {max} m a shelf allows")]
    TooLong { length: f64, max: f64 },
}

/// How far from everything a move must stay to be made without simulation (m).
const FREE_MARGIN: f64 = 0.01;

/// Longest path a push may have: several times across any shelf.
const MAX_PUSH_LENGTH: f64 = 10.0;

impl ShelfWorld {
    /// Moves the pusher's tip from where it is through `waypoints` in straight segments at
    /// `speed` (m/s), then lets the scene settle. Stops at the first infeasibility.
    pub fn push(&mut self, waypoints: &[Vec2], speed: f64) -> Result<PushOutcome, PushError> {
        if !(speed.is_finite() && speed > 0.0) {
            return Err(PushError::BadSpeed(speed));
        }
        if !(self.tip[0].is_finite() && self.tip[1].is_finite() && self.yaw.is_finite()) {
            return Err(PushError::NonFiniteStart(self.tip));
        }
        if self.pusher_parked() {
            self.place_pusher(self.tip, self.yaw);
        }
        let mut length = 0.0;
        let mut from = self.tip;
        for (index, &point) in waypoints.iter().enumerate() {
            if !(point[0].is_finite() && point[1].is_finite()) {
                return Err(PushError::NonFiniteWaypoint { index, point });
            }
            length += dist(from, point);
            from = point;
        }
        if length > MAX_PUSH_LENGTH {
            return Err(PushError::TooLong { length, max: MAX_PUSH_LENGTH });
        }

        let start = self.wall_corners();
        let step_len = speed * self.dt();
        let mut steps = 0;
        let mut failure = None;
        let mut from = self.tip;
        'segments: for &to in waypoints {
            // A move through free space (nothing within reach of the stick's sweep, and
            // nothing moving) cannot change anything: the stick goes there at once.
            if self.sweep_is_clear(from, to) {
                self.place_pusher(to, self.yaw);
                from = to;
                continue;
            }
            let n = (dist(from, to) / step_len).ceil() as usize;
            for k in 1..=n {
                let t = k as f64 / n as f64;
                let tip = [from[0] + (to[0] - from[0]) * t, from[1] + (to[1] - from[1]) * t];
                let pose = self.stick_pose(tip);
                self.physics.bodies[self.pusher].set_next_kinematic_position(pose);
                self.tip = tip;
                self.step();
                steps += 1;
                failure = self.check_feasibility(&start);
                if failure.is_some() {
                    break 'segments;
                }
            }
            self.tip = to;
            from = to;
        }
        Ok(self.settle_and_report(&start, steps, failure))
    }

    /// Lets the scene settle (unless the push already failed) and reports the outcome.
    fn settle_and_report(
        &mut self,
        start: &super::feasibility::WallCorners,
        mut steps: usize,
        mut failure: Option<Infeasibility>,
    ) -> PushOutcome {
        if failure.is_none() {
            let max_settle = (self.config.physics.max_settle_time / self.dt()).ceil() as usize;
            let mut settled = false;
            for _ in 0..max_settle {
                self.step();
                steps += 1;
                failure = self.check_feasibility(start);
                if failure.is_some() {
                    break;
                }
                if self.settled() {
                    settled = true;
                    break;
                }
            }
            if failure.is_none() && !settled {
                failure = Some(Infeasibility::NotSettled { after: self.config.physics.max_settle_time });
            }
        }
        let walls = self
            .walls
            .iter()
            .zip(self.wall_displacements(start))
            .map(|(w, displacement)| WallPose { name: w.name.clone(), displacement })
            .collect();
        PushOutcome {
            feasible: failure.is_none(),
            infeasibility: failure,
            objects: self.object_poses(),
            walls,
            tip: self.tip,
            steps,
            simulated_seconds: steps as f64 * self.dt(),
        }
    }

    /// Runs a motion of the kinematic bodies (an arm) one physics step at a time, then
    /// lets the scene settle. Before each step `next` says where the bodies are to be
    /// after it ([`ShelfWorld::move_kinematic`]) and returns false when the motion is
    /// over. A step in which no kinematic body comes near an object or a wall, while no
    /// object moves at all, is not simulated: the bodies are put there at once. Stops
    /// at the first infeasibility.
    pub fn drive(&mut self, mut next: impl FnMut(&mut ShelfWorld) -> bool) -> PushOutcome {
        let start = self.wall_corners();
        let mut steps = 0;
        let mut failure = None;
        // The bounding boxes of the objects and walls, kept while nothing is simulated:
        // at rest nothing moves, and a transit of many skipped steps reuses them.
        let mut still_boxes = Vec::new();
        let mut boxes_current = false;
        while next(self) {
            if self.at_rest() && {
                if !boxes_current {
                    self.still_boxes(&mut still_boxes);
                    boxes_current = true;
                }
                self.kinematic_clear(&still_boxes)
            } {
                for &(h, _) in &self.kinematic {
                    let body = &mut self.physics.bodies[h];
                    let pose = *body.next_position();
                    body.set_position(pose, false);
                }
                continue;
            }
            self.step();
            boxes_current = false;
            steps += 1;
            failure = self.check_feasibility(&start);
            if failure.is_some() {
                break;
            }
        }
        self.settle_and_report(&start, steps, failure)
    }

    /// Whether no object moves at all (asleep or exactly still): only then does skipping
    /// a step change nothing (objects creeping below the settling thresholds would move on
    /// in the real world, and do in the twin).
    fn at_rest(&self) -> bool {
        self.objects.iter().all(|o| {
            let b = &self.physics.bodies[o.handle];
            b.is_sleeping() || (b.linvel().length() == 0.0 && b.angvel().length() == 0.0)
        })
    }

    /// The bounding boxes of every object's and wall's colliders, into `boxes`.
    fn still_boxes(&self, boxes: &mut Vec<Aabb>) {
        let p = &self.physics;
        boxes.clear();
        let handles = self.objects.iter().map(|o| o.handle).chain(self.walls.iter().map(|w| w.handle));
        boxes.extend(handles.flat_map(|h| p.bodies[h].colliders().iter().map(|&c| p.colliders[c].compute_aabb())));
    }

    /// Whether every kinematic body, where it is and where it is to be next, stays
    /// `FREE_MARGIN` clear of every box of [`ShelfWorld::still_boxes`].
    fn kinematic_clear(&self, boxes: &[Aabb]) -> bool {
        let margin = FREE_MARGIN as f32;
        let p = &self.physics;
        self.kinematic.iter().all(|&(h, c)| {
            let collider = &p.colliders[c];
            let local = collider.position_wrt_parent().copied().unwrap_or_default();
            let next = *p.bodies[h].next_position() * local;
            let shape = collider.shape();
            let mut swept = aabb_at(shape, collider.position()).merged(&aabb_at(shape, &next));
            swept.mins -= rapier3d::prelude::Vector::splat(margin);
            swept.maxs += rapier3d::prelude::Vector::splat(margin);
            boxes.iter().all(|b| !b.intersects(&swept))
        })
    }

    /// Whether the stick, moved in a straight line from tip `a` to tip `b`, stays at least
    /// `FREE_MARGIN` clear of every object and wall while everything is at rest.
    fn sweep_is_clear(&self, a: Vec2, b: Vec2) -> bool {
        if !self.settled() {
            return false;
        }
        // The swept area lies inside the bounding box of the stick at both ends.
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for tip in [a, b] {
            for part in crate::scene::stick_footprints(&self.config.pusher, tip, self.yaw) {
                let (l, h) = part.aabb();
                lo = [lo[0].min(l[0]), lo[1].min(l[1])];
                hi = [hi[0].max(h[0]), hi[1].max(h[1])];
            }
        }
        let (lo, hi) = ([lo[0] - FREE_MARGIN, lo[1] - FREE_MARGIN], [hi[0] + FREE_MARGIN, hi[1] + FREE_MARGIN]);
        let apart = |l: Vec2, h: Vec2| h[0] < lo[0] || l[0] > hi[0] || h[1] < lo[1] || l[1] > hi[1];
        let objects_clear = self.objects.iter().all(|o| {
            let body = &self.physics.bodies[o.handle];
            let t = body.translation();
            let (x, y) = (t.x as f64, t.y as f64);
            // The object's footprint lies within its bounding radius of its centre.
            apart([x - o.reach, y - o.reach], [x + o.reach, y + o.reach])
        });
        objects_clear
            && self.walls.iter().all(|w| {
                // Walls stand square (one that turned has already made the push infeasible).
                let t = self.physics.bodies[w.handle].translation();
                let (x, y) = (t.x as f64, t.y as f64);
                apart([x - w.half[0], y - w.half[1]], [x + w.half[0], y + w.half[1]])
            })
    }

    /// Every object's pose now, the target first.
    pub fn object_poses(&self) -> Vec<ObjectPose> {
        self.objects
            .iter()
            .map(|o| {
                let b = &self.physics.bodies[o.handle];
                let t = b.translation();
                let r = b.rotation();
                let x_axis = *r * rapier3d::prelude::Vector::X;
                let up = (*r * rapier3d::prelude::Vector::Z).z as f64;
                ObjectPose {
                    id: o.id,
                    position: [t.x as f64, t.y as f64],
                    z: t.z as f64,
                    yaw: libm::atan2(x_axis.y as f64, x_axis.x as f64),
                    tilt_deg: libm::acos(up.clamp(-1.0, 1.0)).to_degrees(),
                }
            })
            .collect()
    }
}

/// A shape's bounding box at `pose`; in closed form for a cylinder (the arm's links are
/// cylinders, and parry finds a cylinder's box from six support points, which was a
/// fifth of a planning arm push while the arm moves through free space).
fn aabb_at(shape: &dyn rapier3d::parry::shape::Shape, pose: &rapier3d::prelude::Pose) -> Aabb {
    let Some(c) = shape.as_cylinder() else { return shape.compute_aabb(pose) };
    // A parry cylinder stands along its local y axis.
    let axis = pose.rotation * rapier3d::prelude::Vector::Y;
    let extent = |a: f32| c.half_height * a.abs() + c.radius * (1.0 - a * a).max(0.0).sqrt();
    let half = rapier3d::prelude::Vector::new(extent(axis.x), extent(axis.y), extent(axis.z));
    Aabb::new(pose.translation - half, pose.translation + half)
}

fn dist(a: Vec2, b: Vec2) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use rapier3d::parry::shape::{Cylinder, Shape};
    use rapier3d::prelude::{Pose, Rotation, Vector};

    /// Seeded poses; the closed form against parry's support-map box, to 1e-5 m (f32).
    #[test]
    fn a_cylinders_box_in_closed_form_is_parrys() {
        let mut rng = Rng::new(17);
        for _ in 0..500 {
            let c = Cylinder::new(rng.range(0.001, 0.3) as f32, rng.range(0.001, 0.1) as f32);
            let axis =
                Vector::new(rng.range(-1.0, 1.0) as f32, rng.range(-1.0, 1.0) as f32, rng.range(-1.0, 1.0) as f32);
            let angle = rng.range(-3.2, 3.2) as f32;
            let rotation = Rotation::from_axis_angle(axis.normalize_or(Vector::Z), angle);
            let t = Vector::new(rng.range(-2.0, 2.0) as f32, rng.range(-2.0, 2.0) as f32, rng.range(-2.0, 2.0) as f32);
            let pose = Pose::from_parts(t, rotation);
            let (ours, parrys) = (aabb_at(&c, &pose), Shape::compute_aabb(&c, &pose));
            let off = (ours.mins - parrys.mins).abs().max(ours.maxs - parrys.maxs).max_element();
            assert!(off < 1e-5, "{off} m apart for {c:?} at {pose:?}: {ours:?} against {parrys:?}");
        }
    }
}
