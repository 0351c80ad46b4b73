//! A push: the pusher's tip along straight segments at a speed, then settling.

use super::feasibility::Infeasibility;
use super::shelf_world::ShelfWorld;
use crate::footprint::Vec2;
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
    /// The time after the motion until the scene came to rest (s): the executor holds the
    /// arm still at least this long before it moves on, so that it leaves the objects as
    /// the planner's world did.
    pub settle_seconds: f64,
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
        Ok(self.settle_and_report(&start, steps, failure, false))
    }

    /// Lets the scene settle (unless the push already failed) and reports the outcome.
    /// With `until_asleep`, settling goes on (within `max_settle_time`) until every object
    /// and wall sleeps, as it would while the robot looks and decides: see [`ShelfWorld::drive`].
    fn settle_and_report(
        &mut self,
        start: &super::feasibility::WallCorners,
        mut steps: usize,
        mut failure: Option<Infeasibility>,
        until_asleep: bool,
    ) -> PushOutcome {
        let moving = steps;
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
                settled = settled || self.settled();
                if settled && (!until_asleep || self.asleep()) {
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
            settle_seconds: (steps - moving) as f64 * self.dt(),
            simulated_seconds: steps as f64 * self.dt(),
        }
    }

    /// Runs a motion of the kinematic bodies (an arm) one physics step at a time, then
    /// lets the scene settle. Before each step `next` says where the bodies are to be
    /// after it ([`ShelfWorld::move_kinematic`]) and returns false when the motion is
    /// over. Stops at the first infeasibility.
    ///
    /// Every step is simulated, as the twin simulates it, even while the arm moves
    /// through free space and nothing else moves. Skipping those steps (putting the arm
    /// there at once) looked exact and was not: rapier's broad phase and sleep state
    /// remember how the arm came near a can, so a world that skipped the transit met the
    /// can a step apart from one that did not, and on a 0.05-friction table that moved
    /// where cans ended by centimetres (S5's first push under single-obstacle actions
    /// landed 158 mm from the plan in the twin; 1 mm now). It cost 40 % of an arm push.
    pub fn drive(&mut self, mut next: impl FnMut(&mut ShelfWorld) -> bool) -> PushOutcome {
        let start = self.wall_corners();
        let mut steps = 0;
        let mut failure = None;
        while next(self) {
            self.step();
            steps += 1;
            failure = self.check_feasibility(&start);
            if failure.is_some() {
                break;
            }
        }
        self.settle_and_report(&start, steps, failure, true)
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

fn dist(a: Vec2, b: Vec2) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}
