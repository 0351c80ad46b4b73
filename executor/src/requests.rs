//! Asking the planner for plans: the request outstanding, when it was last sent, which
//! plan answers it, and the replans counted against `max_replans`.
//!
//! The rules, each a method below: the planner's first plan is waited for one
//! `request_every` before one is asked for; a request unanswered is sent again every
//! `request_every`; a plan is taken only when it answers the request outstanding (or is
//! the planner's first plan while there has been none); asking because of drift or a
//! blocked path counts as a replan, asking for a first plan does not.

use crate::events::ReplanReason;
use shm_types::{Plan, ReplanRequest};

/// Too many replans: the executor gives up.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GaveUp {
    pub replans: u32,
}

/// The executor's side of the plan exchange.
#[derive(Clone, Debug)]
pub struct Requests {
    /// The latest request (seq 0: none made yet).
    request: ReplanRequest,
    /// When the awaited plan was last asked for (or, before any request, when the
    /// waiting for the planner's first plan began); None while no plan is awaited.
    sent_at: Option<f64>,
    had_plan: bool,
    replans: u32,
    every: f64,
    max_replans: u32,
}

impl Requests {
    pub fn new(every: f64, max_replans: u32) -> Requests {
        Requests { request: ReplanRequest::default(), sent_at: None, had_plan: false, replans: 0, every, max_replans }
    }

    /// Replans asked for so far (not counting requests for a first plan).
    pub fn replans(&self) -> u32 {
        self.replans
    }

    /// Whether `plan` is the one awaited, given that one is awaited at all.
    pub fn answers(&self, plan: &Plan) -> bool {
        (self.request.seq > 0 && plan.replan_seq == self.request.seq) || (plan.replan_seq == 0 && !self.had_plan)
    }

    /// A plan was taken: nothing is awaited until the next request.
    pub fn accepted(&mut self) {
        self.had_plan = true;
        self.sent_at = None;
    }

    /// A new request, numbered after the last; `request.seq`, `reason` and the count of
    /// replans are filled in here, the rest comes from `fill`.
    pub fn ask(&mut self, why: ReplanReason, fill: impl FnOnce(&mut ReplanRequest)) -> Result<&ReplanRequest, GaveUp> {
        let replan = why.is_replan();
        if replan && self.replans >= self.max_replans {
            return Err(GaveUp { replans: self.replans });
        }
        self.replans += replan as u32;
        let mut request = ReplanRequest { seq: self.request.seq + 1, reason: why.code(), ..ReplanRequest::default() };
        fill(&mut request);
        self.request = request;
        self.sent_at = None;
        Ok(&self.request)
    }

    /// While a plan is awaited at `now`, what to do this cycle.
    pub fn due(&mut self, now: f64) -> Due {
        if self.request.seq == 0 && !self.had_plan && self.sent_at.is_none() {
            self.sent_at = Some(now);
            return Due::Nothing;
        }
        if self.sent_at.is_some_and(|t| now - t < self.every) {
            return Due::Nothing;
        }
        if self.request.seq == 0 {
            Due::FirstRequest
        } else {
            Due::Send
        }
    }

    /// The request is (re)sent at `now`: the next is due a `request_every` later.
    pub fn sent(&mut self, now: f64) -> ReplanRequest {
        self.sent_at = Some(now);
        self.request
    }

    pub fn current(&self) -> &ReplanRequest {
        &self.request
    }
}

/// What [`Requests::due`] asks of the executor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Due {
    Nothing,
    /// No plan came by itself: ask for one ([`ReplanReason::NoPlan`]), then send it.
    FirstRequest,
    /// Send the request outstanding again.
    Send,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(replan_seq: u64) -> Plan {
        let mut p = Plan::empty(7, 0);
        p.replan_seq = replan_seq;
        p
    }

    #[test]
    fn the_first_plan_is_waited_for_once_then_asked_for_and_asked_again() {
        let mut r = Requests::new(1.0, 3);
        assert_eq!(r.due(0.0), Due::Nothing, "the planner's own first plan is waited for");
        assert_eq!(r.due(0.9), Due::Nothing);
        assert_eq!(r.due(1.0), Due::FirstRequest);
        let seq = r.ask(ReplanReason::NoPlan, |_| {}).unwrap().seq;
        assert_eq!((seq, r.replans()), (1, 0), "a first plan is no replan");
        assert_eq!(r.sent(1.0).seq, 1);
        assert_eq!(r.due(1.5), Due::Nothing);
        assert_eq!(r.due(2.0), Due::Send);
    }

    #[test]
    fn only_the_answer_to_the_request_outstanding_is_taken() {
        let mut r = Requests::new(1.0, 3);
        assert!(r.answers(&plan(0)), "the planner's first plan, unasked");
        r.accepted();
        assert!(!r.answers(&plan(0)), "a second unasked plan is not awaited");
        r.ask(ReplanReason::Drift, |q| q.drift = 0.05).unwrap();
        r.ask(ReplanReason::Drift, |_| {}).unwrap();
        assert!(!r.answers(&plan(1)), "the answer to an older request");
        assert!(r.answers(&plan(2)));
        assert_eq!(r.current().drift, 0.0, "each request is filled afresh");
        assert_eq!(r.current().reason, ReplanReason::Drift.code());
    }

    #[test]
    fn replans_beyond_the_limit_give_up_and_first_plan_requests_never_do() {
        let mut r = Requests::new(1.0, 2);
        for _ in 0..2 {
            r.ask(ReplanReason::PathNotClear, |_| {}).unwrap();
        }
        assert_eq!(r.ask(ReplanReason::Drift, |_| {}), Err(GaveUp { replans: 2 }));
        assert_eq!(r.current().seq, 2, "a refused request is not made");
        assert!(r.ask(ReplanReason::NoPlan, |_| {}).is_ok());
    }

    #[test]
    fn a_request_made_after_a_plan_is_sent_in_the_cycle_it_is_made() {
        let mut r = Requests::new(1.0, 2);
        assert_eq!(r.due(0.0), Due::Nothing);
        r.accepted();
        r.ask(ReplanReason::Drift, |_| {}).unwrap();
        assert_eq!(r.due(0.2), Due::Send, "no timer runs on from before the plan");
        r.sent(0.2);
        assert_eq!(r.due(0.3), Due::Nothing);
    }
}
