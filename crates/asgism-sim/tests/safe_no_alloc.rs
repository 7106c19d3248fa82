//! A control update of `asg-ism-safe` (the boxed controller of `asgism-nav`, which
//! owns its plan and obstacles) touches no heap, along the states of its own run on the
//! paper scene. Its own test binary, for its counting `#[global_allocator]`; the
//! counter is per thread.

// A global allocator is an `unsafe impl`; it only forwards to `System` and counts.
#![allow(unsafe_code)]

mod safe_common;

use asgism_core::Controller;
use asgism_sim::simulation::{simulate, PerfectSensor, Timing};
use nalgebra::Vector2;
use safe_common::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static EVENTS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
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

#[test]
fn safe_update_allocates_nothing() {
    let sc = scene("paper", &[]);
    let plan = plan(&sc, &[]);
    let mut states = States::default();
    let mut c = controller(&sc, &plan);
    simulate(
        &sc.plant(),
        &mut c,
        &mut PerfectSensor,
        &sc.initial_state(),
        &sc.sim,
        Timing::Off,
        &mut states,
    );
    let states: Vec<_> = states.0.iter().step_by(10).map(|(_, s)| *s).collect();
    assert!(states.len() > 5000);
    let mut c = controller(&sc, &plan);
    c.reset(0.0, &states[0]);
    let before = EVENTS.with(Cell::get);
    let mut sum = Vector2::zeros();
    for (i, st) in states.iter().enumerate() {
        sum += c.update(i as f64 * 1e-3, st).unwrap();
    }
    let n = EVENTS.with(Cell::get) - before;
    assert_eq!(n, 0, "{n} heap events in {} updates", states.len());
    assert!(sum.iter().all(|v| v.is_finite()));
    // The counter works.
    let before = EVENTS.with(Cell::get);
    let v = vec![1.0f64; 16];
    assert!(EVENTS.with(Cell::get) > before);
    drop(v);
}
