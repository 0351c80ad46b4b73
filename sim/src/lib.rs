//! The digital twin of the robot and the shelf: the shelf's rapier world in which the
//! Baxter arm's gripper and forearm are kinematic bodies placed, every step, by forward
//! kinematics of the joints.
//!
//! The joints follow the commanded positions as Baxter's position controller does: each
//! joint moves toward its command at no more than its URDF velocity limit. Like the real
//! robot, the twin stops following when commands stop: a command older than the timeout
//! (0.2 s) is no longer chased, the arm holds where it is. Time is the caller's: `step`
//! advances the twin by the physics time step, so a test can run it faster than real time.

use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};
use robot::Chain;
use shm_types::{arm, mode, role, JointCommand, JointState, TagPoses, WireError};
use world::physics::{KinematicId, PartShape};
use world::{Config, Scene, ShelfWorld};

/// The twin's tunables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwinOptions {
    /// A command older than this is no longer followed (s): Baxter's command timeout.
    pub command_timeout: f64,
    /// The gripper's closed fingers as a box beyond the tool frame: half extents along the
    /// tool's x, y, z (z along the fingers).
    pub finger_half: [f64; 3],
    /// The forearm as a cylinder from the w0 joint to the w2 joint.
    pub forearm_radius: f64,
}

impl Default for TwinOptions {
    fn default() -> Self {
        TwinOptions { command_timeout: 0.2, finger_half: [0.012, 0.04, 0.04], forearm_radius: 0.045 }
    }
}

/// Why a twin could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TwinError {
    #[error(transparent)]
    World(#[from] world::physics::WorldError),
    #[error("the initial joint {joint} = {value} is outside its limits")]
    JointOutOfLimits { joint: String, value: f64 },
}

pub struct Twin {
    world: ShelfWorld,
    arm: Chain<7>,
    side: u32,
    options: TwinOptions,
    joints: SVector<f64, 7>,
    velocities: SVector<f64, 7>,
    target: SVector<f64, 7>,
    /// Twin time (s) and when the last command arrived.
    now: f64,
    commanded_at: Option<f64>,
    fingers: KinematicId,
    forearm: KinematicId,
    /// Commands dropped because they failed validation or named the other arm.
    pub rejected: usize,
}

fn parts(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.i, q.j, q.k, q.w]
}

impl Twin {
    /// The twin of `scene` with the arm at `joints` (`side` an [`arm`] code).
    pub fn new(
        scene: &Scene,
        config: &Config,
        chain: Chain<7>,
        side: u32,
        joints: SVector<f64, 7>,
        options: TwinOptions,
    ) -> Result<Twin, TwinError> {
        if let Some((j, &v)) = chain.joints.iter().zip(joints.iter()).find(|(j, &v)| v < j.lower || v > j.upper) {
            return Err(TwinError::JointOutOfLimits { joint: j.name.clone(), value: v });
        }
        let mut world = ShelfWorld::new(scene, config)?;
        world.park_pusher();
        let (fingers_pose, forearm_pose, forearm_half) = link_poses(&chain, &joints, &options);
        let fingers = world.add_kinematic(
            PartShape::Box { half: options.finger_half },
            xyz(&fingers_pose),
            parts(&fingers_pose.rotation),
        );
        let forearm = world.add_kinematic(
            PartShape::Cylinder { radius: options.forearm_radius, half_length: forearm_half },
            xyz(&forearm_pose),
            parts(&forearm_pose.rotation),
        );
        Ok(Twin {
            world,
            arm: chain,
            side,
            options,
            joints,
            velocities: SVector::zeros(),
            target: joints,
            now: 0.0,
            commanded_at: None,
            fingers,
            forearm,
            rejected: 0,
        })
    }

    /// A command arrived (validated; one for the other arm is ignored and counted).
    pub fn command(&mut self, c: &JointCommand) -> Result<(), WireError> {
        c.validate().inspect_err(|_| self.rejected += 1)?;
        if c.arm != self.side {
            self.rejected += 1;
            return Ok(());
        }
        self.target =
            if c.mode == mode::HOLD { self.joints } else { self.arm.clamp_to_limits(SVector::from(c.positions)) };
        self.commanded_at = Some(self.now);
        Ok(())
    }

    /// Advances the twin by one physics step.
    pub fn step(&mut self) {
        let dt = self.world.dt();
        let fresh = self.commanded_at.is_some_and(|t| self.now - t <= self.options.command_timeout);
        let before = self.joints;
        if fresh {
            for k in 0..7 {
                let limit = self.arm.joints[k].velocity * dt;
                self.joints[k] += (self.target[k] - self.joints[k]).clamp(-limit, limit);
            }
        }
        self.velocities = (self.joints - before) / dt;
        let (f, a, _) = link_poses(&self.arm, &self.joints, &self.options);
        self.world.move_kinematic(self.fingers, xyz(&f), parts(&f.rotation));
        self.world.move_kinematic(self.forearm, xyz(&a), parts(&a.rotation));
        self.world.step();
        self.now += dt;
    }

    /// Twin time (s).
    pub fn now(&self) -> f64 {
        self.now
    }

    pub fn joints(&self) -> SVector<f64, 7> {
        self.joints
    }

    /// The tool frame's pose now.
    pub fn tool_pose(&self) -> Isometry3<f64> {
        self.arm.pose(&self.joints)
    }

    pub fn joint_state(&self, seq: u64) -> JointState {
        JointState {
            seq,
            stamp_ns: (self.now * 1e9) as u64,
            arm: self.side,
            _reserved: 0,
            positions: self.joints.into(),
            velocities: self.velocities.into(),
        }
    }

    /// Every object's true pose as a perception frame (the target first).
    pub fn ground_truth(&self, seq: u64) -> TagPoses {
        let mut f = TagPoses::empty(seq, (self.now * 1e9) as u64);
        for (k, o) in self.world.object_poses().iter().take(shm_types::MAX_TAGS).enumerate() {
            f.tags[k] = shm_types::Tag {
                id: o.id,
                role: if k == 0 { role::TARGET } else { role::OBSTACLE },
                x: o.position[0],
                y: o.position[1],
                z: o.z,
                yaw: o.yaw,
                quality: 1.0,
            };
            f.count = k as u32 + 1;
        }
        f
    }

    /// Moves every object by `offset` (a disturbance, for tests).
    pub fn disturb(&mut self, offset: [f64; 2]) {
        self.world.displace_objects(offset);
    }
}

/// The right arm code for [`Twin::new`].
pub const RIGHT: u32 = arm::RIGHT;

fn xyz(p: &Isometry3<f64>) -> [f64; 3] {
    [p.translation.x, p.translation.y, p.translation.z]
}

/// The fingers' box (centred beyond the tool frame) and the forearm's cylinder (from the
/// w0 joint to the w2 joint, its axis the part's z), and the cylinder's half length.
fn link_poses(chain: &Chain<7>, q: &SVector<f64, 7>, o: &TwinOptions) -> (Isometry3<f64>, Isometry3<f64>, f64) {
    let frames = chain.frames(q);
    let tool = chain.pose(q);
    // The fingers extend from the tool frame back toward the hand by their length.
    let fingers =
        tool * Isometry3::from_parts(Translation3::new(0.0, 0.0, -o.finger_half[2]), UnitQuaternion::identity());
    let (a, b) = (frames[4].translation.vector, frames[6].translation.vector);
    let axis = b - a;
    let length = axis.norm().max(1e-6);
    let rotation =
        UnitQuaternion::rotation_between(&Vector3::z(), &(axis / length)).unwrap_or_else(UnitQuaternion::identity);
    let middle = (a + b) / 2.0;
    (fingers, Isometry3::from_parts(Translation3::from(middle), rotation), length / 2.0)
}
