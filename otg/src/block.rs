//! Which durations a degree of freedom can be stretched to.
//!
//! The extremal profiles of step 1 bound the feasible durations: the fastest is the minimum,
//! and when the target moves (a non-zero target velocity or acceleration cannot be waited
//! out) further extremals come in pairs that enclose durations no profile has. With `n`
//! extremals ascending, the intervals between the 2nd and 3rd, the 4th and 5th are blocked;
//! an even count (an extremal lost to rounding, in practice a twin of the fastest) blocks
//! from the fastest to the next, as Ruckig does.

use crate::profile::Segments;
use crate::step1::Extremals;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Block {
    /// The time-optimal profile and its duration.
    pub fastest: Segments,
    pub t_min: f64,
    /// Open intervals of durations no profile has, with the profile at each right end.
    pub blocked: [(f64, f64); 2],
    pub right_ends: [Segments; 2],
    pub len: usize,
}

impl Block {
    pub fn new(ex: &Extremals) -> Option<Self> {
        if ex.len == 0 {
            return None;
        }
        let mut block = Self { fastest: ex.profiles[0], t_min: ex.durations[0], ..Self::default() };
        let first = if ex.len % 2 == 1 { 1 } else { 0 };
        let mut k = first;
        while k + 1 < ex.len && block.len < 2 {
            block.blocked[block.len] = (ex.durations[k], ex.durations[k + 1]);
            block.right_ends[block.len] = ex.profiles[k + 1];
            block.len += 1;
            k += 2;
        }
        Some(block)
    }

    /// No profile of exactly this duration exists.
    pub fn is_blocked(&self, t: f64) -> bool {
        // Braking durations are added and taken away again: a rounding's width is not a block.
        let eps = 1e-12 * t.abs().max(1.0);
        t < self.t_min - eps || self.blocked[..self.len].iter().any(|&(lo, hi)| lo + eps < t && t < hi - eps)
    }

    /// The extremal profile of exactly this duration, if `t` is one.
    pub fn extremal_of(&self, t: f64) -> Option<Segments> {
        let near = |d: f64| (t - d).abs() <= 1e-12 * d.max(1.0);
        if near(self.t_min) {
            return Some(self.fastest);
        }
        (0..self.len).find(|&k| near(self.blocked[k].1)).map(|k| self.right_ends[k])
    }
}
