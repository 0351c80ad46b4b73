//! The control loop's logic, one call per cycle, free of any transport: `src/main.rs`
//! feeds it from iceoryx2, the tests feed it directly.
//!
//! Per cycle: pick up a prepared motion from the worker, decide whether the arm may move
//! (fresh perception, no recent bad message, a plan), advance the current segment of the
//! motion one cycle — along a sweep's joint path with its path parameter's jerk-limited
//! profile (the same profile the planner simulated; a hold brakes along the path), or a
//! joint move with the trajectory generator — and return the command, the status and any
//! replan request. After each push action it waits for the objects to settle, measures how
//! far they drifted from what the plan expected, and in closed loop asks for a new plan
//! when an object the rest of the plan depends on drifted too far ([`crate::drift`]) or Π
//! is not clear at the end. Nothing here allocates once the executor is built: messages are
//! copied into buffers made at start-up, motions are prepared by the worker thread.

use crate::drift::{self, Drift};
use crate::events::{Event, Events, ReplanReason};
use crate::hold::{self, Hold};
use crate::options::{ExecutorOptions, Mode};
use crate::phase::{Phase, Sequence};
use crate::requests::{Due, Requests};
use crate::worker::{Discard, Job, Prepared, Worker};
use motion::segment::{path_parameter_limits, path_problem, JointLimits};
use motion::{JointPath, Policy, Segment};
use otg::{stopping_position, Limits, Otg, Problem, State, Status, Synchronization, Trajectory};
use shm_types::{
    gripper, mode, role, tag_flags, ExecutorStatus, JointCommand, JointState, Plan, ReplanRequest, TagPoses, WireError,
};
use world::config::Config;
use world::path_region::PathRegion;
use world::scene::{Scene, Shape, Shelf};

/// One cycle's output.
#[derive(Clone, Copy, Debug)]
pub struct Output {
    /// None until the arm's joints are known.
    pub command: Option<JointCommand>,
    pub status: ExecutorStatus,
    pub replan: Option<ReplanRequest>,
    /// Every event of the cycle, in order.
    pub events: Events,
}

/// Why the executor cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ExecutorError {
    #[error("rate {0}: 10 to 1000 cycles per second")]
    Rate(f64),
    #[error("{0}")]
    Otg(#[from] otg::OtgError),
    #[error("the motion worker thread: {0}")]
    Thread(String),
}

pub struct Executor {
    options: ExecutorOptions,
    side: u32,
    limits: [Limits; 7],
    position_min: [f64; 7],
    position_max: [f64; 7],
    otg: Otg<7>,
    /// The state commanded last.
    state: [State; 7],
    gripper: u32,
    phase: Phase,
    worker: Worker,
    worker_busy: bool,
    /// Results taken from the worker so far (a journal notes the cycles they come in).
    worker_results: u64,
    plan: Box<Plan>,
    plan_id: Option<u64>,
    actions: Vec<Vec<Segment>>,
    grasp: Vec<Segment>,
    /// The path parameter of the sweep or path being followed, and its generator.
    path_state: State,
    /// Where `path_state` is along the current path's zones.
    path_progress: PathProgress,
    path_otg: Otg<1>,
    /// Where the gripper waits outside the shelf: the grasp comes in from there.
    home: [f64; 2],
    tags: Box<TagPoses>,
    tags_at: Option<f64>,
    /// When the arm's joints last arrived, what the robot said of itself then, and where
    /// the joints were.
    joints_at: Option<f64>,
    robot_state: u32,
    measured: [f64; 7],
    /// The fastest object between the last two perception frames (m/s).
    object_speed: f64,
    /// Objects slower than this have settled; settling ends after `max_settle` at most:
    /// the planner's rule (`physics.settle_linear_speed`, `physics.max_settle_time`).
    settle_speed: f64,
    max_settle: f64,
    invalid_until: f64,
    requests: Requests,
    rejected: u32,
    max_drift: f64,
    /// Where the plan in hand goes on should the replan asked for find no plan: the
    /// action after the one that drifted, or the grasp.
    resume: Option<Sequence>,
    /// The plan in hand was kept after a replan found none: its drift is known, and no
    /// longer a reason to ask again.
    kept: bool,
    /// Why the arm holds, and the rest it brakes to.
    holding: Option<(Hold, [State; 7])>,
    command_seq: u64,
    /// Π's geometry for the end-of-plan check: the config, the shelf, the shapes.
    config: Config,
    shelf: Shelf,
    shapes: Vec<(u32, Shape)>,
    default_shape: Shape,
    chain: robot::Chain<7>,
    /// Why the executor failed, for the operator.
    pub error: Option<String>,
}

impl Executor {
    /// An executor for one arm (`side` an [`shm_types::arm`] code), pushing in `scene`'s
    /// shelf, with the config's joint limits.
    pub fn new(
        policy: Policy,
        options: ExecutorOptions,
        side: u32,
        scene: &Scene,
        config: &Config,
    ) -> Result<Executor, ExecutorError> {
        if !(options.rate.is_finite() && (10.0..=1000.0).contains(&options.rate)) {
            return Err(ExecutorError::Rate(options.rate));
        }
        let JointLimits { limits, position_min, position_max } = policy.otg_limits();
        let chain = policy.chain.clone();
        let home = policy.home(scene.pusher.tip[1]);
        let worker = if options.scripted_worker {
            Worker::scripted(policy)
        } else if options.inline_worker {
            Worker::inline(policy)
        } else {
            Worker::spawn(policy).map_err(|e| ExecutorError::Thread(e.to_string()))?
        };
        let rate = options.rate;
        let requests = Requests::new(options.request_every, options.max_replans);
        Ok(Executor {
            limits,
            position_min,
            position_max,
            otg: Otg::new(1.0 / options.rate)?,
            options,
            side,
            state: [State::default(); 7],
            gripper: gripper::CLOSED,
            phase: Phase::Start,
            worker,
            worker_busy: false,
            worker_results: 0,
            plan: Box::new(Plan::empty(0, 0)),
            plan_id: None,
            actions: Vec::new(),
            grasp: Vec::new(),
            path_state: State::default(),
            path_progress: PathProgress::default(),
            path_otg: Otg::new(1.0 / rate)?,
            home,
            tags: Box::new(TagPoses::empty(0, 0)),
            tags_at: None,
            joints_at: None,
            robot_state: shm_types::robot_state::READY,
            measured: [0.0; 7],
            object_speed: f64::INFINITY,
            settle_speed: config.physics.settle_linear_speed,
            max_settle: config.physics.max_settle_time,
            invalid_until: f64::NEG_INFINITY,
            requests,
            rejected: 0,
            max_drift: 0.0,
            resume: None,
            kept: false,
            holding: None,
            command_seq: 0,
            shelf: scene.shelf.clone(),
            shapes: scene.objects().map(|o| (o.id, o.shape)).collect(),
            default_shape: Shape::default_cylinder(&config.objects),
            config: config.clone(),
            chain,
            error: None,
        })
    }

    /// Results taken from the motion worker so far.
    pub fn worker_results(&self) -> u64 {
        self.worker_results
    }

    /// A replay: whether the scripted worker hands its result over in the next cycle.
    pub fn release_worker(&mut self, now: bool) {
        self.worker.release(now);
    }

    pub fn options(&self) -> &ExecutorOptions {
        &self.options
    }

    pub fn limits(&self) -> &[Limits; 7] {
        &self.limits
    }

    /// Messages rejected so far.
    pub fn rejected(&self) -> u32 {
        self.rejected
    }

    fn reject(&mut self, now: f64) {
        self.rejected += 1;
        self.invalid_until = now + self.options.invalid_hold;
    }

    /// A perception frame arrived at `now` (s, the executor's clock).
    pub fn on_tags(&mut self, now: f64, tags: &TagPoses) -> Result<(), WireError> {
        tags.validate().inspect_err(|_| self.reject(now))?;
        self.object_speed = match self.tags_at {
            Some(then) if now > then => {
                // A stale tag's pose is an old one: it says nothing of motion now.
                let moved = tags.tags().iter().filter(|t| t.flags & tag_flags::STALE == 0).map(|t| {
                    let before = self.tags.tags().iter().find(|b| b.id == t.id);
                    before.map_or(f64::INFINITY, |b| (t.x - b.x).hypot(t.y - b.y))
                });
                moved.fold(0.0, f64::max) / (now - then)
            }
            _ => f64::INFINITY,
        };
        *self.tags = *tags;
        self.tags_at = Some(now);
        Ok(())
    }

    /// The arm's joints arrived: the first one starts the executor from where the arm is.
    pub fn on_joint_state(&mut self, now: f64, js: &JointState) -> Result<(), WireError> {
        js.validate().inspect_err(|_| self.reject(now))?;
        if js.arm != self.side {
            return Ok(());
        }
        self.joints_at = Some(now);
        self.robot_state = js.robot_state;
        self.measured = js.positions;
        if self.phase == Phase::Start {
            self.state = std::array::from_fn(|k| State::new(js.positions[k], 0.0, 0.0));
            self.phase = Phase::AwaitPlan;
        }
        Ok(())
    }

    /// A plan arrived: taken when it is the one awaited (the answer to the request
    /// outstanding, or the planner's first plan when there has been none).
    pub fn on_plan(&mut self, now: f64, plan: &Plan) -> Result<Option<Event>, WireError> {
        plan.validate().inspect_err(|_| self.reject(now))?;
        let awaited = self.phase == Phase::AwaitPlan && self.requests.answers(plan);
        if !awaited {
            return Ok(Some(Event::PlanIgnored { id: plan.id, replan_seq: plan.replan_seq }));
        }
        if plan.success == 0 {
            // A replan found nothing from the drifted state: the plan in hand goes on, as
            // open loop would. It may still clear the path from there; giving up never does.
            if let Some(next) = self.resume.take() {
                self.requests.accepted();
                self.kept = true;
                let next_action = match next {
                    Sequence::Action(k) => {
                        self.phase = Phase::moving(next);
                        Some(k)
                    }
                    Sequence::Grasp => {
                        self.phase = Phase::PreparingGrasp;
                        None
                    }
                };
                return Ok(Some(Event::PlanKept { id: plan.id, next_action }));
            }
            self.phase = Phase::Failed;
            self.error = Some(format!("the planner found no plan (plan {})", plan.id));
            return Ok(Some(Event::PlanFailed { id: plan.id }));
        }
        *self.plan = *plan;
        self.plan_id = Some(plan.id);
        self.requests.accepted();
        self.max_drift = 0.0;
        (self.resume, self.kept) = (None, false);
        self.phase = Phase::Preparing;
        Ok(Some(Event::PlanAccepted { id: plan.id, actions: plan.count }))
    }

    fn joints(&self) -> [f64; 7] {
        std::array::from_fn(|k| self.state[k].p)
    }

    /// The tool's position in the table plane.
    fn tip(&self) -> [f64; 2] {
        let t = self.chain.pose(&nalgebra::SVector::from(self.joints())).translation.vector;
        [t.x, t.y]
    }

    /// Asks for a new plan (or gives up after too many).
    fn request_replan(&mut self, now: f64, why: ReplanReason, drift: f64) -> Option<Event> {
        let tip = self.tip();
        let plan_id = self.plan_id.unwrap_or(0);
        let asked = self.requests.ask(why, |request| {
            request.stamp_ns = (now * 1e9) as u64;
            request.has_tip = (why != ReplanReason::NoPlan) as u32;
            request.drift = drift;
            request.plan_id = plan_id;
            request.tip = tip;
        });
        match asked {
            Ok(request) => {
                let seq = request.seq;
                self.phase = Phase::AwaitPlan;
                Some(Event::ReplanRequested { seq, reason: why, drift })
            }
            Err(gave_up) => {
                self.phase = Phase::Failed;
                self.error = Some(format!("gave up after {} replans", gave_up.replans));
                Some(Event::Failed)
            }
        }
    }

    /// How far the objects are from where action `k` expected them (`Some(k)`), or from
    /// where the plan's frame saw them before its first push (`None`): all of them, and
    /// those the rest of the plan depends on ([`crate::drift`]). An object unseen (stale)
    /// is not measured: its old pose is no drift.
    fn drift(&self, after: Option<usize>) -> Drift {
        let region = self.region();
        let rule = self.config.planner.path_membership;
        let tag = |id: u32| self.tags.tags().iter().find(|t| t.id == id && t.flags & tag_flags::STALE == 0).copied();
        let seen = |id: u32| tag(id).map(|t| [t.x, t.y]);
        let reach = |id: u32| self.shape_of(id).reach();
        let in_region = |id: u32, p: [f64; 2]| {
            let yaw = tag(id).map_or(0.0, |t| t.yaw);
            region.as_ref().is_some_and(|r| r.holds(&self.shape_of(id).footprint_at(p, yaw), rule))
        };
        match after {
            Some(k) => drift::after_push(&self.plan, k, seen, reach, in_region),
            None => drift::before_plan(&self.plan, seen, reach, in_region),
        }
    }

    fn shape_of(&self, id: u32) -> Shape {
        self.shapes.iter().find(|(i, _)| *i == id).map_or(self.default_shape, |(_, s)| *s)
    }

    fn target_tag(&self) -> Option<shm_types::Tag> {
        self.tags.tags().iter().copied().find(|t| t.role == role::TARGET)
    }

    /// The true Π (no robust margin) of the plan's start, around the target where
    /// perception sees it.
    fn region(&self) -> Option<PathRegion> {
        let target = self.target_tag()?;
        let tip = if self.plan.count > 0 { self.plan.actions[0].waypoints[0] } else { self.tip() };
        Some(PathRegion::exact([target.x, target.y], tip, &self.shelf, &self.config))
    }

    /// Obstacles perception sees in the true Π.
    fn obstacles_in_region(&self) -> usize {
        let Some(region) = self.region() else { return 0 };
        let rule = self.config.planner.path_membership;
        self.tags
            .tags()
            .iter()
            .filter(|t| t.role == role::OBSTACLE)
            .filter(|t| region.holds(&self.shape_of(t.id).footprint_at([t.x, t.y], t.yaw), rule))
            .count()
    }

    /// The grasp's target: where perception sees it (closed loop) or where the plan
    /// expected it after its last action (open loop).
    fn grasp_job(&self) -> Job {
        let seen = self.target_tag().map(|t| ([t.x, t.y], t.id));
        let planned = (self.plan.count > 0).then(|| {
            let last = &self.plan.actions[self.plan.count as usize - 1];
            let e = last.expected[0];
            ([e.x, e.y], e.id)
        });
        let (target, id) = match self.options.mode {
            Mode::ClosedLoop => seen.or(planned),
            Mode::OpenLoop => planned.or(seen),
        }
        .unwrap_or(([0.0, 0.0], 0));
        let radius = self.shape_of(id).grip_radius();
        Job::Grasp { target, radius, home: self.home, from: self.joints() }
    }

    fn start_grasp(&mut self) -> Option<Event> {
        self.phase = Phase::PreparingGrasp;
        Some(Event::GraspStarted)
    }

    /// After action `k` settled: compare, then go on, replan or grasp.
    fn after_action(&mut self, now: f64, k: usize, events: &mut Events) {
        let Drift { all: drift, ahead } = self.drift(Some(k));
        self.max_drift = drift;
        let last = k + 1 >= self.plan.count as usize;
        if self.options.mode == Mode::ClosedLoop {
            let acted_on = if self.options.drift_anywhere { drift } else { ahead };
            if acted_on > self.options.drift_threshold && !self.kept {
                self.resume = Some(if last { Sequence::Grasp } else { Sequence::Action(k + 1) });
                events.push(self.request_replan(now, ReplanReason::Drift, drift));
                return;
            }
            if last && self.obstacles_in_region() > 0 {
                self.resume = Some(Sequence::Grasp);
                events.push(self.request_replan(now, ReplanReason::PathNotClear, drift));
                return;
            }
        }
        events.push(Some(Event::ActionDone { index: k, drift }));
        if last {
            events.push(self.start_grasp());
        } else {
            self.phase = Phase::moving(Sequence::Action(k + 1));
        }
    }

    /// Closed loop, before a new plan's first push: where the world is no longer what the
    /// plan's frame saw (a can moved while the plan was made), a new plan from what
    /// perception sees now; the plan in hand goes on from its start if none is found.
    fn replan_before_pushing(&mut self, now: f64) -> Option<Event> {
        if self.options.mode != Mode::ClosedLoop || self.kept {
            return None;
        }
        let Drift { all, ahead } = self.drift(None);
        let acted_on = if self.options.drift_anywhere { all } else { ahead };
        if acted_on <= self.options.drift_threshold {
            return None;
        }
        self.max_drift = all;
        self.resume = Some(Sequence::Action(0));
        self.request_replan(now, ReplanReason::WorldChanged, all)
    }

    fn waypoints(&self, sequence: Sequence) -> &[Segment] {
        match sequence {
            Sequence::Action(k) => self.actions.get(k).map_or(&[], |w| w.as_slice()),
            Sequence::Grasp => &self.grasp,
        }
    }

    /// A worker result arrived.
    fn on_prepared(&mut self, now: f64, prepared: Prepared) -> Option<Event> {
        match (prepared, self.phase) {
            (Prepared::Actions { plan_id, result }, Phase::Preparing) if Some(plan_id) == self.plan_id => {
                match result {
                    Ok(actions) => {
                        let n = actions.len();
                        let replaced = std::mem::replace(&mut self.actions, actions);
                        self.worker.discard(Discard::Actions(replaced));
                        if n == 0 {
                            return self.start_grasp();
                        }
                        self.phase = Phase::moving(Sequence::Action(0));
                        if let Some(event) = self.replan_before_pushing(now) {
                            return Some(event);
                        }
                        Some(Event::MotionReady { actions: n })
                    }
                    Err(e) => {
                        self.error = Some(e);
                        self.phase = Phase::Failed;
                        Some(Event::Failed)
                    }
                }
            }
            (Prepared::Grasp { result }, Phase::PreparingGrasp) => match result {
                Ok(waypoints) => {
                    let replaced = std::mem::replace(&mut self.grasp, waypoints);
                    self.worker.discard(Discard::Grasp(replaced));
                    self.phase = Phase::moving(Sequence::Grasp);
                    None
                }
                Err(e) => {
                    self.error = Some(e);
                    self.phase = Phase::Failed;
                    Some(Event::Failed)
                }
            },
            // A result for a plan no longer wanted.
            (late, _) => {
                self.worker.discard(Discard::Prepared(late));
                None
            }
        }
    }

    /// Where each joint comes to rest when braked now within the limits.
    fn stop_state(&self) -> [State; 7] {
        std::array::from_fn(|k| {
            let p = stopping_position(self.state[k], &self.limits[k]);
            State::new(p.clamp(self.position_min[k], self.position_max[k]), 0.0, 0.0)
        })
    }

    /// One control cycle at time `now` (s, the executor's monotonic clock): the worker's
    /// results taken and its next job given, a plan asked for while none comes, the hold
    /// decided, one step of the motion (or of the stop), then the settling after an
    /// action, the status and the command.
    pub fn cycle(&mut self, now: f64) -> Output {
        let mut events = Events::default();
        events.push(self.exchange_with_worker(now));
        let replan = self.ask_for_plan(now, &mut events);
        self.decide_hold(now, &mut events);
        let moving = matches!(self.phase, Phase::Moving { .. });
        let finished = self.step_motion();
        if moving && self.holding.is_none() && finished {
            events.push(self.advance(now));
        }
        self.check_settled(now, &mut events);
        let status = self.status(now);
        let command = (self.phase != Phase::Start).then(|| self.command(now));
        Output { command, status, replan, events }
    }

    /// Takes a result the worker finished, and gives it the job the phase needs.
    fn exchange_with_worker(&mut self, now: f64) -> Option<Event> {
        let mut event = None;
        if let Some(p) = self.worker.poll() {
            self.worker_results += 1;
            self.worker_busy = false;
            event = self.on_prepared(now, p);
        }
        let job = match self.phase {
            Phase::Preparing => Some(Job::Actions { plan: *self.plan, from: self.joints() }),
            Phase::PreparingGrasp => Some(self.grasp_job()),
            _ => None,
        };
        if let Some(job) = job.filter(|_| !self.worker_busy) {
            self.worker_busy = self.worker.submit(job);
        }
        event
    }

    /// While a plan is awaited: the request to send this cycle, if any ([`Requests::due`]).
    fn ask_for_plan(&mut self, now: f64, events: &mut Events) -> Option<ReplanRequest> {
        if self.phase != Phase::AwaitPlan {
            return None;
        }
        match self.requests.due(now) {
            Due::Nothing => None,
            Due::FirstRequest => {
                events.push(self.request_replan(now, ReplanReason::NoPlan, 0.0));
                Some(self.requests.sent(now))
            }
            Due::Send => Some(self.requests.sent(now)),
        }
    }

    /// Starts, changes or ends the hold ([`hold::wanted`]); a new hold brakes to the
    /// nearest rest.
    fn decide_hold(&mut self, now: f64, events: &mut Events) {
        let stale = self.tags_at.is_none_or(|t| now - t > self.options.stale_after);
        let wanted = hold::wanted(hold::Conditions {
            robot_not_ready: self.robot_state != shm_types::robot_state::READY,
            stale_joints: self.joints_at.is_some_and(|t| now - t > self.options.joints_stale_after),
            invalid_message: now < self.invalid_until,
            stale_among_objects: stale && self.phase.among_objects(),
            failed: self.phase == Phase::Failed,
            waiting: self.phase.waiting(),
        });
        let robot_was_not_ready = matches!(self.holding, Some((Hold::RobotNotReady, _)));
        if robot_was_not_ready && wanted != Some(Hold::RobotNotReady) {
            self.check_arm_where_commanded(events);
        }
        if !robot_was_not_ready && wanted == Some(Hold::RobotNotReady) {
            // A robot that is not ready follows nothing: braking along the motion would
            // only move the command away from the arm. The command stops where it is, at
            // rest, and the motion starts again from rest when the robot is back.
            self.state = std::array::from_fn(|k| State::new(self.state[k].p, 0.0, 0.0));
            self.path_state = State::new(self.path_state.p, 0.0, 0.0);
        }
        match (wanted, self.holding) {
            (Some(hold), None) => {
                self.holding = Some((hold, self.stop_state()));
                if hold.announced() {
                    events.push(Some(Event::Holding { hold }));
                }
            }
            (Some(hold), Some((old, target))) if old != hold => self.holding = Some((hold, target)),
            (None, Some((hold, _))) => {
                self.holding = None;
                if hold.announced() {
                    events.push(Some(Event::Resumed));
                }
            }
            _ => {}
        }
    }

    /// The robot is ready again after a hold: unless the arm is still where it was last
    /// commanded (it may have sagged or been moved by hand while disabled), the executor
    /// fails rather than command a jump back.
    fn check_arm_where_commanded(&mut self, events: &mut Events) {
        let (off, joint) = (0..7)
            .map(|k| ((self.measured[k] - self.state[k].p).abs(), k))
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .unwrap_or((0.0, 0));
        if off > self.options.resume_tolerance && self.phase != Phase::Failed {
            const JOINTS: [&str; 7] = ["s0", "s1", "e0", "e1", "w0", "w1", "w2"];
            self.phase = Phase::Failed;
            self.error = Some(format!(
                "the arm moved while the robot was not ready ({} is {:.3} rad from the last command; more than {} rad): \
                 not resuming",
                JOINTS[joint], off, self.options.resume_tolerance
            ));
            events.push(Some(Event::Failed));
        }
    }

    /// This cycle's step: along the current segment, or to the hold's stop, or to rest.
    /// True once the segment's end is reached.
    fn step_motion(&mut self) -> bool {
        let segment = match self.phase {
            Phase::Moving { sequence: Sequence::Action(k), waypoint, .. } => {
                self.actions.get(k).and_then(|a| a.get(waypoint))
            }
            Phase::Moving { sequence: Sequence::Grasp, waypoint, .. } => self.grasp.get(waypoint),
            _ => None,
        };
        if let Some(segment) = segment {
            self.gripper = if segment.open() { gripper::OPEN } else { gripper::CLOSED };
        }
        match (segment, self.holding) {
            (Some(Segment::Path { path, .. }), holding) => {
                let bounds = (&self.position_min, &self.position_max);
                match follow_path(
                    path,
                    &mut self.path_otg,
                    &mut self.path_state,
                    &mut self.path_progress,
                    holding.is_some(),
                    bounds,
                ) {
                    Ok((states, done)) => {
                        self.state = states;
                        done
                    }
                    Err(_) => {
                        let stop = self.stop_state();
                        self.holding = Some((Hold::NoTrajectory, stop));
                        false
                    }
                }
            }
            (_, Some((_, stop))) => self.step_toward(stop, Synchronization::None),
            (Some(Segment::Joints { to, .. }), None) => {
                let to = *to;
                self.step_toward(std::array::from_fn(|k| State::new(to[k], 0.0, 0.0)), Synchronization::Phase)
            }
            (_, None) => {
                let here = self.rest_here();
                self.step_toward(here, Synchronization::None)
            }
        }
    }

    /// After an action, as the planner settles: once every object is slower than the
    /// settling speed (seen over two frames after the action), at least `settle` and at
    /// least as long as the objects took to come to rest in the planner's world, at most
    /// `max_settle`, the objects are compared with the plan. (Moving on sooner, while a can
    /// the planner's world let come to rest still creeps against the finger, left it
    /// elsewhere: 6 of 100 generated scenes drifted, one by 26 cm.)
    fn check_settled(&mut self, now: f64, events: &mut Events) {
        let Phase::Settle { action, since } = self.phase else { return };
        let planned = self.plan.actions.get(action).map_or(0.0, |a| a.settle);
        let until = since + self.options.settle.max(planned);
        let seen = self.tags_at.is_some_and(|t| t >= until);
        let still = self.object_speed < self.settle_speed || now >= since + self.max_settle;
        if now >= until && seen && still && self.holding.is_none() {
            self.after_action(now, action, events);
        }
    }

    fn status(&self, now: f64) -> ExecutorStatus {
        let (code, hold_now) = self.phase.status_code(self.holding.map(|(hold, _)| hold));
        ExecutorStatus {
            stamp_ns: (now * 1e9) as u64,
            plan_id: self.plan_id.unwrap_or(0),
            state: code,
            action_index: self.phase.action_index(self.plan.count),
            action_count: self.plan.count,
            hold: hold_now,
            replans: self.requests.replans(),
            rejected: self.rejected,
            max_drift: self.max_drift,
        }
    }

    fn command(&mut self, now: f64) -> JointCommand {
        self.command_seq += 1;
        JointCommand {
            seq: self.command_seq,
            stamp_ns: (now * 1e9) as u64,
            arm: self.side,
            mode: mode::POSITION,
            gripper: self.gripper,
            _reserved: 0,
            positions: std::array::from_fn(|k| self.state[k].p),
            velocities: std::array::from_fn(|k| self.state[k].v),
            accelerations: std::array::from_fn(|k| self.state[k].a),
        }
    }

    /// At rest where the arm is (a stop already made).
    fn rest_here(&self) -> [State; 7] {
        if self.state.iter().all(|s| s.v == 0.0 && s.a == 0.0) {
            std::array::from_fn(|k| State::new(self.state[k].p, 0.0, 0.0))
        } else {
            self.stop_state()
        }
    }

    /// One trajectory-generator cycle; true once the target is reached. A target the
    /// generator cannot reach stops the arm instead.
    fn step_toward(&mut self, target: [State; 7], synchronization: Synchronization) -> bool {
        let mut problem = Problem::new(self.state, target, self.limits);
        problem.synchronization = synchronization;
        problem.position_min = self.position_min;
        problem.position_max = self.position_max;
        let mut out = self.state;
        match self.otg.update(&problem, &mut out) {
            Ok(status) => {
                self.state = out;
                status == Status::Finished
            }
            Err(_) => {
                problem.target = self.stop_state();
                problem.synchronization = Synchronization::None;
                if self.otg.update(&problem, &mut out).is_ok() {
                    self.state = out;
                }
                if self.holding.is_none() {
                    self.holding = Some((Hold::NoTrajectory, problem.target));
                }
                false
            }
        }
    }

    /// The segment's end is reached: [`Phase::reached`].
    fn advance(&mut self, now: f64) -> Option<Event> {
        let Phase::Moving { sequence, waypoint, .. } = self.phase else { return None };
        let segments = self.waypoints(sequence);
        let dwell = match segments.get(waypoint) {
            Some(Segment::Dwell { seconds, .. }) => *seconds,
            _ => 0.0,
        };
        let transition = self.phase.reached(now, dwell, segments.len());
        if transition.left_segment {
            self.path_state = State::default();
            self.path_progress = PathProgress::default();
        }
        self.phase = transition.phase;
        transition.event
    }
}

/// Where the executor is along the current joint path's zones.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct PathProgress {
    /// The zone s crosses.
    zone: usize,
    /// The speed it is to leave that zone at, when not the planned one: set when s starts
    /// from rest (after a stop, inside the zone), kept until the zone's end, since a target
    /// that changed on the way would change the motion.
    exit: Option<f64>,
    /// A stop took s off the path's planned time law: from then on the online generator
    /// moves it. Until then s follows the law itself ([`follow_planned`]).
    off_plan: bool,
    /// Along the planned law: cycles since the path began, when the current zone began
    /// (s since the path began) and the zone's trajectory.
    cycles: u64,
    zone_start: f64,
    law: Option<Trajectory<1>>,
}

/// One cycle along a joint path: at the path's planned time law until a stop
/// ([`follow_planned`]); after one, the path parameter advanced by its generator across its
/// current zone toward the zone's end state (the path's end at rest after the last), or,
/// when `stop`, toward the nearest rest along the path within the limits of that zone and
/// the next; the joints and their velocities and accelerations from the spline (positions
/// held within `bounds`: between knots solved at a joint limit the spline may overshoot it
/// by a hair). True once the end is reached.
fn follow_path(
    path: &JointPath,
    generator: &mut Otg<1>,
    s: &mut State,
    progress: &mut PathProgress,
    stop: bool,
    bounds: (&[f64; 7], &[f64; 7]),
) -> Result<([State; 7], bool), otg::OtgError> {
    if !stop && !progress.off_plan {
        return follow_planned(path, generator.dt(), s, progress, bounds);
    }
    progress.off_plan = true;
    let end = path.length();
    let last = path.zones.len() - 1;
    // A stop may have carried s into a later zone.
    let zone = progress.zone.max(path.zone_at(s.p)).min(last);
    if zone != progress.zone {
        *progress = PathProgress { zone, exit: None, off_plan: true, ..PathProgress::default() };
    }
    // A stop brakes within the limits of this zone and the next (a brake that runs into
    // a slower zone still keeps its joints within theirs); one that would not come to
    // rest before the path's end goes on as planned, to rest at the end.
    let brake = path_parameter_limits(path.zones[zone].limits.min(&path.zones[(zone + 1).min(last)].limits));
    let stop_at = if stop { Some(stopping_position(*s, &brake)).filter(|&at| at < end) } else { None };
    let problem = if let Some(at) = stop_at {
        progress.exit = None;
        Problem::new([*s], [State::new(at.max(0.0), 0.0, 0.0)], [brake])
    } else {
        let z = &path.zones[zone];
        if s.v == 0.0 && s.a == 0.0 && progress.exit.is_none() {
            // From rest (the path's start, or a stop that left s anywhere in the zone):
            // no faster at the zone's end than the rest of it allows from rest. On a path
            // begun at its start this changes nothing (each zone has room for its planned
            // change of speed); the next zone starts from whatever speed this is.
            let room = motion::path_speed::LENGTH_MARGIN * (z.end - s.p);
            progress.exit = Some(z.exit_speed.min(motion::path_speed::reachable_within(0.0, room, z.limits)));
        }
        // The planner's problem of the zone, from where s is.
        let mut problem = path_problem(path, zone);
        problem.current = [*s];
        problem.target[0].v = progress.exit.unwrap_or(z.exit_speed);
        problem
    };
    let mut out = [*s];
    let status = generator.update(&problem, &mut out)?;
    *s = out[0];
    let finished = status == Status::Finished && stop_at.is_none();
    let done = finished && zone == last;
    if finished && zone < last {
        *progress = PathProgress { zone: zone + 1, exit: None, off_plan: true, ..PathProgress::default() };
    }
    Ok((joint_states(path, s, bounds), done))
}

/// One cycle along a joint path as planned: s at the path's own time law, each zone's
/// trajectory from its planned start evaluated at the time since the zone began, the
/// part of a cycle left at a zone's end carried into the next — as `motion::Sampler`
/// samples it for the planner. (An online generator restarted at each zone's end would
/// lose that part of a cycle at every border: along a sweep the arm fell behind the
/// planner's by a varying fraction of a cycle, 4–7 mrad, and on a 0.05-friction table
/// that moved where cans ended by centimetres.)
fn follow_planned(
    path: &JointPath,
    dt: f64,
    s: &mut State,
    progress: &mut PathProgress,
    bounds: (&[f64; 7], &[f64; 7]),
) -> Result<([State; 7], bool), otg::OtgError> {
    let last = path.zones.len() - 1;
    progress.cycles += 1;
    let t = progress.cycles as f64 * dt;
    let mut law = match progress.law {
        Some(law) => law,
        None => Trajectory::calculate(&path_problem(path, progress.zone))?,
    };
    while progress.zone < last && t >= progress.zone_start + law.duration {
        progress.zone_start += law.duration;
        progress.zone += 1;
        law = Trajectory::calculate(&path_problem(path, progress.zone))?;
    }
    progress.law = Some(law);
    let done = progress.zone == last && t >= progress.zone_start + law.duration - 1e-12;
    *s = if done { State::new(path.length(), 0.0, 0.0) } else { law.at_time(t - progress.zone_start)[0] };
    Ok((joint_states(path, s, bounds), done))
}

/// The joints' states where s puts them on the path (positions held within `bounds`).
fn joint_states(path: &JointPath, s: &State, bounds: (&[f64; 7], &[f64; 7])) -> [State; 7] {
    let [q, dq, ddq] = path.spline.eval(s.p);
    std::array::from_fn(|k| {
        State::new(q[k].clamp(bounds.0[k], bounds.1[k]), dq[k] * s.v, ddq[k] * s.v * s.v + dq[k] * s.a)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use motion::{MotionOptions, Sampler};
    use robot::baxter::{self, Side};

    /// An S2-like sweep's pushing path on the right arm (in beside the cluster, forward,
    /// across), and the policy that made it.
    fn sweep() -> (Policy, JointPath, Vec<Segment>) {
        let chain = baxter::arm(Side::Right, baxter::ELECTRIC_GRIPPER).unwrap();
        let limits: [[f64; 3]; 7] = std::array::from_fn(|k| [chain.joints[k].velocity, 2.0, 10.0]);
        let policy = Policy::new(chain, MotionOptions::default(), limits);
        let start = policy.ready(-0.3).unwrap();
        let waypoints = [[0.65, -0.30], [0.65, -0.40], [0.95, -0.40], [0.95, -0.15]];
        let (segments, _) = policy.push(&start, &waypoints, 0.0).unwrap();
        let path = segments
            .iter()
            .find_map(|s| match s {
                Segment::Path { path, push: true, .. } => Some(path.clone()),
                _ => None,
            })
            .unwrap();
        let only: Vec<Segment> = vec![Segment::Path { path: path.clone(), open: false, push: true }];
        (policy, path, only)
    }

    fn bounds() -> ([f64; 7], [f64; 7]) {
        ([f64::NEG_INFINITY; 7], [f64::INFINITY; 7])
    }

    #[test]
    fn the_executor_follows_a_zoned_path_as_the_planner_samples_it() {
        let (policy, path, only) = sweep();
        assert!(path.zones.len() > 2, "a sweep with corners has zones: {:?}", path.zones);
        let dt = 0.001;
        let mut sampler = Sampler::new(&only, policy.otg_limits(), dt);
        let mut offline = Vec::new();
        while let Some(s) = sampler.next_sample().unwrap() {
            offline.push(s.q);
        }
        let (lo, hi) = bounds();
        let (mut otg, mut s, mut zone) = (Otg::<1>::new(dt).unwrap(), State::default(), PathProgress::default());
        let mut online = Vec::new();
        loop {
            let (states, done) = follow_path(&path, &mut otg, &mut s, &mut zone, false, (&lo, &hi)).unwrap();
            online.push(Joints7::from(std::array::from_fn::<f64, 7, _>(|k| states[k].p)));
            if done {
                break;
            }
            assert!(online.len() < 10 * offline.len(), "the executor never reaches the path's end");
        }
        // Cycle for cycle the planner's samples, bit for bit: the same time law, each
        // zone's leftover part of a cycle carried into the next.
        assert_eq!(online.len(), offline.len());
        for (k, (a, b)) in online.iter().zip(&offline).enumerate() {
            assert_eq!(a, b, "cycle {k}");
        }
    }

    #[test]
    fn a_stop_inside_a_zoned_path_resumes_forward_to_its_end() {
        let (_, path, _) = sweep();
        let (lo, hi) = bounds();
        let dt = 0.001;
        let (mut otg, mut s, mut zone) = (Otg::<1>::new(dt).unwrap(), State::default(), PathProgress::default());
        let mut last = 0.0;
        let mut cycles = 0;
        // Stop in the middle of each zone in turn (held until at rest), then go on.
        let mut stops = path.zones.iter().map(|z| (z.start + z.end) / 2.0).collect::<Vec<_>>().into_iter().peekable();
        loop {
            let stop = stops.peek().is_some_and(|&at| s.p >= at);
            let (_, done) = follow_path(&path, &mut otg, &mut s, &mut zone, stop, (&lo, &hi)).unwrap();
            // Never back along the path (by more than the generator's rounding, nanometres).
            assert!(s.p >= last - 1e-7, "s went back from {last} to {}", s.p);
            assert!(s.p <= path.length() + 1e-9);
            last = s.p;
            if stop && s.v == 0.0 && s.a == 0.0 {
                stops.next();
            }
            cycles += 1;
            assert!(cycles < 200_000, "never reached the end (s = {}, {zone:?})", s.p);
            if done {
                break;
            }
        }
        assert!((s.p - path.length()).abs() < 1e-9 && s.v.abs() < 1e-9);
    }

    type Joints7 = motion::Joints;
}
