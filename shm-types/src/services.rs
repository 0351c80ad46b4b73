//! The services, one name each, versioned with the wire layout.
//!
//! A deployment (or a test) may prefix the names to keep several pipelines apart on one
//! machine: see [`Services::with_prefix`].

/// The layout version in every service name; bump it when a payload changes.
pub const WIRE_VERSION: u32 = 6;

/// The names of all services of one pipeline.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Services {
    pub tag_poses: String,
    pub plan: String,
    pub joint_command: String,
    pub joint_state: String,
    pub executor_status: String,
    pub replan_request: String,
    pub ground_truth: String,
}

impl Services {
    /// The names under `prefix` (e.g. "phim" in production, a unique one per test).
    pub fn with_prefix(prefix: &str) -> Services {
        let name = |s: &str| format!("{prefix}/v{WIRE_VERSION}/{s}");
        Services {
            tag_poses: name("perception/tag_poses"),
            plan: name("planner/plan"),
            joint_command: name("executor/joint_command"),
            joint_state: name("robot/joint_state"),
            executor_status: name("executor/status"),
            replan_request: name("executor/replan_request"),
            ground_truth: name("sim/ground_truth"),
        }
    }
}

impl Default for Services {
    fn default() -> Self {
        Services::with_prefix("phim")
    }
}
