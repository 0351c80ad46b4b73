//! Perception as the pipeline sees it: frames of tag poses from a source, made as
//! imperfect as asked (noise per axis, dropped frames, latency), recorded to and replayed
//! from a plain-text log.
//!
//! - [`Degrade`]: σ per axis, dropout probability, latency; seeded.
//! - [`log`]: the recording format, one line per tag, and its reader.
//!
//! Sources: a scene file (a static world, before the simulated twin exists), a recorded
//! log; the twin's ground truth comes with the sim.

pub mod camera;
pub mod cli;
pub mod log;

use shm_types::TagPoses;
use std::collections::VecDeque;
use world::rng::Rng;
use world::Scene;

/// How perception falls short of the truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Imperfection {
    /// Standard deviation of the noise on x, y, z (m) and yaw (rad).
    pub sigma: [f64; 4],
    /// Probability that a frame is lost.
    pub dropout: f64,
    /// Frames reach subscribers this long after capture (s).
    pub latency: f64,
}

impl Default for Imperfection {
    fn default() -> Self {
        Imperfection { sigma: [0.0; 4], dropout: 0.0, latency: 0.0 }
    }
}

/// Applies an [`Imperfection`] to a stream of true frames, seeded.
pub struct Degrade {
    pub imperfection: Imperfection,
    rng: Rng,
    /// Frames captured but not yet due (latency), oldest first, with their due times.
    pending: VecDeque<(f64, TagPoses)>,
}

impl Degrade {
    pub fn new(imperfection: Imperfection, seed: u64) -> Degrade {
        Degrade { imperfection, rng: Rng::new(seed), pending: VecDeque::new() }
    }

    fn gaussian(&mut self) -> f64 {
        let u = 1.0 - self.rng.unit();
        let v = self.rng.unit();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }

    /// Takes the true frame captured at time `now` (s); returns the frames due at `now`
    /// (noise applied, dropped ones gone), oldest first.
    pub fn step(&mut self, truth: &TagPoses, now: f64) -> Vec<TagPoses> {
        let mut frame = *truth;
        let s = self.imperfection.sigma;
        for k in 0..frame.tags().len() {
            let noise = [self.gaussian(), self.gaussian(), self.gaussian(), self.gaussian()];
            let t = &mut frame.tags[k];
            t.x += s[0] * noise[0];
            t.y += s[1] * noise[1];
            t.z += s[2] * noise[2];
            t.yaw += s[3] * noise[3];
        }
        if self.rng.unit() >= self.imperfection.dropout {
            self.pending.push_back((now + self.imperfection.latency, frame));
        }
        let mut due = Vec::new();
        while self.pending.front().is_some_and(|(t, _)| *t <= now + 1e-12) {
            if let Some((_, f)) = self.pending.pop_front() {
                due.push(f);
            }
        }
        due
    }
}

/// A perception frame of a scene (tests, the simulated source): one tag per object.
pub fn tags_of(scene: &Scene, seq: u64, stamp_ns: u64) -> TagPoses {
    let z = scene.shelf.table_top_z;
    let objects = scene
        .objects()
        .enumerate()
        .map(|(k, o)| (o.id, k == 0, [o.position[0], o.position[1], z + o.shape.height() / 2.0], o.yaw));
    TagPoses::of_objects(seq, stamp_ns, objects)
}
