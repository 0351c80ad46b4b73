//! The executor's state machine, one transition per test: the executor driven directly
//! on a clock of the test's (100 Hz, the worker inline), S2's shelf, perception a fixed
//! frame of S2 (nothing moves the objects here: the plans' expectations decide the drift).

use executor::{Event, Executor, ExecutorOptions, Hold, Mode, Output, ReplanReason};
use robot::baxter::Side;
use shm_types::{
    arm, hold, robot_state, state, JointState, ObjectPose, Plan, PlanAction, ReplanRequest, TagPoses, MAX_OBJECTS,
    MAX_WAYPOINTS,
};
use std::path::PathBuf;
use world::scene::{self, LoadOptions, Scene};
use world::Config;

const RATE: f64 = 100.0;
/// A short sweep by the shelf's front, clear of S2's cans.
const SWEEP: [[f64; 2]; 4] = [[0.65, -0.30], [0.65, -0.42], [0.78, -0.42], [0.78, -0.36]];

struct Rig {
    executor: Executor,
    scene: Scene,
    tags: TagPoses,
    now: f64,
    cycle: u64,
    /// Every event so far, with its time.
    events: Vec<(f64, Event)>,
    /// Every replan request sent.
    requests: Vec<ReplanRequest>,
    last: Option<Output>,
    /// The arm: where it is (a perfect follower of the commands), what the robot says of
    /// itself, and whether its joint states arrive.
    joints: [f64; 7],
    robot_state: u32,
    joints_flowing: bool,
}

impl Rig {
    fn new(options: ExecutorOptions) -> Rig {
        let config = Config::default();
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes/paper/S2.txt");
        let scene = scene::load(&path, &config, LoadOptions::default()).unwrap().scene;
        let policy = motion::Policy::baxter(Side::Right, &scene, &config).unwrap();
        let ready = policy.ready(scene.pusher.tip[1]).unwrap();
        let options = ExecutorOptions { rate: RATE, inline_worker: true, ..options };
        let mut executor = Executor::new(policy, options, arm::RIGHT, &scene, &config).unwrap();
        let js = JointState {
            seq: 1,
            stamp_ns: 0,
            arm: arm::RIGHT,
            robot_state: 0,
            positions: ready.into(),
            velocities: [0.0; 7],
        };
        executor.on_joint_state(0.0, &js).unwrap();
        let tags = perception_bridge::tags_of(&scene, 1, 0);
        Rig {
            executor,
            scene,
            tags,
            now: 0.0,
            cycle: 0,
            events: Vec::new(),
            requests: Vec::new(),
            last: None,
            joints: ready.into(),
            robot_state: robot_state::READY,
            joints_flowing: true,
        }
    }

    /// A rig given, after 0.1 s, the one-sweep plan 1 (see [`Rig::one_sweep`]).
    fn with_plan(options: ExecutorOptions, moved: &[(u32, [f64; 2])]) -> Rig {
        let mut rig = Rig::new(options);
        rig.run(0.1, true);
        let plan = rig.one_sweep(1, 0, moved);
        assert_eq!(rig.plan(&plan), Some(Event::PlanAccepted { id: 1, actions: 1 }));
        rig
    }

    /// Runs `seconds` of cycles, perception arriving at 30 Hz when `seeing`, the arm's
    /// joints every cycle while they flow.
    fn run(&mut self, seconds: f64, seeing: bool) {
        let end = self.now + seconds;
        while self.now < end {
            if self.joints_flowing {
                let js = JointState {
                    seq: self.cycle + 2,
                    stamp_ns: (self.now * 1e9) as u64,
                    arm: arm::RIGHT,
                    robot_state: self.robot_state,
                    positions: self.joints,
                    velocities: [0.0; 7],
                };
                self.executor.on_joint_state(self.now, &js).unwrap();
            }
            if seeing && self.cycle.is_multiple_of(3) {
                self.tags.seq += 1;
                self.tags.stamp_ns = (self.now * 1e9) as u64;
                self.executor.on_tags(self.now, &self.tags).unwrap();
            }
            let out = self.executor.cycle(self.now);
            // A robot follows only while it is ready.
            if let Some(c) = out.command.filter(|_| self.robot_state == robot_state::READY) {
                self.joints = c.positions;
            }
            self.events.extend(out.events.iter().map(|&e| (self.now, e)));
            self.requests.extend(out.replan);
            self.last = Some(out);
            self.cycle += 1;
            self.now = self.cycle as f64 / RATE;
        }
    }

    /// Runs until `until` holds of an event (at most `seconds`); the event's time.
    fn run_until(&mut self, seconds: f64, until: impl Fn(&Event) -> bool) -> f64 {
        let end = self.now + seconds;
        let seen = self.events.len();
        while self.now < end {
            self.run(1.0 / RATE, true);
            if let Some(&(t, _)) = self.events[seen..].iter().find(|(_, e)| until(e)) {
                return t;
            }
        }
        panic!("no such event in {seconds} s; events: {:?}", self.events);
    }

    fn plan(&mut self, plan: &Plan) -> Option<Event> {
        let event = self.executor.on_plan(self.now, plan).unwrap();
        self.events.extend(event.map(|e| (self.now, e)));
        event
    }

    fn state(&self) -> u32 {
        self.last.expect("a cycle ran").status.state
    }

    fn hold(&self) -> u32 {
        self.last.expect("a cycle ran").status.hold
    }

    fn request_seq(&self) -> u64 {
        self.events
            .iter()
            .rev()
            .find_map(|(_, e)| match e {
                Event::ReplanRequested { seq, .. } => Some(*seq),
                _ => None,
            })
            .expect("a request was made")
    }

    /// A one-action plan (the sweep) expecting every object where the scene has it, but
    /// `moved` (by id) shifted by `offset`.
    fn one_sweep(&self, id: u64, replan_seq: u64, moved: &[(u32, [f64; 2])]) -> Plan {
        let mut expected = [ObjectPose::default(); MAX_OBJECTS];
        let objects: Vec<_> = self.scene.objects().collect();
        for (slot, o) in expected.iter_mut().zip(&objects) {
            let offset = moved.iter().find(|(m, _)| *m == o.id).map_or([0.0; 2], |(_, d)| *d);
            *slot = ObjectPose {
                id: o.id,
                _reserved: 0,
                x: o.position[0] + offset[0],
                y: o.position[1] + offset[1],
                yaw: o.yaw,
            };
        }
        let mut waypoints = [[0.0; 2]; MAX_WAYPOINTS];
        waypoints[..SWEEP.len()].copy_from_slice(&SWEEP);
        let action = PlanAction {
            waypoint_count: SWEEP.len() as u32,
            object_count: objects.len() as u32,
            yaw: 0.0,
            settle: 0.0,
            waypoints,
            expected,
        };
        let mut plan = Plan { id, count: 1, success: 1, replan_seq, ..Plan::empty(id, 1) };
        plan.actions[0] = action;
        // Made from a frame that saw every object where perception sees it.
        plan.start_count = objects.len() as u32;
        for (slot, o) in plan.start.iter_mut().zip(&objects) {
            *slot = ObjectPose { id: o.id, _reserved: 0, x: o.position[0], y: o.position[1], yaw: o.yaw };
        }
        plan
    }
}

fn options(mode: Mode) -> ExecutorOptions {
    ExecutorOptions { mode, ..ExecutorOptions::default() }
}

/// The planner's world let the objects come to rest before its next motion; the arm holds
/// still after an action at least as long, whatever perception says of the objects' speed
/// (here they never move: 0.5 s, the executor's least settling, would do).
#[test]
fn after_an_action_the_arm_holds_as_long_as_the_planned_objects_took_to_settle() {
    let done_after = |settle: f64| {
        let mut rig = Rig::new(options(Mode::OpenLoop));
        rig.run(0.1, true);
        let mut plan = rig.one_sweep(1, 0, &[]);
        plan.actions[0].settle = settle;
        assert_eq!(rig.plan(&plan), Some(Event::PlanAccepted { id: 1, actions: 1 }));
        rig.run_until(120.0, |e| matches!(e, Event::ActionDone { .. }))
    };
    let (least, planned) = (done_after(0.0), done_after(1.7));
    let longer = planned - least;
    assert!((longer - 1.2).abs() <= 0.05, "held {longer:.3} s longer for a planned 1.7 s (least 0.5 s)");
}

#[test]
fn only_the_plan_awaited_is_taken() {
    let mut rig = Rig::new(options(Mode::ClosedLoop));
    rig.run(0.1, true);
    assert_eq!((rig.state(), rig.hold()), (state::HOLDING, shm_types::hold::NO_PLAN), "waits for a plan");
    // An answer to a request never made.
    let stale = rig.one_sweep(7, 5, &[]);
    assert_eq!(rig.plan(&stale), Some(Event::PlanIgnored { id: 7, replan_seq: 5 }));
    // The planner's first plan, unasked.
    let first = rig.one_sweep(8, 0, &[]);
    assert_eq!(rig.plan(&first), Some(Event::PlanAccepted { id: 8, actions: 1 }));
    // Another unasked plan while this one is prepared and run.
    let again = rig.one_sweep(9, 0, &[]);
    assert_eq!(rig.plan(&again), Some(Event::PlanIgnored { id: 9, replan_seq: 0 }));
    rig.run_until(5.0, |e| matches!(e, Event::MotionReady { actions: 1 }));
    assert_eq!(rig.last.unwrap().status.plan_id, 8);
}

#[test]
fn without_a_plan_it_asks_for_one_and_again_until_answered() {
    let mut rig = Rig::new(ExecutorOptions { request_every: 1.0, ..options(Mode::ClosedLoop) });
    rig.run(3.5, true);
    let requests: Vec<f64> = rig
        .events
        .iter()
        .filter(|(_, e)| matches!(e, Event::ReplanRequested { reason: ReplanReason::NoPlan, .. }))
        .map(|(t, _)| *t)
        .collect();
    assert_eq!(requests.len(), 1, "one request, re-sent (not re-made) every second: {requests:?}");
    let sent: Vec<u64> = rig.requests.iter().map(|r| r.seq).collect();
    assert_eq!(sent, [1, 1, 1], "sent at 1, 2 and 3 s");
    assert!((requests[0] - 1.0).abs() < 0.02, "made after a second without a plan: {requests:?}");
    let seq = rig.request_seq();
    let answer = rig.one_sweep(3, seq, &[]);
    assert_eq!(rig.plan(&answer), Some(Event::PlanAccepted { id: 3, actions: 1 }));
}

#[test]
fn no_plan_from_the_planner_fails_with_the_reason() {
    let mut rig = Rig::new(options(Mode::ClosedLoop));
    rig.run(0.1, true);
    let mut none = rig.one_sweep(4, 0, &[]);
    (none.success, none.count) = (0, 0);
    assert_eq!(rig.plan(&none), Some(Event::PlanFailed { id: 4 }));
    rig.run(0.1, true);
    assert_eq!(rig.state(), state::FAILED);
    assert!(rig.executor.error.as_deref().unwrap().contains("no plan"), "{:?}", rig.executor.error);
}

#[test]
fn drift_in_closed_loop_replans_until_max_replans_then_fails() {
    // Obstacle 1 expected 5 cm from where perception sees it.
    let off = [(1, [0.05, 0.0])];
    let mut rig = Rig::with_plan(ExecutorOptions { max_replans: 1, ..options(Mode::ClosedLoop) }, &off);
    rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { reason: ReplanReason::Drift, .. }));
    let Some(&(_, Event::ReplanRequested { drift, .. })) = rig.events.last() else { unreachable!() };
    assert!((drift - 0.05).abs() < 1e-6, "the drift is the offset: {drift}");
    assert_eq!(rig.last.unwrap().status.replans, 1);
    // The answer drifts the same way: that is one replan too many.
    let answer = rig.one_sweep(2, rig.request_seq(), &off);
    assert_eq!(rig.plan(&answer), Some(Event::PlanAccepted { id: 2, actions: 1 }));
    rig.run_until(120.0, |e| *e == Event::Failed);
    rig.run(0.05, true);
    assert_eq!(rig.state(), state::FAILED);
    assert_eq!(rig.executor.error.as_deref(), Some("gave up after 1 replans"));
}

/// Closed loop compares a new plan's frame with what perception sees before its first
/// push: a can that moved while the plan was made asks for another plan, and no push of
/// this one runs; a replan that finds none runs it after all. Open loop never asks.
#[test]
fn closed_loop_replans_before_pushing_where_a_can_moved_while_the_plan_was_made() {
    let stale_plan = |rig: &Rig| {
        let mut plan = rig.one_sweep(1, 0, &[]);
        let k = plan.start[..plan.start_count as usize].iter().position(|e| e.id == 1).expect("obstacle 1");
        plan.start[k].x += 0.05;
        plan
    };
    let mut rig = Rig::new(options(Mode::ClosedLoop));
    rig.run(0.1, true);
    assert_eq!(rig.plan(&stale_plan(&rig)), Some(Event::PlanAccepted { id: 1, actions: 1 }));
    rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { .. }));
    let Some(&(_, Event::ReplanRequested { reason, drift, .. })) = rig.events.last() else { unreachable!() };
    assert_eq!(reason, ReplanReason::WorldChanged);
    assert!((drift - 0.05).abs() < 1e-6, "the drift is the can's move: {drift}");
    assert!(!rig.events.iter().any(|(_, e)| matches!(e, Event::ActionDone { .. })), "{:?}", rig.events);
    let mut none = rig.one_sweep(2, rig.request_seq(), &[]);
    (none.success, none.count) = (0, 0);
    assert_eq!(rig.plan(&none), Some(Event::PlanKept { id: 2, next_action: Some(0) }));
    // The sweep runs; done, it asks again only because S2's cans are still in Π.
    let asked = rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { .. }));
    assert!(asked > 5.0, "a sweep's time later: {asked} s");
    let Some(&(_, Event::ReplanRequested { reason, .. })) = rig.events.last() else { unreachable!() };
    assert_eq!(reason, ReplanReason::PathNotClear, "{:?}", rig.events);
    // Open loop runs the same plan as it came.
    let mut rig = Rig::new(options(Mode::OpenLoop));
    rig.run(0.1, true);
    assert_eq!(rig.plan(&stale_plan(&rig)), Some(Event::PlanAccepted { id: 1, actions: 1 }));
    rig.run_until(120.0, |e| matches!(e, Event::ActionDone { .. }));
    assert!(!rig.events.iter().any(|(_, e)| matches!(e, Event::ReplanRequested { .. })), "{:?}", rig.events);
}

#[test]
fn a_replan_that_finds_no_plan_keeps_the_plan_in_hand_and_goes_on_to_the_grasp() {
    // Obstacle 1 expected 5 cm from where perception sees it: the one action done, the drift
    // asks for a replan, and the planner finds none from there.
    let mut rig = Rig::with_plan(options(Mode::ClosedLoop), &[(1, [0.05, 0.0])]);
    rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { reason: ReplanReason::Drift, .. }));
    let mut none = rig.one_sweep(2, rig.request_seq(), &[]);
    (none.success, none.count) = (0, 0);
    assert_eq!(rig.plan(&none), Some(Event::PlanKept { id: 2, next_action: None }));
    // The grasp follows, as open loop's would, and nothing more is asked of the planner.
    let asked = rig.requests.len();
    rig.run_until(120.0, |e| *e == Event::Done);
    assert_ne!(rig.state(), state::FAILED, "{:?}", rig.executor.error);
    assert!(rig.events.iter().any(|(_, e)| *e == Event::Done), "the grasp ran to its end: {:?}", rig.events);
    assert_eq!(rig.requests.len(), asked, "no request after the plan was kept");
    assert_eq!(rig.last.unwrap().status.replans, 1);
}

#[test]
fn drift_in_open_loop_is_reported_and_the_plan_goes_on() {
    let mut rig = Rig::with_plan(options(Mode::OpenLoop), &[(2, [0.0, -0.06])]);
    rig.run_until(120.0, |e| *e == Event::GraspStarted);
    let done: Vec<_> = rig
        .events
        .iter()
        .filter_map(|(_, e)| if let Event::ActionDone { drift, .. } = e { Some(*drift) } else { None })
        .collect();
    assert_eq!(done.len(), 1);
    assert!((done[0] - 0.06).abs() < 1e-6, "drift reported: {done:?}");
    assert!(!rig.events.iter().any(|(_, e)| matches!(e, Event::ReplanRequested { .. })), "never replans");
}

#[test]
fn a_stale_tag_is_not_measured_as_drift() {
    // Obstacle 2 is expected 6 cm from the pose perception last saw it at, but perception
    // has not seen it for a while (a camera's tag under the arm): no drift, no replan.
    let mut rig = Rig::with_plan(options(Mode::ClosedLoop), &[(2, [0.0, -0.06])]);
    let k = rig.tags.tags().iter().position(|t| t.id == 2).expect("tag 2");
    rig.tags.tags[k].flags = shm_types::tag_flags::STALE;
    rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { .. }));
    // The sweep done, it asks again only because S2's cans are still in Π (as the same
    // plan does with nothing stale); the 6 cm never counted.
    let Some(&(_, Event::ReplanRequested { reason, drift, .. })) = rig.events.last() else { unreachable!() };
    assert_eq!((reason, drift), (ReplanReason::PathNotClear, 0.0), "{:?}", rig.events);
}

#[test]
fn a_plan_done_with_obstacles_still_in_the_path_asks_for_another_in_closed_loop() {
    // The sweep moves nothing here: S2's cans stay in Π, where the plan expected them.
    let mut rig = Rig::with_plan(options(Mode::ClosedLoop), &[]);
    rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { reason: ReplanReason::PathNotClear, .. }));
    assert!(!rig.events.iter().any(|(_, e)| *e == Event::GraspStarted), "no grasp through obstacles");
    rig.run(0.05, true);
    assert_eq!((rig.state(), rig.hold()), (state::HOLDING, shm_types::hold::NO_PLAN));
    let sent = rig.requests.last().expect("the request went out");
    assert_eq!((sent.reason, sent.has_tip, sent.plan_id), (shm_types::reason::PATH_NOT_CLEAR, 1, 1));
}

#[test]
fn stale_perception_holds_the_arm_and_fresh_frames_resume_it() {
    let mut rig = Rig::with_plan(options(Mode::OpenLoop), &[]);
    rig.run_until(5.0, |e| matches!(e, Event::MotionReady { .. }));
    rig.run(2.0, true);
    assert_eq!(rig.state(), state::EXECUTING);
    // The camera goes dark for a second.
    let dark_from = rig.now;
    rig.run(1.0, false);
    let held = rig.events.iter().find(|(_, e)| *e == Event::Holding { hold: Hold::StalePerception });
    let held_at = held.expect("a stale-perception hold").0;
    let stale_after = ExecutorOptions::default().stale_after;
    assert!(held_at > dark_from + stale_after - 0.05 && held_at < dark_from + stale_after + 0.1, "held at {held_at}");
    assert_eq!((rig.state(), rig.hold()), (state::HOLDING, shm_types::hold::STALE_PERCEPTION));
    // Braked to rest.
    let c = rig.last.unwrap().command.unwrap();
    assert!(c.velocities.iter().all(|v| v.abs() < 1e-9), "at rest while holding: {:?}", c.velocities);
    let back = rig.now;
    let resumed = rig.run_until(1.0, |e| *e == Event::Resumed);
    assert!(resumed - back < 0.05, "resumed {} s after the first fresh frame", resumed - back);
    rig.run(0.1, true);
    assert_eq!(rig.state(), state::EXECUTING);
    rig.run_until(120.0, |e| matches!(e, Event::ActionDone { index: 0, .. }));
}

#[test]
fn a_rejected_message_holds_for_invalid_hold_then_resumes() {
    let mut rig = Rig::with_plan(options(Mode::ClosedLoop), &[]);
    rig.run_until(5.0, |e| matches!(e, Event::MotionReady { .. }));
    rig.run(1.0, true);
    let mut bad = rig.tags;
    bad.tags[0].x = f64::NAN;
    let at = rig.now;
    assert!(rig.executor.on_tags(at, &bad).is_err(), "a NaN pose is rejected");
    rig.run(0.02, true);
    assert_eq!(rig.events.last().map(|(_, e)| *e), Some(Event::Holding { hold: Hold::InvalidMessage }));
    assert_eq!(rig.last.unwrap().status.rejected, 1);
    let resumed = rig.run_until(1.0, |e| *e == Event::Resumed);
    let hold = ExecutorOptions::default().invalid_hold;
    assert!((resumed - (at + hold)).abs() < 0.02, "held {} s", resumed - at);
}

#[test]
fn joint_states_that_stop_hold_the_arm_and_their_return_resumes_it() {
    let mut rig = Rig::with_plan(options(Mode::OpenLoop), &[]);
    rig.run_until(5.0, |e| matches!(e, Event::MotionReady { .. }));
    rig.run(1.0, true);
    assert_eq!(rig.state(), state::EXECUTING);
    rig.joints_flowing = false;
    let silent_from = rig.now;
    let held_at = rig.run_until(1.0, |e| *e == Event::Holding { hold: Hold::StaleJoints });
    let limit = ExecutorOptions::default().joints_stale_after;
    assert!(held_at > silent_from + limit - 0.02 && held_at < silent_from + limit + 0.03, "held at {held_at}");
    assert_eq!((rig.state(), rig.hold()), (state::HOLDING, hold::STALE_JOINTS));
    rig.joints_flowing = true;
    let back = rig.now;
    let resumed = rig.run_until(1.0, |e| *e == Event::Resumed);
    assert!(resumed - back < 0.05, "resumed {} s after the joints came back", resumed - back);
    rig.run_until(120.0, |e| matches!(e, Event::ActionDone { index: 0, .. }));
}

#[test]
fn a_robot_not_ready_holds_and_resumes_only_where_it_stopped() {
    // Disabled for a second, the arm where it was: the push goes on.
    let mut rig = Rig::with_plan(options(Mode::OpenLoop), &[]);
    rig.run_until(5.0, |e| matches!(e, Event::MotionReady { .. }));
    rig.run(1.0, true);
    rig.robot_state = robot_state::DISABLED;
    rig.run(0.02, true);
    assert_eq!(rig.events.last().map(|(_, e)| *e), Some(Event::Holding { hold: Hold::RobotNotReady }));
    assert_eq!((rig.state(), rig.hold()), (state::HOLDING, hold::ROBOT_NOT_READY));
    rig.run(1.0, true);
    rig.robot_state = robot_state::READY;
    rig.run_until(0.1, |e| *e == Event::Resumed);
    rig.run_until(120.0, |e| matches!(e, Event::ActionDone { index: 0, .. }));

    // E-stopped, and the arm sags 0.2 rad meanwhile: re-enabled, it does not jump back.
    let mut rig = Rig::with_plan(options(Mode::OpenLoop), &[]);
    rig.run_until(5.0, |e| matches!(e, Event::MotionReady { .. }));
    rig.run(1.0, true);
    rig.robot_state = robot_state::STOPPED;
    rig.run(0.5, true);
    rig.joints[1] += 0.2;
    rig.run(0.1, true);
    rig.robot_state = robot_state::READY;
    rig.run_until(0.1, |e| *e == Event::Failed);
    rig.run(0.02, true);
    assert_eq!(rig.state(), state::FAILED);
    let error = rig.executor.error.clone().unwrap();
    assert!(error.contains("s1 is 0.2") && error.contains("not resuming"), "{error}");
}

#[test]
fn a_grasp_out_of_reach_fails_with_the_reason() {
    // Open loop grasps where the plan left the target: 2 m into the shelf.
    let mut rig = Rig::with_plan(options(Mode::OpenLoop), &[(0, [1.0, 0.0])]);
    rig.run_until(120.0, |e| *e == Event::GraspStarted);
    rig.run_until(10.0, |e| *e == Event::Failed);
    rig.run(0.05, true);
    assert_eq!(rig.state(), state::FAILED);
    let error = rig.executor.error.clone().unwrap();
    assert!(error.contains("grasp"), "names the grasp: {error}");
}

/// Plans that pass validation but make no sense — waypoints anywhere within the wire's
/// 10 m, any number of them, expected poses anywhere — and frames the same: the
/// executor takes or refuses them, fails with a reason where it must, never panics.
#[test]
fn nonsense_that_passes_validation_never_panics_the_executor() {
    use fuzz_input::{cases, no_panic, Mutator};
    let coordinate = |m: &mut Mutator| (m.below(20_001) as f64 - 10_000.0) / 1000.0;
    let accepted = no_panic(
        41,
        cases(150),
        |m| {
            let mut rig_plan = Plan::empty(1, 1);
            rig_plan.success = 1;
            rig_plan.count = 1 + m.below(3) as u32;
            for a in rig_plan.actions.iter_mut().take(rig_plan.count as usize) {
                a.waypoint_count = m.below(MAX_WAYPOINTS + 1) as u32;
                a.object_count = m.below(MAX_OBJECTS + 1) as u32;
                a.yaw = coordinate(m);
                for w in a.waypoints.iter_mut() {
                    // Mostly near the shelf, sometimes anywhere.
                    *w = if m.below(3) == 0 {
                        [coordinate(m), coordinate(m)]
                    } else {
                        [0.6 + m.below(600) as f64 / 1000.0, -0.6 + m.below(600) as f64 / 1000.0]
                    };
                }
                for (k, e) in a.expected.iter_mut().enumerate() {
                    *e = ObjectPose {
                        id: k as u32,
                        _reserved: 0,
                        x: coordinate(m),
                        y: coordinate(m),
                        yaw: coordinate(m),
                    };
                }
            }
            let mode = if m.below(2) == 0 { Mode::ClosedLoop } else { Mode::OpenLoop };
            (Box::new(rig_plan), mode, m.next_u64())
        },
        |(plan, mode, seed)| {
            assert!(plan.validate().is_ok(), "the generator makes valid plans");
            let mut rig = Rig::new(options(*mode));
            rig.run(0.05, true);
            rig.plan(plan);
            // Frames that move about too: the target anywhere on the wire's range.
            let mut m = Mutator::new(*seed);
            for _ in 0..20 {
                rig.tags.tags[0].x = coordinate(&mut m);
                rig.run(0.1, true);
            }
            let state = rig.state();
            assert!(state != state::FAILED || rig.executor.error.is_some(), "a failure says why");
            state != state::FAILED
        },
    );
    eprintln!("{accepted} of the plans still running after 2 s");
}

#[test]
fn drift_the_rest_of_the_plan_does_not_depend_on_asks_for_no_replan_unless_drift_anywhere() {
    // Obstacle 7 (y −0.418, beyond Π's right edge at −0.369) expected 5 cm further out:
    // the last push done, only the target and Π are left, and neither is affected. The
    // request that follows is for S2's cans still in Π, with the drift reported.
    let off = [(7, [0.0, -0.05])];
    let mut rig = Rig::with_plan(options(Mode::ClosedLoop), &off);
    rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { .. }));
    let Some(&(_, Event::ReplanRequested { reason, drift, .. })) = rig.events.last() else { unreachable!() };
    assert_eq!(reason, ReplanReason::PathNotClear, "{:?}", rig.events);
    assert!((drift - 0.05).abs() < 1e-6, "the drift is reported whole: {drift}");
    // Replanning on any drift, the same drift asks for a plan first.
    let mut rig = Rig::with_plan(ExecutorOptions { drift_anywhere: true, ..options(Mode::ClosedLoop) }, &off);
    rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { .. }));
    let Some(&(_, Event::ReplanRequested { reason, .. })) = rig.events.last() else { unreachable!() };
    assert_eq!(reason, ReplanReason::Drift, "{:?}", rig.events);
    // The target's drift always counts.
    let mut rig = Rig::with_plan(options(Mode::ClosedLoop), &[(0, [0.0, -0.03])]);
    rig.run_until(120.0, |e| matches!(e, Event::ReplanRequested { .. }));
    let Some(&(_, Event::ReplanRequested { reason, .. })) = rig.events.last() else { unreachable!() };
    assert_eq!(reason, ReplanReason::Drift, "{:?}", rig.events);
}
