//! Why the arm holds still, and the rule that decides it each cycle.
//!
//! The wire's codes (`shm_types::hold`) appear only where the status is written.

use shm_types::hold;

/// Why the arm holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
    /// The robot reports itself disabled, e-stopped or in error.
    RobotNotReady,
    /// The arm's joint states are older than `joints_stale_after`: where the arm is is
    /// not known.
    StaleJoints,
    /// A message was rejected less than `invalid_hold` ago.
    InvalidMessage,
    /// The latest perception frame is older than `stale_after` while the arm works
    /// among the objects.
    StalePerception,
    /// No plan to follow: waiting for the planner, or for the worker's motions.
    NoPlan,
    /// The trajectory generator found no way to the next target.
    NoTrajectory,
    /// The executor failed (a motion out of reach, no plan, too many replans).
    Failed,
}

impl Hold {
    /// The wire's code.
    pub fn code(self) -> u32 {
        match self {
            Hold::RobotNotReady => hold::ROBOT_NOT_READY,
            Hold::StaleJoints => hold::STALE_JOINTS,
            Hold::InvalidMessage => hold::INVALID_MESSAGE,
            Hold::StalePerception => hold::STALE_PERCEPTION,
            Hold::NoPlan => hold::NO_PLAN,
            Hold::NoTrajectory => hold::NO_TRAJECTORY,
            Hold::Failed => hold::UNREACHABLE,
        }
    }

    /// Whether starting or ending it is worth an event: waiting for a plan is the
    /// executor's normal state between plans, and says so in its status.
    pub fn announced(self) -> bool {
        self != Hold::NoPlan
    }

    /// For people.
    pub fn name(self) -> &'static str {
        hold::name(self.code())
    }
}

/// What a cycle knows that may hold the arm.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Conditions {
    pub robot_not_ready: bool,
    pub stale_joints: bool,
    pub invalid_message: bool,
    /// Perception is stale while the arm works among the objects (it may wait for a plan
    /// with its eyes closed).
    pub stale_among_objects: bool,
    pub failed: bool,
    /// Waiting for a plan or for motions.
    pub waiting: bool,
}

/// The hold a cycle wants, if any, the most serious first: the robot itself, then not
/// knowing where the arm is, a bad message, stale perception among the objects, failure,
/// waiting.
pub fn wanted(c: Conditions) -> Option<Hold> {
    [
        (c.robot_not_ready, Hold::RobotNotReady),
        (c.stale_joints, Hold::StaleJoints),
        (c.invalid_message, Hold::InvalidMessage),
        (c.stale_among_objects, Hold::StalePerception),
        (c.failed, Hold::Failed),
        (c.waiting, Hold::NoPlan),
    ]
    .into_iter()
    .find_map(|(when, hold)| when.then_some(hold))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_robot_and_the_joints_hold_before_a_bad_message_and_stale_eyes_before_waiting() {
        let all = Conditions {
            robot_not_ready: true,
            stale_joints: true,
            invalid_message: true,
            stale_among_objects: true,
            failed: true,
            waiting: true,
        };
        assert_eq!(wanted(all), Some(Hold::RobotNotReady));
        let joints = Conditions { robot_not_ready: false, ..all };
        assert_eq!(wanted(joints), Some(Hold::StaleJoints));
        let message = Conditions { stale_joints: false, ..joints };
        assert_eq!(wanted(message), Some(Hold::InvalidMessage));
        let eyes = Conditions { invalid_message: false, ..message };
        assert_eq!(wanted(eyes), Some(Hold::StalePerception));
        let failed = Conditions { stale_among_objects: false, ..eyes };
        assert_eq!(wanted(failed), Some(Hold::Failed));
        assert_eq!(wanted(Conditions { failed: false, ..failed }), Some(Hold::NoPlan));
        assert_eq!(wanted(Conditions::default()), None);
        assert!(!Hold::NoPlan.announced() && Hold::StalePerception.announced() && Hold::RobotNotReady.announced());
        assert_eq!(Hold::Failed.code(), shm_types::hold::UNREACHABLE);
        assert_eq!(Hold::RobotNotReady.name(), "robot not ready");
    }
}
