//! Bringing one degree of freedom to rest without a position target: the time-optimal
//! jerk-limited drive of velocity and acceleration to zero (Ruckig's velocity interface with
//! a target velocity of zero), in closed form. What a stream does when its source goes
//! silent: it cannot fail for lack of a profile, as a position problem can in a numerical
//! corner, because no position has to be met.
//!
//! The switching function σ = v + a|a|/(2J) is the velocity the degree of freedom reaches
//! if its acceleration is ramped to zero at full jerk now. σ > 0: the jerk is −J until the
//! acceleration reaches the peak that sheds exactly σ (or −A, held until the ramp back to
//! zero sheds the rest), then +J. σ < 0 mirrored. At most three phases.

use crate::state::{Limits, State};

/// One degree of freedom braked to rest from a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Halt {
    start: State,
    /// +1 when the brake decelerates a forward motion, −1 mirrored.
    direction: f64,
    /// (duration, jerk) of each phase, in the mirrored (forward) frame.
    phases: [(f64, f64); 3],
    pub duration: f64,
}

impl Halt {
    /// The brake from `start` within `limits` (an acceleration beyond them is first ramped
    /// into them).
    pub fn new(start: State, limits: &Limits) -> Halt {
        let (j, a_max) = (limits.j_max, limits.a_max.min(-limits.a_min));
        let sigma = start.v + start.a * start.a.abs() / (2.0 * j);
        let direction = if sigma != 0.0 { sigma.signum() } else { start.a.signum() };
        if direction == 0.0 {
            return Halt { start, direction: 1.0, phases: [(0.0, 0.0); 3], duration: 0.0 };
        }
        // Mirrored: the velocity to shed is forward.
        let (v, a) = (start.v * direction, start.a * direction);
        let phases = if sigma == 0.0 {
            // On the switching curve: ramp the acceleration to zero.
            [(a.abs() / j, -a.signum() * j), (0.0, 0.0), (0.0, 0.0)]
        } else {
            let peak = ((a * a + 2.0 * j * v) / 2.0).max(0.0).sqrt();
            if peak <= a_max {
                [((a + peak).abs() / j, -(a + peak).signum() * j), (0.0, 0.0), (peak / j, j)]
            } else {
                // To −A, held, back to zero; the first ramp runs up or down to −A.
                let t1 = (a + a_max).abs() / j;
                let after_ramp = State::new(0.0, v, a).integrate(t1, -(a + a_max).signum() * j);
                let t2 = ((after_ramp.v - a_max * a_max / (2.0 * j)) / a_max).max(0.0);
                [(t1, -(a + a_max).signum() * j), (t2, 0.0), (a_max / j, j)]
            }
        };
        let duration = phases.iter().map(|(t, _)| t).sum();
        Halt { start, direction, phases, duration }
    }

    /// The state `t` seconds into the brake; at rest from its end on.
    pub fn at(&self, t: f64) -> State {
        let mut s = State::new(0.0, self.start.v * self.direction, self.start.a * self.direction);
        let mut left = t.max(0.0);
        for &(duration, jerk) in &self.phases {
            let dt = left.min(duration);
            s = s.integrate(dt, jerk);
            left -= dt;
        }
        if t >= self.duration {
            s.v = 0.0;
            s.a = 0.0;
        }
        State::new(self.start.p + self.direction * s.p, self.direction * s.v, self.direction * s.a)
    }

    /// Where it comes to rest.
    pub fn rest(&self) -> f64 {
        self.at(self.duration).p
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stopping_position;

    fn seeded(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// From 20,000 seeded states within the limits (and the corner of the executor's that
    /// made a position problem fail): every sample keeps |a| ≤ A and |jerk| ≤ J (to 1e-9),
    /// the speed never grows beyond what the start's acceleration adds, the end is at rest,
    /// and where the profile of `stopping_position` applies, the rest is the same to 1e-9.
    #[test]
    fn seeded_states_come_to_rest_within_the_limits() {
        let limits = Limits::symmetric(1.5, 2.0, 10.0);
        let mut seed = 0x4a17_u64;
        let corner = State::new(1.683769402009163, -0.004134119218639959, 0.28754544749091926);
        for k in 0..20_001 {
            let s = if k == 0 {
                corner
            } else {
                State::new(
                    seeded(&mut seed) - 0.5,
                    (seeded(&mut seed) * 2.0 - 1.0) * 1.5,
                    (seeded(&mut seed) * 2.0 - 1.0) * 2.0,
                )
            };
            let halt = Halt::new(s, &limits);
            let dt = 0.001;
            let steps = (halt.duration / dt).ceil() as usize + 2;
            let bound = s.v.abs() + s.a * s.a / (2.0 * limits.j_max) + 1e-9;
            let mut before = halt.at(0.0);
            assert!((before.p - s.p).abs() < 1e-12 && (before.v - s.v).abs() < 1e-12 && (before.a - s.a).abs() < 1e-12);
            for i in 1..=steps {
                let now = halt.at(i as f64 * dt);
                assert!(now.a.abs() <= limits.a_max + 1e-9, "{s:?}: a {} at {}", now.a, i as f64 * dt);
                assert!((now.a - before.a).abs() <= limits.j_max * dt + 1e-9, "{s:?}: jerk at {}", i as f64 * dt);
                assert!(now.v.abs() <= bound, "{s:?}: v {} beyond {bound}", now.v);
                before = now;
            }
            assert_eq!((before.v, before.a), (0.0, 0.0), "{s:?}");
            let moving_on = s.v * s.a >= 0.0 || s.v == 0.0;
            if moving_on {
                let expected = stopping_position(s, &limits);
                assert!((halt.rest() - expected).abs() < 1e-9, "{s:?}: rest {} vs {expected}", halt.rest());
            }
        }
    }

    #[test]
    fn the_braking_time_is_the_textbook_one() {
        let limits = Limits::symmetric(1.5, 2.0, 10.0);
        // From 1.5 rad/s at rest acceleration: 0.2 s ramp, 0.55 s at −2, 0.2 s ramp.
        let halt = Halt::new(State::new(0.0, 1.5, 0.0), &limits);
        assert!((halt.duration - 0.95).abs() < 1e-12, "{}", halt.duration);
        assert!((halt.rest() - 1.5 * 0.95 / 2.0).abs() < 1e-9, "{}", halt.rest());
        // Backward, peak below the limit: v = 0.1 → peak √(10·0.1) = 1 < 2, 0.2 s.
        let halt = Halt::new(State::new(0.3, -0.1, 0.0), &limits);
        assert!((halt.duration - 0.2).abs() < 1e-12 && halt.rest() < 0.3);
        assert_eq!(Halt::new(State::new(0.7, 0.0, 0.0), &limits).duration, 0.0);
    }
}
