//! Seeded bad inputs for the no-panic tests, on stable Rust and without a dependency: a
//! valid text mutated (numbers made NaN, infinite, huge, negative or garbage; lines
//! dropped, doubled, swapped or cut; bytes flipped), and random bit patterns for binary
//! messages. The same seed gives the same inputs on every machine, so a failure names
//! its seed and case and reproduces.
//!
//! `PHIM_FUZZ_CASES=N` runs N cases per test instead of its default (the long run of
//! docs/BENCHMARKS.md).

use std::fmt::Debug;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A splitmix64 stream.
#[derive(Clone, Debug)]
pub struct Mutator {
    state: u64,
}

/// Numbers that break parsers and arithmetic.
pub const NASTY: [&str; 24] = [
    "NaN",
    "nan",
    "inf",
    "-inf",
    "1e309",
    "-1e309",
    "1e-320",
    "0",
    "-0",
    "-1",
    "1e30",
    "-1e30",
    "18446744073709551616",
    "-9223372036854775809",
    "4294967296",
    "0x10",
    "1.2.3",
    "",
    "--1",
    "1e",
    ".",
    "+",
    "9999999999",
    "3.4e38",
];

impl Mutator {
    pub fn new(seed: u64) -> Mutator {
        Mutator { state: seed }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// A number as text: nasty one time in two, else an ordinary one of any sign and size.
    pub fn number(&mut self) -> String {
        if self.below(2) == 0 {
            NASTY[self.below(NASTY.len())].to_string()
        } else {
            let magnitude = 10f64.powi(self.below(12) as i32 - 6);
            let v = (self.next_u64() as f64 / u64::MAX as f64 * 2.0 - 1.0) * magnitude;
            format!("{v}")
        }
    }

    /// An f64 from random bits half the time (NaNs, infinities, subnormals, huge), else a
    /// value of ordinary size.
    pub fn f64(&mut self) -> f64 {
        match self.below(4) {
            0 => f64::from_bits(self.next_u64()),
            1 => [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, f64::MAX, f64::MIN_POSITIVE][self.below(7)],
            _ => (self.next_u64() as f64 / u64::MAX as f64 * 2.0 - 1.0) * 10f64.powi(self.below(8) as i32 - 4),
        }
    }

    /// A u32 that is often at or near the edge of a count's range.
    pub fn count(&mut self, max: u32) -> u32 {
        match self.below(4) {
            0 => self.next_u64() as u32,
            1 => [0, 1, max.saturating_sub(1), max, max.saturating_add(1), u32::MAX][self.below(6)],
            _ => self.below(max as usize + 2) as u32,
        }
    }

    /// `text` with one to three mutations.
    pub fn mutate(&mut self, text: &str) -> String {
        let mut t = text.to_string();
        for _ in 0..1 + self.below(3) {
            t = self.mutate_once(&t);
        }
        t
    }

    fn mutate_once(&mut self, text: &str) -> String {
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        if lines.is_empty() {
            return self.number();
        }
        let k = self.below(lines.len());
        match self.below(9) {
            // A number replaced (the common case: most of these inputs are numbers).
            0..=3 => lines[k] = self.replace_a_number(&lines[k]),
            4 => drop(lines.remove(k)),
            5 => {
                let copy = lines[k].clone();
                lines.insert(self.below(lines.len() + 1), copy);
            }
            6 => {
                let j = self.below(lines.len());
                lines.swap(k, j);
            }
            7 => {
                // Cut the line (or the whole text) at a char boundary.
                let cut = self.char_boundary(&lines[k]);
                lines[k].truncate(cut);
                if self.below(4) == 0 {
                    lines.truncate(k + 1);
                }
            }
            _ => {
                // A byte flipped to another printable one, or a control character inserted.
                let at = self.char_boundary(&lines[k]);
                let c = if self.below(3) == 0 {
                    ['\0', '\t', '"', '[', ']', '=', '#', '\u{feff}'][self.below(8)]
                } else {
                    (b' ' + self.below(95) as u8) as char
                };
                lines[k].insert(at, c);
            }
        }
        lines.join("\n")
    }

    fn char_boundary(&mut self, s: &str) -> usize {
        let bounds: Vec<usize> = s.char_indices().map(|(i, _)| i).chain(std::iter::once(s.len())).collect();
        bounds[self.below(bounds.len())]
    }

    /// One number-like token of `line` replaced by [`Mutator::number`].
    fn replace_a_number(&mut self, line: &str) -> String {
        let is_num = |c: char| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e' | 'E');
        let mut spans = Vec::new();
        let mut start = None;
        for (i, c) in line.char_indices().chain(std::iter::once((line.len(), ' '))) {
            match (start, is_num(c) && i < line.len()) {
                (None, true) => start = Some(i),
                (Some(s), false) => {
                    if line[s..i].chars().any(|c| c.is_ascii_digit()) {
                        spans.push((s, i));
                    }
                    start = None;
                }
                _ => {}
            }
        }
        if spans.is_empty() {
            return format!("{line} {}", self.number());
        }
        let (s, e) = spans[self.below(spans.len())];
        format!("{}{}{}", &line[..s], self.number(), &line[e..])
    }
}

/// How many cases a test runs: `PHIM_FUZZ_CASES`, else `default`.
pub fn cases(default: usize) -> usize {
    std::env::var("PHIM_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Runs `check` on `cases` inputs made by `make` from a [`Mutator`] seeded `seed`; a
/// panic fails the test naming the case and showing its input. Returns how many of the
/// inputs `check` accepted (returned true for), so a test can tell it exercised both
/// ways.
pub fn no_panic<T: Debug>(
    seed: u64,
    cases: usize,
    mut make: impl FnMut(&mut Mutator) -> T,
    mut check: impl FnMut(&T) -> bool,
) -> usize {
    let mut m = Mutator::new(seed);
    let mut accepted = 0;
    for case in 0..cases {
        let input = make(&mut m);
        match catch_unwind(AssertUnwindSafe(|| check(&input))) {
            Ok(ok) => accepted += ok as usize,
            Err(e) => {
                let why =
                    e.downcast_ref::<String>().cloned().or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()));
                panic!("seed {seed}, case {case} panicked ({}) on input {input:?}", why.unwrap_or_default());
            }
        }
    }
    accepted
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_seed_gives_the_same_inputs_and_mutations_change_the_text() {
        let text = "[target]\nposition = [0.9, -0.25]\nfriction = 0.5";
        let (mut a, mut b) = (Mutator::new(4), Mutator::new(4));
        let (xs, ys): (Vec<_>, Vec<_>) = (0..200).map(|_| (a.mutate(text), b.mutate(text))).unzip();
        assert_eq!(xs, ys);
        let changed = xs.iter().filter(|x| x.as_str() != text).count();
        assert!(changed > 180, "{changed} of 200 changed");
        let accepted = no_panic(1, 100, |m| m.below(10), |&k| k < 5);
        assert!((30..70).contains(&accepted), "{accepted}");
    }

    #[test]
    #[should_panic(expected = "case")]
    fn a_panic_names_its_case() {
        no_panic(1, 100, |m| m.below(10), |&k| k < 9 || panic!("nine"));
    }
}
