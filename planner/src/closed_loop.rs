//! Closed-loop execution in the experiment, as `phim executor --mode closed-loop` does it
//! in the pipeline: before the first push and after every push the world is observed the
//! way perception reports it (before the first, against the scene the plan was made on: a
//! plan made on stale positions is made again before it pushes anything);
//! an object the rest of the plan depends on ([`world::ahead`]: the target, one in Π, one
//! the remaining pushes come near) farther than the drift threshold from where the plan
//! expected it, or Π (as the planner sees it, with its robust margin) still blocked once
//! the plan is done, makes the method plan again from what it sees, up to a number of
//! replans. A replan that finds nothing keeps the plan in hand, as the executor does.
//! Success is judged on the world as it really is, in the true Π.
//!
//! What perception gets wrong after the first plan is the [`Observation`]: each object
//! off by the offset the trial drew for it (a tag stuck off the object's centre, turning
//! with the object: closed loop sees the world no better than the first plan did, only
//! after each push), a fresh draw at every look, or nothing (the first plan was made on
//! stale positions, the world seen since is the world). An error that stays repeats
//! every replan's mistake: a push aimed where a can is reported misses it, and so does
//! the next plan's. So a push that met an object it was expected to move is evidence
//! against perception, and the loop believes that object, from then on, where the push
//! would have missed it ([`crate::evidence`], [`Replanning::explain_misses`]).

use crate::actions::{self, Poses};
use crate::baselines::{self, Method};
use crate::evidence::{self, Corrections};
use crate::execute::{Draw, Executing, Execution, GaveUp, Noise};
use crate::mcts::PlanError;
use crate::plan::PlannedAction;
use serde::Serialize;
use world::config::Config;
use world::footprint::Vec2;
use world::rng::Rng;
use world::scene::{reconcile, validate};
use world::Scene;

/// When closed loop replans.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Replanning {
    /// An object farther than this from where the plan expected it (m) is drift.
    pub drift_threshold: f64,
    /// Plans made after the first one, at most.
    pub max_replans: usize,
    /// Replan on any object's drift, not only on that of the objects the rest of the plan
    /// depends on (the executor's `--drift-anywhere`).
    pub drift_anywhere: bool,
    /// Where a push the plan expected to move an object leaves it seen where it was, move
    /// the belief of that object, from then on, the least distance (up to twice
    /// `planner.belief_noise`) that explains the miss ([`crate::evidence`]).
    pub explain_misses: bool,
}

impl Default for Replanning {
    /// The executor's defaults (`phim executor --drift-threshold`) and the bench's 8 replans.
    fn default() -> Self {
        Replanning { drift_threshold: 0.02, max_replans: 8, drift_anywhere: false, explain_misses: true }
    }
}

/// What closed loop's perception gets wrong after the first plan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Observation {
    /// Each object stays off by its trial's offset, turning with it: a tag stuck off the
    /// object's centre, or a calibration error. Closed loop never sees better than the
    /// first plan did.
    #[default]
    Offset,
    /// Every observation draws its error afresh from the noise model.
    Fresh,
    /// The truth: the error was the first plan's alone.
    Exact,
}

/// What perception reports of a trial's world: each object's true pose, off by the
/// trial's offset for it turned with the object since the start, or by a fresh draw.
#[derive(Clone, Debug)]
pub struct Perception {
    /// Per object, the target first: reported minus true position at the start.
    offsets: Vec<Vec2>,
    /// The objects' true yaws at the start.
    yaws: Vec<f64>,
    /// Draws a new error per observation (seeded).
    fresh: Option<(Noise, Rng)>,
}

impl Perception {
    /// Perception without error, of `scene`'s objects.
    pub fn exact(scene: &Scene) -> Perception {
        Perception {
            offsets: scene.objects().map(|_| [0.0, 0.0]).collect(),
            yaws: scene.objects().map(|o| o.yaw).collect(),
            fresh: None,
        }
    }

    /// The error of `draw` (what the planner was given against the world), kept or drawn
    /// afresh from `noise` with `seed` as `observation` says.
    pub fn of(draw: &Draw, observation: Observation, noise: &Noise, seed: u64) -> Perception {
        let exact = Perception::exact(&draw.actual);
        match observation {
            Observation::Exact => exact,
            Observation::Fresh => Perception { fresh: Some((*noise, Rng::new(seed ^ 0x6f62_7365))), ..exact },
            Observation::Offset => Perception {
                offsets: draw
                    .perceived
                    .objects()
                    .zip(draw.actual.objects())
                    .map(|(p, a)| [p.position[0] - a.position[0], p.position[1] - a.position[1]])
                    .collect(),
                ..exact
            },
        }
    }

    /// The poses perception reports for the true `poses`.
    pub fn observe(&mut self, poses: &Poses) -> Poses {
        if let Some((noise, rng)) = &mut self.fresh {
            return poses
                .iter()
                .map(|&(p, yaw)| {
                    let d = crate::execute::offset(noise, rng);
                    ([p[0] + d[0], p[1] + d[1]], yaw)
                })
                .collect();
        }
        poses
            .iter()
            .zip(self.offsets.iter().zip(&self.yaws))
            .map(|(&(p, yaw), (d, yaw0))| {
                let (s, c) = libm::sincos(yaw - yaw0);
                ([p[0] + c * d[0] - s * d[1], p[1] + s * d[0] + c * d[1]], yaw)
            })
            .collect()
    }
}

/// `scene` with its objects at `poses` (the target first), made consistent as the planner
/// node makes a perception frame: overlaps separated, then validated.
pub fn scene_at(scene: &Scene, poses: &Poses, config: &Config) -> Result<Scene, String> {
    let mut s = scene.clone();
    s.target.position = poses[0].0;
    s.target.yaw = poses[0].1;
    for (o, &(p, yaw)) in s.obstacles.iter_mut().zip(&poses[1..]) {
        o.position = p;
        o.yaw = yaw;
    }
    reconcile::separate(&mut s)
        .map_err(|(i, shift)| format!("object {i} would need a {:.1} cm correction", shift * 100.0))?;
    validate(&s, config, &s.name).map_err(|e| e.to_string())?;
    Ok(s)
}

/// The largest distance of an object from where `plan[k]` expected it (m), among the
/// objects the rest of the plan depends on: the target, those in Π (where they are seen,
/// or where they were expected), those within reach of the pushes after `k` or of the
/// objects they move ([`world::ahead`]). `scene` gives the objects' shapes and the shelf.
pub fn drift_ahead(observed: &Poses, plan: &[PlannedAction], k: usize, scene: &Scene, config: &Config) -> f64 {
    let expected: Poses = plan[k].objects.iter().map(|o| (o.position, o.yaw)).collect();
    drift_before(observed, &expected, &plan[k + 1..], scene, config)
}

/// The largest distance of an object from `expected` (m), among the objects the pushes
/// `rest`, which begin with the objects at `expected`, depend on (as [`drift_ahead`]).
/// Before a plan's first push, `expected` is the scene it was made on: a world that
/// changed while the plan was made (or was never where the planner was told) is drift.
pub fn drift_before(observed: &Poses, expected: &Poses, rest: &[PlannedAction], scene: &Scene, config: &Config) -> f64 {
    let tip = scene.pusher.tip;
    let seen_in = actions::view(scene, observed, tip, config).in_region;
    let expected_in = actions::view(scene, expected, tip, config).in_region;
    let reach: Vec<f64> = scene.objects().map(|o| o.shape.reach()).collect();
    // Where each object stands before push j of `rest`.
    let before = |j: usize, o: usize| if j == 0 { expected[o].0 } else { rest[j - 1].objects[o].position };
    let near_rest = |i: usize, p: Vec2| {
        rest.iter().enumerate().any(|(j, next)| {
            let a = &next.action;
            world::ahead::arm_comes_near(&a.waypoints, a.yaw, p, reach[i])
                || (0..next.objects.len().min(expected.len())).filter(|&o| o != i).any(|o| {
                    let (from, to) = (before(j, o), next.objects[o].position);
                    world::ahead::moved_object_comes_near(from, to, reach[o], p, reach[i])
                })
        })
    };
    observed
        .iter()
        .zip(expected)
        .enumerate()
        .filter(|&(i, ((p, _), (e, _)))| {
            let in_region = i > 0 && (seen_in.contains(&(i - 1)) || expected_in.contains(&(i - 1)));
            world::ahead::matters(i, in_region, *p, *e, |at| near_rest(i, at))
        })
        .map(|(_, ((p, _), (e, _)))| (p[0] - e[0]).hypot(p[1] - e[1]))
        .fold(0.0, f64::max)
}

/// The poses `action` left, as the plan expected them.
fn poses_of(action: &PlannedAction) -> Poses {
    action.objects.iter().map(|o| (o.position, o.yaw)).collect()
}

/// The largest distance of an object from where it was expected (m).
fn drift(observed: &Poses, expected: impl IntoIterator<Item = Vec2>) -> f64 {
    observed.iter().zip(expected).map(|((p, _), e)| (p[0] - e[0]).hypot(p[1] - e[1])).fold(0.0, f64::max)
}

/// How one closed-loop trial runs: the method that replans, how, and what it sees.
pub struct Loop {
    pub method: Method,
    pub rules: Replanning,
    pub perception: Perception,
    /// The pusher's path noise.
    pub noise: Noise,
}

/// Executes `first` (planned by `l.method` on `draw.perceived`) in `draw.actual`,
/// replanning on what `l.perception` reports as `l.rules` say. Replan `k`'s seed follows
/// from `seed` and `k`.
pub fn closed_loop(
    draw: &Draw,
    config: &Config,
    first: &[PlannedAction],
    l: &Loop,
    seed: u64,
) -> Result<Execution, PlanError> {
    let (mut perception, rules) = (l.perception.clone(), &l.rules);
    let mut run = Executing::new(&draw.actual, config, &l.noise, seed)?;
    let mut plan = first.to_vec();
    // The plan's first action still to run, and whether the plan in hand was kept when a
    // replan found nothing (its drift is known then, and no longer replanned on).
    let (mut start, mut kept) = (0, false);
    let mut replans = 0;
    // What the misses taught of perception's error, and the poses the plan in hand was
    // made on.
    let mut corrections = Corrections::none(run.poses.len());
    let mut planned_on = actions::scene_poses(&draw.perceived);
    loop {
        // Where the plan in hand goes on when a replan after a drift finds nothing.
        let mut resume = None;
        let mut observed = corrections.apply(&perception.observe(&run.poses));
        if replans == 0 {
            // Before the first push: the world against the scene the plan was made on.
            let off = if rules.drift_anywhere {
                drift(&observed, planned_on.iter().map(|(p, _)| *p))
            } else {
                drift_before(&observed, &planned_on, &plan, &run.actual, config)
            };
            if off > rules.drift_threshold {
                resume = Some(0);
            }
        }
        for (k, action) in plan.iter().enumerate().skip(start) {
            if resume.is_some() {
                break;
            }
            let before = std::mem::take(&mut observed);
            if let Some(failed) = run.push(action, config)? {
                return Ok(Execution { replans, ..failed });
            }
            // One look per push: a fresh error is drawn per look, and a correction learnt
            // from this look applies to it.
            let seen = perception.observe(&run.poses);
            observed = corrections.apply(&seen);
            if rules.explain_misses {
                let expected = if k == 0 { planned_on.clone() } else { poses_of(&plan[k - 1]) };
                let missed = evidence::missed(action, &expected, &before, &observed);
                if let (false, Ok(believed)) = (missed.is_empty(), scene_at(&draw.perceived, &before, config)) {
                    let max_shift = 2.0 * config.planner.belief_noise;
                    for i in missed {
                        if let Some(shift) = evidence::explain_miss(&believed, action, i, max_shift, config)? {
                            corrections.add(i, shift, observed[i].1);
                        }
                    }
                    observed = corrections.apply(&seen);
                }
            }
            let acted_on = if rules.drift_anywhere {
                drift(&observed, action.objects.iter().map(|o| o.position))
            } else {
                drift_ahead(&observed, &plan, k, &run.actual, config)
            };
            if acted_on > rules.drift_threshold && !kept {
                resume = Some(k + 1);
                break;
            }
        }
        // The plan is done (an empty one too): done for good where perception sees Π
        // clear as the planner sees it, widened by its margin against perception's error.
        let clear = || actions::view(&run.actual, &observed, run.actual.pusher.tip, config).in_region.is_empty();
        if resume.is_none() && clear() {
            return Ok(run.end(config, replans, None));
        }
        if replans == rules.max_replans {
            return Ok(run.end(config, replans, Some(GaveUp::Replans(replans))));
        }
        replans += 1;
        let scene = match scene_at(&draw.perceived, &observed, config) {
            Ok(s) => s,
            Err(why) => return Ok(run.end(config, replans, Some(GaveUp::Unobservable(why)))),
        };
        let seed = crate::experiment::mix(&[seed, 0x7265_706c, replans as u64]);
        let next = baselines::plan(l.method, &scene, config, seed)?;
        if !next.success {
            // As the executor does (`Event::PlanKept`): the plan in hand goes on after the
            // push that drifted, as open loop would (it may still clear the path from
            // there; giving up never does); with none of it left, the grasp is tried where
            // things stand, and succeeds where the true Π is clear.
            match resume {
                Some(k) if k < plan.len() => (start, kept) = (k, true),
                _ => {
                    let end = run.end(config, replans, None);
                    let gave_up = (!end.success).then_some(GaveUp::NoPlan(replans));
                    return Ok(Execution { gave_up, ..end });
                }
            }
            continue;
        }
        if next.actions.is_empty() {
            // The planner sees Π clear (on a band narrower than the check above, where it
            // fell back to one): as the executor does with an empty plan, the grasp is
            // tried where things stand.
            return Ok(run.end(config, replans, None));
        }
        (plan, start, kept) = (next.actions, 0, false);
        planned_on = actions::scene_poses(&scene);
    }
}
