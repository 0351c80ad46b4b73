//! The planner's world: the shelf's physics with the pusher the config names — the
//! original's stick, or the arm that executes the plan (its body moved by the same
//! motions the executor will command, crate `motion`) — and the one way an action is
//! simulated from a state: restore, move the pusher, push, snapshot.

use crate::actions::Action;
use crate::mcts::PlanError;
use motion::{ArmInWorld, Joints, Policy, Segment};
use nalgebra::Point3;
use robot::body::ArmBody;
use std::borrow::Cow;
use world::config::{Config, PusherModel};
use world::physics::{Infeasibility, PushError, PushOutcome};
use world::{Scene, ShelfWorld, Snapshot};

/// How far (m) the grasp's approach may move an obstacle before the grasp is refused.
const SHOVED: f64 = 0.03;

/// The arm's state in a planning world.
#[derive(Clone)]
struct Arm {
    policy: Policy,
    body: ArmInWorld,
    q: Joints,
    /// Where the gripper waits outside the shelf: the grasp comes in from there.
    home: [f64; 2],
    /// Where in a physics step the arm's motions begin (`motion::Sampler::with_phase`).
    phase: f64,
}

/// A planning world.
pub struct SimWorld {
    pub world: ShelfWorld,
    arm: Option<Arm>,
}

/// A planning world's state: the physics and where the arm is.
#[derive(Clone)]
pub struct SimSnapshot {
    world: Snapshot,
    q: Joints,
    phase: f64,
}

/// Why the grasp would fail, and the obstacles its approach ran into (by id).
#[derive(Clone, Debug, PartialEq)]
pub struct GraspFailure {
    pub why: String,
    pub in_the_way: Vec<u32>,
}

/// The scene as the planner plans it: with the arm, the pusher starts outside the shelf
/// (at the arm's waiting line, at the scene's start y), so Π reaches the front and a can
/// right at the front is in the way, not under the pusher.
pub fn planning_scene<'a>(scene: &'a Scene, config: &Config) -> Cow<'a, Scene> {
    match config.pusher.model {
        PusherModel::Stick => Cow::Borrowed(scene),
        PusherModel::Arm => {
            let mut s = scene.clone();
            s.pusher.tip = [motion::MotionOptions::for_scene(scene, config).waiting_x(), scene.pusher.tip[1]];
            Cow::Owned(s)
        }
    }
}

impl SimWorld {
    /// The world of `scene` (a planning scene: see [`planning_scene`]).
    pub fn new(scene: &Scene, config: &Config) -> Result<SimWorld, PlanError> {
        let mut world = ShelfWorld::new(scene, config)?;
        let arm = match config.pusher.model {
            PusherModel::Stick => None,
            PusherModel::Arm => {
                let arm_error = |e: String| PlanError::Arm(e);
                let policy = Policy::configured(scene, config).map_err(|e| arm_error(e.to_string()))?;
                let body = ArmBody::baxter(&policy.chain).map_err(|e| arm_error(e.to_string()))?;
                let q = policy.ready(scene.pusher.tip[1]).map_err(|e| arm_error(e.to_string()))?;
                world.park_pusher();
                let body = ArmInWorld::add(&mut world, policy.chain.clone(), body, &q, false);
                Some(Arm { policy, body, q, home: scene.pusher.tip, phase: 0.0 })
            }
        };
        Ok(SimWorld { world, arm })
    }

    pub fn snapshot(&self) -> SimSnapshot {
        let (q, phase) = self.arm.as_ref().map_or((Joints::zeros(), 0.0), |a| (a.q, a.phase));
        SimSnapshot { world: self.world.snapshot(), q, phase }
    }

    /// Makes the arm's motions in this world begin `phase` of a physics step late (in
    /// [0, 1); 0 by default; no effect on the stick). Kept in its snapshots.
    pub fn set_phase(&mut self, phase: f64) {
        if let Some(arm) = &mut self.arm {
            arm.phase = phase;
        }
    }

    pub fn restore(&mut self, s: &SimSnapshot) {
        self.world.restore(&s.world);
        if let Some(arm) = &mut self.arm {
            arm.q = s.q;
            arm.phase = s.phase;
        }
    }

    /// Simulates one push along `waypoints` (the tip's start, then the segments' ends)
    /// at heading `yaw`: the stick placed at the start and pushed at `speed`, or the arm
    /// moved out of the shelf, in to the sweep and along it. A sweep the arm cannot follow
    /// is an infeasible push that moved nothing.
    pub fn push(&mut self, waypoints: &[[f64; 2]], yaw: f64, speed: f64) -> Result<PushOutcome, PushError> {
        let Some(arm) = &mut self.arm else {
            self.world.place_pusher(waypoints[0], yaw);
            return self.world.push(&waypoints[1..], speed);
        };
        if let Some((index, &point)) =
            waypoints.iter().enumerate().find(|(_, w)| !(w[0].is_finite() && w[1].is_finite()))
        {
            return Err(PushError::NonFiniteWaypoint { index, point });
        }
        let infeasible = |world: &ShelfWorld, why: String| PushOutcome {
            feasible: false,
            infeasibility: Some(Infeasibility::Unreachable { why }),
            objects: world.object_poses(),
            walls: Vec::new(),
            tip: waypoints[0],
            steps: 0,
            settle_seconds: 0.0,
            simulated_seconds: 0.0,
        };
        let (segments, end) = match arm.policy.push(&arm.q, waypoints, yaw) {
            Ok(m) => m,
            Err(e) => return Ok(infeasible(&self.world, e.to_string())),
        };
        let mut outcome = match arm.body.run(&mut self.world, &segments, arm.policy.otg_limits(), arm.phase) {
            Ok(o) => o,
            Err(e) => return Ok(infeasible(&self.world, e.to_string())),
        };
        arm.q = end;
        let p = arm.policy.tool_pose(&end).translation.vector;
        outcome.tip = [p.x, p.y];
        Ok(outcome)
    }

    /// Why the executor's grasp of a target of grip radius `radius` standing at `target`
    /// would fail from the state `s`: its motion out of reach, the approach knocking
    /// something over, or the target not between the fingers when they close (the
    /// approach simulated, the arm's whole body in the world). None when it holds, and
    /// always with the stick. Leaves the world in the approach's end state.
    pub fn grasp_fails(&mut self, s: &SimSnapshot, target: [f64; 2], radius: f64) -> Option<GraspFailure> {
        let fail = |why: String| Some(GraspFailure { why, in_the_way: Vec::new() });
        let arm = self.arm.as_ref()?;
        let segments = match arm.policy.grasp(&s.q, arm.home, target, radius) {
            Ok(g) => g,
            Err(e) => return fail(format!("the grasp: {e}")),
        };
        let Some((close, &Segment::Dwell { at, .. })) =
            segments.iter().enumerate().find(|(_, g)| matches!(g, Segment::Dwell { open: false, .. }))
        else {
            return fail("the grasp has no closing".into());
        };
        self.restore(s);
        let before = self.world.object_poses();
        let arm = self.arm.as_mut().expect("checked above");
        let outcome = match arm.body.run(&mut self.world, &segments[..close], arm.policy.otg_limits(), arm.phase) {
            Ok(o) => o,
            Err(e) => return fail(format!("the grasp's approach: {e}")),
        };
        // How far the approach moved each obstacle: those it moved are in the way (with
        // one it could not move).
        let target_id = before[0].id;
        let moved: Vec<(u32, f64)> = before
            .iter()
            .zip(&outcome.objects)
            .filter(|(_, b)| b.id != target_id)
            .map(|(a, b)| (b.id, (b.position[0] - a.position[0]).hypot(b.position[1] - a.position[1])))
            .collect();
        let mut in_the_way: Vec<u32> = moved.iter().filter(|(_, d)| *d > 0.005).map(|(id, _)| *id).collect();
        if let Some(Infeasibility::PusherBlocked { id, .. }) = outcome.infeasibility {
            in_the_way.push(id);
        }
        in_the_way.retain(|&id| id != target_id);
        // An approach that shoves an obstacle far grasps by luck: where it goes, and what it
        // pushes the target into, a few millimetres of the arm decide.
        let shoved = moved.iter().filter(|(_, d)| *d > SHOVED).count();
        let (p, _) = self.world.object_pose(0)?;
        let c = arm.policy.tool_pose(&at).inverse_transform_point(&Point3::new(p[0], p[1], p[2]));
        let why = match outcome.infeasibility {
            Some(why) => format!("the grasp's approach: {why}"),
            None if shoved > 0 => format!("the grasp's approach shoves {shoved} obstacle(s) more than {SHOVED} m"),
            None if !arm.body.body.gripper.encloses([c.x, c.y, c.z]) => {
                let moved = (p[0] - target[0]).hypot(p[1] - target[1]);
                format!(
                    "the target is not between the fingers when they close (moved {:.1} cm on the approach)",
                    moved * 100.0
                )
            }
            None => return None,
        };
        Some(GraspFailure { why, in_the_way })
    }

    /// Simulates `action` from `from`; returns the outcome and the state after it.
    pub fn try_action(
        &mut self,
        from: &SimSnapshot,
        action: &Action,
        speed: f64,
    ) -> Result<(PushOutcome, SimSnapshot), PushError> {
        self.restore(from);
        let outcome = self.push(&action.waypoints, action.yaw, speed)?;
        Ok((outcome, self.snapshot()))
    }
}
