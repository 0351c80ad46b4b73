//! Where the executor is in its work, and how it moves on when a segment of a motion is
//! done: the states and the sequencing transitions, free of motion and transport so that
//! each transition is tested on its own.
//!
//! ```text
//! Start ─joints─▶ AwaitPlan ─plan─▶ Preparing ─motions─▶ Moving(Action 0) ─…─▶ Settle
//!   Settle ─drift or blocked Π (closed loop)─▶ AwaitPlan
//!   Settle ─next action─▶ Moving(Action k+1)      Settle ─last─▶ PreparingGrasp
//!   PreparingGrasp ─motion─▶ Moving(Grasp) ─…─▶ Done          any ─error─▶ Failed
//! ```

use crate::events::Event;
use crate::hold::Hold;
use shm_types::state;

/// Which motion the arm follows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sequence {
    Action(usize),
    Grasp,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Phase {
    /// No joint state yet.
    Start,
    /// Waiting for a plan (the first, or the answer to a replan request).
    AwaitPlan,
    /// The worker turns the plan into motions.
    Preparing,
    PreparingGrasp,
    Moving {
        sequence: Sequence,
        /// The segment being followed.
        waypoint: usize,
        /// While the segment's dwell runs: when it ends.
        dwell_until: Option<f64>,
    },
    /// An action is done (at `since`); the objects settle before they are compared with
    /// the plan.
    Settle {
        action: usize,
        since: f64,
    },
    Done,
    Failed,
}

/// What [`Phase::reached`] decided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transition {
    pub phase: Phase,
    /// The segment is left: the next starts from its beginning.
    pub left_segment: bool,
    pub event: Option<Event>,
}

impl Phase {
    /// The start of `sequence`'s motion.
    pub fn moving(sequence: Sequence) -> Phase {
        Phase::Moving { sequence, waypoint: 0, dwell_until: None }
    }

    /// The arm is among the objects or about to be: perception must be fresh.
    pub fn among_objects(self) -> bool {
        matches!(self, Phase::Moving { .. } | Phase::Settle { .. } | Phase::PreparingGrasp)
    }

    /// Waiting for a plan or for the worker's motions.
    pub fn waiting(self) -> bool {
        matches!(self, Phase::AwaitPlan | Phase::Preparing | Phase::PreparingGrasp)
    }

    /// The wire's state and hold codes.
    pub fn status_code(self, holding: Option<Hold>) -> (u32, u32) {
        let none = shm_types::hold::NONE;
        match (self, holding) {
            (Phase::Start, _) => (state::IDLE, none),
            (Phase::Done, _) => (state::DONE, none),
            (Phase::Failed, _) => (state::FAILED, none),
            (_, Some(hold)) => (state::HOLDING, hold.code()),
            (Phase::AwaitPlan | Phase::Preparing, None) => (state::HOLDING, Hold::NoPlan.code()),
            _ => (state::EXECUTING, none),
        }
    }

    /// The action the status reports: the one under way, or the plan's count once the
    /// grasp has begun.
    pub fn action_index(self, plan_count: u32) -> u32 {
        match self {
            Phase::Moving { sequence: Sequence::Action(k), .. } | Phase::Settle { action: k, .. } => k as u32,
            Phase::Moving { sequence: Sequence::Grasp, .. } | Phase::PreparingGrasp | Phase::Done => plan_count,
            _ => 0,
        }
    }

    /// The end of the current segment is reached at `now`; it asks for a `dwell` (s, 0 for
    /// none) and its sequence has `segments` of them: dwell, then the next segment, the
    /// settling after an action, or done after the grasp.
    pub fn reached(self, now: f64, dwell: f64, segments: usize) -> Transition {
        let stay = |phase| Transition { phase, left_segment: false, event: None };
        let Phase::Moving { sequence, waypoint, dwell_until } = self else { return stay(self) };
        if dwell > 0.0 {
            match dwell_until {
                None => return stay(Phase::Moving { sequence, waypoint, dwell_until: Some(now + dwell) }),
                Some(t) if now < t => return stay(self),
                Some(_) => {}
            }
        }
        let (phase, event) = if waypoint + 1 < segments {
            (Phase::Moving { sequence, waypoint: waypoint + 1, dwell_until: None }, None)
        } else {
            match sequence {
                Sequence::Action(k) => (Phase::Settle { action: k, since: now }, None),
                Sequence::Grasp => (Phase::Done, Some(Event::Done)),
            }
        };
        Transition { phase, left_segment: true, event }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_without_dwell_leads_to_the_next_then_to_settling() {
        let t = Phase::moving(Sequence::Action(2)).reached(1.0, 0.0, 2);
        assert_eq!(t.phase, Phase::Moving { sequence: Sequence::Action(2), waypoint: 1, dwell_until: None });
        assert!(t.left_segment && t.event.is_none());
        let t = t.phase.reached(2.0, 0.0, 2);
        assert_eq!(t.phase, Phase::Settle { action: 2, since: 2.0 });
        assert!(t.left_segment);
    }

    #[test]
    fn a_dwell_holds_the_segment_until_it_has_run() {
        let start = Phase::moving(Sequence::Grasp);
        let t = start.reached(1.0, 0.5, 3);
        assert_eq!(t.phase, Phase::Moving { sequence: Sequence::Grasp, waypoint: 0, dwell_until: Some(1.5) });
        assert!(!t.left_segment);
        assert_eq!(t.phase.reached(1.4, 0.5, 3).phase, t.phase, "still dwelling");
        let next = t.phase.reached(1.5, 0.5, 3);
        assert!(next.left_segment);
        assert_eq!(next.phase, Phase::Moving { sequence: Sequence::Grasp, waypoint: 1, dwell_until: None });
    }

    #[test]
    fn the_grasps_last_segment_ends_the_work() {
        let last = Phase::Moving { sequence: Sequence::Grasp, waypoint: 4, dwell_until: None };
        let t = last.reached(9.0, 0.0, 5);
        assert_eq!((t.phase, t.event), (Phase::Done, Some(Event::Done)));
        assert_eq!(Phase::Done.status_code(None).0, state::DONE);
        assert_eq!(Phase::Done.action_index(3), 3);
    }

    #[test]
    fn outside_a_motion_reaching_changes_nothing() {
        for p in [Phase::Start, Phase::AwaitPlan, Phase::Settle { action: 0, since: 0.0 }, Phase::Failed] {
            assert_eq!(p.reached(1.0, 0.0, 1), Transition { phase: p, left_segment: false, event: None });
        }
    }

    #[test]
    fn a_hold_shows_in_the_status_unless_the_work_has_ended() {
        let moving = Phase::moving(Sequence::Action(0));
        assert_eq!(moving.status_code(None), (state::EXECUTING, shm_types::hold::NONE));
        let stale = Some(Hold::StalePerception);
        assert_eq!(moving.status_code(stale), (state::HOLDING, Hold::StalePerception.code()));
        assert_eq!(Phase::AwaitPlan.status_code(None), (state::HOLDING, Hold::NoPlan.code()));
        assert_eq!(Phase::Failed.status_code(stale).0, state::FAILED);
        assert!(moving.among_objects() && !moving.waiting());
        assert!(Phase::PreparingGrasp.among_objects() && Phase::PreparingGrasp.waiting());
    }
}
