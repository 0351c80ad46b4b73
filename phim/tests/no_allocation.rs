//! What the executor's loop allocates on its thread, counted by a counting allocator
//! that counts, per thread, every allocation and free made while counting is on:
//!
//! - the executor's logic, every call the loop makes into it, over a whole retrieval on S2
//!   in the twin (plans accepted, motions picked up from the worker, drift checks, replan
//!   requests, the grasp) and a perception blackout that holds the arm: nothing. The
//!   worker thread's allocations (IK) are not the loop's.
//! - the `phim executor` process loop, over a whole retrieval on S2 with the twin,
//!   perception and the planner as real processes, counted once the first plan is taken:
//!   exactly one allocation and one free per sample it sends, and nothing else. That one
//!   is iceoryx2's: in 0.10 every loaned sample carries a small reference-counted state
//!   on the heap (`ChunkMutSharedState::new`), freed when the sample is sent. iceoryx2's
//!   receive and the event log allocate nothing: the log's text is made on a thread of
//!   its own. Counting starts at the first plan because until every peer is up iceoryx2
//!   allocates as it connects to each new publisher and subscriber.

use shm_types::{process, state};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use trial::Setup;

struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    /// This thread's (allocations, frees) while counting.
    static COUNTS: Cell<(usize, usize)> = const { Cell::new((0, 0)) };
}

fn count(allocations: usize, frees: usize) {
    if COUNTING.with(|c| c.get()) {
        COUNTS.with(|c| {
            let (a, f) = c.get();
            c.set((a + allocations, f + frees));
        });
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(1, 0);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        count(0, 1);
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count(1, 0);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn counting(on: bool) {
    COUNTING.with(|c| c.set(on));
}

/// Held for the whole of a test: the process loop's pipeline keeps its pace best with
/// the cores to itself.
fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static RUN: std::sync::Mutex<()> = std::sync::Mutex::new(());
    RUN.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// This thread's (allocations, frees) so far.
fn counts() -> (usize, usize) {
    COUNTS.with(|c| c.get())
}

#[test]
fn a_whole_retrieval_allocates_nothing_in_the_loop() {
    let _alone = one_at_a_time();
    // The worker on its own thread, as in the real-time loop: its IK is not the loop's.
    let setup = Setup {
        rate: Some(500.0),
        max_seconds: 240.0,
        blackout: Some((5.0, 6.0)),
        // Every object moved 4 cm while the arm comes down outside the shelf to the second
        // push (the twin loop's disturbance): a replan, whose motions replace the first's.
        // On any object's drift: the shift stops where it would press a can into the arm,
        // and what it leaves beyond 2 cm need not be what the rest of the plan depends on.
        disturb: Some((16.0, [0.0, 0.04])),
        drift_anywhere: true,
        around_executor: Some(counting),
        inline_worker: false,
        ..Setup::default()
    };
    let config = trial::with_arm(&world::Config::default());
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/paper/S2.txt");
    let scene = world::scene::load(std::path::Path::new(path), &config, Default::default()).unwrap().scene;
    let r = trial::run(&scene, &config, &setup).unwrap();
    assert_eq!(r.outputs.last().unwrap().status.state, state::DONE, "{:?}", r.events);
    let cycles = r.outputs.len();
    assert!(cycles > 10_000, "{cycles} cycles");
    // The blackout held the arm: the check ran through a hold.
    assert!(r.outputs.iter().any(|o| o.status.hold == shm_types::hold::STALE_PERCEPTION));
    // The disturbance was replanned: a second plan's motions replaced the first's.
    assert!(r.outputs.last().unwrap().status.replans >= 1, "{:?}", r.events);
    assert_eq!(counts(), (0, 0), "(allocations, frees) in {cycles} cycles");
    // A message rejected in the loop is rejected without allocating: its error names
    // the field without text.
    let mut bad = shm_types::TagPoses::empty(1, 0);
    bad.count = 3;
    bad.tags[2].x = f64::NAN;
    counting(true);
    let rejected = std::hint::black_box(bad.validate());
    counting(false);
    assert!(rejected.is_err());
    assert_eq!(counts(), (0, 0), "rejecting {rejected:?}");
    // The counter sees an allocation when there is one.
    counting(true);
    let boxed = std::hint::black_box(Box::new(cycles));
    drop(boxed);
    counting(false);
    assert_eq!(counts(), (1, 1));
}

const SCALE: f64 = 4.0;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The twin, the bridge and the planner as processes, stopped (SIGTERM) when dropped.
struct Peers {
    children: Vec<Child>,
}

impl Peers {
    fn start(prefix: &str, scene: &str, ready: &str) -> Peers {
        let scale = SCALE.to_string();
        let roles: [(&str, Vec<&str>); 3] = [
            ("sim", vec!["--scene", scene, "--time-scale", &scale, "--joints", ready]),
            ("perception", vec!["--source", "sim", "--time-scale", &scale]),
            ("planner", vec!["--scene", scene]),
        ];
        let children = roles
            .into_iter()
            .map(|(role, args)| {
                Command::new(env!("CARGO_BIN_EXE_phim"))
                    .arg(role)
                    .args(["--prefix", prefix])
                    .args(args)
                    .stdout(Stdio::null())
                    .stderr(Stdio::null())
                    .spawn()
                    .unwrap()
            })
            .collect();
        Peers { children }
    }
}

impl Drop for Peers {
    fn drop(&mut self) {
        for c in &mut self.children {
            // SAFETY: kill(2) on our own, not yet reaped, child.
            unsafe { libc::kill(c.id() as libc::pid_t, libc::SIGTERM) };
        }
        for c in &mut self.children {
            let _ = c.wait();
        }
        let _ = process::remove_dead_nodes();
    }
}

#[test]
fn the_executor_process_loop_allocates_only_what_iceoryx2_loans_for_each_sample() {
    let _alone = one_at_a_time();
    let scene = root().join("scenes/paper/S2.txt").display().to_string();
    let config = world::Config::default();
    let loaded = world::scene::load(std::path::Path::new(&scene), &config, Default::default()).unwrap().scene;
    let policy = motion::Policy::baxter(robot::baxter::Side::Right, &loaded, &config).unwrap();
    let ready = policy.ready(loaded.pusher.tip[1]).unwrap();
    let ready = ready.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",");
    let prefix = format!("phim-test-process-loop-{}", std::process::id());
    let peers = Peers::start(&prefix, &scene, &ready);
    let journal = std::env::temp_dir().join(format!("{prefix}.journal"));
    let args = executor::cli::Args {
        prefix: prefix.clone(),
        scene: Some(scene.into()),
        config: None,
        mode: "closed-loop".into(),
        rate: 100.0,
        drift_threshold: 0.02,
        drift_anywhere: false,
        // 0.1 s of real time, as `phim run` gives it.
        joints_stale_after: 0.1 * SCALE,
        // Journaled, as `phim run --record` has it: the journal allocates nothing either.
        journal: Some(journal.clone()),
        // S2's second push is fragile: on a loaded machine closed loop may replan five
        // times and still be grasping at 200 s (seen once in CI beside a build).
        max_seconds: Some(400.0),
        spin_us: 0,
        time_scale: SCALE,
    };
    let (counted, sent, done_seen) = (Cell::new(0u64), Cell::new(0usize), Cell::new(false));
    let retrieved = executor::cli::run_observed(&args, |stage| match stage {
        executor::cli::Stage::Cycle { out, sent: samples } => {
            if COUNTING.with(|c| c.get()) {
                counted.set(counted.get() + 1);
                sent.set(sent.get() + samples);
                done_seen.set(done_seen.get() || out.status.state == state::DONE);
            }
            // From the next cycle on: this one's samples were loaned before it.
            if out.status.plan_id != 0 && out.status.state == state::EXECUTING {
                counting(true);
            }
        }
        executor::cli::Stage::Leaving => counting(false),
    });
    drop(peers);
    assert_eq!(retrieved, Ok(true), "the retrieval ends with the grasp done");
    let cycles = counted.get();
    // S2 takes about a minute of pipeline time at 100 Hz.
    assert!(cycles > 2_000, "{cycles} cycles counted");
    assert!(done_seen.get(), "counting ran to the end, the cycles after the grasp included");
    let sent = sent.get();
    assert!(sent >= cycles as usize, "a command at least per cycle: {sent} samples");
    assert_eq!(counts(), (sent, sent), "(allocations, frees) in {cycles} cycles, {sent} samples sent");
    assert_eq!(process::services_under(&prefix).unwrap(), Vec::<String>::new(), "services left behind");
    // The journal was written, every cycle of it.
    let journaled = executor::journal::read(&std::fs::read(&journal).unwrap()).unwrap();
    assert!(journaled.cycles.len() as u64 >= cycles, "{} cycles journaled", journaled.cycles.len());
    let _ = std::fs::remove_file(&journal);
}
