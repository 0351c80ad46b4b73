//! Why the arm holds still, and the rule that decides it each cycle.
//!
//! The wire's codes (`shm_types::hold`) appear only where the status is written.

use shm_types::hold;

/// Why the arm holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Hold {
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

/// The hold a cycle wants, if any: a bad message first, then stale perception while the
/// arm works among the objects (it may wait for a plan with its eyes closed), then
/// failure, then waiting for a plan or motions.
pub fn wanted(invalid_message: bool, stale_among_objects: bool, waiting: bool, failed: bool) -> Option<Hold> {
    if invalid_message {
        Some(Hold::InvalidMessage)
    } else if stale_among_objects {
        Some(Hold::StalePerception)
    } else if failed {
        Some(Hold::Failed)
    } else if waiting {
        Some(Hold::NoPlan)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bad_message_holds_before_anything_else_and_stale_eyes_before_waiting() {
        for (stale, waiting, failed) in
            [(true, true, false), (false, false, true), (false, true, false), (false, false, false)]
        {
            assert_eq!(wanted(true, stale, waiting, failed), Some(Hold::InvalidMessage));
        }
        assert_eq!(wanted(false, true, true, false), Some(Hold::StalePerception));
        assert_eq!(wanted(false, false, true, false), Some(Hold::NoPlan));
        assert_eq!(wanted(false, false, false, true), Some(Hold::Failed));
        assert_eq!(wanted(false, false, false, false), None);
        assert!(!Hold::NoPlan.announced() && Hold::StalePerception.announced());
        assert_eq!(Hold::Failed.code(), shm_types::hold::UNREACHABLE);
    }
}
