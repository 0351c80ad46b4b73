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
    /// Perception older than this holds the arm (s).
    pub stale_after: f64,
    /// A rejected message holds the arm this long (s).
    pub invalid_hold: f64,
    /// After an action, wait this long for the objects to come to rest before comparing (s).
    pub settle: f64,
    /// Re-send an unanswered replan request after this long (s).
    pub request_every: f64,
    /// Give up after this many replans.
    pub max_replans: u32,
    /// The table top's height in the base frame, and the tool's height above it when
    /// pushing (m).
    pub table_top_z: f64,
    pub push_height: f64,
    /// The shelf's open front (m, base x), and how far in front of it the gripper moves
    /// sideways.
    pub front_x: f64,
    pub front_clearance: f64,
    /// The tool's height above the table when it crosses over the objects (m): above the
    /// tallest object by the finger's half height and a margin.
    pub transit_height: f64,
    /// Largest distance of the tool from a planned straight segment (m).
    pub path_tolerance: f64,
    /// Grasp: stop this far in front of the target to open (m); the tool's depth past the
    /// target's centre when closing (m); the lift (m); the retreat past the front (m); the
    /// time a gripper takes to open or close (s).
    pub grasp_standoff: f64,
    pub grasp_depth: f64,
    pub lift: f64,
    pub retract: f64,
    pub gripper_time: f64,
}

impl Default for ExecutorOptions {
    fn default() -> Self {
        ExecutorOptions {
            mode: Mode::ClosedLoop,
            rate: 100.0,
            drift_threshold: 0.02,
            stale_after: 0.5,
            invalid_hold: 0.5,
            settle: 0.5,
            request_every: 1.0,
            max_replans: 8,
            table_top_z: 0.0,
            push_height: 0.117,
            front_x: 0.68,
            front_clearance: 0.03,
            transit_height: 0.32,
            path_tolerance: 0.004,
            grasp_standoff: 0.05,
            grasp_depth: 0.03,
            lift: 0.06,
            retract: 0.1,
            gripper_time: 0.4,
        }
    }
}
