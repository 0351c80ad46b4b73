//! What `phim run` makes of the pipeline's streams: lines for the operator, the progress
//! bar's message, the target's lift, and the run's outcome at the end.

use shm_types::{hold, role, state, ExecutorStatus, Plan, TagPoses};

/// The lift (m) that counts as retrieved: the target's centre this far above its rest.
pub const RETRIEVED_LIFT: f64 = 0.03;

/// What has been seen so far.
#[derive(Debug, Default)]
pub struct Watch {
    /// The executor's latest status.
    pub last: Option<ExecutorStatus>,
    pub plans: usize,
    /// Holds other than waiting for a plan.
    pub holds: usize,
    /// The target's height when first seen, and its largest lift above it since.
    rest_z: Option<f64>,
    pub lift: f64,
}

impl Watch {
    /// A plan arrived: the line that says so.
    pub fn on_plan(&mut self, p: &Plan) -> String {
        self.plans += 1;
        let answering =
            if p.replan_seq > 0 { format!(", answering replan request {}", p.replan_seq) } else { String::new() };
        format!("plan {} received: {} actions (from frame {}{answering})", p.id, p.count, p.perception_seq)
    }

    /// The twin's ground truth: how high the target is.
    pub fn on_truth(&mut self, t: &TagPoses) {
        if let Some(target) = t.tags().iter().find(|x| x.role == role::TARGET) {
            let z0 = *self.rest_z.get_or_insert(target.z);
            self.lift = self.lift.max(target.z - z0);
        }
    }

    /// A status arrived: the lines worth printing (a replan, a hold, an action done) and
    /// the progress bar's message.
    pub fn on_status(&mut self, s: &ExecutorStatus) -> (Vec<String>, String) {
        let before = self.last.unwrap_or_default();
        let mut lines = Vec::new();
        if s.replans > before.replans {
            lines.push(format!("replan requested (drift {:.1} cm)", s.max_drift * 100.0));
        }
        if s.state == state::HOLDING && s.hold != before.hold && s.hold != hold::NO_PLAN {
            self.holds += 1;
            lines.push(format!("holding: {}", hold::name(s.hold)));
        }
        if s.action_index > before.action_index && s.plan_id == before.plan_id {
            lines.push(format!(
                "action {} of {} done, drift {:.1} cm",
                s.action_index,
                s.action_count,
                s.max_drift * 100.0
            ));
        }
        let what = match s.state {
            state::EXECUTING if s.action_index < s.action_count => {
                format!("plan {} · action {} of {}", s.plan_id, s.action_index + 1, s.action_count)
            }
            state::EXECUTING => format!("plan {} · grasping", s.plan_id),
            state::HOLDING => format!("holding: {}", hold::name(s.hold)),
            other => state::name(other).to_string(),
        };
        let message =
            format!("{what} · drift {:.1} cm · replans {} · rejected {}", s.max_drift * 100.0, s.replans, s.rejected);
        self.last = Some(*s);
        (lines, message)
    }
}

/// How the watching ended.
#[derive(Debug, Default)]
pub struct Ending {
    /// Ctrl-C or a signal.
    pub interrupted: bool,
    /// A child other than the executor exited first: its role and exit status.
    pub died: Option<(&'static str, String)>,
    /// The executor exited: whether with success, and its exit status.
    pub executor: Option<(bool, String)>,
}

/// The run's outcome in words, and whether it succeeded: the executor done (exit 0, state
/// DONE) and, on the twin (`lift` known), the target lifted more than [`RETRIEVED_LIFT`].
pub fn outcome(ending: &Ending, last: &ExecutorStatus, lift: Option<f64>) -> (String, bool) {
    let done = ending.executor.as_ref().is_some_and(|(ok, _)| *ok) && last.state == state::DONE;
    let retrieved = done && lift.is_none_or(|l| l > RETRIEVED_LIFT);
    let words = if ending.interrupted {
        "interrupted".to_string()
    } else if let Some((role, code)) = &ending.died {
        format!("`phim {role}` exited early ({code})")
    } else if retrieved && lift.is_none() {
        "plan and grasp executed".to_string()
    } else if retrieved {
        "target retrieved".to_string()
    } else if done {
        format!("grasp done but the target was not lifted (lift {:.1} cm)", lift.unwrap_or(0.0) * 100.0)
    } else if let Some((_, code)) = &ending.executor {
        format!("executor failed ({code})")
    } else {
        "timed out".to_string()
    };
    (words, retrieved)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(state: u32, plan_id: u64, action_index: u32, replans: u32, hold: u32) -> ExecutorStatus {
        ExecutorStatus {
            state,
            plan_id,
            action_index,
            action_count: 3,
            replans,
            hold,
            max_drift: 0.034,
            ..Default::default()
        }
    }

    #[test]
    fn statuses_become_lines_only_when_something_changed() {
        let mut w = Watch::default();
        let (lines, bar) = w.on_status(&status(state::EXECUTING, 1, 0, 0, hold::NONE));
        assert!(lines.is_empty(), "{lines:?}");
        assert_eq!(bar, "plan 1 · action 1 of 3 · drift 3.4 cm · replans 0 · rejected 0");
        let (lines, _) = w.on_status(&status(state::EXECUTING, 1, 1, 0, hold::NONE));
        assert_eq!(lines, ["action 1 of 3 done, drift 3.4 cm"]);
        let (lines, bar) = w.on_status(&status(state::HOLDING, 1, 1, 0, hold::STALE_PERCEPTION));
        assert_eq!(lines, [format!("holding: {}", hold::name(hold::STALE_PERCEPTION))]);
        assert!(bar.starts_with("holding: "), "{bar}");
        // Waiting for a plan is no hold worth a line; a replan is.
        let (lines, _) = w.on_status(&status(state::HOLDING, 1, 1, 1, hold::NO_PLAN));
        assert_eq!(lines, ["replan requested (drift 3.4 cm)"]);
        // A new plan restarts the action count: no "done" line for it.
        let (lines, _) = w.on_status(&status(state::EXECUTING, 2, 0, 1, hold::NONE));
        assert!(lines.is_empty(), "{lines:?}");
        assert_eq!(w.holds, 1);
    }

    #[test]
    fn the_lift_is_measured_from_where_the_target_was_first_seen() {
        let mut w = Watch::default();
        let mut frame = TagPoses::empty(1, 0);
        frame.count = 1;
        frame.tags[0].role = role::TARGET;
        for z in [0.12, 0.119, 0.16, 0.14] {
            frame.tags[0].z = z;
            w.on_truth(&frame);
        }
        assert!((w.lift - 0.04).abs() < 1e-12, "{}", w.lift);
    }

    #[test]
    fn retrieved_needs_the_executor_done_and_the_target_lifted() {
        let done = ExecutorStatus { state: state::DONE, ..Default::default() };
        let exited =
            |ok: bool| Ending { executor: Some((ok, format!("exit status: {}", !ok as u8))), ..Default::default() };
        assert_eq!(outcome(&exited(true), &done, Some(0.05)), ("target retrieved".to_string(), true));
        let (words, retrieved) = outcome(&exited(true), &done, Some(0.01));
        assert!(!retrieved && words.contains("not lifted (lift 1.0 cm)"), "{words}");
        let failed = ExecutorStatus { state: state::FAILED, ..Default::default() };
        assert_eq!(
            outcome(&exited(false), &failed, Some(0.0)),
            ("executor failed (exit status: 1)".to_string(), false)
        );
        let died = Ending { died: Some(("planner", "signal: 9".into())), ..exited(true) };
        assert_eq!(outcome(&died, &done, Some(0.05)).0, "`phim planner` exited early (signal: 9)");
        let interrupted = Ending { interrupted: true, ..exited(true) };
        assert_eq!(outcome(&interrupted, &done, Some(0.05)), ("interrupted".to_string(), true));
        assert_eq!(outcome(&Ending::default(), &ExecutorStatus::default(), Some(0.0)).0, "timed out");
        // On a robot nothing measures the lift: the executor's word is the outcome.
        assert_eq!(outcome(&exited(true), &done, None), ("plan and grasp executed".to_string(), true));
        assert!(!outcome(&exited(false), &failed, None).1);
    }
}
