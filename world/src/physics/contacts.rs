//! Which kinematic body touches which object: what the arm is pushing with, now.

use super::shelf_world::{KinematicId, ShelfWorld};

/// A kinematic body in contact with an object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KinematicContact {
    pub body: KinematicId,
    /// The object's index (the target is 0), as in [`ShelfWorld::object_pose`].
    pub object: usize,
    /// How deep the two overlap at their deepest point (m, ≥ 0).
    pub depth: f64,
}

impl ShelfWorld {
    /// Every kinematic body touching an object after the last step, into `out` (cleared
    /// first), in the order the bodies were added. Allocation-free once `out` has room.
    pub fn kinematic_contacts(&self, out: &mut Vec<KinematicContact>) {
        out.clear();
        let p = &self.physics;
        for (k, &(_, collider)) in self.kinematic.iter().enumerate() {
            for pair in p.narrow_phase.contact_pairs_with(collider) {
                let Some((_, contact)) = pair.find_deepest_contact() else { continue };
                if contact.dist > 0.0 {
                    continue;
                }
                let other = if pair.collider1 == collider { pair.collider2 } else { pair.collider1 };
                let parent = p.colliders.get(other).and_then(|c| c.parent());
                let Some(object) = self.objects.iter().position(|o| Some(o.handle) == parent) else { continue };
                out.push(KinematicContact { body: KinematicId(k), object, depth: -contact.dist as f64 });
            }
        }
    }
}
