//! The arm's body in a shelf world: its parts as kinematic bodies placed by forward
//! kinematics, and a motion run through the world's physics (what the planner predicts).

use crate::joint_path::Joints;
use crate::segment::{JointLimits, Sampler, Segment};
use nalgebra::Isometry3;
use robot::body::{ArmBody, PartShape};
use robot::Chain;
use world::physics::{KinematicId, PartShape as WorldShape, PushOutcome};
use world::ShelfWorld;

fn world_shape(shape: PartShape) -> WorldShape {
    match shape {
        PartShape::Box { half } => WorldShape::Box { half },
        PartShape::Cylinder { radius, half_length } => WorldShape::Cylinder { radius, half_length },
        PartShape::Ball { radius } => WorldShape::Ball { radius },
    }
}

fn parts(p: &Isometry3<f64>) -> ([f64; 3], [f64; 4]) {
    let (t, r) = (p.translation.vector, p.rotation);
    ([t.x, t.y, t.z], [r.i, r.j, r.k, r.w])
}

/// The arm's parts in one world.
#[derive(Clone, Debug)]
pub struct ArmInWorld {
    pub chain: Chain<7>,
    pub body: ArmBody,
    ids: Vec<KinematicId>,
    poses: Vec<Isometry3<f64>>,
}

impl ArmInWorld {
    /// Adds the body's parts to `world` at the joints `q`.
    pub fn add(world: &mut ShelfWorld, chain: Chain<7>, body: ArmBody, q: &Joints, open: bool) -> ArmInWorld {
        let mut poses = vec![Isometry3::identity(); body.parts.len()];
        body.poses(&chain, q, open, &mut poses);
        let ids = body
            .parts
            .iter()
            .zip(&poses)
            .map(|(part, pose)| {
                let (t, r) = parts(pose);
                world.add_kinematic(world_shape(part.shape), t, r)
            })
            .collect();
        ArmInWorld { chain, body, ids, poses }
    }

    /// The parts' poses for `q` (computed into a buffer of their own: no allocation).
    pub fn poses(&mut self, q: &Joints, open: bool) -> &[Isometry3<f64>] {
        self.body.poses(&self.chain, q, open, &mut self.poses);
        &self.poses
    }

    /// The parts to be at `q` after the next physics step.
    pub fn move_to(&mut self, world: &mut ShelfWorld, q: &Joints, open: bool) {
        self.body.poses(&self.chain, q, open, &mut self.poses);
        for (id, pose) in self.ids.iter().zip(&self.poses) {
            let (t, r) = parts(pose);
            world.move_kinematic(*id, t, r);
        }
    }

    /// The parts at `q` at once.
    pub fn place(&mut self, world: &mut ShelfWorld, q: &Joints, open: bool) {
        self.body.poses(&self.chain, q, open, &mut self.poses);
        for (id, pose) in self.ids.iter().zip(&self.poses) {
            let (t, r) = parts(pose);
            world.place_kinematic(*id, t, r);
        }
    }

    /// The world's ids of the parts, in the body's order.
    pub fn ids(&self) -> &[KinematicId] {
        &self.ids
    }

    /// Runs `segments` through the world's physics at its time step, then lets the scene
    /// settle: the outcome of executing them. `phase` is where in a step each segment
    /// begins ([`Sampler::with_phase`]; 0 for on a step). An error when a joint move has
    /// no trajectory (limits that cannot be met).
    pub fn run(
        &mut self,
        world: &mut ShelfWorld,
        segments: &[Segment],
        limits: JointLimits,
        phase: f64,
    ) -> Result<PushOutcome, otg::OtgError> {
        let mut sampler = Sampler::new(segments, limits, world.dt()).with_phase(phase);
        let mut error = None;
        let outcome = world.drive(|w| match sampler.next_sample() {
            Ok(Some(sample)) => {
                self.move_to(w, &sample.q, sample.open);
                true
            }
            Ok(None) => false,
            Err(e) => {
                error = Some(e);
                false
            }
        });
        match error {
            Some(e) => Err(e),
            None => Ok(outcome),
        }
    }
}
