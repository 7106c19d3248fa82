//! CPU time (of the thread) of the plan at reset, split into its parts (clearance grid, slowness,
//! connectivity, fast marching, gradient; and the exact-order fast marching the untidy
//! queue replaced), for asg-ism-safe's and plan-track's
//! plans on the paper scene (footprint 0.2 m) and on the map scenes of
//! `scenarios/maps/`. The numbers of `bench/README.md` ("Plan at reset").
//!
//! `cargo run --release -p asgism-sim --example plan_speed [REPEATS]` (default 5; the
//! median of the repeats is printed, in ms). With `--safe` (after `REPEATS`):
//! asg-ism-safe's plan on the four scenes and the hard scenes, with and without the
//! narrow-passage price (`no-narrow`; `docs/safe-variant.md`, "Speed"). Not a test: the numbers depend on the
//! machine and its load.

use asgism_core::Obstacle;
use asgism_nav::grid::{clearance, GridSpec};
use asgism_nav::reach::Connectivity;
use asgism_nav::{field, Plan, PlanParams};
use asgism_sim::controllers::{asg_ism_safe, plan_track};
use asgism_sim::scenario::{self, Scenario};

/// The scene `name` with the controller `kind`.
fn scene(name: &str, kind: &str) -> Scenario {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let set = |k: &str, v: &str| (k.to_string(), v.to_string());
    let mut o = vec![set("controller.kind", kind)];
    if name == "paper" {
        o.push(set("simulation.footprint_radius", "0.2"));
        scenario::from_str(scenario::PAPER_TOML, "paper", &o).unwrap()
    } else {
        scenario::load(&root.join(format!("{name}.toml")), &o).unwrap()
    }
}

/// CPU seconds of the calling thread (the first field of Linux's
/// `/proc/thread-self/schedstat`, in ns): unlike wall time, it does not count the waits
/// for a core on a loaded machine.
fn cpu() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").unwrap_or_default();
    s.split_whitespace()
        .next()
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or(f64::NAN)
        * 1e-9
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `[clearance, slowness, connectivity, fast march, gradient, Plan::new, exact fast
/// march]` in ms.
fn parts(obs: &[Obstacle], sc: &Scenario, p: &PlanParams) -> [f64; 7] {
    let mut pts = vec![sc.scene.start, sc.scene.goal];
    pts.dedup();
    let spec = GridSpec::covering(obs, &pts, p.padding, p.resolution, p.max_nodes);
    let k = p.connect_radius;
    let cap = (k + 3.0 * p.clearance_decay).max(k + 4.0 * spec.h) + spec.h;
    let ms = |t: f64| (cpu() - t) * 1e3;
    let t = cpu();
    let clear = clearance(obs, &spec, cap);
    let a = ms(t);
    let t = cpu();
    let slow: Vec<f64> = clear.iter().map(|&c| p.slowness(c, spec.h)).collect();
    let b = ms(t);
    let t = cpu();
    let conn = Connectivity::with_exact_edges(spec, clear, k, obs);
    let c = ms(t);
    std::hint::black_box(conn.components());
    let t = cpu();
    let tt = field::fast_march(&spec, &slow, &sc.scene.goal);
    let d = ms(t);
    let t = cpu();
    let g = field::upwind_gradient(&spec, &tt);
    let e = ms(t);
    std::hint::black_box(g.len());
    let t = cpu();
    let plan = Plan::new(obs, &sc.scene.goal, &[sc.scene.start], p);
    let f = ms(t);
    std::hint::black_box(plan.spec().len());
    let t = cpu();
    let tx = field::fast_march_exact(&spec, &slow, &sc.scene.goal);
    let x = ms(t);
    std::hint::black_box(tx.len());
    [a, b, c, d, e, f, x]
}

fn main() {
    let reps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    println!(
        "{:<16} {:<12} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>11} {:>11}",
        "scene",
        "plan",
        "nodes",
        "clear",
        "slow",
        "connect",
        "march",
        "grad",
        "Plan::new",
        "exact march"
    );
    // With `--safe`: asg-ism-safe's plan only, on the four scenes and the hard scenes,
    // also without the narrow-passage price (the plan of main before it).
    let safe_only = std::env::args().any(|a| a == "--safe");
    let names: &[&str] = if safe_only {
        &[
            "paper",
            "narrow-passage",
            "cluttered",
            "dead-end",
            "hard/bigscene-gap0.9-no-path",
            "hard/channel-mouth-g0.8",
            "hard/cylinder-field",
            "hard/gap0.65-no-path",
            "hard/maze-c1.0-w0.2",
            "hard/spiral-c1.0",
            "hard/thinwall-2cm-60m",
        ]
    } else {
        &["paper", "maps/office", "maps/maze", "maps/warehouse"]
    };
    let kinds: &[&str] = if safe_only {
        &["asg-ism-safe", "no-narrow"]
    } else {
        &["asg-ism-safe", "plan-track"]
    };
    for &name in names {
        for &pname in kinds {
            let kind = if pname == "no-narrow" {
                "asg-ism-safe"
            } else {
                pname
            };
            let sc = scene(name, kind);
            let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
            let p = match pname {
                "no-narrow" => PlanParams {
                    narrow_cost: 0.0,
                    ..sc.controller
                        .get::<asg_ism_safe::Spec>()
                        .unwrap()
                        .plan_params(&sc)
                },
                "asg-ism-safe" => sc
                    .controller
                    .get::<asg_ism_safe::Spec>()
                    .unwrap()
                    .plan_params(&sc),
                _ => sc
                    .controller
                    .get::<plan_track::Spec>()
                    .unwrap()
                    .plan_params_for(&sc),
            };
            let runs: Vec<[f64; 7]> = (0..reps).map(|_| parts(&obs, &sc, &p)).collect();
            let m: Vec<f64> = (0..7)
                .map(|i| median(runs.iter().map(|r| r[i]).collect()))
                .collect();
            let plan = Plan::new(&obs, &sc.scene.goal, &[sc.scene.start], &p);
            println!(
                "{:<16} {:<12} {:>9} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>9.2} {:>11.2} {:>11.2}",
                name,
                pname,
                plan.spec().len(),
                m[0],
                m[1],
                m[2],
                m[3],
                m[4],
                m[5],
                m[6]
            );
        }
    }
}
