//! One `mppi` re-plan (2,000 samples × 56 steps, Nav2's load at 30 Hz): noise,
//! rollouts, every critic, the weights and the smoothing.
//!
//! `cargo bench -p asgism-baselines --bench mppi`; the numbers are in `docs/mppi.md`.

use asgism_baselines::{Mppi, MppiParams};
use asgism_core::{DiffDriveParams, Obstacle};
use divan::{black_box, Bencher};
use nalgebra::Vector2;

fn main() {
    divan::main();
}

/// Three circles around a straight 10 m path; the vehicle 2 m along it at 0.5 m/s, so
/// that the path critics and the inflation band are active.
fn controller(batch_size: usize) -> Mppi {
    let obs: Vec<Obstacle> = [(3.0, 0.9), (5.0, -0.9), (7.0, 0.9)]
        .iter()
        .map(|&(x, y)| Obstacle::Circle {
            center: Vector2::new(x, y),
            radius: 0.4,
            chi: 0.0,
        })
        .collect();
    let goal = Vector2::new(10.0, 0.0);
    let path: Vec<Vector2<f64>> = (0..=200)
        .map(|i| Vector2::new(i as f64 * 0.05, 0.0))
        .collect();
    let mut c = Mppi::new(
        MppiParams {
            batch_size,
            ..MppiParams::default()
        },
        DiffDriveParams::default(),
        &obs,
        goal,
        &[Vector2::zeros()],
    );
    c.set_path(&path);
    c
}

// Fixed sample counts: automatic sizing misbehaves on the shared 2-core machine.
#[divan::bench(args = [1000, 2000], sample_count = 30, sample_size = 1)]
fn replan(bencher: Bencher, batch_size: usize) {
    let mut c = controller(batch_size);
    bencher.bench_local(move || black_box(c.optimise(black_box((2.0, 0.05, 0.02)), 0.5, 0.0)));
}
