//! The digital twin of the robot and the shelf: the shelf's rapier world in which the
//! arm's body — forearm, wrist, hand, gripper and fingers, `robot::body::ArmBody`, the
//! same body the planner pushes with — is placed, every step, by forward kinematics of
//! the joints.
//!
//! The joints follow the commanded positions as Baxter's position controller does: each
//! joint moves toward its command at no more than its URDF velocity limit. A command's
//! positions are where the joints are to be one sender's cycle after it arrives
//! (`command_lead`), as the planner's world places the arm where it is to be at the end
//! of a step: with the executor at the physics rate the twin moves the arm exactly as the
//! planner's world did. Otherwise the command's velocity carries it to the end of each
//! step (for at most `feed_forward` seconds), so the arm moves smoothly whatever the
//! ratio of the command rate to the twin's step. Like the real
//! robot, the twin stops following when commands stop: a command older than the timeout
//! (0.2 s) is no longer chased, the arm holds where it is. Time is the caller's: `step`
//! advances the twin by the physics time step, so a test can run it faster than real time.
//!
//! The gripper's two finger boxes close together (the pushing finger) or open apart.
//! Closing with the target between the open fingers grasps it: the target becomes a body
//! the hand carries (rapier's contact model does not hold an object by friction between
//! two kinematic fingers). Opening again releases it.

pub mod cli;
use motion::ArmInWorld;
use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion};
use robot::body::ArmBody;
use robot::Chain;
use shm_types::{arm, gripper, mode, JointCommand, JointState, TagPoses, WireError};
use world::{Config, Scene, ShelfWorld};

/// A part of the twin's arm touching an object.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArmContact {
    /// The part's index in the body ([`Twin::part_names`]).
    pub part: usize,
    /// The object's id (the scene's).
    pub object: u32,
    /// How deep they overlap (m).
    pub depth: f64,
    /// The object's centre height now (m): a can carried up rises, a toppled one drops.
    pub object_z: f64,
}

/// The twin's tunables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TwinOptions {
    /// A command older than this is no longer followed (s): Baxter's command timeout.
    pub command_timeout: f64,
    /// How far ahead (s) a command's velocity carries its position between commands.
    pub feed_forward: f64,
    /// How long after it arrives a command's positions are meant for (s): the sender's
    /// cycle. The executor sends where the joints are to be at the end of its cycle, as
    /// the planner's world places the arm where it is to be at the end of a step.
    pub command_lead: f64,
}

impl Default for TwinOptions {
    fn default() -> Self {
        TwinOptions { command_timeout: 0.2, feed_forward: 0.05, command_lead: 0.01 }
    }
}

/// Why a twin could not be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TwinError {
    #[error(transparent)]
    World(#[from] world::physics::WorldError),
    #[error("the initial joint {joint} = {value} is outside its limits")]
    JointOutOfLimits { joint: String, value: f64 },
    #[error("the arm's body: {0}")]
    Body(#[from] robot::body::BodyError),
}

pub struct Twin {
    world: ShelfWorld,
    side: u32,
    options: TwinOptions,
    joints: SVector<f64, 7>,
    velocities: SVector<f64, 7>,
    target: SVector<f64, 7>,
    target_velocity: SVector<f64, 7>,
    /// Twin time (s) and when the last command arrived.
    now: f64,
    commanded_at: Option<f64>,
    body: ArmInWorld,
    gripper: u32,
    /// The target's pose in the tool frame while grasped.
    grasp: Option<Isometry3<f64>>,
    /// The target's centre height at rest.
    target_rest_z: f64,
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
        let body = ArmBody::baxter(&chain)?;
        let body = ArmInWorld::add(&mut world, chain, body, &joints, false);
        let target_rest_z = world.object_pose(0).map_or(0.0, |(p, _)| p[2]);
        Ok(Twin {
            world,
            side,
            options,
            joints,
            velocities: SVector::zeros(),
            target: joints,
            target_velocity: SVector::zeros(),
            now: 0.0,
            commanded_at: None,
            body,
            gripper: gripper::CLOSED,
            grasp: None,
            target_rest_z,
            rejected: 0,
        })
    }

    /// A command arrived (validated; one for the other arm is ignored and counted).
    pub fn command(&mut self, c: &JointCommand) -> Result<(), WireError> {
        self.command_at(c, self.now)
    }

    /// A command that arrived at twin time `at` (between two steps: a caller that runs
    /// the sender on a finer clock says when), from which its velocity carries it forward.
    pub fn command_at(&mut self, c: &JointCommand, at: f64) -> Result<(), WireError> {
        c.validate().inspect_err(|_| self.rejected += 1)?;
        if c.arm != self.side {
            self.rejected += 1;
            return Ok(());
        }
        (self.target, self.target_velocity) = if c.mode == mode::HOLD {
            (self.joints, SVector::zeros())
        } else {
            (self.body.chain.clamp_to_limits(SVector::from(c.positions)), SVector::from(c.velocities))
        };
        self.commanded_at = Some(if at.is_finite() { at.clamp(self.now - 1.0, self.now + 1.0) } else { self.now });
        if c.gripper != self.gripper {
            self.gripper = c.gripper;
            if c.gripper == gripper::OPEN {
                self.release();
            } else {
                self.try_grasp();
            }
        }
        Ok(())
    }

    /// Closing: the target is grasped when its centre lies between the open fingers, along
    /// their length, within half its height of the fingers' mid-plane.
    fn try_grasp(&mut self) {
        let Some((p, r)) = self.world.object_pose(0) else { return };
        let tool = self.body.chain.pose(&self.joints);
        let target = Isometry3::from_parts(
            Translation3::new(p[0], p[1], p[2]),
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r[3], r[0], r[1], r[2])),
        );
        let local = tool.inverse() * target;
        let c = local.translation.vector;
        if self.body.body.gripper.encloses([c.x, c.y, c.z]) {
            self.grasp = Some(local);
            self.world.carry_object(0, true);
        }
    }

    fn release(&mut self) {
        if self.grasp.take().is_some() {
            self.world.carry_object(0, false);
        }
    }

    /// Whether the target is in the hand.
    pub fn holding(&self) -> bool {
        self.grasp.is_some()
    }

    /// How far the target's centre is above where it rested (m).
    pub fn target_lift(&self) -> f64 {
        self.world.object_pose(0).map_or(0.0, |(p, _)| p[2] - self.target_rest_z)
    }

    /// Advances the twin by one physics step.
    pub fn step(&mut self) {
        let dt = self.world.dt();
        let fresh = self.commanded_at.is_some_and(|t| self.now - t <= self.options.command_timeout);
        let before = self.joints;
        if let (true, Some(at)) = (fresh, self.commanded_at) {
            // Where the command says the joints are by the end of this step: its positions
            // are for `command_lead` after it arrived, carried from there by its velocity
            // (back, when the step ends before then). When the sender's cycle is the step
            // and in phase with it, that is the commanded positions exactly.
            let lead = self.options.command_lead;
            let ahead = (self.now + dt - (at + lead)).clamp(-lead, self.options.feed_forward);
            // The two clocks are sums of different floats: within a nanosecond they agree.
            let ahead = if ahead.abs() < 1e-9 { 0.0 } else { ahead };
            let goal = self.body.chain.clamp_to_limits(self.target + self.target_velocity * ahead);
            for k in 0..7 {
                let limit = self.body.chain.joints[k].velocity * dt;
                let step = goal[k] - self.joints[k];
                // Within the limit the joint is where it was commanded, exactly: `a + (b - a)`
                // need not be `b` in floating point, and a last-bit difference in a joint
                // grows, on a low-friction table, into centimetres where a can ends (the
                // planner's world puts the arm at the commanded joints).
                self.joints[k] = if step.abs() <= limit { goal[k] } else { self.joints[k] + step.clamp(-limit, limit) };
            }
        }
        self.velocities = (self.joints - before) / dt;
        self.body.move_to(&mut self.world, &self.joints, self.gripper == gripper::OPEN);
        if let Some(local) = self.grasp {
            let carried = self.body.chain.pose(&self.joints) * local;
            self.world.move_object(0, xyz(&carried), parts(&carried.rotation));
        }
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
        self.body.chain.pose(&self.joints)
    }

    pub fn joint_state(&self, seq: u64) -> JointState {
        JointState {
            seq,
            stamp_ns: (self.now * 1e9) as u64,
            arm: self.side,
            robot_state: 0,
            positions: self.joints.into(),
            velocities: self.velocities.into(),
        }
    }

    /// Every object's true pose as a perception frame (the target first).
    pub fn ground_truth(&self, seq: u64) -> TagPoses {
        // An object that fell off the table is out of the camera's view: no tag.
        let floor = self.target_rest_z - 0.1;
        let poses = self.world.object_poses().into_iter().enumerate().filter(|(_, o)| o.z > floor);
        let seen = poses.map(|(index, o)| (o.id, index == 0, [o.position[0], o.position[1], o.z], o.yaw));
        TagPoses::of_objects(seq, (self.now * 1e9) as u64, seen)
    }

    /// Every part of the arm's body as the twin's world holds it now: position and unit
    /// quaternion (x, y, z, w), in the body's order.
    pub fn body_poses(&self) -> Vec<([f64; 3], [f64; 4])> {
        self.body.ids().iter().filter_map(|&id| self.world.kinematic_pose(id)).collect()
    }

    /// The names of the arm's parts, in the body's order: URDF links, `gripper`, and the
    /// fingers numbered (`finger 1`, `finger 2`) where a name repeats.
    pub fn part_names(&self) -> Vec<String> {
        let parts = &self.body.body.parts;
        let mut seen: Vec<&str> = Vec::with_capacity(parts.len());
        parts
            .iter()
            .map(|p| {
                let name = p.name.as_str();
                seen.push(name);
                let twins = parts.iter().filter(|q| q.name == name).count();
                if twins > 1 {
                    format!("{name} {}", seen.iter().filter(|&&n| n == name).count())
                } else {
                    name.to_string()
                }
            })
            .collect()
    }

    /// Which part of the arm touches which object now, into `out` (cleared first):
    /// what the arm pushes with, and what it should not touch.
    pub fn arm_contacts(&self, out: &mut Vec<ArmContact>) {
        out.clear();
        let mut contacts = Vec::new();
        self.world.kinematic_contacts(&mut contacts);
        if contacts.is_empty() {
            return;
        }
        let objects = self.world.object_poses();
        for c in &contacts {
            let (Some(part), Some(o)) = (self.body.ids().iter().position(|&id| id == c.body), objects.get(c.object))
            else {
                continue;
            };
            out.push(ArmContact { part, object: o.id, depth: c.depth, object_z: o.z });
        }
    }

    /// Moves every object by `offset`, or as much of it as keeps them out of the walls (a
    /// disturbance, for tests); returns the offset applied.
    pub fn disturb(&mut self, offset: [f64; 2]) -> [f64; 2] {
        self.world.displace_objects(offset)
    }

    /// Whether the whole of `offset` fits now: no object would move into a wall or the arm.
    pub fn disturbance_fits(&self, offset: [f64; 2]) -> bool {
        self.world.shift_fits(offset)
    }
}

/// The right arm code for [`Twin::new`].
pub const RIGHT: u32 = arm::RIGHT;

fn xyz(p: &Isometry3<f64>) -> [f64; 3] {
    [p.translation.x, p.translation.y, p.translation.z]
}
