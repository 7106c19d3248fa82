//! `replay.html` / `compare.html`: one self-contained file (no reference to anything
//! outside it), whose embedded data reads back to the recording (to the rounding a
//! screen needs), and whose size stays bounded for a 60 s run.

use asgism_plot::replay::{
    collision_entries, replay_html, write_replay, ReplayRun, VehicleShape, MAX_FRAMES,
};
use asgism_sim::controllers;
use asgism_sim::scenario;
use asgism_sim::{run, RunOptions, RunResult};
use serde_json::Value;

fn paper_run(controller: &str) -> (asgism_sim::Scenario, RunResult) {
    let sc = scenario::paper().with_controller(controller).unwrap();
    let r = run(&sc, RunOptions::default());
    (sc, r)
}

/// The JSON between the data element's tags, parsed.
fn embedded_data(html: &str) -> Value {
    let open = "<script id=\"asg-replay-data\" type=\"application/json\">";
    let start = html.find(open).expect("data element") + open.len();
    let len = html[start..]
        .find("</script>")
        .expect("end of data element");
    serde_json::from_str(&html[start..start + len]).expect("the data is JSON")
}

fn shape(sc: &asgism_sim::Scenario) -> VehicleShape {
    sc.plant.into()
}

/// Nothing in the page loads from elsewhere: no URL scheme, no `src=`/`href=`
/// attribute, no `import`, no `fetch`; the one data element and the script are inline.
#[test]
fn the_page_is_self_contained() {
    let (sc, r) = paper_run("asg-ism/look-ahead");
    let runs = [ReplayRun {
        label: "asg-ism/look-ahead",
        recording: &r.recording,
        summary: Some(&r.summary),
    }];
    let html = replay_html(&runs, &sc.scene, shape(&sc), "a <title> & \"quotes\"");
    // `URL.createObjectURL(blob)` (the PNG and WebM export) names data made in the page,
    // not a place to load from; any other `url(` still fails.
    let lower = html
        .to_ascii_lowercase()
        .replace("url.createobjecturl(", "")
        .replace("url.revokeobjecturl(", "");
    for bad in [
        "http:", "https:", "src=", "href=", "@import", "url(", "fetch(", "import(", "<link",
        "<iframe", "<img",
    ] {
        assert!(!lower.contains(bad), "the page contains {bad:?}");
    }
    assert!(!html.contains("<!--TITLE-->") && !html.contains("<!--DATA-->"));
    assert!(!html.contains("<!--SCRIPT-->") && !html.contains("<!--CSS-->"));
    assert!(html.contains("a &lt;title&gt; &amp; &quot;quotes&quot;"));
    assert!(html.contains("AsgReplay"));
    // Exactly three script elements: the data, the viewer, the start-up.
    assert_eq!(lower.matches("<script").count(), 3);
    assert_eq!(lower.matches("</script>").count(), 3);
    // The title reaches the data as a string, `<` escaped so it cannot end the element.
    assert_eq!(embedded_data(&html)["title"], "a <title> & \"quotes\"");
}

/// The frames read back to the recorded samples: first and last kept, every kept
/// position within 0.1 mm, times within 10⁻⁴ s, torques within 4 significant digits,
/// and each frame's torque band contains the torques of the samples it stands for.
#[test]
fn the_data_round_trips() {
    let (sc, r) = paper_run("asg-ism/look-ahead");
    let runs = [ReplayRun {
        label: "la",
        recording: &r.recording,
        summary: Some(&r.summary),
    }];
    let html = replay_html(&runs, &sc.scene, shape(&sc), "t");
    let d = embedded_data(&html);
    assert_eq!(d["format"], "asgism-replay/1");
    assert_eq!(d["scene"]["goal"][0].as_f64(), Some(sc.scene.goal.x));
    assert_eq!(
        d["scene"]["goal_tolerance"].as_f64(),
        Some(sc.scene.goal_tolerance)
    );
    assert_eq!(
        d["scene"]["obstacles"].as_array().unwrap().len(),
        sc.scene.penalties.len()
    );
    let run = &d["runs"][0];
    assert_eq!(run["label"], "la");
    assert_eq!(
        run["samples"].as_u64(),
        Some(r.recording.samples.len() as u64)
    );
    assert_eq!(run["summary"]["status"], r.summary.status.as_str());
    assert_eq!(
        run["summary"]["collisions"].as_u64(),
        Some(r.summary.collisions)
    );
    let f = &run["frames"];
    let col = |k: &str| -> Vec<f64> {
        f[k].as_array()
            .unwrap_or_else(|| panic!("column {k}"))
            .iter()
            .map(|v| v.as_f64().unwrap_or(f64::NAN))
            .collect()
    };
    let (t, x, y, tau_r) = (col("t"), col("x"), col("y"), col("tau_r"));
    let (lo, hi) = (col("tau_r_lo"), col("tau_r_hi"));
    let samples = &r.recording.samples;
    assert!(
        samples.len() > MAX_FRAMES,
        "the run is long enough to decimate"
    );
    assert!(
        t.len() <= MAX_FRAMES && t.len() > MAX_FRAMES / 2,
        "{}",
        t.len()
    );
    assert_eq!(t[0], 0.0);
    assert!((t[t.len() - 1] - samples.last().unwrap().t).abs() < 1e-4);
    // Map each frame back to its sample by time (the recording is uniform in time).
    let mut j = 0;
    for i in 0..t.len() {
        while (samples[j].t - t[i]).abs() > 0.6e-4 {
            j += 1;
        }
        let s = &samples[j];
        assert!((s.q[0] - x[i]).abs() <= 0.51e-4, "x at {}", s.t);
        assert!((s.q[1] - y[i]).abs() <= 0.51e-4, "y at {}", s.t);
        let tol = 1e-3 * s.tau[0].abs() + 1e-12;
        assert!((s.tau[0] - tau_r[i]).abs() <= tol, "tau_r at {}", s.t);
        // The band covers this sample and those up to the next frame.
        let next = if i + 1 < t.len() {
            samples
                .iter()
                .position(|q| (q.t - t[i + 1]).abs() < 0.6e-4)
                .unwrap()
        } else {
            samples.len()
        };
        for q in &samples[j..next.max(j + 1)] {
            let tol = 1e-3 * q.tau[0].abs() + 1e-12;
            assert!(
                lo[i] - tol <= q.tau[0] && q.tau[0] <= hi[i] + tol,
                "band at {}",
                q.t
            );
        }
    }
}

/// Collision entries in the data are those of the recorded samples, with their place
/// and time: the look-ahead run on the paper scene does enter obstacles.
#[test]
fn collisions_are_marked_where_and_when() {
    let (sc, r) = paper_run("asg-ism/look-ahead");
    let entries = collision_entries(&r.recording, &sc.scene);
    assert!(
        !entries.is_empty(),
        "the look-ahead paper run enters an obstacle"
    );
    // Each entry of this run lasts longer than the record period, so the recorded
    // samples see every entry the metrics counted at every integration step.
    assert_eq!(entries.len() as u64, r.summary.collisions);
    let runs = [ReplayRun {
        label: "la",
        recording: &r.recording,
        summary: None,
    }];
    let d = embedded_data(&replay_html(&runs, &sc.scene, shape(&sc), "t"));
    let marks = d["runs"][0]["collisions"].as_array().unwrap();
    assert_eq!(marks.len(), entries.len());
    for (m, &(i, k)) in marks.iter().zip(&entries) {
        let s = &r.recording.samples[i];
        assert!((m["t"].as_f64().unwrap() - s.t).abs() < 1e-4);
        assert!((m["x"].as_f64().unwrap() - s.q[0]).abs() < 1e-4);
        assert_eq!(m["obstacle"].as_u64(), Some(k as u64));
    }
    let inside = d["runs"][0]["frames"]["inside"].as_array().unwrap();
    assert!(inside.iter().any(|v| v == 1));
}

/// A 60 s paper run stays under 1 MB, and so does the comparison of every controller.
#[test]
fn sixty_seconds_stay_under_a_megabyte() {
    let (sc, r) = paper_run("asg-ism/full-state");
    assert!(sc.sim.duration >= 60.0);
    let one = [ReplayRun {
        label: "full-state",
        recording: &r.recording,
        summary: Some(&r.summary),
    }];
    let single = replay_html(&one, &sc.scene, shape(&sc), "paper").len();
    let all: Vec<(String, RunResult)> = controllers::compare_default()
        .iter()
        .map(|n| (n.to_string(), paper_run(n).1))
        .collect();
    let runs: Vec<ReplayRun<'_>> = all
        .iter()
        .map(|(n, r)| ReplayRun {
            label: n,
            recording: &r.recording,
            summary: Some(&r.summary),
        })
        .collect();
    let compare = replay_html(&runs, &sc.scene, shape(&sc), "paper").len();
    println!("replay.html {single} bytes, compare.html {compare} bytes");
    assert!(single < 1_000_000, "{single} bytes");
    assert!(compare < 1_000_000, "{compare} bytes");
}

/// The file is written through a temporary name in the same directory: afterwards
/// only `replay.html` is there.
#[test]
fn written_atomically() {
    let (sc, r) = paper_run("asg-ism/look-ahead");
    let dir = std::env::temp_dir().join(format!("asgism-replay-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let runs = [ReplayRun {
        label: "la",
        recording: &r.recording,
        summary: None,
    }];
    let p = write_replay(&runs, &sc.scene, shape(&sc), "t", &dir, "replay.html").unwrap();
    assert_eq!(p, dir.join("replay.html"));
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["replay.html".to_string()]);
    assert!(write_replay(&runs, &sc.scene, shape(&sc), "t", &dir, "../x.html").is_err());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The entries and the `inside` flags of the data, which skip exact distances where a
/// Lipschitz bound decides, are those of evaluating every recorded sample against every
/// obstacle exactly, for runs that enter obstacles, graze them and stay clear, and with
/// footprints from 0 to 1 m.
#[test]
fn overlaps_are_those_of_every_exact_distance() {
    for controller in ["asg-ism/look-ahead", "smc", "cbf", "asg-ism-safe"] {
        let (mut sc, r) = paper_run(controller);
        for radius in [0.0, 0.2, 0.35, 1.0] {
            sc.scene.footprint_radius = radius;
            let rec = &r.recording;
            let mut want = Vec::new();
            let mut was = vec![false; sc.scene.penalties.len()];
            let mut any = Vec::new();
            for (i, s) in rec.samples.iter().enumerate() {
                let p = nalgebra::Vector2::new(s.q[0], s.q[1]);
                let mut a = false;
                for (k, pen) in sc.scene.penalties.iter().enumerate() {
                    let now = pen.obstacle.signed_distance(&p) < radius;
                    if now && !was[k] {
                        want.push((i, k));
                    }
                    was[k] = now;
                    a |= now;
                }
                any.push(a);
            }
            assert_eq!(
                collision_entries(rec, &sc.scene),
                want,
                "{controller} {radius}"
            );
            // Undecimated data: one `inside` flag per sample.
            let runs = [ReplayRun {
                label: controller,
                recording: rec,
                summary: None,
            }];
            let d = embedded_data(&replay_html(&runs, &sc.scene, shape(&sc), "t"));
            let inside: Vec<bool> = d["runs"][0]["frames"]["inside"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_u64() == Some(1))
                .collect();
            // A frame is inside if a sample of its bucket (from its sample up to the
            // next frame's) is; frames are found by their time.
            let times = d["runs"][0]["frames"]["t"].as_array().unwrap();
            let start: Vec<usize> = times
                .iter()
                .map(|t| {
                    let t = t.as_f64().unwrap();
                    rec.samples
                        .iter()
                        .position(|s| (s.t - t).abs() < 5e-5)
                        .unwrap()
                })
                .collect();
            let buckets: Vec<bool> = (0..start.len())
                .map(|j| {
                    let end = start.get(j + 1).copied().unwrap_or(any.len());
                    any[start[j]..end.max(start[j] + 1)].iter().any(|&f| f)
                })
                .collect();
            assert_eq!(inside, buckets, "{controller} {radius}");
            assert!(
                radius < 1.0 || inside.iter().any(|&f| f),
                "{controller}: a 1 m footprint overlaps somewhere"
            );
        }
    }
}
