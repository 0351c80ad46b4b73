//! The generator allocates nothing: the executor calls it inside its control loop.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use otg::{Otg, State, Trajectory};

struct Counting;
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn calculation_and_online_cycles_allocate_nothing() {
    let mut rng = Rng::new(7);
    let problems: Vec<_> =
        (0..500).map(|i| problem(&mut rng, [Kind::ToRest, Kind::StateToState, Kind::OutsideLimits][i % 3])).collect();
    let mut otg = Otg::<DOF>::new(0.001).unwrap();
    let mut out = [State::default(); DOF];
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    let mut solved = 0;
    for p in &problems {
        if Trajectory::calculate(p).is_ok() {
            solved += 1;
        }
        let mut input = *p;
        for _ in 0..50 {
            if otg.update(&input, &mut out).is_err() {
                break;
            }
            input.current = out;
        }
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert!(solved > 490);
    assert_eq!(after - before, 0, "allocations during {} calculations and online cycles", problems.len());
}
