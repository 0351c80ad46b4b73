//! A degree of freedom's kinematic state and its limits.

use crate::error::OtgError;

/// Position, velocity and acceleration of one degree of freedom.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct State {
    pub p: f64,
    pub v: f64,
    pub a: f64,
}

impl State {
    pub const fn new(p: f64, v: f64, a: f64) -> Self {
        Self { p, v, a }
    }

    /// The state after `t` seconds of constant jerk `j`.
    #[inline]
    pub fn integrate(self, t: f64, j: f64) -> Self {
        Self {
            p: self.p + t * (self.v + t * (self.a / 2.0 + t * j * (1.0 / 6.0))),
            v: self.v + t * (self.a + t * j / 2.0),
            a: self.a + t * j,
        }
    }

    pub(crate) fn mirrored(self) -> Self {
        Self { p: -self.p, v: -self.v, a: -self.a }
    }
}

/// Kinematic limits of one degree of freedom. Velocity and acceleration may be asymmetric
/// (`v_min < 0 < v_max`, `a_min < 0 < a_max`); jerk is symmetric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub v_max: f64,
    pub v_min: f64,
    pub a_max: f64,
    pub a_min: f64,
    pub j_max: f64,
}

impl Limits {
    /// Limits symmetric about zero.
    pub const fn symmetric(v: f64, a: f64, j: f64) -> Self {
        Self { v_max: v, v_min: -v, a_max: a, a_min: -a, j_max: j }
    }

    /// The limits of the mirrored problem (every quantity negated).
    pub(crate) fn mirrored(&self) -> Self {
        Self { v_max: -self.v_min, v_min: -self.v_max, a_max: -self.a_min, a_min: -self.a_max, j_max: self.j_max }
    }

    /// Refuses limits that leave no motion possible or are not numbers, naming the field.
    pub fn validate(&self, dof: usize) -> Result<(), OtgError> {
        let checks = [
            ("v_max", self.v_max, self.v_max > 0.0),
            ("v_min", self.v_min, self.v_min < 0.0),
            ("a_max", self.a_max, self.a_max > 0.0),
            ("a_min", self.a_min, self.a_min < 0.0),
            ("j_max", self.j_max, self.j_max > 0.0),
        ];
        for (field, value, ok) in checks {
            if !value.is_finite() || !ok {
                return Err(OtgError::Limit { dof, field, value });
            }
        }
        Ok(())
    }
}
