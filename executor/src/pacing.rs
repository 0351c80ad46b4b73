//! Absolute-deadline pacing: cycle k starts at `start + k·period`, whatever the cycles
//! before it took, so that timing errors never accumulate. A cycle that overran its
//! deadline is counted as missed and the next starts at once; the schedule is not shifted.
//!
//! Sleeping alone wakes late by the machine's wake-up latency (about 90 µs at the median
//! on this VM, milliseconds at the tail): the pacer sleeps until `spin` before the
//! deadline and spins the rest (without yielding: a yield hands the core away for a
//! scheduler slice, milliseconds), which trades that much CPU
//! per cycle for a wake-up on time.

use std::time::{Duration, Instant};

pub struct Pacer {
    start: Instant,
    period: Duration,
    cycle: u64,
    spin: Duration,
    /// Cycles whose work ran past the next cycle's deadline.
    pub missed: u64,
}

impl Pacer {
    /// Cycles at `rate` per second, sleeping until `spin` before each deadline.
    pub fn new(rate: f64, spin: Duration) -> Pacer {
        Pacer { start: Instant::now(), period: Duration::from_secs_f64(1.0 / rate), cycle: 0, spin, missed: 0 }
    }

    /// Seconds since the first cycle's deadline.
    pub fn now(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// The deadline of the cycle about to start.
    pub fn deadline(&self) -> Instant {
        self.start + self.period * (self.cycle as u32)
    }

    /// Waits for the next cycle's deadline with `sleep` (which returns false to stop);
    /// returns how late the wake-up was, or None to stop.
    pub fn wait(&mut self, mut sleep: impl FnMut(Duration) -> bool) -> Option<Duration> {
        self.cycle += 1;
        let deadline = self.deadline();
        let now = Instant::now();
        if now > deadline {
            self.missed += 1;
        } else {
            if !sleep((deadline - now).saturating_sub(self.spin)) {
                return None;
            }
            while Instant::now() < deadline {
                std::hint::spin_loop();
            }
        }
        Some(Instant::now().saturating_duration_since(deadline))
    }
}
