//! `mppi` allocates nothing per update: its buffers are sized at construction and
//! `set_path` (a test binary of its own, for the counting allocator).

// The counting global allocator is an `unsafe impl`; it only forwards to `System`.
#![allow(unsafe_code)]

#[path = "../../asgism-sim/tests/counting_alloc/mod.rs"]
mod counting_alloc;

use asgism_baselines::{Mppi, MppiParams};
use asgism_core::{Controller, DiffDriveParams, Obstacle, State};
use counting_alloc::heap_events;
use nalgebra::Vector2;

#[test]
fn updates_do_not_allocate() {
    let obs = [Obstacle::Circle {
        center: Vector2::new(3.0, 0.9),
        radius: 0.5,
        chi: 0.0,
    }];
    let path: Vec<Vector2<f64>> = (0..=120)
        .map(|i| Vector2::new(i as f64 * 0.05, 0.0))
        .collect();
    let params = MppiParams {
        batch_size: 100,
        ..MppiParams::default()
    };
    let mut c = Mppi::new(
        params,
        DiffDriveParams::default(),
        &obs,
        Vector2::new(6.0, 0.0),
        &[Vector2::zeros()],
    );
    c.set_path(&path);
    let mut st = State::at_rest(0.0, 0.0, 0.0);
    c.reset(0.0, &st);
    // 1 ms updates over 0.5 s: 15 re-plans and the updates between them.
    let (events, ()) = heap_events(|| {
        for i in 0..500 {
            let t = i as f64 * 1e-3;
            let tau = c.update(t, &st).unwrap();
            st.dphi += tau * 1e-3;
        }
    });
    assert_eq!(events, 0);
}
