//! The arm's moves around a shelf: how a push action, the way out of the shelf and the
//! grasp become motions. The planner simulates exactly these motions and the executor
//! commands exactly these, so a plan is a prediction of what the arm will do.
//!
//! - A push enters from outside the shelf: a joint-space move (outside, in free space)
//!   to the joints that hold the gripper level at push height at the sweep's entry
//!   point, solved from one fixed seed so that the entry depends on the point alone;
//!   then the sweep as one continuous tool path at push speed, corners rounded.
//! - Between pushes the arm leaves the shelf: straight up above the objects, then back out
//!   above them to just outside the front. Nothing is dragged back along the table.
//! - The grasp comes in along the path region, level at push height, opens in front of
//!   the target, closes around it, lifts it and carries it out the way it came.

use crate::joint_path::{JointPath, Joints, Limits3, PathError, PathOptions};
use crate::segment::{JointLimits, Segment};
use crate::tool_path::{split_sharp, ToolPath};
use nalgebra::{Isometry3, Vector3};
use robot::baxter::level_pose;
use robot::ik::{IkError, IkOptions};
use robot::Chain;
use std::time::Duration;

/// The arm's moves' settings.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionOptions {
    /// The table top's height in the base frame, and the tool's height above it when
    /// pushing (m).
    pub table_top_z: f64,
    pub push_height: f64,
    /// The shelf's open front (m, base x); the gripper waits this far in front of it.
    pub front_x: f64,
    pub front_clearance: f64,
    /// The tool's height above the table top when it moves above the objects (m).
    pub transit_height: f64,
    /// Tool speed along a sweep (m/s): the planner's push speed.
    pub push_speed: f64,
    /// Tool speed on the way out of the shelf and during the grasp (m/s).
    pub transit_speed: f64,
    /// The tool's acceleration (m/s²) and jerk (m/s³) along its path.
    pub tool_acceleration: f64,
    pub tool_jerk: f64,
    /// Radius of a sweep's rounded corners (m).
    pub corner_radius: f64,
    pub path: PathOptions,
    /// Grasp: stop this far in front of the target to open (m); the tool's depth past the
    /// target's centre when closing (m); the lift (m); the gripper's open/close time (s).
    pub grasp_standoff: f64,
    pub grasp_depth: f64,
    /// The tool's height above the table top when it grasps (m): the push height where
    /// the fingers, level with it, hold the target's centre, else the target's centre
    /// (YCB scenes push at 5 cm, below the shortest object's top, and a 23.5 cm can's
    /// centre is 6.8 cm above that: the fingers closed under it).
    pub grasp_height: f64,
    pub lift: f64,
    pub gripper_time: f64,
    /// The ready pose: this far in front of the waiting line (m).
    pub retract: f64,
    /// After a sweep, the tool backs off this far along the reverse of its last motion
    /// before it leaves the shelf (m; `pusher.release`): the arm lets go of the cans it
    /// pressed, which it would otherwise drag up by friction as it rises.
    pub release: f64,
    /// A push ends out of the shelf ([`Policy::retreat`] after the sweep;
    /// `pusher.leave_after_sweep`), else at the sweep's end.
    pub leave_after_sweep: bool,
}

impl Default for MotionOptions {
    fn default() -> Self {
        MotionOptions {
            table_top_z: 0.0,
            push_height: 0.117,
            front_x: 0.68,
            front_clearance: 0.03,
            transit_height: 0.32,
            push_speed: 0.1,
            transit_speed: 0.25,
            tool_acceleration: 0.5,
            tool_jerk: 5.0,
            corner_radius: 0.02,
            path: PathOptions::default(),
            grasp_standoff: 0.05,
            grasp_depth: 0.03,
            grasp_height: 0.117,
            lift: 0.06,
            gripper_time: 0.4,
            retract: 0.1,
            release: 0.0,
            leave_after_sweep: true,
        }
    }
}

impl MotionOptions {
    /// The defaults, fitted to `scene`'s shelf and objects and the config's push speed.
    pub fn for_scene(scene: &world::Scene, config: &world::Config) -> MotionOptions {
        let tallest = scene.objects().map(|o| o.shape.height()).fold(0.0, f64::max);
        let defaults = MotionOptions::default();
        MotionOptions {
            table_top_z: scene.shelf.table_top_z,
            push_height: scene.pusher.height,
            front_x: scene.shelf.interior_x[0],
            push_speed: config.pusher.speed,
            path: PathOptions { zoned: config.pusher.zoned_speed, ..defaults.path },
            // Above the tallest object by the fingers' half height and 4 cm.
            transit_height: defaults.transit_height.max(tallest + 0.08),
            grasp_height: grasp_height(scene.pusher.height, scene.target.shape.height()),
            release: config.pusher.release,
            leave_after_sweep: config.pusher.leave_after_sweep,
            ..defaults
        }
    }

    /// The line in front of the shelf where the gripper waits (base x).
    pub fn waiting_x(&self) -> f64 {
        self.front_x - self.front_clearance
    }
}

/// Where the fingers close on a target `target_height` tall (above the table): at the
/// push height while the target's centre is within 3 cm of it (the fingers, 8 cm long
/// across the tool's level, hold it there), else at the target's centre.
fn grasp_height(push_height: f64, target_height: f64) -> f64 {
    let centre = target_height / 2.0;
    if (centre - push_height).abs() <= GRASP_LEVEL_SLACK {
        push_height
    } else {
        centre
    }
}

/// How far the grasp height may stand from the target's centre (m): within the fingers'
/// half height (4 cm), with a centimetre to spare.
const GRASP_LEVEL_SLACK: f64 = 0.03;

/// Why a move cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MotionError {
    #[error("{what}: {source}")]
    Path { what: String, source: PathError },
    #[error("{what}: {source}")]
    Ik { what: String, source: IkError },
}

/// The seed of every canonical IK solve: the right arm bent, the gripper forward (the left
/// arm's is its mirror image, [`mirror`]).
const SEED: [f64; 7] = [0.3, -0.5, 0.0, 1.2, 0.0, 0.9, 0.0];

/// Other seeds for an entry, tried in order when the arm cannot follow a sweep from the
/// first: the elbow rolled either way, the shoulder turned in and out (a 7-joint arm
/// holds the same gripper pose in a one-parameter family of postures, and one may run
/// into a joint limit along the sweep where another does not).
const ENTRY_SEEDS: [[f64; 7]; 5] = [
    SEED,
    [0.3, -0.5, -0.8, 1.2, 0.8, 0.9, 0.0],
    [0.3, -0.5, 0.8, 1.2, -0.8, 0.9, 0.0],
    [-0.3, -0.6, 0.0, 1.4, 0.0, 0.8, 0.0],
    [0.7, -0.4, 0.0, 1.0, 0.0, 1.0, 0.0],
];

/// The left arm's joints for the right arm's `q`, mirrored through Baxter's xz plane: the
/// twisting joints (s0, e0, w0, w2) change sign, the bending ones keep theirs.
pub fn mirror(q: &[f64; 7]) -> [f64; 7] {
    [-q[0], q[1], -q[2], q[3], -q[4], q[5], -q[6]]
}

/// The arm, its limits, and the moves.
#[derive(Clone, Debug)]
pub struct Policy {
    pub chain: Chain<7>,
    pub options: MotionOptions,
    /// Per joint velocity, acceleration and jerk limits.
    pub joint_limits: [Limits3; 7],
    /// The left arm: the IK seeds are the right arm's mirrored.
    left: bool,
}

impl Policy {
    /// `limits` per joint: (velocity, acceleration, jerk).
    pub fn new(chain: Chain<7>, options: MotionOptions, limits: [[f64; 3]; 7]) -> Policy {
        let joint_limits = limits.map(|[v, a, j]| Limits3 { v, a, j });
        Policy { chain, options, joint_limits, left: false }
    }

    /// An IK seed for this arm.
    fn seed(&self, right: &[f64; 7]) -> [f64; 7] {
        if self.left {
            mirror(right)
        } else {
            *right
        }
    }

    /// The limits as the trajectory generator takes them.
    pub fn otg_limits(&self) -> JointLimits {
        JointLimits {
            limits: self.joint_limits.map(|l| otg::Limits::symmetric(l.v, l.a, l.j)),
            position_min: std::array::from_fn(|k| self.chain.joints[k].lower),
            position_max: std::array::from_fn(|k| self.chain.joints[k].upper),
        }
    }

    /// The tool's height while pushing.
    pub fn push_z(&self) -> f64 {
        self.options.table_top_z + self.options.push_height
    }

    /// The line in front of the shelf where the gripper waits (base x).
    pub fn out_x(&self) -> f64 {
        self.options.waiting_x()
    }

    /// Where the gripper waits for the first push at `y`: just outside the shelf.
    pub fn home(&self, y: f64) -> [f64; 2] {
        [self.out_x(), y]
    }

    /// Whether a tool position is inside the shelf (the finger tips past its front).
    pub fn inside(&self, x: f64) -> bool {
        x > self.options.front_x
    }

    /// The joints that put the gripper level at `tip`, height `z`, heading `yaw`: solved
    /// from one fixed seed, so they depend on the pose alone.
    pub fn canonical(&self, tip: [f64; 2], z: f64, yaw: f64, what: &str) -> Result<Joints, MotionError> {
        self.solve_from(&self.seed(&SEED), tip, z, yaw).map_err(|source| MotionError::Ik { what: what.into(), source })
    }

    fn solve_from(&self, seed: &[f64; 7], tip: [f64; 2], z: f64, yaw: f64) -> Result<Joints, IkError> {
        let ik = IkOptions { time_budget: Duration::from_secs(3600), ..IkOptions::default() };
        self.chain.inverse(&level_pose(tip, z, yaw), &Joints::from(*seed), &ik).map(|s| s.joints)
    }

    /// From the joints `q`, a joint move to an entry posture at `points[0]` (level, at
    /// heading `yaw`), then the tool along `points`; each entry seed in turn until the arm
    /// can follow the whole path from it. Appended to `out`; returns the end joints.
    #[allow(clippy::too_many_arguments)]
    fn enter_and_follow(
        &self,
        q: &Joints,
        points: &[Vector3<f64>],
        yaw: f64,
        speed: f64,
        flags: (bool, bool),
        what: &str,
        out: &mut Vec<Segment>,
    ) -> Result<Joints, MotionError> {
        self.enter_then(q, points, yaw, flags.0, what, out, |entry, segments| {
            self.tool_path(entry, points, speed, flags, what, segments)
        })
    }

    /// From the joints `q`, a joint move to an entry posture at `points[0]` (level, at
    /// heading `yaw`), then `follow` from it; each entry seed in turn until `follow`
    /// succeeds (the first error otherwise). Appended to `out`; returns `follow`'s result.
    #[allow(clippy::too_many_arguments)]
    fn enter_then<T>(
        &self,
        q: &Joints,
        points: &[Vector3<f64>],
        yaw: f64,
        open: bool,
        what: &str,
        out: &mut Vec<Segment>,
        follow: impl Fn(&Joints, &mut Vec<Segment>) -> Result<T, MotionError>,
    ) -> Result<T, MotionError> {
        let start = [points[0].x, points[0].y];
        let mut first_error = None;
        let mut tried: Vec<Joints> = Vec::new();
        for seed in &ENTRY_SEEDS.map(|s| self.seed(&s)) {
            let entry = match self.solve_from(seed, start, points[0].z, yaw) {
                Ok(e) => e,
                Err(source) => {
                    first_error.get_or_insert(MotionError::Ik { what: format!("{what}'s entry"), source });
                    continue;
                }
            };
            // The same posture from another seed fails the same way.
            if tried.iter().any(|t| (t - entry).abs().max() < 1e-3) {
                continue;
            }
            tried.push(entry);
            let mut segments = vec![Segment::Joints { from: *q, to: entry, open }];
            match follow(&entry, &mut segments) {
                Ok(end) => {
                    out.extend(segments);
                    return Ok(end);
                }
                Err(e) => {
                    first_error.get_or_insert(e);
                }
            }
        }
        Err(first_error.unwrap_or_else(|| MotionError::Path {
            what: what.into(),
            source: PathError::StartOffPath { distance: f64::NAN },
        }))
    }

    /// The arm's ready pose: level at push height, in front of the waiting line at `y`.
    pub fn ready(&self, y: f64) -> Result<Joints, MotionError> {
        self.canonical([self.out_x() - self.options.retract, y], self.push_z(), 0.0, "the ready pose")
    }

    fn tool(&self, speed: f64) -> Limits3 {
        Limits3 { v: speed, a: self.options.tool_acceleration, j: self.options.tool_jerk }
    }

    /// Straight or rounded tool motion through `points` at the rotation of the pose at
    /// `from`, split at sharp corners; appended to `out`. Returns the end joints.
    fn tool_path(
        &self,
        from: &Joints,
        points: &[Vector3<f64>],
        speed: f64,
        flags: (bool, bool),
        what: &str,
        out: &mut Vec<Segment>,
    ) -> Result<Joints, MotionError> {
        let rotation = self.chain.pose(from).rotation;
        let mut q = *from;
        for run in split_sharp(points) {
            let path = ToolPath::through(&run, self.options.corner_radius, rotation);
            if path.length() < 1e-6 {
                continue;
            }
            let joint_path =
                JointPath::along(&self.chain, &path, &q, self.tool(speed), &self.joint_limits, &self.options.path)
                    .map_err(|source| MotionError::Path { what: what.into(), source })?;
            q = joint_path.spline.last();
            out.push(Segment::Path { path: joint_path, open: flags.0, push: flags.1 });
        }
        Ok(q)
    }

    fn position(&self, q: &Joints) -> Vector3<f64> {
        self.chain.pose(q).translation.vector
    }

    /// Out of the shelf from `from` (nothing when the tool is outside): straight up above
    /// the objects, then back out to the waiting line above them; where the arm cannot
    /// rise, straight back out at its height.
    pub fn retreat(&self, from: &Joints, open: bool, out: &mut Vec<Segment>) -> Result<Joints, MotionError> {
        let p = self.position(from);
        if !self.inside(p.x) {
            return Ok(*from);
        }
        let high = (self.options.table_top_z + self.options.transit_height).max(p.z);
        let up = Vector3::new(p.x, p.y, high);
        let speed = self.options.transit_speed;
        let q = if p.z < high - 1e-3 {
            let mut rise = Vec::new();
            match self.tool_path(from, &[p, up], speed, (open, false), "rising above the objects", &mut rise) {
                Ok(q) => {
                    out.extend(rise);
                    q
                }
                // A gripper turned toward a side wall near the shelf's front can meet the
                // edge of its reach on the way up: it backs out at push height instead
                // (what it brushes on the way, the planner's physics sees).
                Err(e) => {
                    let back = Vector3::new(self.options.front_x - 0.01, p.y, p.z);
                    return self.tool_path(from, &[p, back], speed, (open, false), "backing out", out).map_err(|_| e);
                }
            }
        } else {
            *from
        };
        // Back out at that height until the fingers are out of the shelf, as far as the arm
        // follows: near its shoulder a level gripper held high meets the edge of its reach
        // and a wrist singularity. The joint move that follows takes it out and down.
        let outside = Vector3::new(self.options.front_x - 0.01, p.y, high);
        let what = "leaving the shelf above the objects";
        self.line_as_far_as(&q, up, outside, 0.0, speed, (open, false), what, out).map(|(q, _)| q)
    }

    /// The straight tool motion from `a` (where `from` holds the tool) toward `b`, as far
    /// as the arm follows it: to `b`, or to 2 cm before where it stops following — but
    /// never short of `min` when the arm follows to 5 mm past it (a shorter motion than
    /// `min` is an error; with `min` 0 the arm may also stay). Returns the end joints and
    /// the point reached.
    #[allow(clippy::too_many_arguments)]
    fn line_as_far_as(
        &self,
        from: &Joints,
        a: Vector3<f64>,
        b: Vector3<f64>,
        min: f64,
        speed: f64,
        flags: (bool, bool),
        what: &str,
        out: &mut Vec<Segment>,
    ) -> Result<(Joints, Vector3<f64>), MotionError> {
        // Where to stop when the arm stops following at `s` along: 2 cm before, at 1 cm
        // at least; with a minimum (a grasp at the edge of reach, where the last
        // centimetres matter) at the minimum, if the arm follows 5 mm past it.
        let stop_at = |s: f64| {
            if min > 0.0 {
                (s - 0.005 >= min).then(|| (s - 0.02).max(min))
            } else {
                (s - 0.02 >= 0.01).then_some(s - 0.02)
            }
        };
        let mut tried = Vec::new();
        match self.tool_path(from, &[a, b], speed, flags, what, &mut tried) {
            Ok(q) => {
                out.extend(tried);
                Ok((q, b))
            }
            Err(MotionError::Path { source, .. }) if source.at().and_then(stop_at).is_some() => {
                let s = source.at().and_then(stop_at).unwrap_or(0.0);
                let shorter = a + (b - a).normalize() * s;
                self.tool_path(from, &[a, shorter], speed, flags, what, out).map(|q| (q, shorter))
            }
            Err(MotionError::Path { source, .. }) if min <= 0.0 && source.at().is_some() => Ok((*from, a)),
            Err(e) => Err(e),
        }
    }

    /// One push action from the joints `from`: out of the shelf if inside, a joint move to
    /// the entry, then along the sweep through the tip `waypoints` at heading `yaw`.
    pub fn push(&self, from: &Joints, waypoints: &[[f64; 2]], yaw: f64) -> Result<(Vec<Segment>, Joints), MotionError> {
        let mut out = Vec::new();
        let mut q = self.retreat(from, false, &mut out)?;
        let Some(&first) = waypoints.first() else { return Ok((out, q)) };
        // Enter at the last waypoint outside the shelf before the first inside it.
        let entry = waypoints.iter().position(|w| self.inside(w[0])).map_or(0, |i| i.saturating_sub(1));
        let z = self.push_z();
        let start = waypoints[entry];
        let mut points: Vec<Vector3<f64>> = Vec::with_capacity(waypoints.len() + 1);
        if self.inside(start[0]) {
            // A sweep that starts inside the shelf is entered straight from the waiting line.
            points.push(Vector3::new(self.out_x(), first[1], z));
        }
        points.extend(waypoints[entry..].iter().map(|w| Vector3::new(w[0], w[1], z)));
        q = self.enter_and_follow(&q, &points, yaw, self.options.push_speed, (false, true), "the sweep", &mut out)?;
        q = self.release(&q, &points, &mut out)?;
        if self.options.leave_after_sweep {
            q = self.retreat(&q, false, &mut out)?;
        }
        Ok((out, q))
    }

    /// After a sweep through `points` that left the arm at `q`: back `release` along the
    /// reverse of its last line, at push height and push speed, through the room the sweep
    /// just cleared (as far as the arm follows: a sweep at the edge of reach may end
    /// where backing off is out of it, and stays there).
    fn release(&self, q: &Joints, points: &[Vector3<f64>], out: &mut Vec<Segment>) -> Result<Joints, MotionError> {
        let release = self.options.release;
        if release <= 0.0 {
            return Ok(*q);
        }
        let end = self.position(q);
        let Some(before) = points.iter().rev().find(|p| (*p - end).norm() > 1e-6) else { return Ok(*q) };
        let back = end + (before - end).normalize() * release.min((before - end).norm());
        let speed = self.options.push_speed;
        let what = "letting go of the cans";
        self.line_as_far_as(q, end, back, 0.0, speed, (false, false), what, out).map(|(q, _)| q)
    }

    /// The grasp of a target of `radius` at `target`, approached from `home` along the
    /// line to it: in, open in front of it, in around it, close, lift, carry out.
    pub fn grasp(
        &self,
        from: &Joints,
        home: [f64; 2],
        target: [f64; 2],
        radius: f64,
    ) -> Result<Vec<Segment>, MotionError> {
        let o = &self.options;
        let mut out = Vec::new();
        let q = self.retreat(from, false, &mut out)?;
        let (dx, dy) = (target[0] - home[0], target[1] - home[1]);
        let distance = dx.hypot(dy).max(1e-9);
        let (ux, uy) = (dx / distance, dy / distance);
        let yaw = uy.atan2(ux);
        let z = self.options.table_top_z + o.grasp_height;
        let at = |d: f64| Vector3::new(target[0] + ux * d, target[1] + uy * d, z);
        let start = Vector3::new(home[0], home[1], z);
        let before = at(-(radius + o.grasp_standoff));
        // To the target, open in front of it, the fingers around it, closed and lifted. Around
        // it: `grasp_depth` past its centre, or, at the edge of the arm's reach, as far past
        // it as the arm goes (5 mm at least). Near that edge the wrist turns fast and each
        // entry posture reaches a little differently: the first from which the arm gets
        // around the target and lifts it.
        let min = radius + o.grasp_standoff + 0.005;
        let (q, lifted) =
            self.enter_then(&q, &[start, before], yaw, false, "to the target", &mut out, |entry, segments| {
                let q = self.tool_path(
                    entry,
                    &[start, before],
                    o.transit_speed,
                    (false, false),
                    "to the target",
                    segments,
                )?;
                segments.push(Segment::Dwell { at: q, seconds: o.gripper_time, open: true });
                let what = "around the target";
                let (q, around) = self.line_as_far_as(
                    &q,
                    before,
                    at(o.grasp_depth),
                    min,
                    o.push_speed,
                    (true, false),
                    what,
                    segments,
                )?;
                segments.push(Segment::Dwell { at: q, seconds: o.gripper_time, open: false });
                let lifted = around + Vector3::new(0.0, 0.0, o.lift);
                let what = "lifting the target";
                let q = self.tool_path(&q, &[around, lifted], o.push_speed, (false, false), what, segments)?;
                Ok((q, lifted))
            })?;
        // Carried out the way it came, as far as the arm follows a level gripper there.
        let back = Vector3::new(home[0], home[1], z + o.lift);
        self.line_as_far_as(&q, lifted, back, 0.0, o.transit_speed, (false, false), "carrying it out", &mut out)?;
        Ok(out)
    }

    /// The tool's pose for joints.
    pub fn tool_pose(&self, q: &Joints) -> Isometry3<f64> {
        self.chain.pose(q)
    }
}

impl Policy {
    /// The Baxter arm `side` with the electric gripper, pushing in `scene`'s shelf with
    /// the config's push speed and joint limits: the one policy the planner simulates and
    /// the executor runs.
    pub fn baxter(
        side: robot::baxter::Side,
        scene: &world::Scene,
        config: &world::Config,
    ) -> Result<Policy, robot::ModelError> {
        let chain = robot::baxter::arm(side, robot::baxter::ELECTRIC_GRIPPER)?;
        let urdf_velocity: [f64; 7] = std::array::from_fn(|k| chain.joints[k].velocity);
        let limits = config.executor.joint_limits(&urdf_velocity);
        let options = MotionOptions::for_scene(scene, config);
        Ok(Policy { left: side == robot::baxter::Side::Left, ..Policy::new(chain, options, limits) })
    }

    /// The Baxter arm the config names (`pusher.side`), as [`Policy::baxter`].
    pub fn configured(scene: &world::Scene, config: &world::Config) -> Result<Policy, robot::ModelError> {
        Policy::baxter(side_of(config), scene, config)
    }
}

/// The arm the config names (`pusher.side`).
pub fn side_of(config: &world::Config) -> robot::baxter::Side {
    match config.pusher.side {
        world::config::ArmSide::Left => robot::baxter::Side::Left,
        world::config::ArmSide::Right => robot::baxter::Side::Right,
    }
}
