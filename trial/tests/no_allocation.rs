//! The control loop allocates and frees nothing once the executor is built: a counting
//! allocator counts every allocation and every free made on this thread inside a call
//! into the executor, over a
//! whole retrieval on S2 (plans accepted, motions picked up from the worker, drift checks,
//! replan requests, the grasp) and a perception blackout that holds the arm. The worker
//! thread's allocations (IK) are not the loop's and are not counted.

use shm_types::state;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use trial::Setup;

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);
static FREES: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if COUNTING.with(|c| c.get()) {
            FREES.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn counting(on: bool) {
    COUNTING.with(|c| c.set(on));
}

#[test]
fn a_whole_retrieval_allocates_nothing_in_the_loop() {
    // The worker on its own thread, as in the real-time loop: its IK is not the loop's.
    let setup = Setup {
        rate: 500.0,
        max_seconds: 120.0,
        blackout: Some((5.0, 6.0)),
        // Every object moved 4 cm mid-sweep: a replan, whose motions replace the first's.
        disturb: Some((16.0, [0.0, 0.04])),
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
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0, "allocations in {cycles} cycles");
    assert_eq!(FREES.load(Ordering::Relaxed), 0, "frees in {cycles} cycles");
    // A message rejected in the loop is rejected without allocating: its error names
    // the field without text.
    let mut bad = shm_types::TagPoses::empty(1, 0);
    bad.count = 3;
    bad.tags[2].x = f64::NAN;
    counting(true);
    let rejected = std::hint::black_box(bad.validate());
    counting(false);
    assert!(rejected.is_err());
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0, "rejecting {rejected:?}");
    // The counter sees an allocation when there is one.
    counting(true);
    let boxed = std::hint::black_box(Box::new(cycles));
    drop(boxed);
    counting(false);
    assert_eq!((ALLOCATIONS.load(Ordering::Relaxed), FREES.load(Ordering::Relaxed)), (1, 1));
}
