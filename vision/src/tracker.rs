//! Tags over frames: smoothing, outlier rejection and staleness.
//!
//! - Each tag's pose is smoothed exponentially (a pushed can moves a few millimetres a
//!   frame; the smoothing lags it by about a frame).
//! - A sighting that jumps beyond `jump` (or `jump_yaw`) from the estimate is held back:
//!   it replaces the estimate only once `confirm` sightings in a row agree with it (a can
//!   truly moved while hidden under the arm), never from a single misread.
//! - A tag not seen for `stale_after` is flagged stale and keeps its last pose.

/// What the tracker is told per frame: one tag's sighting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sighting {
    pub id: u32,
    pub position: [f64; 3],
    pub yaw: f64,
    pub quality: f64,
}

/// A tracked tag's state after a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Track {
    pub id: u32,
    pub position: [f64; 3],
    pub yaw: f64,
    pub quality: f64,
    /// When it was last seen (s, the caller's clock).
    pub last_seen: f64,
    /// Not seen for `stale_after`: the pose is the last one seen.
    pub stale: bool,
    /// Sightings held back as jumps so far (the pose is the one before the jump).
    pub held_back: usize,
}

impl Track {
    /// A tag as first seen, at `now`: the sighting as it is.
    pub fn first(s: &Sighting, now: f64) -> Track {
        Track {
            id: s.id,
            position: s.position,
            yaw: s.yaw,
            quality: s.quality,
            last_seen: now,
            stale: false,
            held_back: 0,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackerOptions {
    /// The weight of a new sighting in the estimate, in (0, 1] (1: no smoothing).
    pub smoothing: f64,
    /// A sighting farther than this from the estimate is a jump (m).
    pub jump: f64,
    /// A sighting turned more than this from the estimate is a jump (rad).
    pub jump_yaw: f64,
    /// Consecutive agreeing sightings that confirm a jump.
    pub confirm: usize,
    /// A tag not seen for this long is stale (s).
    pub stale_after: f64,
}

impl Default for TrackerOptions {
    fn default() -> Self {
        TrackerOptions { smoothing: 0.5, jump: 0.03, jump_yaw: 0.5, confirm: 3, stale_after: 0.5 }
    }
}

struct State {
    track: Track,
    /// A jump seen but not yet confirmed, and how many sightings agree with it.
    candidate: Option<(Sighting, usize)>,
}

pub struct Tracker {
    pub options: TrackerOptions,
    states: Vec<State>,
}

fn wrap(angle: f64) -> f64 {
    let a = angle.rem_euclid(std::f64::consts::TAU);
    if a > std::f64::consts::PI {
        a - std::f64::consts::TAU
    } else {
        a
    }
}

fn far(options: &TrackerOptions, a: ([f64; 3], f64), b: ([f64; 3], f64)) -> bool {
    let d = ((a.0[0] - b.0[0]).powi(2) + (a.0[1] - b.0[1]).powi(2) + (a.0[2] - b.0[2]).powi(2)).sqrt();
    d > options.jump || wrap(a.1 - b.1).abs() > options.jump_yaw
}

impl Tracker {
    pub fn new(options: TrackerOptions) -> Tracker {
        Tracker { options, states: Vec::new() }
    }

    /// Takes frame `now`'s sightings (one per id); returns every tag ever seen, by id.
    pub fn update(&mut self, now: f64, sightings: &[Sighting]) -> Vec<Track> {
        let o = self.options;
        for s in sightings {
            let Some(state) = self.states.iter_mut().find(|st| st.track.id == s.id) else {
                self.states.push(State { track: Track::first(s, now), candidate: None });
                continue;
            };
            let t = &mut state.track;
            t.last_seen = now;
            if far(&o, (s.position, s.yaw), (t.position, t.yaw)) {
                t.held_back += 1;
                let agreeing = match state.candidate {
                    Some((c, n)) if !far(&o, (s.position, s.yaw), (c.position, c.yaw)) => n + 1,
                    _ => 1,
                };
                if agreeing >= o.confirm {
                    // Confirmed: the tag is there now.
                    t.position = s.position;
                    t.yaw = s.yaw;
                    t.quality = s.quality;
                    state.candidate = None;
                } else {
                    state.candidate = Some((*s, agreeing));
                }
                continue;
            }
            state.candidate = None;
            let a = o.smoothing;
            for k in 0..3 {
                t.position[k] += a * (s.position[k] - t.position[k]);
            }
            t.yaw = wrap(t.yaw + a * wrap(s.yaw - t.yaw));
            t.quality += a * (s.quality - t.quality);
        }
        self.states.sort_by_key(|s| s.track.id);
        for state in &mut self.states {
            state.track.stale = now - state.track.last_seen > o.stale_after;
        }
        self.states.iter().map(|s| s.track).collect()
    }
}
