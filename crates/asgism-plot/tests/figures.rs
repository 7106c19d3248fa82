//! End-to-end tests: every figure is written as a valid SVG and PNG.

use std::path::{Path, PathBuf};
use std::time::Instant;

use asgism_core::obstacle::Polygon;
use asgism_core::{Obstacle, Penalty};
use asgism_plot::{
    histogram, line_chart, overlay_paths, overlay_torques, paper_figures, PAPER_FIGURE_STEMS,
};
use asgism_sim::{Recording, Sample, Scene};
use nalgebra::{Matrix2, Vector2};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1a, b'\n'];

/// A fresh, empty directory under the system temporary directory.
fn temp_dir(name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let dir =
        std::env::temp_dir().join(format!("asgism-plot-{name}-{}-{nanos}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn scene() -> Scene {
    let triangle = Polygon::from_half_planes(
        &[
            (Vector2::new(-1.0, -1.0), -5.0),
            (Vector2::new(1.0, 0.0), 4.0),
            (Vector2::new(0.0, 1.0), 9.0),
        ],
        0.0,
    )
    .unwrap();
    let obstacles = [
        Obstacle::Ellipse {
            center: Vector2::new(-4.0, 0.0),
            a: Matrix2::new(0.3, 0.2, 0.2, 0.9),
            chi: 0.05,
        },
        Obstacle::Circle {
            center: Vector2::new(6.0, 4.0),
            radius: 1.5,
            chi: 0.1,
        },
        Obstacle::Polygon(triangle),
    ];
    Scene {
        name: "synthetic".into(),
        start: Vector2::new(-8.0, -5.0),
        start_heading: 0.3,
        goal: Vector2::new(8.0, 13.0),
        goal_tolerance: 0.5,
        penalties: obstacles
            .into_iter()
            .map(|obstacle| Penalty {
                obstacle,
                mu: 1.0,
                eps: 0.1,
            })
            .collect(),
        footprint_radius: 0.2,
    }
}

/// A smooth synthetic run from the start to the goal with chattering torques, a
/// decaying Lyapunov function that reaches exactly zero, and a few non-finite values.
fn recording(n: usize, n_sliding: usize) -> Recording {
    let samples = (0..n)
        .map(|k| {
            let u = k as f64 / (n.max(2) - 1) as f64;
            let t = 30.0 * u;
            let x = -8.0 + 16.0 * u + 3.0 * (std::f64::consts::PI * u).sin();
            let y = -5.0 + 18.0 * u * u;
            let theta = (36.0 * u).atan2(16.0);
            let decay = (-t / 2.0).exp();
            let mut s = [0.0; 5];
            for (i, v) in s.iter_mut().enumerate() {
                *v = decay * ((i + 1) as f64 * t).cos();
            }
            let lyapunov = if t > 25.0 {
                0.0
            } else {
                0.5 * s.iter().map(|v| v * v).sum::<f64>()
            };
            let chatter = if k % 2 == 0 { 1.0 } else { -1.0 };
            let mut sample = Sample {
                t,
                q: [x, y, theta, 0.0, 0.0],
                dphi: [1.0, 1.0],
                tau: [2.0 * decay + 0.3 * chatter, -1.5 * decay - 0.3 * chatter],
                cost: 20.0 * decay + 0.1,
                lyapunov,
                s,
                output_point: [x + 0.3 * theta.cos(), y + 0.3 * theta.sin()],
            };
            if k == n / 3 {
                sample.cost = f64::NAN;
                sample.tau[0] = f64::INFINITY;
                sample.q[0] = f64::NAN;
            }
            if k == n / 2 {
                sample.tau[1] = 40.0; // a spike that must survive downsampling
            }
            sample
        })
        .collect();
    Recording { n_sliding, samples }
}

fn check_files(paths: &[PathBuf], dir: &Path, stems: &[&str]) {
    assert_eq!(paths.len(), 2 * stems.len(), "{paths:?}");
    for stem in stems {
        for ext in ["svg", "png"] {
            let p = dir.join(format!("{stem}.{ext}"));
            assert!(paths.contains(&p), "{p:?} not returned");
            let bytes = std::fs::read(&p).unwrap_or_else(|e| panic!("{p:?}: {e}"));
            assert!(!bytes.is_empty(), "{p:?} is empty");
            if ext == "png" {
                assert_eq!(bytes[..8], PNG_SIGNATURE, "{p:?} is not a PNG");
            } else {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("<svg"), "{p:?} is not an SVG");
                assert!(text.contains("</svg>"), "{p:?} is truncated");
            }
        }
    }
    // No temporary files are left behind.
    for entry in std::fs::read_dir(dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(!name.starts_with('.'), "leftover temporary file {name}");
    }
}

/// Removes `dir`, unless `ASGISM_PLOT_KEEP` is set (to look at the figures).
fn cleanup(dir: &Path) {
    if std::env::var_os("ASGISM_PLOT_KEEP").is_some() {
        eprintln!("figures kept in {}", dir.display());
    } else {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

fn svg(dir: &Path, stem: &str) -> String {
    std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap()
}

#[test]
fn paper_figures_writes_ten_valid_files() {
    let dir = temp_dir("paper");
    let rec = recording(60_000, 2);
    let t0 = Instant::now();
    let paths = paper_figures(&rec, &scene(), "synthetic", &dir).unwrap();
    eprintln!("paper_figures on 60 000 samples: {:?}", t0.elapsed());
    check_files(&paths, &dir, &PAPER_FIGURE_STEMS);

    let fig2 = svg(&dir, "fig2_trajectory");
    for text in [
        "x (m)",
        "y (m)",
        "axle midpoint path",
        "output point path",
        "goal",
        "start",
        "obstacle",
    ] {
        assert!(fig2.contains(text), "fig2 lacks {text:?}");
    }
    let fig3 = svg(&dir, "fig3_control");
    assert!(fig3.contains("torque (N m)") && fig3.contains("τ_R") && fig3.contains("τ_L"));
    let fig5 = svg(&dir, "fig5_sliding");
    assert!(fig5.contains("s_1") && fig5.contains("s_2") && !fig5.contains("s_3"));
    // Fig. 4 spans many decades: log axis with exponent tick labels.
    assert!(
        svg(&dir, "fig4_lyapunov").contains("e-"),
        "fig4 should use a log axis"
    );
    // The SVG is thinned: far fewer path vertices than samples.
    assert!(fig3.len() < 2_000_000, "fig3 SVG is {} bytes", fig3.len());
    cleanup(&dir);
}

#[test]
fn paper_figures_overwrites_existing_files() {
    let dir = temp_dir("overwrite");
    let rec = recording(500, 5);
    paper_figures(&rec, &scene(), "", &dir).unwrap();
    let paths = paper_figures(&rec, &scene(), "again", &dir).unwrap();
    check_files(&paths, &dir, &PAPER_FIGURE_STEMS);
    assert!(svg(&dir, "fig2_trajectory").contains("again"));
    assert!(svg(&dir, "fig5_sliding").contains("s_5"));
    cleanup(&dir);
}

#[test]
fn empty_recording_does_not_panic() {
    let dir = temp_dir("empty");
    let paths = paper_figures(&Recording::default(), &scene(), "empty", &dir).unwrap();
    check_files(&paths, &dir, &PAPER_FIGURE_STEMS);
    assert!(svg(&dir, "fig5_sliding").contains("no sliding variable"));
    assert!(svg(&dir, "fig3_control").contains("no data"));

    // One sample, all values non-finite, and a degenerate scene.
    let mut rec = recording(1, 2);
    rec.samples[0].q[0] = f64::NAN;
    rec.samples[0].tau = [f64::NAN, f64::NEG_INFINITY];
    rec.samples[0].cost = f64::INFINITY;
    rec.samples[0].lyapunov = f64::NAN;
    rec.samples[0].s = [f64::NAN; 5];
    let mut bad = scene();
    bad.goal_tolerance = f64::NAN;
    bad.start_heading = f64::NAN;
    bad.penalties.push(Penalty {
        obstacle: Obstacle::Ellipse {
            center: Vector2::new(0.0, 0.0),
            a: Matrix2::new(-1.0, 0.0, 0.0, 1.0),
            chi: 0.0,
        },
        mu: 1.0,
        eps: 0.1,
    });
    let sub = dir.join("degenerate");
    let paths = paper_figures(&rec, &bad, "degenerate", &sub).unwrap();
    check_files(&paths, &sub, &PAPER_FIGURE_STEMS);

    // n_sliding larger than the sample's storage is clamped.
    let mut rec = recording(10, 2);
    rec.n_sliding = 9;
    let sub = dir.join("clamped");
    let paths = paper_figures(&rec, &scene(), "clamped", &sub).unwrap();
    check_files(&paths, &sub, &PAPER_FIGURE_STEMS);
    assert!(svg(&sub, "fig5_sliding").contains("s_5"));
    cleanup(&dir);
}

#[test]
fn overlays_and_generic_charts() {
    let dir = temp_dir("overlay");
    let a = recording(3_000, 2);
    let mut b = recording(2_000, 2);
    for s in &mut b.samples {
        s.q[0] += 1.0;
        s.tau[0] *= 0.5;
    }
    let runs = [("run A", &a), ("run B", &b)];
    let p = overlay_paths(&runs, &scene(), "two runs", &dir, "paths").unwrap();
    check_files(&p, &dir, &["paths"]);
    assert!(svg(&dir, "paths").contains("run B"));
    let p = overlay_torques(&runs, "two runs: torques", &dir, "torques").unwrap();
    assert!(svg(&dir, "torques").contains("run A"));
    assert_eq!(p.len(), 2);
    overlay_paths(&[], &scene(), "no runs", &dir, "paths_none").unwrap();
    overlay_torques(&[], "no runs", &dir, "torques_none").unwrap();

    let ratio: Vec<(f64, f64)> = (0..10_000)
        .map(|i| (i as f64 * 1e-3, 1.0 + (i as f64 * 1e-2).sin()))
        .collect();
    let other: Vec<(f64, f64)> = (0..100)
        .map(|i| (i as f64 * 0.1, if i == 5 { f64::NAN } else { 0.5 }))
        .collect();
    let p = line_chart(
        &[("ratio", ratio.clone()), ("other", other)],
        "ratio vs time",
        "t (s)",
        "ratio (–)",
        false,
        &dir,
        "ratio",
    )
    .unwrap();
    assert_eq!(p.len(), 2);
    line_chart(
        &[("ratio", ratio)],
        "log ratio",
        "t (s)",
        "ratio (–)",
        true,
        &dir,
        "ratio_log",
    )
    .unwrap();
    line_chart(
        &[("neg", vec![(0.0, -1.0), (1.0, -2.0)])],
        "log of negatives",
        "x",
        "y",
        true,
        &dir,
        "neg_log",
    )
    .unwrap();
    line_chart(&[], "nothing", "x (m)", "y (m)", false, &dir, "nothing").unwrap();
    line_chart(
        &[("a", vec![(1.0, 1.0)])],
        "",
        "",
        "",
        true,
        &dir,
        "untitled",
    )
    .unwrap();

    let values: Vec<f64> = (0..5_000)
        .map(|i| ((i as f64) * 0.37).sin() * 3.0)
        .chain([f64::NAN])
        .collect();
    histogram(&values, 40, "distribution", "value (m)", &dir, "hist").unwrap();
    assert!(svg(&dir, "hist").contains("count"));
    histogram(&[], 10, "empty", "value (m)", &dir, "hist_empty").unwrap();
    histogram(&[2.0, 2.0], 0, "constant", "value (m)", &dir, "hist_const").unwrap();
    check_files(
        &[],
        &dir,
        &[], // only checks for leftover temporary files
    );
    cleanup(&dir);
}

#[test]
fn invalid_stem_is_an_error() {
    let dir = temp_dir("stem");
    assert!(line_chart(&[], "t", "x", "y", false, &dir, "../escape").is_err());
    assert!(histogram(&[1.0], 3, "t", "x", &dir, "").is_err());
    cleanup(&dir);
}
