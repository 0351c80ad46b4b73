//! What the executor tells the operator: events, every one of a cycle kept.

use crate::hold::Hold;
use shm_types::reason;

/// Why the executor asks the planner for a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReplanReason {
    /// It has none: it started after the planner's first one, or the planner restarted.
    NoPlan,
    /// An object lies farther than the threshold from where the plan expected it.
    Drift,
    /// The plan is done but perception sees obstacles in Π.
    PathNotClear,
    /// Before the plan's first push, an object lies farther than the threshold from where
    /// the plan's frame saw it.
    WorldChanged,
}

impl ReplanReason {
    /// The wire's code (`shm_types::reason`).
    pub fn code(self) -> u32 {
        match self {
            ReplanReason::NoPlan => reason::NO_PLAN,
            ReplanReason::Drift => reason::DRIFT,
            ReplanReason::PathNotClear => reason::PATH_NOT_CLEAR,
            ReplanReason::WorldChanged => reason::WORLD_CHANGED,
        }
    }

    /// Its name in reports: `no-plan`, `drift`, `path-not-clear`, `world-changed`.
    pub fn name(self) -> &'static str {
        match self {
            ReplanReason::NoPlan => "no-plan",
            ReplanReason::Drift => "drift",
            ReplanReason::PathNotClear => "path-not-clear",
            ReplanReason::WorldChanged => "world-changed",
        }
    }

    /// Whether it counts against `max_replans` (asking for a first plan does not).
    pub fn is_replan(self) -> bool {
        self != ReplanReason::NoPlan
    }
}

/// Something worth telling the operator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Event {
    PlanAccepted {
        id: u64,
        actions: u32,
    },
    /// A plan that is not the one awaited (an old answer, or a plan while one runs).
    PlanIgnored {
        id: u64,
        replan_seq: u64,
    },
    /// The planner found no plan.
    PlanFailed {
        id: u64,
    },
    /// A replan (plan `id`) found no plan from where the world drifted to: the plan in
    /// hand goes on with its action `next_action` (None: the grasp), and its drift is no
    /// longer a reason to replan.
    PlanKept {
        id: u64,
        next_action: Option<usize>,
    },
    MotionReady {
        actions: usize,
    },
    ActionDone {
        index: usize,
        drift: f64,
    },
    ReplanRequested {
        seq: u64,
        reason: ReplanReason,
        drift: f64,
    },
    GraspStarted,
    Holding {
        hold: Hold,
    },
    Resumed,
    Done,
    Failed,
}

/// Most events one cycle can raise: a worker result, a request, a hold change, the end
/// of a motion and of a settling (no cycle raises more than four).
pub const MAX_EVENTS: usize = 6;

/// A cycle's events, in the order they happened, in a fixed buffer (the loop allocates
/// nothing).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Events {
    items: [Option<Event>; MAX_EVENTS],
    len: usize,
}

impl Events {
    pub(crate) fn push(&mut self, event: Option<Event>) {
        if let Some(e) = event {
            // Capacity is an invariant of the cycle, not input: a debug build says so.
            debug_assert!(self.len < MAX_EVENTS, "more than {MAX_EVENTS} events in one cycle");
            if let Some(slot) = self.items.get_mut(self.len) {
                *slot = Some(e);
                self.len += 1;
            }
        }
    }

    pub fn iter(&self) -> impl Iterator<Item = &Event> {
        self.items[..self.len].iter().flatten()
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn len(&self) -> usize {
        self.len
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_keep_their_order_and_none_is_nothing() {
        let mut e = Events::default();
        e.push(Some(Event::GraspStarted));
        e.push(None);
        e.push(Some(Event::Holding { hold: Hold::StalePerception }));
        e.push(Some(Event::Resumed));
        assert_eq!(e.len(), 3);
        let all: Vec<_> = e.iter().copied().collect();
        assert_eq!(all, [Event::GraspStarted, Event::Holding { hold: Hold::StalePerception }, Event::Resumed]);
        assert!(Events::default().is_empty());
    }
}
