//! A counting global allocator for the no-allocation tests of the actor
//! libraries (`processes/*/tests/no_alloc.rs`). Each of those test files is
//! its own binary and includes this file with `#[path]`, so the allocator is
//! that binary's global allocator and counts nothing of the others.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Set on the thread that runs the steps while they run: only its
    /// allocations count: the test harness's own threads may allocate
    /// meanwhile.
    static COUNT_HERE: Cell<bool> = const { Cell::new(false) };
}

/// Count this thread's allocations from now on (`true`) or stop (`false`).
pub fn counting(on: bool) {
    COUNT_HERE.with(|c| c.set(on));
}

/// Allocations counted so far.
pub fn allocations() -> usize {
    ALLOCS.load(Ordering::SeqCst)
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
