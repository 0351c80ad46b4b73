//! Validation of every payload, called by every receiver before it uses a message.

use crate::messages::*;

/// Why a message was rejected: the message type, the field, and what is wrong. Made
/// without allocating (a receiver's loop may reject a message and go on).
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum WireError {
    #[error("{message}.{field}: {value} is not finite")]
    NotFinite { message: &'static str, field: Field, value: f64 },
    #[error("{message}.{field}: count {count} exceeds the {max} entries")]
    TooMany { message: &'static str, field: &'static str, count: u32, max: usize },
    #[error("{message}.{field}: unknown code {code}")]
    UnknownCode { message: &'static str, field: Field, code: u32 },
    #[error("{message}.{field}: {value} is outside [{min}, {max}]")]
    OutOfRange { message: &'static str, field: Field, value: f64, min: f64, max: f64 },
}

/// Where in a message, as it reads: `tags[3].role`, `actions[1].waypoints[3]`, `arm`.
/// Held inline (up to three names, each with an index or none): no allocation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Field {
    names: [&'static str; 3],
    /// `NO_INDEX` for a name without one.
    indices: [u32; 3],
    len: u8,
}

const NO_INDEX: u32 = u32::MAX;

impl Field {
    pub const fn of(name: &'static str) -> Field {
        Field { names: [name, "", ""], indices: [NO_INDEX; 3], len: 1 }
    }

    pub const fn at(name: &'static str, index: usize) -> Field {
        Field { names: [name, "", ""], indices: [index as u32, NO_INDEX, NO_INDEX], len: 1 }
    }

    /// A field inside this one (at most three deep; deeper names are dropped).
    pub const fn then(self, name: &'static str, index: Option<usize>) -> Field {
        let mut f = self;
        if (f.len as usize) < 3 {
            f.names[f.len as usize] = name;
            f.indices[f.len as usize] = match index {
                Some(i) => i as u32,
                None => NO_INDEX,
            };
            f.len += 1;
        }
        f
    }
}

impl std::fmt::Display for Field {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for k in 0..self.len as usize {
            if k > 0 {
                f.write_str(".")?;
            }
            f.write_str(self.names[k])?;
            if self.indices[k] != NO_INDEX {
                write!(f, "[{}]", self.indices[k])?;
            }
        }
        Ok(())
    }
}

fn finite(message: &'static str, field: Field, values: &[f64]) -> Result<(), WireError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(WireError::NotFinite { message, field, value }),
        None => Ok(()),
    }
}

/// Positions farther than this from the robot's base are not of this world (m): a wrong
/// unit or a corrupt value.
pub const MAX_DISTANCE: f64 = 10.0;
/// The longest an action's settling may take (s): the config's `physics.max_settle_time`
/// is at most this.
pub const MAX_SETTLE: f64 = 60.0;
/// Joint values beyond this are corrupt (rad or m); the arm's own limits are the
/// executor's to check.
pub const MAX_JOINT: f64 = 10.0;

fn within(message: &'static str, field: Field, values: &[f64], max: f64) -> Result<(), WireError> {
    finite(message, field, values)?;
    match values.iter().find(|v| v.abs() > max) {
        Some(&value) => Err(WireError::OutOfRange { message, field, value, min: -max, max }),
        None => Ok(()),
    }
}

fn count(message: &'static str, field: &'static str, count: u32, max: usize) -> Result<usize, WireError> {
    if count as usize > max {
        Err(WireError::TooMany { message, field, count, max })
    } else {
        Ok(count as usize)
    }
}

fn code(message: &'static str, field: Field, code: u32, known: &[u32]) -> Result<(), WireError> {
    if known.contains(&code) {
        Ok(())
    } else {
        Err(WireError::UnknownCode { message, field, code })
    }
}

impl TagPoses {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "TagPoses";
        let n = count(M, "count", self.count, MAX_TAGS)?;
        for (i, t) in self.tags[..n].iter().enumerate() {
            code(M, Field::at("tags", i).then("role", None), t.role, &[role::TARGET, role::OBSTACLE, role::WALL])?;
            finite(M, Field::at("tags", i), &[t.yaw, t.quality])?;
            if t.flags & !tag_flags::ALL != 0 {
                return Err(WireError::UnknownCode {
                    message: M,
                    field: Field::at("tags", i).then("flags", None),
                    code: t.flags,
                });
            }
            within(M, Field::at("tags", i), &[t.x, t.y, t.z], MAX_DISTANCE)?;
            if !(0.0..=1.0).contains(&t.quality) {
                return Err(WireError::OutOfRange {
                    message: M,
                    field: Field::at("tags", i).then("quality", None),
                    value: t.quality,
                    min: 0.0,
                    max: 1.0,
                });
            }
        }
        Ok(())
    }
}

impl Plan {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "Plan";
        let n = count(M, "count", self.count, MAX_ACTIONS)?;
        code(M, Field::of("success"), self.success, &[0, 1])?;
        let s = count(M, "start_count", self.start_count, MAX_OBJECTS)?;
        for (k, e) in self.start[..s].iter().enumerate() {
            finite(M, Field::at("start", k).then("yaw", None), &[e.yaw])?;
            within(M, Field::at("start", k), &[e.x, e.y], MAX_DISTANCE)?;
        }
        for (i, a) in self.actions[..n].iter().enumerate() {
            let w = count(M, "actions[].waypoint_count", a.waypoint_count, MAX_WAYPOINTS)?;
            let o = count(M, "actions[].object_count", a.object_count, MAX_OBJECTS)?;
            finite(M, Field::at("actions", i).then("yaw", None), &[a.yaw])?;
            let settle = Field::at("actions", i).then("settle", None);
            finite(M, settle, &[a.settle])?;
            if !(0.0..=MAX_SETTLE).contains(&a.settle) {
                return Err(WireError::OutOfRange {
                    message: M,
                    field: settle,
                    value: a.settle,
                    min: 0.0,
                    max: MAX_SETTLE,
                });
            }
            for (k, p) in a.waypoints[..w].iter().enumerate() {
                within(M, Field::at("actions", i).then("waypoints", Some(k)), p, MAX_DISTANCE)?;
            }
            for (k, e) in a.expected[..o].iter().enumerate() {
                finite(M, Field::at("actions", i).then("expected", Some(k)).then("yaw", None), &[e.yaw])?;
                within(M, Field::at("actions", i).then("expected", Some(k)), &[e.x, e.y], MAX_DISTANCE)?;
            }
        }
        Ok(())
    }
}

impl JointCommand {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "JointCommand";
        code(M, Field::of("arm"), self.arm, &[arm::LEFT, arm::RIGHT])?;
        code(M, Field::of("mode"), self.mode, &[mode::POSITION, mode::HOLD])?;
        code(M, Field::of("gripper"), self.gripper, &[gripper::CLOSED, gripper::OPEN])?;
        within(M, Field::of("positions"), &self.positions, MAX_JOINT)?;
        finite(M, Field::of("velocities"), &self.velocities)?;
        finite(M, Field::of("accelerations"), &self.accelerations)
    }
}

impl JointState {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "JointState";
        code(M, Field::of("arm"), self.arm, &[arm::LEFT, arm::RIGHT])?;
        let robot = [robot_state::READY, robot_state::DISABLED, robot_state::STOPPED, robot_state::ERROR];
        code(M, Field::of("robot_state"), self.robot_state, &robot)?;
        within(M, Field::of("positions"), &self.positions, MAX_JOINT)?;
        finite(M, Field::of("velocities"), &self.velocities)
    }
}

impl ExecutorStatus {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "ExecutorStatus";
        code(
            M,
            Field::of("state"),
            self.state,
            &[state::IDLE, state::EXECUTING, state::HOLDING, state::DONE, state::FAILED],
        )?;
        count(M, "action_index", self.action_index, MAX_ACTIONS)?;
        count(M, "action_count", self.action_count, MAX_ACTIONS)?;
        code(
            M,
            Field::of("hold"),
            self.hold,
            &[
                hold::NONE,
                hold::NO_PLAN,
                hold::STALE_PERCEPTION,
                hold::INVALID_MESSAGE,
                hold::NO_TRAJECTORY,
                hold::UNREACHABLE,
                hold::STALE_JOINTS,
                hold::ROBOT_NOT_READY,
            ],
        )?;
        finite(M, Field::of("max_drift"), &[self.max_drift])
    }
}

impl ReplanRequest {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "ReplanRequest";
        code(
            M,
            Field::of("reason"),
            self.reason,
            &[reason::DRIFT, reason::PATH_NOT_CLEAR, reason::OPERATOR, reason::NO_PLAN, reason::WORLD_CHANGED],
        )?;
        code(M, Field::of("has_tip"), self.has_tip, &[0, 1])?;
        finite(M, Field::of("drift"), &[self.drift])?;
        within(M, Field::of("tip"), &self.tip, MAX_DISTANCE)
    }
}
