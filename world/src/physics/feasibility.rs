//! Why a push is infeasible, and the checks that find out.

use super::shelf_world::ShelfWorld;
use rapier3d::prelude::*;
use serde::Serialize;

/// The first reason a push failed.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum Infeasibility {
    /// A wall moved by more than the tolerance (m).
    WallMoved { wall: String, displacement: f64 },
    /// An object fell off the table.
    ObjectFell { id: u32 },
    /// An object's axis tilted more than the topple angle.
    ObjectToppled { id: u32, tilt_deg: f64 },
    /// The pusher dug into an object that could not give way (m of overlap).
    PusherBlocked { id: u32, penetration: f64 },
    /// The objects were still moving when the settling time ran out (s).
    NotSettled { after: f64 },
    /// The arm cannot make the motion (out of reach, a joint limit, a branch change).
    Unreachable { why: String },
}

impl Infeasibility {
    /// The reason's name, as in JSON: wall_moved, object_fell, object_toppled, pusher_blocked, not_settled, unreachable.
    pub fn kind(&self) -> &'static str {
        match self {
            Infeasibility::WallMoved { .. } => "wall_moved",
            Infeasibility::ObjectFell { .. } => "object_fell",
            Infeasibility::ObjectToppled { .. } => "object_toppled",
            Infeasibility::PusherBlocked { .. } => "pusher_blocked",
            Infeasibility::NotSettled { .. } => "not_settled",
            Infeasibility::Unreachable { .. } => "unreachable",
        }
    }
}

impl std::fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Infeasibility::WallMoved { wall, displacement } => {
                write!(f, "the {wall} wall moved by {:.1} mm", displacement * 1e3)
            }
            Infeasibility::ObjectFell { id } => write!(f, "object {id} fell off the table"),
            Infeasibility::ObjectToppled { id, tilt_deg } => write!(f, "object {id} toppled (tilted {tilt_deg:.0}°)"),
            Infeasibility::PusherBlocked { id, penetration } => {
                write!(f, "the pusher was blocked by object {id} ({:.1} mm overlap)", penetration * 1e3)
            }
            Infeasibility::NotSettled { after } => write!(f, "objects still moving after {after:.1} s of settling"),
            Infeasibility::Unreachable { why } => write!(f, "the arm cannot make the motion: {why}"),
        }
    }
}

/// The eight corners of every wall, where a push began.
pub(crate) type WallCorners = Vec<[Vector; 8]>;

impl ShelfWorld {
    pub(crate) fn wall_corners(&self) -> WallCorners {
        self.walls
            .iter()
            .map(|w| {
                let pose = self.physics.bodies[w.handle].position();
                let h = w.half;
                std::array::from_fn(|i| {
                    let sign = |bit: usize| if i >> bit & 1 == 1 { 1.0 } else { -1.0 };
                    pose.transform_point(super::shelf_world::v3(sign(0) * h[0], sign(1) * h[1], sign(2) * h[2]))
                })
            })
            .collect()
    }

    /// The largest corner displacement of each wall since `start`.
    pub(crate) fn wall_displacements(&self, start: &WallCorners) -> Vec<f64> {
        self.wall_corners()
            .iter()
            .zip(start)
            .map(|(now, then)| now.iter().zip(then).map(|(a, b)| (*a - *b).length() as f64).fold(0.0, f64::max))
            .collect()
    }

    /// The first infeasibility in the current state, if any.
    pub(crate) fn check_feasibility(&self, start: &WallCorners) -> Option<Infeasibility> {
        let f = &self.config.feasibility;
        for (w, d) in self.walls.iter().zip(self.wall_displacements(start)) {
            if d > f.wall_displacement {
                return Some(Infeasibility::WallMoved { wall: w.name.clone(), displacement: d });
            }
        }
        let cos_topple = libm::cos(f.topple_angle_deg.to_radians());
        for o in &self.objects {
            let body = &self.physics.bodies[o.handle];
            let t = body.translation();
            let (x, y, z) = (t.x as f64, t.y as f64, t.z as f64);
            let off_table = x < self.table_x[0] || x > self.table_x[1] || y < self.table_y[0] || y > self.table_y[1];
            if off_table || z < o.rest_z - f.fall_depth {
                return Some(Infeasibility::ObjectFell { id: o.id });
            }
            let up = (body.rotation() * Vector::Z).z as f64;
            if up < cos_topple {
                return Some(Infeasibility::ObjectToppled {
                    id: o.id,
                    tilt_deg: libm::acos(up.clamp(-1.0, 1.0)).to_degrees(),
                });
            }
        }
        self.pusher_blocked()
    }

    fn pusher_blocked(&self) -> Option<Infeasibility> {
        let limit = self.config.feasibility.blocked_penetration;
        let np = &self.physics.narrow_phase;
        let pushers = std::iter::once(self.pusher_collider).chain(self.kinematic.iter().map(|&(_, c)| c));
        for pusher in pushers {
            for pair in np.contact_pairs_with(pusher) {
                let Some((_, contact)) = pair.find_deepest_contact() else { continue };
                let penetration = -contact.dist as f64;
                if penetration > limit {
                    let other = if pair.collider1 == pusher { pair.collider2 } else { pair.collider1 };
                    let parent = self.physics.colliders.get(other).and_then(|c| c.parent());
                    let id = self.objects.iter().find(|o| Some(o.handle) == parent).map_or(u32::MAX, |o| o.id);
                    return Some(Infeasibility::PusherBlocked { id, penetration });
                }
            }
        }
        None
    }

    /// Every object slower than the settling thresholds.
    pub(crate) fn settled(&self) -> bool {
        let p = &self.config.physics;
        self.objects.iter().all(|o| {
            let b = &self.physics.bodies[o.handle];
            (b.linvel().length() as f64) < p.settle_linear_speed
                && (b.angvel().length() as f64) < p.settle_angular_speed
        })
    }
}
