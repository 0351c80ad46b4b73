//! Where a degree of freedom comes to rest when braked now as fast as its limits allow:
//! the target of an emergency stop or a hold (the generator then plans the stop itself).

use crate::state::{Limits, State};

/// Where a degree of freedom at `s` comes to rest when braked as fast as the limits allow:
/// acceleration ramped to the decelerating peak, held, ramped back to zero. (The
/// generator then plans the actual stop to this point; an estimate off by a little only
/// makes the stop a little longer.)
pub fn stopping_position(s: State, limits: &Limits) -> f64 {
    let sign = if s.v != 0.0 { s.v.signum() } else { s.a.signum() };
    if sign == 0.0 {
        return s.p;
    }
    // Mirrored so that the motion is forward.
    let (v, a, j, a_max) = (s.v * sign, s.a * sign, limits.j_max, limits.a_max.min(-limits.a_min));
    let peak_squared = a * a / 2.0 + j * v;
    if (a < 0.0 && peak_squared < a * a) || a < -a_max {
        // Already braking harder than the profile would. Ramping the acceleration back
        // to zero at full jerk ends where it does, unless the velocity reaches zero first
        // (the braking is strong against what is left of it): then where it does.
        let t = if a * a > 2.0 * j * v { (-a - (a * a - 2.0 * j * v).sqrt()) / j } else { -a / j };
        return s.p + sign * (v * t + a * t * t / 2.0 + j * t * t * t / 6.0).max(0.0);
    }
    let peak = peak_squared.sqrt().min(a_max);
    let ramp_down = State::new(0.0, v, a).integrate((a + peak) / j, -j);
    let cruise_time = if peak < a_max {
        0.0
    } else {
        // The velocity left once the two ramps are accounted for, shed at -a_max.
        (ramp_down.v - peak * peak / (2.0 * j)).max(0.0) / a_max
    };
    let cruised = ramp_down.integrate(cruise_time, 0.0);
    let stopped = cruised.integrate(peak / j, j);
    s.p + sign * stopped.p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Problem, Trajectory};
    use fuzz_input::Mutator;

    /// From 2,000 seeded states within the limits, the time-optimal move to rest at the
    /// stopping position never passes it (it is not short of where a stop can end, to
    /// 1e-6 of the limits' scale) and the position at rest comes first in the direction
    /// of motion (it is not behind the state either).
    #[test]
    fn a_stop_ends_at_the_stopping_position_without_passing_it() {
        let mut m = Mutator::new(3);
        for _ in 0..2000 {
            let (v_max, a_max, j_max) = (0.3 + 2.7 * m.unit(), 0.5 + 7.5 * m.unit(), 2.0 + 58.0 * m.unit());
            let limits = Limits::symmetric(v_max, a_max, j_max);
            let v = (2.0 * m.unit() - 1.0) * v_max;
            // Accelerations that the jerk limit can still turn before the velocity limit.
            let a_room = (2.0 * j_max * (v_max - v.abs())).sqrt().min(a_max);
            let a = (2.0 * m.unit() - 1.0) * a_room;
            let s = State::new(0.0, v, a);
            let stop = stopping_position(s, &limits);
            let problem = Problem::new([s], [State::new(stop, 0.0, 0.0)], [limits]);
            let t = Trajectory::calculate(&problem).unwrap();
            let direction = if v != 0.0 { v.signum() } else { a.signum() };
            let farthest = (0..=200)
                .map(|k| t.at_time(t.duration * k as f64 / 200.0)[0].p * direction)
                .fold(f64::NEG_INFINITY, f64::max);
            assert!(farthest <= stop * direction + 1e-6, "{s:?} {limits:?}: stop {stop}, passes it at {farthest}");
        }
        assert_eq!(stopping_position(State::new(1.5, 0.0, 0.0), &Limits::symmetric(1.0, 1.0, 1.0)), 1.5);
    }
}
