//! Where the time of `POST /api/compare` (paper scene, every controller, with
//! trajectories) goes, in this process without HTTP: each controller's run (timed
//! alone, one after another), then the replay data and its JSON text, and all runs at
//! once as the server does them (a thread each, its replay entry included). Minimum of
//! `REPEAT` (default 5) rounds; a second round reuses the plans the server keeps.
//!
//!     cargo run --release -p asgism-web --example compare_parts [REPEAT]

use std::time::Instant;

use asgism_plot::replay::{replay_value, ReplayRun, VehicleShape};
use asgism_sim::{controllers, scenario};

fn main() {
    let repeat: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
    asgism_nav::set_plan_cache(asgism_web::PLAN_CACHE_NODES);
    let mut sc = scenario::paper();
    sc.file.simulation.footprint_radius = asgism_web::DEFAULT_FOOTPRINT;
    sc.scene.footprint_radius = asgism_web::DEFAULT_FOOTPRINT;
    let names = controllers::compare_default();
    let scenarios: Vec<_> = names
        .iter()
        .map(|n| sc.with_controller(n).unwrap())
        .collect();
    let mut best = vec![f64::INFINITY; names.len() + 2];
    let mut first = vec![0.0; names.len()];
    for round in 0..repeat {
        let mut results = Vec::new();
        for (k, s) in scenarios.iter().enumerate() {
            let t = Instant::now();
            results.push(asgism_sim::run(s, asgism_sim::RunOptions::default()));
            let ms = t.elapsed().as_secs_f64() * 1e3;
            if round == 0 {
                first[k] = ms;
            }
            best[k] = best[k].min(ms);
        }
        let t = Instant::now();
        let runs: Vec<ReplayRun<'_>> = names
            .iter()
            .zip(&results)
            .map(|(n, r)| ReplayRun {
                label: n,
                recording: &r.recording,
                summary: Some(&r.summary),
            })
            .collect();
        let shape: VehicleShape = sc.plant.into();
        let v = replay_value(&runs, &sc.scene, shape, &sc.name);
        let k = names.len();
        best[k] = best[k].min(t.elapsed().as_secs_f64() * 1e3);
        let t = Instant::now();
        let text = serde_json::to_vec(&v).unwrap();
        best[k + 1] = best[k + 1].min(t.elapsed().as_secs_f64() * 1e3);
        if round == 0 {
            println!("answer: {} bytes", text.len());
        }
    }
    let mut total = 0.0;
    for (k, n) in names.iter().enumerate() {
        println!(
            "{n:20} {:7.1} ms (first round {:7.1} ms)",
            best[k], first[k]
        );
        total += best[k];
    }
    println!("{:20} {:7.1} ms", "replay data", best[names.len()]);
    println!("{:20} {:7.1} ms", "JSON text", best[names.len() + 1]);
    println!(
        "{:20} {:7.1} ms (runs, one after another)",
        "sum of runs", total
    );
    // The server's way: every run on a thread of its own, its replay entry there too.
    let mut wall = f64::INFINITY;
    let budget = asgism_plot::replay::frame_budget(names.len());
    for _ in 0..repeat {
        let t = Instant::now();
        std::thread::scope(|s| {
            for (n, one) in names.iter().zip(&scenarios) {
                let scene = &sc.scene;
                s.spawn(move || {
                    let r = asgism_sim::run(one, asgism_sim::RunOptions::default());
                    let run = ReplayRun {
                        label: n,
                        recording: &r.recording,
                        summary: Some(&r.summary),
                    };
                    asgism_plot::replay::run_value(&run, scene, budget)
                });
            }
        });
        wall = wall.min(t.elapsed().as_secs_f64() * 1e3);
    }
    println!(
        "{:20} {wall:7.1} ms (a thread per run, replay entries included)",
        "in parallel"
    );
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "load average {}",
        load.split_whitespace()
            .take(3)
            .collect::<Vec<_>>()
            .join(" ")
    );
}
