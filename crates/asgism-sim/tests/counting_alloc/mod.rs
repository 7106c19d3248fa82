//! A counting `#[global_allocator]` for the allocation tests (`no_alloc.rs`,
//! `safe_no_alloc.rs`): it forwards to `System` and counts heap events (allocations,
//! reallocations, deallocations) per thread, since the test harness allocates on other
//! threads. Include it only in a test binary of its own.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static EVENTS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    // `try_with`: the slot may be gone while a thread is being torn down.
    let _ = EVENTS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        bump();
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Heap events on this thread during `f`.
pub fn heap_events<R>(f: impl FnOnce() -> R) -> (usize, R) {
    let before = EVENTS.with(Cell::get);
    let r = f();
    (EVENTS.with(Cell::get) - before, r)
}
