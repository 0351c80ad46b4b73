//! Validation of every payload, called by every receiver before it uses a message.

use crate::messages::*;

/// Why a message was rejected: the message type, the field, and what is wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum WireError {
    #[error("{message}.{field}: {value} is not finite")]
    NotFinite { message: &'static str, field: String, value: f64 },
    #[error("{message}.{field}: count {count} exceeds the {max} entries")]
    TooMany { message: &'static str, field: &'static str, count: u32, max: usize },
    #[error("{message}.{field}: unknown code {code}")]
    UnknownCode { message: &'static str, field: String, code: u32 },
    #[error("{message}.{field}: {value} is outside [{min}, {max}]")]
    OutOfRange { message: &'static str, field: String, value: f64, min: f64, max: f64 },
}

fn finite(message: &'static str, field: impl Fn() -> String, values: &[f64]) -> Result<(), WireError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(WireError::NotFinite { message, field: field(), value }),
        None => Ok(()),
    }
}

/// Positions farther than this from the robot's base are not of this world (m): a wrong
/// unit or a corrupt value.
pub const MAX_DISTANCE: f64 = 10.0;
/// Joint values beyond this are corrupt (rad or m); the arm's own limits are the
/// executor's to check.
pub const MAX_JOINT: f64 = 10.0;

fn within(message: &'static str, field: impl Fn() -> String, values: &[f64], max: f64) -> Result<(), WireError> {
    finite(message, &field, values)?;
    match values.iter().find(|v| v.abs() > max) {
        Some(&value) => Err(WireError::OutOfRange { message, field: field(), value, min: -max, max }),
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

fn code(message: &'static str, field: impl Fn() -> String, code: u32, known: &[u32]) -> Result<(), WireError> {
    if known.contains(&code) {
        Ok(())
    } else {
        Err(WireError::UnknownCode { message, field: field(), code })
    }
}

impl TagPoses {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "TagPoses";
        let n = count(M, "count", self.count, MAX_TAGS)?;
        for (i, t) in self.tags[..n].iter().enumerate() {
            code(M, || format!("tags[{i}].role"), t.role, &[role::TARGET, role::OBSTACLE, role::WALL])?;
            finite(M, || format!("tags[{i}]"), &[t.yaw, t.quality])?;
            within(M, || format!("tags[{i}]"), &[t.x, t.y, t.z], MAX_DISTANCE)?;
            if !(0.0..=1.0).contains(&t.quality) {
                return Err(WireError::OutOfRange {
                    message: M,
                    field: format!("tags[{i}].quality"),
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
        code(M, || "success".into(), self.success, &[0, 1])?;
        for (i, a) in self.actions[..n].iter().enumerate() {
            let w = count(M, "actions[].waypoint_count", a.waypoint_count, MAX_WAYPOINTS)?;
            let o = count(M, "actions[].object_count", a.object_count, MAX_OBJECTS)?;
            finite(M, || format!("actions[{i}].yaw"), &[a.yaw])?;
            for (k, p) in a.waypoints[..w].iter().enumerate() {
                within(M, || format!("actions[{i}].waypoints[{k}]"), p, MAX_DISTANCE)?;
            }
            for (k, e) in a.expected[..o].iter().enumerate() {
                finite(M, || format!("actions[{i}].expected[{k}].yaw"), &[e.yaw])?;
                within(M, || format!("actions[{i}].expected[{k}]"), &[e.x, e.y], MAX_DISTANCE)?;
            }
        }
        Ok(())
    }
}

impl JointCommand {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "JointCommand";
        code(M, || "arm".into(), self.arm, &[arm::LEFT, arm::RIGHT])?;
        code(M, || "mode".into(), self.mode, &[mode::POSITION, mode::HOLD])?;
        code(M, || "gripper".into(), self.gripper, &[gripper::CLOSED, gripper::OPEN])?;
        within(M, || "positions".into(), &self.positions, MAX_JOINT)?;
        finite(M, || "velocities".into(), &self.velocities)?;
        finite(M, || "accelerations".into(), &self.accelerations)
    }
}

impl JointState {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "JointState";
        code(M, || "arm".into(), self.arm, &[arm::LEFT, arm::RIGHT])?;
        within(M, || "positions".into(), &self.positions, MAX_JOINT)?;
        finite(M, || "velocities".into(), &self.velocities)
    }
}

impl ExecutorStatus {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "ExecutorStatus";
        code(
            M,
            || "state".into(),
            self.state,
            &[state::IDLE, state::EXECUTING, state::HOLDING, state::DONE, state::FAILED],
        )?;
        count(M, "action_index", self.action_index, MAX_ACTIONS)?;
        count(M, "action_count", self.action_count, MAX_ACTIONS)?;
        code(
            M,
            || "hold".into(),
            self.hold,
            &[
                hold::NONE,
                hold::NO_PLAN,
                hold::STALE_PERCEPTION,
                hold::INVALID_MESSAGE,
                hold::NO_TRAJECTORY,
                hold::UNREACHABLE,
            ],
        )?;
        finite(M, || "max_drift".into(), &[self.max_drift])
    }
}

impl ReplanRequest {
    pub fn validate(&self) -> Result<(), WireError> {
        const M: &str = "ReplanRequest";
        code(
            M,
            || "reason".into(),
            self.reason,
            &[reason::DRIFT, reason::PATH_NOT_CLEAR, reason::OPERATOR, reason::NO_PLAN],
        )?;
        code(M, || "has_tip".into(), self.has_tip, &[0, 1])?;
        finite(M, || "drift".into(), &[self.drift])?;
        within(M, || "tip".into(), &self.tip, MAX_DISTANCE)
    }
}
