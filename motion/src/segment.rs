//! A motion: segments the arm runs one after the other, each from rest to rest, and their
//! timing — the one definition of "how the arm moves" that the planner simulates and the
//! executor commands.
//!
//! A [`Segment::Path`] follows a joint path with its parameter s(t) a time-optimal
//! jerk-limited profile from rest at 0 to rest at the path's end, zone by zone (otg, one
//! degree of freedom; [`crate::path_speed`]); a [`Segment::Joints`] is a
//! phase-synchronised joint-space move (a straight line in joint space); a [`Segment::Dwell`] waits at rest while the gripper moves. The
//! executor runs the same profiles online at its rate; [`Sampler`] runs them offline at
//! any step, for the planner's physics.

use crate::joint_path::{JointPath, Joints, Limits3};
use otg::{Limits, OtgError, Problem, State, Synchronization, Trajectory};

/// One piece of a motion.
#[derive(Clone, Debug, PartialEq)]
pub enum Segment {
    /// Along a joint path, rest to rest; `push` marks the sweeps that push objects.
    Path { path: JointPath, open: bool, push: bool },
    /// A joint-space move, rest to rest.
    Joints { from: Joints, to: Joints, open: bool },
    /// At rest while the gripper opens or closes.
    Dwell { at: Joints, seconds: f64, open: bool },
}

impl Segment {
    /// Whether the gripper is open during the segment.
    pub fn open(&self) -> bool {
        match *self {
            Segment::Path { open, .. } | Segment::Joints { open, .. } | Segment::Dwell { open, .. } => open,
        }
    }

    /// The joints at the segment's end.
    pub fn end(&self) -> Joints {
        match self {
            Segment::Path { path, .. } => path.spline.last(),
            Segment::Joints { to, .. } => *to,
            Segment::Dwell { at, .. } => *at,
        }
    }
}

/// The path parameter's limits as otg's.
pub fn path_parameter_limits(l: Limits3) -> Limits {
    Limits::symmetric(l.v, l.a, l.j)
}

/// The problem of a joint path's parameter across its zone `zone`: from the zone's start
/// at its entry speed to its end at its exit speed, within its limits (rest to rest over
/// the whole path).
pub fn path_problem(path: &JointPath, zone: usize) -> Problem<1> {
    let z = &path.zones[zone];
    Problem::new(
        [State::new(z.start, z.entry_speed, 0.0)],
        [State::new(z.end, z.exit_speed, 0.0)],
        [path_parameter_limits(z.limits)],
    )
}

/// The joint limits of the arm as otg's, with the position bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    pub limits: [Limits; 7],
    pub position_min: [f64; 7],
    pub position_max: [f64; 7],
}

impl JointLimits {
    /// The rest-to-rest, phase-synchronised problem from `from` to `to`.
    pub fn problem(&self, from: &Joints, to: &Joints) -> Problem<7> {
        let mut p = Problem::new(
            std::array::from_fn(|k| State::new(from[k], 0.0, 0.0)),
            std::array::from_fn(|k| State::new(to[k], 0.0, 0.0)),
            self.limits,
        );
        p.synchronization = Synchronization::Phase;
        p.position_min = self.position_min;
        p.position_max = self.position_max;
        p
    }
}

/// A motion sampled at a fixed step: the joints and the gripper after each step.
pub struct Sampler<'a> {
    segments: &'a [Segment],
    limits: JointLimits,
    dt: f64,
    /// How far into a step (a fraction of `dt`) the motion's clock lags the steps'.
    phase: f64,
    index: usize,
    cycle: u64,
    current: Option<Timed>,
}

// One lives at a time, in the sampler: boxing the larger would allocate per segment.
#[allow(clippy::large_enum_variant)]
enum Timed {
    /// The trajectory across zone `zone`, which began `offset` s after the segment did.
    Path {
        zone: usize,
        offset: f64,
        trajectory: Trajectory<1>,
    },
    Joints(Trajectory<7>),
    Dwell(f64),
}

/// One sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    pub q: Joints,
    pub open: bool,
    /// The segment it belongs to, and whether that segment pushes.
    pub segment: usize,
    pub push: bool,
}

impl<'a> Sampler<'a> {
    pub fn new(segments: &'a [Segment], limits: JointLimits, dt: f64) -> Sampler<'a> {
        Sampler { segments, limits, dt, phase: 0.0, index: 0, cycle: 0, current: None }
    }

    /// Samples each segment at `(k − phase)·dt` after its start instead of `k·dt`: a
    /// motion that began `phase` of a step after a physics step did (clamped to [0, 1)).
    /// Where a push ends can depend on that by millimetres (the arm meets a can a
    /// fraction of a step earlier or later), and an executor's clock is not the
    /// planner's physics clock: a planner samples it to tell such pushes apart.
    pub fn with_phase(mut self, phase: f64) -> Sampler<'a> {
        self.phase = if phase.is_finite() { phase.clamp(0.0, 1.0 - 1e-9) } else { 0.0 };
        self
    }

    /// The next sample, None after the last segment's end; an error when a joint move has
    /// no trajectory.
    pub fn next_sample(&mut self) -> Result<Option<Sample>, OtgError> {
        loop {
            let Some(segment) = self.segments.get(self.index) else { return Ok(None) };
            if self.current.is_none() {
                self.current = Some(match segment {
                    Segment::Path { path, .. } => {
                        Timed::Path { zone: 0, offset: 0.0, trajectory: Trajectory::calculate(&path_problem(path, 0))? }
                    }
                    Segment::Joints { from, to, .. } => {
                        Timed::Joints(Trajectory::calculate(&self.limits.problem(from, to))?)
                    }
                    Segment::Dwell { seconds, .. } => Timed::Dwell(*seconds),
                });
                self.cycle = 0;
            }
            self.cycle += 1;
            let t = (self.cycle as f64 - self.phase) * self.dt;
            if let (Some(Timed::Path { zone, offset, trajectory }), Segment::Path { path, .. }) =
                (self.current.as_mut(), segment)
            {
                // On to the zone this sample falls in.
                while *zone + 1 < path.zones.len() && t >= *offset + trajectory.duration {
                    *offset += trajectory.duration;
                    *zone += 1;
                    *trajectory = Trajectory::calculate(&path_problem(path, *zone))?;
                }
            }
            let (duration, q) = match (self.current.as_ref().expect("set above"), segment) {
                (Timed::Path { zone, offset, trajectory }, Segment::Path { path, .. }) => {
                    let last = *zone + 1 == path.zones.len();
                    let end = offset + trajectory.duration;
                    let s = if last && t >= end - 1e-12 { path.length() } else { trajectory.at_time(t - offset)[0].p };
                    (if last { end } else { f64::INFINITY }, path.spline.eval(s)[0])
                }
                (Timed::Joints(traj), Segment::Joints { to, .. }) => {
                    let q = if t >= traj.duration - 1e-12 {
                        *to
                    } else {
                        let states = traj.at_time(t);
                        Joints::from(std::array::from_fn::<f64, 7, _>(|k| states[k].p))
                    };
                    (traj.duration, q)
                }
                (Timed::Dwell(seconds), s) => (*seconds, s.end()),
                _ => unreachable!("the timing matches its segment"),
            };
            if self.cycle > 1 && t - self.dt >= duration - 1e-12 {
                // The previous sample was this segment's end: on to the next.
                self.index += 1;
                self.current = None;
                continue;
            }
            let push = matches!(segment, Segment::Path { push: true, .. });
            // A path's spline through IK points within the limits can overshoot one by a
            // hair between them (S5: s0 by 8e-5 rad). The arm stops at the limit, as the
            // executor clamps and the twin follows: the planner's arm must too, or the two
            // meet a can a hair apart and part by centimetres.
            let (lo, hi) = (&self.limits.position_min, &self.limits.position_max);
            let q = Joints::from(std::array::from_fn::<f64, 7, _>(|k| q[k].clamp(lo[k], hi[k])));
            return Ok(Some(Sample { q, open: segment.open(), segment: self.index, push }));
        }
    }
}
