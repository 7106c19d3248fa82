//! One `mppi` re-plan (2,000 samples × 56 steps, Nav2's load at 30 Hz): noise,
//! rollouts, every critic, the weights and the smoothing.
//!
//! `cargo bench -p asgism-baselines --bench mppi`; the numbers are in `docs/mppi.md`.

use asgism_baselines::mppi::straight_path_scene;
use asgism_baselines::{Mppi, MppiParams};
use divan::{black_box, Bencher};

fn main() {
    divan::main();
}

/// Three circles around a straight 10 m path; the vehicle 2 m along it at 0.5 m/s, so
/// that the path critics and the inflation band are active.
fn controller(batch_size: usize) -> Mppi {
    straight_path_scene(
        MppiParams {
            batch_size,
            ..MppiParams::default()
        },
        &[(3.0, 0.9), (5.0, -0.9), (7.0, 0.9)],
        10.0,
    )
}

// Fixed sample counts: automatic sizing misbehaves on the shared 2-core machine.
#[divan::bench(args = [1000, 2000], sample_count = 30, sample_size = 1)]
fn replan(bencher: Bencher, batch_size: usize) {
    let mut c = controller(batch_size);
    bencher.bench_local(move || black_box(c.optimise(black_box((2.0, 0.05, 0.02)), 0.5, 0.0)));
}
