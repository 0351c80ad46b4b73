//! Keeping the robot's command stream whole. Baxter leaves command mode when no command
//! arrives for 0.2 s and an arm that stops in one cycle jerks; so between the executor's
//! commands the bridge fills in: when one is late by half a period, it sends the next step
//! of a jerk-limited brake from the last command (never a step beyond the limits), and it
//! brakes to rest the same way when it is stopped. After `silent_after` without the
//! executor it stops streaming: the robot then leaves command mode and holds by itself.
//!
//! And no step it sends is faster than the velocity limits over one period: an executor
//! that stalled and catches up (its deadlines are absolute: the cycles it missed run back
//! to back) or two commands found in one poll would otherwise jump; such a jump is spread
//! over the next periods at the limit, and counted.

use otg::{Halt, Limits, State};

/// How late the stream has been.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Gaps {
    /// The longest time between two commands sent (s).
    pub longest: f64,
    /// Commands sent more than two periods after the one before.
    pub late: u64,
}

/// What to do between the executor's commands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fill {
    /// Send these positions now.
    Send([f64; 7]),
    /// Nothing to send yet.
    Wait,
    /// The executor has been silent too long: stop streaming.
    Silent,
}

pub struct Streamer {
    period: f64,
    limits: [Limits; 7],
    /// The executor's last command (its full state) and when it arrived.
    last: Option<(f64, [State; 7])>,
    /// While the bridge fills a gap: the brake of each joint from the last command, and
    /// the periods of it sent.
    filling: Option<([Halt; 7], u32)>,
    sent_at: Option<f64>,
    /// The positions last sent.
    sent_positions: Option<[f64; 7]>,
    silent_after: f64,
    pub gaps: Gaps,
    /// Commands held to the velocity limits (a jump spread over periods).
    pub held: u64,
}

impl Streamer {
    /// A stream at `rate` commands per second within `limits`.
    pub fn new(rate: f64, limits: [Limits; 7], silent_after: f64) -> Result<Streamer, String> {
        if !(rate.is_finite() && (10.0..=1000.0).contains(&rate)) {
            return Err(format!("--rate {rate}: 10 to 1000 commands per second"));
        }
        Ok(Streamer {
            period: 1.0 / rate,
            limits,
            last: None,
            filling: None,
            sent_at: None,
            sent_positions: None,
            silent_after,
            gaps: Gaps::default(),
            held: 0,
        })
    }

    fn sent(&mut self, now: f64) {
        if let Some(t) = self.sent_at {
            let gap = now - t;
            self.gaps.longest = self.gaps.longest.max(gap);
            if gap > 2.0 * self.period {
                self.gaps.late += 1;
            }
        }
        self.sent_at = Some(now);
    }

    /// `wanted`, each joint at most one period at its velocity limit from what was sent
    /// last: what goes out.
    fn limited(&mut self, wanted: [f64; 7]) -> [f64; 7] {
        let Some(before) = self.sent_positions else {
            self.sent_positions = Some(wanted);
            return wanted;
        };
        let mut held = false;
        let out = std::array::from_fn(|k| {
            let l = &self.limits[k];
            let step = (wanted[k] - before[k]).clamp(l.v_min * self.period, l.v_max * self.period);
            // A motion at the limit is clamped by its rounding: not a jump.
            held |= (step - (wanted[k] - before[k])).abs() > 1e-9;
            before[k] + step
        });
        self.held += held as u64;
        self.sent_positions = Some(out);
        out
    }

    /// The executor's command arrived at `now`: it goes out (within the velocity limits).
    pub fn command(&mut self, now: f64, state: [State; 7]) -> [f64; 7] {
        self.last = Some((now, state));
        self.filling = None;
        self.sent(now);
        self.limited(state.map(|s| s.p))
    }

    /// Between the executor's commands: what to send at `now`.
    pub fn fill(&mut self, now: f64) -> Fill {
        let (Some((at, last)), Some(sent_at)) = (self.last, self.sent_at) else { return Fill::Wait };
        if now - at > self.silent_after {
            return Fill::Silent;
        }
        // The first fill when a command is half a period late, then one per period (a
        // tenth early: the loop that asks wakes a little late).
        let due = if self.filling.is_some() { 0.9 } else { 1.5 } * self.period;
        if now - sent_at < due {
            return Fill::Wait;
        }
        let limits = self.limits;
        let (halts, k) =
            self.filling.get_or_insert_with(|| (std::array::from_fn(|j| Halt::new(last[j], &limits[j])), 0));
        *k += 1;
        let t = *k as f64 * self.period;
        let next = std::array::from_fn(|j| halts[j].at(t).p);
        self.sent(now);
        Fill::Send(self.limited(next))
    }

    /// The command last sent, as a state.
    fn current(&self) -> Option<[State; 7]> {
        match (self.filling, self.last) {
            (Some((halts, k)), _) => Some(std::array::from_fn(|j| halts[j].at(k as f64 * self.period))),
            (None, Some((_, state))) => Some(state),
            (None, None) => None,
        }
    }

    /// Whether the command last sent was at rest.
    pub fn at_rest(&self) -> bool {
        self.current().is_none_or(|s| s.iter().all(|j| j.v == 0.0 && j.a == 0.0))
    }

    /// The brake from the command last sent to rest: the positions to send, one per period,
    /// the last at rest (none when already at rest, or when nothing was ever sent).
    pub fn brake_to_rest(&mut self) -> Vec<[f64; 7]> {
        let Some(state) = self.current().filter(|_| !self.at_rest()) else { return Vec::new() };
        let halts: [Halt; 7] = std::array::from_fn(|j| Halt::new(state[j], &self.limits[j]));
        let duration = halts.iter().map(|h| h.duration).fold(0.0, f64::max);
        let periods = (duration / self.period).ceil().max(1.0) as u32;
        self.filling = Some((halts, periods));
        let rest: [f64; 7] = std::array::from_fn(|j| halts[j].rest());
        let mut out: Vec<[f64; 7]> = (1..=periods)
            .map(|k| self.limited(std::array::from_fn(|j| halts[j].at(k as f64 * self.period).p)))
            .collect();
        // A command that lagged behind a jump catches up with the rest, at the limit.
        while out.last().is_some_and(|p| *p != rest) && out.len() < 10 * periods as usize + 100 {
            out.push(self.limited(rest));
        }
        out
    }

    pub fn period(&self) -> f64 {
        self.period
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limits() -> [Limits; 7] {
        [Limits::symmetric(1.5, 2.0, 10.0); 7]
    }

    fn moving(p: f64, v: f64) -> [State; 7] {
        [State::new(p, v, 0.0); 7]
    }

    #[test]
    fn a_late_command_is_filled_by_braking_within_the_limits() {
        let mut s = Streamer::new(100.0, limits(), 1.0).unwrap();
        assert_eq!(s.fill(0.0), Fill::Wait, "nothing to fill before a first command");
        assert_eq!(s.command(0.0, moving(0.2, 1.0)), [0.2; 7]);
        assert_eq!(s.fill(0.012), Fill::Wait, "within one and a half periods");
        let mut last = 0.2;
        let mut v_last = 1.0;
        for k in 0..20 {
            let t = 0.015 + 0.01 * k as f64;
            let Fill::Send(p) = s.fill(t) else { panic!("a fill at {t}") };
            let step = p[0] - last;
            assert!((-1e-12..=1.5 * 0.01 + 1e-9).contains(&step), "step {step} at {t}");
            assert!(step / 0.01 <= v_last + 1e-9, "slowing down: {} after {v_last}", step / 0.01);
            v_last = step / 0.01;
            last = p[0];
            assert_eq!(s.fill(t + 0.001), Fill::Wait);
        }
        assert!(v_last < 0.9, "braking: {v_last} rad/s after 0.2 s");
        // The executor again, a little ahead of the brake: its command goes out as it is.
        let ahead = last + 0.01;
        assert_eq!(s.command(0.214, moving(ahead, 0.0)), [ahead; 7]);
        assert_eq!((s.gaps.late, s.held), (0, 0));
    }

    #[test]
    fn a_jump_in_the_executors_stream_goes_out_at_the_velocity_limit() {
        let mut s = Streamer::new(100.0, limits(), 1.0).unwrap();
        assert_eq!(s.command(0.0, moving(0.0, 0.0)), [0.0; 7]);
        // Two periods' worth at the limit in one: 0.03 rad where 0.015 may go.
        let first = s.command(0.01, moving(0.03, 1.5));
        assert!((first[0] - 0.015).abs() < 1e-12, "{first:?}");
        let second = s.command(0.02, moving(0.04, 1.0));
        assert!((second[0] - 0.03).abs() < 1e-12, "caught up by the limit: {second:?}");
        let third = s.command(0.03, moving(0.045, 0.5));
        assert!((third[0] - 0.045).abs() < 1e-12, "then as commanded: {third:?}");
        assert_eq!(s.held, 2);
    }

    #[test]
    fn a_silent_executor_ends_the_stream_and_gaps_are_counted() {
        let mut s = Streamer::new(100.0, limits(), 1.0).unwrap();
        s.command(0.0, moving(0.0, 0.0));
        assert!(matches!(s.fill(0.5), Fill::Send(_)));
        assert_eq!(s.fill(1.01), Fill::Silent);
        s.command(1.5, moving(0.0, 0.0));
        assert_eq!(s.gaps.late, 2, "0.5 s and 1 s without a command");
        assert!((s.gaps.longest - 1.0).abs() < 1e-9, "{:?}", s.gaps);
    }

    #[test]
    fn braking_to_rest_stops_a_moving_arm_smoothly_and_an_arm_at_rest_at_once() {
        let mut s = Streamer::new(100.0, limits(), 1.0).unwrap();
        s.command(0.0, moving(0.0, 1.5));
        assert!(!s.at_rest());
        let brake = s.brake_to_rest();
        // From 1.5 rad/s at 2 rad/s² (jerk 10): about 0.9 s, ~0.65 rad.
        assert!(brake.len() > 70 && brake.len() < 120, "{} cycles", brake.len());
        let end = brake.last().unwrap()[0];
        assert!(end > 0.5 && end < 0.8, "stopped at {end}");
        let mut before = 0.0;
        for p in &brake {
            assert!(p[0] - before <= 1.5 * 0.01 + 1e-9 && p[0] >= before - 1e-12);
            before = p[0];
        }
        assert!(s.at_rest());
        let mut still = Streamer::new(100.0, limits(), 1.0).unwrap();
        still.command(0.0, moving(0.3, 0.0));
        assert!(still.brake_to_rest().is_empty());
    }
}
