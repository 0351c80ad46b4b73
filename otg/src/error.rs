//! Why a trajectory could not be computed.

/// Every failure names the degree of freedom and the quantity at fault.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OtgError {
    #[error("dof {dof}: {which} {field} is {value}, not a finite number")]
    NonFinite { dof: usize, which: &'static str, field: &'static str, value: f64 },
    #[error("dof {dof}: limit {field} is {value}; v_max, a_max, j_max must be > 0 and v_min, a_min < 0")]
    Limit { dof: usize, field: &'static str, value: f64 },
    #[error("dof {dof}: target {field} {value} is outside the limits [{min}, {max}]")]
    TargetOutsideLimits { dof: usize, field: &'static str, value: f64, min: f64, max: f64 },
    #[error("dof {dof}: the position bounds [{min}, {max}] cannot be kept: {why}")]
    PositionBounds { dof: usize, min: f64, max: f64, why: &'static str },
    #[error("dof {dof}: no time-optimal profile found from {from:?} to {to:?} (a numerical corner case)")]
    NoProfile { dof: usize, from: crate::State, to: crate::State },
    #[error("dof {dof}: no profile of the synchronised duration {duration} s found")]
    NoSynchronisedProfile { dof: usize, duration: f64 },
    #[error("waypoint {index}, dof {dof}: position is {value}, not a finite number")]
    Waypoint { index: usize, dof: usize, value: f64 },
    #[error("piece {piece} of the passage through waypoints (0 ends at the first waypoint): {error}")]
    Piece { piece: usize, error: Box<OtgError> },
    #[error("the cycle time dt is {0}; it must be a finite number > 0")]
    CycleTime(f64),
}
