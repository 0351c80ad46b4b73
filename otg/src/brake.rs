//! Braking a state that is outside the limits, or bound to leave them, back inside.
//!
//! A state may start above the acceleration limit, above the velocity limit, or with an
//! acceleration that will carry the velocity over its limit before the jerk limit can turn
//! it around. Braking applies the full jerk against the excess (then, if needed, holds the
//! braking acceleration) just until the state is one the seven-segment profiles can start
//! from; the profile then begins where braking ends. The same convention as Ruckig's, so
//! durations of such problems can be compared.

use crate::profile::Brake;
use crate::state::Limits;

/// Velocity where the acceleration reaches zero under constant jerk `j`.
fn v_at_a_zero(v0: f64, a0: f64, j: f64) -> f64 {
    v0 + a0 * a0 / (2.0 * j)
}

fn v_at(v0: f64, a0: f64, j: f64, t: f64) -> f64 {
    v0 + t * (a0 + j * t / 2.0)
}

/// The braking segments for the start (v0, a0), or none when it is within the limits.
pub fn brake(v0: f64, a0: f64, lim: &Limits) -> Brake {
    let j = lim.j_max;
    if a0 > lim.a_max {
        acceleration_brake(v0, a0, lim)
    } else if a0 < lim.a_min {
        acceleration_brake(-v0, -a0, &lim.mirrored()).mirrored()
    } else if (v0 > lim.v_max && v_at_a_zero(v0, a0, -j) > lim.v_min)
        || (a0 > 0.0 && v_at_a_zero(v0, a0, j) > lim.v_max)
    {
        velocity_brake(v0, a0, lim)
    } else if (v0 < lim.v_min && v_at_a_zero(v0, a0, j) < lim.v_max)
        || (a0 < 0.0 && v_at_a_zero(v0, a0, -j) < lim.v_min)
    {
        velocity_brake(-v0, -a0, &lim.mirrored()).mirrored()
    } else {
        Brake::default()
    }
}

impl Brake {
    fn mirrored(self) -> Self {
        Self { t: self.t, j: [-self.j[0], -self.j[1]] }
    }
}

/// a0 above a_max: ramp down to a_max; if the velocity would still overshoot, brake it too;
/// if it is far below v_min, hold a_max until it is back.
fn acceleration_brake(v0: f64, a0: f64, lim: &Limits) -> Brake {
    let j = lim.j_max;
    let t_to_a_max = (a0 - lim.a_max) / j;
    let v_a_max = v_at(v0, a0, -j, t_to_a_max);
    if v_at(v0, a0, -j, a0 / j) > lim.v_max {
        velocity_brake(v0, a0, lim)
    } else if v_a_max < lim.v_min {
        let t_to_v_min = -(v_a_max - lim.v_min) / lim.a_max;
        let t_to_v_max = -lim.a_max / (2.0 * j) - (v_a_max - lim.v_max) / lim.a_max;
        Brake { t: [t_to_a_max, t_to_v_min.min(t_to_v_max).max(0.0)], j: [-j, 0.0] }
    } else {
        Brake { t: [t_to_a_max, 0.0], j: [-j, 0.0] }
    }
}

/// The velocity is above v_max or bound to overshoot it: full negative jerk, down to a_min
/// and held there if need be, until the velocity is back at v_max (or would otherwise
/// undershoot v_min on the way back to zero acceleration).
fn velocity_brake(v0: f64, a0: f64, lim: &Limits) -> Brake {
    let j = lim.j_max;
    let t_to_a_min = (a0 - lim.a_min) / j;
    let t_to_v_max = a0 / j + (a0 * a0 + 2.0 * j * (v0 - lim.v_max)).max(0.0).sqrt() / j;
    let t_to_v_min = a0 / j + (a0 * a0 / 2.0 + j * (v0 - lim.v_min)).max(0.0).sqrt() / j;
    let t_ramp = t_to_v_max.min(t_to_v_min);
    if t_to_a_min < t_ramp {
        let v_a_min = v_at(v0, a0, -j, t_to_a_min);
        let hold_to_v_max = -(v_a_min - lim.v_max) / lim.a_min;
        let hold_to_v_min = lim.a_min / (2.0 * j) - (v_a_min - lim.v_min) / lim.a_min;
        Brake { t: [t_to_a_min.max(0.0), hold_to_v_max.min(hold_to_v_min).max(0.0)], j: [-j, 0.0] }
    } else {
        Brake { t: [t_ramp.max(0.0), 0.0], j: [-j, 0.0] }
    }
}
