//! What a push that met nothing says about where an object is. A push the plan expected
//! to move an object, after which perception sees that object where it was, went through
//! the place perception reports it at without touching it: the object is not there. When
//! perception's error persists (a tag stuck off the object's centre), every replan made on
//! what it reports aims at the same wrong place, and the same push misses the same object
//! again. The closed loop instead moves its belief of the object the least distance that
//! explains the miss: to the nearest place from which the same push, simulated in the
//! world as believed before it (the arm's whole body, every other object), leaves the
//! object where it stood.
//!
//! Among the places equally near, the one in the middle of the widest arc of them is
//! taken: the evidence says where the object is not, and the middle of what is left is
//! the guess least likely to be off by much.

use crate::actions::Poses;
use crate::mcts::PlanError;
use crate::plan::PlannedAction;
use crate::pusher::{planning_scene, SimWorld};
use world::config::Config;
use world::footprint::Vec2;
use world::scene::validate;
use world::Scene;

/// A push expected to move an object at least this far (m) is expected to meet it.
pub const EXPECTED_MOVE: f64 = 0.01;
/// An object moved less than this (m), seen or simulated, was not met.
pub const UNMOVED: f64 = 0.003;
/// The directions tried around the object at each distance.
const DIRECTIONS: usize = 16;
/// The distances tried step by this much (m).
const STEP: f64 = 0.005;

/// What the closed loop has learnt of perception's error: per object, the shift from
/// where perception reports it to where the misses say it is, in the object's own frame
/// (a tag's offset turns with its object).
#[derive(Clone, Debug, PartialEq)]
pub struct Corrections {
    local: Vec<Vec2>,
}

impl Corrections {
    /// None yet, for `objects` objects.
    pub fn none(objects: usize) -> Corrections {
        Corrections { local: vec![[0.0, 0.0]; objects] }
    }

    /// `observed` corrected: each object moved by its shift, turned to its yaw.
    pub fn apply(&self, observed: &Poses) -> Poses {
        observed
            .iter()
            .zip(&self.local)
            .map(|(&(p, yaw), d)| {
                let w = rotate(*d, yaw);
                ([p[0] + w[0], p[1] + w[1]], yaw)
            })
            .collect()
    }

    /// Adds `shift` (the world's frame) to object `index`'s, which stands at `yaw` now.
    pub fn add(&mut self, index: usize, shift: Vec2, yaw: f64) {
        if let Some(d) = self.local.get_mut(index) {
            let l = rotate(shift, -yaw);
            *d = [d[0] + l[0], d[1] + l[1]];
        }
    }

    /// Object `index`'s shift in its own frame.
    pub fn of(&self, index: usize) -> Vec2 {
        self.local.get(index).copied().unwrap_or([0.0, 0.0])
    }
}

fn rotate(v: Vec2, angle: f64) -> Vec2 {
    let (s, c) = libm::sincos(angle);
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// The objects (the target is 0) that `action` was expected to move and that are seen
/// unmoved: `before` and `after` are what perception reported around the push, `expected`
/// the poses the plan expected before it.
pub fn missed(action: &PlannedAction, expected: &Poses, before: &Poses, after: &Poses) -> Vec<usize> {
    (0..expected.len().min(action.objects.len()).min(before.len()).min(after.len()))
        .filter(|&i| {
            distance(expected[i].0, action.objects[i].position) >= EXPECTED_MOVE
                && distance(before[i].0, after[i].0) < UNMOVED
        })
        .collect()
}

/// Where object `index` of `believed` (the world as believed before `action`, the target
/// object 0) must stand, at most `max_shift` (m) from where it is believed, for `action`
/// to leave it unmoved: the shift from its believed place, the least found (in steps of
/// [`STEP`], [`DIRECTIONS`] around). None where no place that near explains the miss.
pub fn explain_miss(
    believed: &Scene,
    action: &PlannedAction,
    index: usize,
    max_shift: f64,
    config: &Config,
) -> Result<Option<Vec2>, PlanError> {
    let steps = (max_shift / STEP).floor() as usize;
    for step in 1..=steps {
        let r = step as f64 * STEP;
        let mut unmet = [false; DIRECTIONS];
        for (d, unmet) in unmet.iter_mut().enumerate() {
            let shift = direction(d as f64, r);
            let Some(scene) = shifted(believed, index, shift, config) else { continue };
            *unmet = leaves_unmoved(&scene, action, index, config)?;
        }
        if let Some(middle) = middle_of_widest_arc(&unmet) {
            return Ok(Some(direction(middle, r)));
        }
    }
    Ok(None)
}

/// The shift of length `r` in direction `d` of [`DIRECTIONS`]; `d` may be fractional
/// (a half: between two).
fn direction(d: f64, r: f64) -> Vec2 {
    let angle = d * std::f64::consts::TAU / DIRECTIONS as f64;
    [r * libm::cos(angle), r * libm::sin(angle)]
}

/// `scene` with object `index` moved by `shift`, where it fits (on the shelf, clear of the
/// others).
fn shifted(scene: &Scene, index: usize, shift: Vec2, config: &Config) -> Option<Scene> {
    let mut s = scene.clone();
    let object = if index == 0 { &mut s.target } else { s.obstacles.get_mut(index - 1)? };
    object.position = [object.position[0] + shift[0], object.position[1] + shift[1]];
    validate(&s, config, &s.name).is_ok().then_some(s)
}

/// Whether `action`, simulated in `scene` (the arm from its waiting pose), leaves object
/// `index` unmoved.
fn leaves_unmoved(scene: &Scene, action: &PlannedAction, index: usize, config: &Config) -> Result<bool, PlanError> {
    let scene = planning_scene(scene, config);
    let mut world = SimWorld::new(&scene, config)?;
    let a = &action.action;
    let outcome =
        world.push(&a.waypoints, a.yaw, config.pusher.speed).map_err(|source| PlanError::Replay { step: 0, source })?;
    let (from, to) = (scene.objects().nth(index).map(|o| o.position), outcome.objects.get(index).map(|o| o.position));
    Ok(matches!((from, to), (Some(a), Some(b)) if distance(a, b) < UNMOVED))
}

fn distance(a: Vec2, b: Vec2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The direction (in [`DIRECTIONS`], fractional for an even count) in the middle of the
/// longest run of `true` around the circle; None for none.
fn middle_of_widest_arc(unmet: &[bool; DIRECTIONS]) -> Option<f64> {
    if unmet.iter().all(|&u| u) {
        return Some(0.0);
    }
    // Runs start right after a `false`, so none wraps unseen.
    let first_false = unmet.iter().position(|&u| !u)?;
    let (mut best, mut run) = (None::<(usize, usize)>, None::<(usize, usize)>);
    for k in 1..=DIRECTIONS {
        let d = (first_false + k) % DIRECTIONS;
        if unmet[d] {
            let (start, len) = run.unwrap_or((d, 0));
            run = Some((start, len + 1));
        } else if let Some(r) = run.take() {
            if best.is_none_or(|b| r.1 > b.1) {
                best = Some(r);
            }
        }
    }
    best.map(|(start, len)| (start as f64 + (len - 1) as f64 / 2.0) % DIRECTIONS as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn arc(on: &[usize]) -> [bool; DIRECTIONS] {
        let mut a = [false; DIRECTIONS];
        for &d in on {
            a[d] = true;
        }
        a
    }

    #[test]
    fn a_correction_turns_with_its_object() {
        let mut c = Corrections::none(2);
        let quarter = std::f64::consts::FRAC_PI_2;
        // Learnt while object 1 stood turned a quarter: 2 cm toward +x then.
        c.add(1, [0.02, 0.0], quarter);
        let seen: Poses = vec![([0.5, 0.0], 0.0), ([0.8, 0.1], quarter)];
        let at = c.apply(&seen);
        assert_eq!(at[0], seen[0], "nothing learnt of object 0");
        assert!((at[1].0[0] - 0.82).abs() < 1e-12 && (at[1].0[1] - 0.1).abs() < 1e-12, "{at:?}");
        // Turned back, the tag's offset turned with it: the correction is along −y now.
        let at = c.apply(&vec![seen[0], ([0.8, 0.1], 0.0)]);
        assert!((at[1].0[0] - 0.8).abs() < 1e-12 && (at[1].0[1] - 0.08).abs() < 1e-12, "{at:?}");
        // A second miss adds to the first.
        c.add(1, [0.0, 0.01], 0.0);
        assert!(c.of(1)[0].abs() < 1e-12 && (c.of(1)[1] - -0.01).abs() < 1e-12, "{:?}", c.of(1));
    }

    #[test]
    fn the_middle_of_the_widest_arc_wraps_around_and_halves() {
        assert_eq!(middle_of_widest_arc(&arc(&[])), None);
        assert_eq!(middle_of_widest_arc(&arc(&[3])), Some(3.0));
        assert_eq!(middle_of_widest_arc(&arc(&[3, 4])), Some(3.5));
        // 14, 15, 0, 1, 2 is wider than 6, 7, 8, and crosses 0.
        assert_eq!(middle_of_widest_arc(&arc(&[6, 7, 8, 14, 15, 0, 1, 2])), Some(0.0));
        assert_eq!(middle_of_widest_arc(&arc(&[15, 0])), Some(15.5));
        assert_eq!(middle_of_widest_arc(&[true; DIRECTIONS]), Some(0.0));
    }
}
