//! The executor's settings, with the defaults a run uses.

/// Whether drift triggers replanning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// After each action compare what perception sees with what the plan expected; replan
    /// when an object drifted too far or Π is not clear when it should be.
    ClosedLoop,
    /// Execute the whole plan as planned; drift is measured and reported, never acted on.
    OpenLoop,
}

impl Mode {
    pub fn parse(s: &str) -> Option<Mode> {
        match s {
            "closed-loop" => Some(Mode::ClosedLoop),
            "open-loop" => Some(Mode::OpenLoop),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Mode::ClosedLoop => "closed-loop",
            Mode::OpenLoop => "open-loop",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ExecutorOptions {
    pub mode: Mode,
    /// Control cycles per second (10 to 1000).
    pub rate: f64,
    /// An object farther than this from where the plan expected it is drift (m).
    pub drift_threshold: f64,
    /// Closed loop replans on any object's drift. Off (the default): only on the drift of
    /// objects the rest of the plan depends on (the target, Π, what the remaining pushes
    /// come near: [`crate::drift`]); any drift is still reported.
    pub drift_anywhere: bool,
    /// Perception older than this holds the arm (s).
    pub stale_after: f64,
    /// Joint states older than this hold the arm (s): a robot streams them at 100 Hz or
    /// more, so 0.1 s is ten missed.
    pub joints_stale_after: f64,
    /// How far (rad, any joint) the measured arm may be from the last command when a
    /// robot hold ends; beyond it the arm was moved while disabled, and the executor fails
    /// rather than jump back.
    pub resume_tolerance: f64,
    /// A rejected message holds the arm this long (s).
    pub invalid_hold: f64,
    /// After an action, wait at least this long for the objects to come to rest before
    /// comparing (s); then until they are slower than `physics.settle_linear_speed`, or
    /// `physics.max_settle_time` has passed, as the planner waits.
    pub settle: f64,
    /// Re-send an unanswered replan request after this long (s).
    pub request_every: f64,
    /// Give up after this many replans.
    pub max_replans: u32,
    /// Prepare motions in the cycle that asks for them, on the loop's thread: the same
    /// inputs give the same run, cycle for cycle (trials on the twin's clock). Off for a
    /// real-time loop, which must never wait for IK.
    pub inline_worker: bool,
    /// A replay's worker ([`crate::worker::Worker::scripted`]): inline, its results taken
    /// in the cycles the journal says. Overrides `inline_worker`.
    pub scripted_worker: bool,
}

impl Default for ExecutorOptions {
    fn default() -> Self {
        ExecutorOptions {
            mode: Mode::ClosedLoop,
            rate: 100.0,
            drift_threshold: 0.02,
            drift_anywhere: false,
            stale_after: 0.5,
            joints_stale_after: 0.1,
            resume_tolerance: 0.05,
            invalid_hold: 0.5,
            settle: 0.5,
            request_every: 1.0,
            max_replans: 8,
            inline_worker: false,
            scripted_worker: false,
        }
    }
}
