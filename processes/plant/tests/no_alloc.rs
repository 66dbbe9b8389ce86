//! `Plant::step` allocates nothing on the heap: a counting global allocator
//! sees zero allocations across many steps (links in every drive mode).

mod common;

use common::*;
use savgs_plant::{LinkDrive, Plant, PlantInput};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Set on the thread that runs the steps while they run: only its
    /// allocations count. The test harness's own threads may allocate
    /// meanwhile (seen once in a full suite run: 4 allocations during the
    /// plant's 500 steps, not reproduced in the test alone).
    static COUNT_HERE: Cell<bool> = const { Cell::new(false) };
}

fn counting(on: bool) {
    COUNT_HERE.with(|c| c.set(on));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNT_HERE.try_with(Cell::get).unwrap_or(false) {
            ALLOCS.fetch_add(1, Ordering::SeqCst);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_does_not_allocate() {
    counting(true);
    let p = preset();
    let m = maneuver("m2");
    let mut plant = Plant::new(&p, &m).unwrap();
    let input = PlantInput { links: [LinkDrive::Locked, LinkDrive::Torque(10.0), LinkDrive::Unpowered, LinkDrive::Torque(-5.0)] };
    plant.step(&input);
    let before = ALLOCS.load(Ordering::SeqCst);
    assert!(before > 0, "the counting allocator counts (loading the preset allocated)");
    let mut sum = 0.0;
    for _ in 0..500 {
        sum += plant.step(&input).pitch_rad;
        sum += plant.output().speed_mps;
    }
    let after = ALLOCS.load(Ordering::SeqCst);
    counting(false);
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "step allocated {} times", after - before);
}
