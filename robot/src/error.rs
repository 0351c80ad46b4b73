//! What can be wrong with a robot model, with the facts that say where.

/// A URDF that cannot give a kinematic chain.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error("{file}: cannot read: {message}")]
    Io { file: String, message: String },
    #[error("{file}: not a URDF: {message}")]
    NotUrdf { file: String, message: String },
    #[error("{file}: no link named `{link}`")]
    MissingLink { file: String, link: String },
    #[error("{file}: `{tip}` does not descend from `{base}`: no serial chain joins them")]
    NoChain { file: String, base: String, tip: String },
    #[error("{file}: link `{link}` has {parents} parent joints: the model is not a tree")]
    NotATree { file: String, link: String, parents: usize },
    #[error("{file}: joint `{joint}` has no limits (a revolute or prismatic joint needs lower, upper and velocity)")]
    JointWithoutLimits { file: String, joint: String },
    #[error("{file}: joint `{joint}`: {field} is not finite")]
    NotFinite { file: String, joint: String, field: &'static str },
    #[error("{file}: joint `{joint}`: {kind} joints are not supported in a serial chain")]
    UnsupportedJoint { file: String, joint: String, kind: String },
    #[error("{file}: joint `{joint}`: axis {axis:?} has no direction")]
    ZeroAxis { file: String, joint: String, axis: [f64; 3] },
    #[error("{file}: the chain `{base}` → `{tip}` has {found} moving joints, {expected} expected")]
    JointCount { file: String, base: String, tip: String, expected: usize, found: usize },
}
