//! The payloads.

use iceoryx2::prelude::ZeroCopySend;

/// Tags a `TagPoses` holds at most.
pub const MAX_TAGS: usize = 64;
/// Actions a `Plan` holds at most.
pub const MAX_ACTIONS: usize = 32;
/// Waypoints of one action at most (a start and up to seven segment ends).
pub const MAX_WAYPOINTS: usize = 8;
/// Objects a plan's expected state holds at most: the target and 64 obstacles.
pub const MAX_OBJECTS: usize = 65;
/// Joints of one arm.
pub const ARM_JOINTS: usize = 7;

/// `Tag::role` codes.
pub mod role {
    pub const TARGET: u32 = 0;
    pub const OBSTACLE: u32 = 1;
    pub const WALL: u32 = 2;
}

/// `Tag::flags` bits.
pub mod tag_flags {
    /// Not seen in the latest frames: the pose is the last one seen (a camera's tag
    /// hidden under the arm). Consumers that measure motion skip it.
    pub const STALE: u32 = 1;
    /// Every bit defined.
    pub const ALL: u32 = STALE;
}

/// `JointCommand::arm` and `JointState::arm` codes.
pub mod arm {
    pub const LEFT: u32 = 0;
    pub const RIGHT: u32 = 1;
}

/// `JointCommand::mode` codes.
pub mod mode {
    /// Follow the positions (velocities and accelerations are feed-forward).
    pub const POSITION: u32 = 0;
    /// Hold the current position.
    pub const HOLD: u32 = 1;
}

/// `JointCommand::gripper` codes.
pub mod gripper {
    /// Fingers closed: the pushing finger, or holding a grasped object.
    pub const CLOSED: u32 = 0;
    pub const OPEN: u32 = 1;
}

/// `ExecutorStatus::hold` codes: why the executor holds.
pub mod hold {
    pub const NONE: u32 = 0;
    /// No plan yet, or waiting for the answer to a replan request.
    pub const NO_PLAN: u32 = 1;
    /// The latest perception frame is older than the staleness limit (0.5 s).
    pub const STALE_PERCEPTION: u32 = 2;
    /// The last message received failed validation.
    pub const INVALID_MESSAGE: u32 = 3;
    /// The trajectory generator found no profile (the arm stops).
    pub const NO_TRAJECTORY: u32 = 4;
    /// A motion of the plan is out of the arm's reach.
    pub const UNREACHABLE: u32 = 5;
    /// The arm's joint states are older than the staleness limit (0.1 s).
    pub const STALE_JOINTS: u32 = 6;
    /// The robot reports itself disabled, e-stopped or in error.
    pub const ROBOT_NOT_READY: u32 = 7;

    /// What a hold code means, for people ("" for none or an unknown code).
    pub fn name(code: u32) -> &'static str {
        match code {
            NO_PLAN => "waiting for a plan",
            STALE_PERCEPTION => "perception stale",
            INVALID_MESSAGE => "a message was rejected",
            NO_TRAJECTORY => "no trajectory",
            UNREACHABLE => "failed",
            STALE_JOINTS => "joint states stale",
            ROBOT_NOT_READY => "robot not ready",
            _ => "",
        }
    }
}

/// `JointState::robot_state` codes: what the robot says of itself.
pub mod robot_state {
    /// Enabled and ready to move (the twin always is).
    pub const READY: u32 = 0;
    pub const DISABLED: u32 = 1;
    /// E-stopped: the button, or a fault.
    pub const STOPPED: u32 = 2;
    pub const ERROR: u32 = 3;

    /// For people.
    pub fn name(code: u32) -> &'static str {
        match code {
            READY => "ready",
            DISABLED => "disabled",
            STOPPED => "e-stopped",
            _ => "in error",
        }
    }
}

/// `ExecutorStatus::state` codes.
pub mod state {
    pub const IDLE: u32 = 0;
    pub const EXECUTING: u32 = 1;
    pub const HOLDING: u32 = 2;
    pub const DONE: u32 = 3;
    pub const FAILED: u32 = 4;

    /// A state code's name, as the recordings write it (an unknown code is "failed").
    pub fn name(code: u32) -> &'static str {
        match code {
            IDLE => "idle",
            EXECUTING => "executing",
            HOLDING => "holding",
            DONE => "done",
            _ => "failed",
        }
    }
}

/// `ReplanRequest::reason` codes.
pub mod reason {
    pub const DRIFT: u32 = 0;
    pub const PATH_NOT_CLEAR: u32 = 1;
    pub const OPERATOR: u32 = 2;
    /// The executor has no plan (it started after the planner's first one, or the
    /// planner restarted).
    pub const NO_PLAN: u32 = 3;
    /// Before the plan's first push, perception sees the objects elsewhere than the frame
    /// the plan was made from (something moved while it was made).
    pub const WORLD_CHANGED: u32 = 4;
}

/// One detected tag: an object or a wall, in the robot's base frame (m, rad).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, ZeroCopySend)]
#[type_name("phim::Tag")]
pub struct Tag {
    pub id: u32,
    /// A [`role`] code.
    pub role: u32,
    /// The object's centre, not the tag's: a source that sees a tag on an object's top
    /// (a camera) reports the centre below it. The planner reads z to tell a standing
    /// object from a toppled one.
    pub x: f64,
    pub y: f64,
    pub z: f64,
    /// Rotation about z (rad).
    pub yaw: f64,
    /// Detection quality in [0, 1].
    pub quality: f64,
    /// [`tag_flags`] bits.
    pub flags: u32,
    pub _reserved: u32,
}

/// What perception sees, one frame.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("phim::TagPoses")]
pub struct TagPoses {
    /// Increases by one per frame published.
    pub seq: u64,
    /// Capture time (ns, the publisher's monotonic clock).
    pub stamp_ns: u64,
    /// Valid entries of `tags`.
    pub count: u32,
    pub _reserved: u32,
    pub tags: [Tag; MAX_TAGS],
}

/// An object's planar pose.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, ZeroCopySend)]
#[type_name("phim::ObjectPose")]
pub struct ObjectPose {
    pub id: u32,
    pub _reserved: u32,
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

/// One push of a plan: the tip's waypoints and the poses the simulation expects after it.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("phim::PlanAction")]
pub struct PlanAction {
    /// Valid entries of `waypoints` (the start, then each segment's end).
    pub waypoint_count: u32,
    /// Valid entries of `expected`.
    pub object_count: u32,
    /// The stick's heading (rad).
    pub yaw: f64,
    /// How long the objects took to come to rest after the action in the planner's world
    /// (s): the executor holds the arm still at least this long before it moves on.
    pub settle: f64,
    pub waypoints: [[f64; 2]; MAX_WAYPOINTS],
    pub expected: [ObjectPose; MAX_OBJECTS],
}

/// A plan.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, ZeroCopySend)]
#[type_name("phim::Plan")]
pub struct Plan {
    /// Increases by one per plan published.
    pub id: u64,
    /// The `TagPoses::seq` it was made from.
    pub perception_seq: u64,
    /// Valid entries of `actions`.
    pub count: u32,
    /// 1 when the planner found a plan, 0 when it found none (then `count` is 0).
    pub success: u32,
    /// The `ReplanRequest::seq` this plan answers; 0 for a plan made unasked.
    pub replan_seq: u64,
    /// Valid entries of `start`.
    pub start_count: u32,
    pub _reserved: u32,
    /// The objects' poses the plan was made on, the target first: before its first push
    /// the executor compares them with what perception sees, and plans again where the
    /// world changed while the plan was made.
    pub start: [ObjectPose; MAX_OBJECTS],
    pub actions: [PlanAction; MAX_ACTIONS],
}

/// One control cycle's command to an arm.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, ZeroCopySend)]
#[type_name("phim::JointCommand")]
pub struct JointCommand {
    pub seq: u64,
    pub stamp_ns: u64,
    /// An [`arm`] code.
    pub arm: u32,
    /// A [`mode`] code.
    pub mode: u32,
    /// A [`gripper`] code.
    pub gripper: u32,
    pub _reserved: u32,
    pub positions: [f64; ARM_JOINTS],
    pub velocities: [f64; ARM_JOINTS],
    pub accelerations: [f64; ARM_JOINTS],
}

/// An arm's measured joints.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, ZeroCopySend)]
#[type_name("phim::JointState")]
pub struct JointState {
    pub seq: u64,
    pub stamp_ns: u64,
    pub arm: u32,
    /// A [`robot_state`] code: the executor holds unless the robot is READY.
    pub robot_state: u32,
    pub positions: [f64; ARM_JOINTS],
    pub velocities: [f64; ARM_JOINTS],
}

/// What the executor is doing.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, ZeroCopySend)]
#[type_name("phim::ExecutorStatus")]
pub struct ExecutorStatus {
    pub stamp_ns: u64,
    pub plan_id: u64,
    /// A [`state`] code.
    pub state: u32,
    /// The action being executed (or next).
    pub action_index: u32,
    /// Actions in the plan.
    pub action_count: u32,
    /// A [`hold`] code: why the arm holds (when `state` is HOLDING).
    pub hold: u32,
    /// Replans asked for so far (drift or a blocked path; not the requests for a first plan).
    pub replans: u32,
    /// Messages rejected by validation so far.
    pub rejected: u32,
    /// The largest distance of an object from where the plan expected it (m), measured
    /// after the last completed action.
    pub max_drift: f64,
}

/// The executor asks the planner for a new plan.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, ZeroCopySend)]
#[type_name("phim::ReplanRequest")]
pub struct ReplanRequest {
    pub seq: u64,
    pub stamp_ns: u64,
    /// A [`reason`] code.
    pub reason: u32,
    /// 1 when `tip` holds where the gripper's tip is: the new plan starts there.
    pub has_tip: u32,
    /// The drift that triggered it (m).
    pub drift: f64,
    /// The plan being executed.
    pub plan_id: u64,
    /// The gripper tip's position in the table plane (m, base frame).
    pub tip: [f64; 2],
}

impl PlanAction {
    /// No waypoints, no expected poses.
    pub const EMPTY: PlanAction = PlanAction {
        waypoint_count: 0,
        object_count: 0,
        yaw: 0.0,
        settle: 0.0,
        waypoints: [[0.0; 2]; MAX_WAYPOINTS],
        expected: [ObjectPose { id: 0, _reserved: 0, x: 0.0, y: 0.0, yaw: 0.0 }; MAX_OBJECTS],
    };
}

impl Plan {
    /// A plan of no actions that is no plan (`success` 0).
    pub fn empty(id: u64, perception_seq: u64) -> Plan {
        Plan {
            id,
            perception_seq,
            count: 0,
            success: 0,
            replan_seq: 0,
            start_count: 0,
            _reserved: 0,
            start: [ObjectPose { id: 0, _reserved: 0, x: 0.0, y: 0.0, yaw: 0.0 }; MAX_OBJECTS],
            actions: [PlanAction::EMPTY; MAX_ACTIONS],
        }
    }
}

impl TagPoses {
    /// An empty frame.
    pub fn empty(seq: u64, stamp_ns: u64) -> TagPoses {
        TagPoses { seq, stamp_ns, count: 0, _reserved: 0, tags: [Tag::default(); MAX_TAGS] }
    }

    /// The valid tags.
    pub fn tags(&self) -> &[Tag] {
        &self.tags[..(self.count as usize).min(MAX_TAGS)]
    }

    /// A frame that sees every object perfectly: one tag per `(id, is the target,
    /// [x, y, z] of its centre, yaw)`, the first [`MAX_TAGS`] of them.
    pub fn of_objects(
        seq: u64,
        stamp_ns: u64,
        objects: impl IntoIterator<Item = (u32, bool, [f64; 3], f64)>,
    ) -> TagPoses {
        let mut f = TagPoses::empty(seq, stamp_ns);
        for (k, (id, target, [x, y, z], yaw)) in objects.into_iter().take(MAX_TAGS).enumerate() {
            let role = if target { role::TARGET } else { role::OBSTACLE };
            f.tags[k] = Tag { id, role, x, y, z, yaw, quality: 1.0, ..Tag::default() };
            f.count = k as u32 + 1;
        }
        f
    }
}
