//! Benchmarks of whole runs: the paper's 60 s at 1 kHz (60,000 closed-loop steps) as a
//! library call with recording and metrics, the same plus the CSV written to memory,
//! and a 1,000-sample robustness sweep run in parallel.
//!
//! `cargo bench -p asgism-sim --bench run`; see `bench/README.md` for the numbers.

mod common;

use asgism_sim::{run, RunOptions};
use divan::{black_box, Bencher};
use rayon::prelude::*;

fn main() {
    divan::main();
}

/// `asgism_sim::run` of the paper scenario: 60 s at 1 kHz, recording every 10 ms
/// (6,001 samples) and the metrics of `summary.json`.
#[divan::bench(args = ["full-state", "look-ahead"], sample_count = 20, sample_size = 1)]
fn paper_run(bencher: Bencher, output: &str) {
    let sc = common::paper(output);
    bencher.bench_local(|| run(black_box(&sc), RunOptions::default()));
}

/// As [`paper_run`], plus `trajectory.csv` written into memory.
#[divan::bench(args = ["full-state", "look-ahead"], sample_count = 20, sample_size = 1)]
fn paper_run_csv(bencher: Bencher, output: &str) {
    let sc = common::paper(output);
    bencher.bench_local(|| {
        let r = run(black_box(&sc), RunOptions::default());
        let mut buf = Vec::with_capacity(2 << 20);
        r.recording.write_csv(&mut buf).unwrap();
        buf
    });
}

/// `write_csv` of the paper run's recording alone (6,001 rows).
#[divan::bench(args = ["full-state", "look-ahead"], sample_count = 50, sample_size = 1)]
fn csv_only(bencher: Bencher, output: &str) {
    let r = run(&common::paper(output), RunOptions::default());
    bencher.bench_local(|| {
        let mut buf = Vec::with_capacity(2 << 20);
        r.recording.write_csv(&mut buf).unwrap();
        buf
    });
}

/// 1,000 runs of the paper's look-ahead scenario (60 s each) with the true plant's
/// masses and inertias drawn ±20 % around the nominal model, without recording (metrics
/// only), on all cores with rayon. Stands in for `asgism sweep` (see bench/README.md).
#[divan::bench(sample_count = 3, sample_size = 1)]
fn sweep_1000(bencher: Bencher) {
    let base = common::paper("look-ahead");
    let mut rng = common::Lcg::new(42);
    let samples: Vec<_> = (0..1000)
        .map(|_| {
            let mut sc = base.clone();
            let mut f = || rng.uniform(0.8, 1.2);
            sc.plant.m_c *= f();
            sc.plant.m_w *= f();
            sc.plant.i_c *= f();
            sc.plant.i_w *= f();
            sc
        })
        .collect();
    bencher.bench_local(|| {
        samples
            .par_iter()
            .map(|sc| {
                run(
                    sc,
                    RunOptions {
                        record: false,
                        ..RunOptions::default()
                    },
                )
                .summary
                .final_distance
            })
            .sum::<f64>()
    });
}
