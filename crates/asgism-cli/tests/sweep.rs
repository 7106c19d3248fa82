//! `asgism sweep`: a campaign's results depend on the campaign alone — not on the number
//! of worker threads, on sharding, or on a kill and `--resume` — and `asgism run
//! --from-sweep` reruns one sample with the same metrics. Bad campaigns exit with
//! status 2, a one-line message naming file, field and value, and write nothing.
//!
//! Every comparison is of file bytes: `samples.csv` holds no wall-clock column.

mod common;

use common::Run;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

/// A small campaign that exercises every distribution and every sampled section.
fn campaign(samples: u64, duration: f64) -> String {
    format!(
        r#"
name = "small"
scenario = "builtin:paper"
set = ["simulation.duration={duration}"]
controllers = ["asg-ism/look-ahead", "asg-ism/full-state"]
samples = {samples}
seed = 11
bins = 4

[plant]
m_c = {{ rel = 0.3 }}
m_w = {{ rel = 0.3 }}
i_c = {{ uniform = [0.1, 0.16] }}
d = {{ abs = 0.01 }}

[disturbance]
scale = {{ uniform = [0.0, 2.0] }}
[disturbance.piecewise]
amplitude = {{ uniform = [0.0, 2.0] }}
period = {{ choice = [0.1, 0.25] }}
[disturbance.sinusoidal]
amplitude = {{ value = 0.3 }}
frequency = {{ uniform = [0.5, 3.0] }}

[noise]
position = {{ value = 0.002 }}
heading = {{ uniform = [0.0, 0.003] }}
wheel_rate = {{ uniform = [0.0, 0.05] }}

[simulation]
control_period = {{ choice = [0.001, 0.002, 0.005] }}
torque_limit = {{ choice = [0.0, 15.0] }}

[start]
x = {{ abs = 0.5 }}
heading = {{ abs = 0.2 }}

[obstacles]
count = {{ choice = [0, 2, 4] }}
radius = {{ uniform = [0.2, 0.8] }}
region = [[-10.0, -7.0], [-4.0, -3.0]]
"#
    )
}

fn asgism(cwd: &Path, args: &[&str], env: &[(&str, &str)]) -> Run {
    common::asgism(cwd, args, env)
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The files that must be identical between two sweeps of the same campaign.
const SAME: [&str; 6] = [
    "samples.csv",
    "summary.json",
    "summary.md",
    "sweep.json",
    "campaign.toml",
    "base-scenario.toml",
];

fn assert_same_sweep(a: &Path, b: &Path) {
    for f in SAME {
        assert!(
            read(&a.join(f)) == read(&b.join(f)),
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

struct Setup {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
}

fn setup(samples: u64, duration: f64) -> Setup {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    std::fs::write(dir.join("small.toml"), campaign(samples, duration)).unwrap();
    Setup { _tmp: tmp, dir }
}

fn sweep(s: &Setup, out: &str, extra: &[&str]) -> Run {
    let mut args = vec!["sweep", "small.toml", "--out", out, "--no-figures"];
    args.extend_from_slice(extra);
    asgism(&s.dir, &args, &[])
}

fn data_rows(p: &Path) -> usize {
    read(p).lines().count().saturating_sub(1)
}

#[test]
fn parallel_sweep_equals_serial_bit_for_bit() {
    let s = setup(16, 1.0);
    sweep(&s, "serial", &["--jobs", "1"]).ok();
    sweep(&s, "parallel", &["--jobs", "3"]).ok();
    assert_same_sweep(&s.dir.join("serial"), &s.dir.join("parallel"));
    let csv = read(&s.dir.join("serial/samples.csv"));
    assert_eq!(csv.lines().count(), 1 + 16 * 2);
    assert!(!csv.lines().next().unwrap().contains("mean_update_ns"));
    // Sorted by (index, controller in campaign order).
    let keys: Vec<(u64, String)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (c[0].parse().unwrap(), c[2].to_string())
        })
        .collect();
    for (k, (i, ctrl)) in keys.iter().enumerate() {
        assert_eq!(*i, k as u64 / 2);
        let want = if k % 2 == 0 {
            "asg-ism/look-ahead"
        } else {
            "asg-ism/full-state"
        };
        assert_eq!(ctrl, want);
    }
}

#[test]
fn merged_shards_equal_the_single_process_run() {
    let s = setup(14, 1.0);
    sweep(&s, "single", &[]).ok();
    sweep(&s, "shards/0", &["--shard", "0/3"]).ok();
    // Shard 1 from a Slurm job array (task ids 1..3), shard 2 from a Kubernetes
    // Indexed Job.
    asgism(
        &s.dir,
        &["sweep", "small.toml", "--out", "shards/1", "--no-figures"],
        &[
            ("SLURM_ARRAY_TASK_ID", "2"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "3"),
        ],
    )
    .ok();
    asgism(
        &s.dir,
        &[
            "sweep",
            "small.toml",
            "--out",
            "shards/2",
            "--shards",
            "3",
            "--no-figures",
        ],
        &[("JOB_COMPLETION_INDEX", "2")],
    )
    .ok();
    for (k, n) in [(0, 5), (1, 5), (2, 4)] {
        let p = s.dir.join(format!("shards/{k}/samples.csv"));
        assert_eq!(data_rows(&p), n * 2, "shard {k}");
        for l in read(&p).lines().skip(1) {
            let i: u64 = l.split(',').next().unwrap().parse().unwrap();
            assert_eq!(i % 3, k, "shard {k} ran sample {i}");
        }
    }
    let r = asgism(
        &s.dir,
        &[
            "sweep",
            "merge",
            "shards/2",
            "shards/0",
            "shards/1",
            "--out",
            "merged",
            "--no-figures",
        ],
        &[],
    );
    r.ok();
    assert_same_sweep(&s.dir.join("single"), &s.dir.join("merged"));

    // An incomplete set of shards is refused.
    let r = asgism(
        &s.dir,
        &["sweep", "merge", "shards/0", "shards/1", "--out", "m2"],
        &[],
    );
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert!(r.stderr.contains("missing shard(s) 2 of 3"), "{}", r.stderr);
    assert!(!s.dir.join("m2").exists());
}

/// A sweep cut short (rows of finished samples in completion order, the rows of one
/// sample only partly there, the last line half written) and resumed ends with the
/// same bytes as an uninterrupted one.
#[test]
fn sweep_resumed_from_a_partial_file_equals_an_uninterrupted_one() {
    let s = setup(12, 1.0);
    sweep(&s, "full", &[]).ok();
    sweep(&s, "cut", &[]).ok();
    let p = s.dir.join("cut/samples.csv");
    let text = read(&p);
    let mut lines: Vec<&str> = text.lines().collect();
    let header = lines.remove(0);
    // Samples 0..4 done (completion order scrambled), sample 5 with one row of two,
    // sample 6 half a line.
    let mut kept: Vec<&str> = lines[..11].to_vec();
    kept.reverse();
    kept.swap(0, 5);
    let half = &lines[12][..lines[12].len() / 2];
    let cut = format!("{header}\n{}\n{half}", kept.join("\n"));
    std::fs::write(&p, cut).unwrap();
    std::fs::remove_file(s.dir.join("cut/summary.json")).unwrap();

    let r = sweep(&s, "cut", &["--resume"]);
    r.ok();
    assert!(r.stderr.contains("7 of 12 samples to run"), "{}", r.stderr);
    assert!(r.stderr.contains("(5 already done)"), "{}", r.stderr);
    assert_same_sweep(&s.dir.join("full"), &s.dir.join("cut"));

    // Resuming a finished sweep runs nothing and changes nothing.
    let r = sweep(&s, "cut", &["--resume"]);
    r.ok();
    assert!(r.stderr.contains("0 of 12 samples to run"), "{}", r.stderr);
    assert_same_sweep(&s.dir.join("full"), &s.dir.join("cut"));
}

/// The process itself killed mid-way (SIGKILL, no chance to clean up), then resumed.
#[test]
fn sweep_killed_mid_way_and_resumed_equals_an_uninterrupted_one() {
    // 300 samples × 2 controllers on one worker: seconds of work, so a kill after the
    // sixth row lands mid-way on any machine (asserted below, not assumed).
    let s = setup(300, 3.0);
    sweep(&s, "full", &["--jobs", "2"]).ok();
    let mut cmd = common::command();
    cmd.args([
        "sweep",
        "small.toml",
        "--out",
        "killed",
        "--jobs",
        "1",
        "--no-figures",
    ])
    .current_dir(&s.dir)
    .stdout(Stdio::null())
    .stderr(Stdio::null());
    let mut child = cmd.spawn().unwrap();
    let p = s.dir.join("killed/samples.csv");
    let t0 = Instant::now();
    let mut killed_early = false;
    while t0.elapsed() < Duration::from_secs(60) {
        if std::fs::read_to_string(&p)
            .map(|t| t.lines().count() > 5)
            .unwrap_or(false)
        {
            killed_early = child.try_wait().unwrap().is_none();
            let _ = child.kill();
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.wait();
    let before = data_rows(&p);
    assert!(
        killed_early,
        "the sweep finished before it was killed ({before} rows)"
    );
    assert!(
        before < 600,
        "the sweep finished before it was killed ({before} rows)"
    );
    let r = sweep(&s, "killed", &["--resume", "--jobs", "2"]);
    r.ok();
    assert_same_sweep(&s.dir.join("full"), &s.dir.join("killed"));
}

#[test]
fn run_from_sweep_reproduces_a_samples_metrics() {
    let s = setup(6, 1.0);
    sweep(&s, "sw", &[]).ok();
    let rows: Vec<String> = read(&s.dir.join("sw/samples.csv"))
        .lines()
        .map(String::from)
        .collect();
    for (i, ctrl, row) in [(4, "asg-ism/full-state", 10), (5, "asg-ism/look-ahead", 11)] {
        let out = format!("rerun-{i}");
        let r = asgism(
            &s.dir,
            &[
                "run",
                "--from-sweep",
                "sw",
                "--sample",
                &i.to_string(),
                "--controller",
                ctrl,
                "--out",
                &out,
                "--no-figures",
            ],
            &[],
        );
        r.ok();
        let mine = read(&s.dir.join(&out).join("sample.csv"));
        let mut l = mine.lines();
        assert_eq!(l.next(), Some(rows[0].as_str()));
        assert_eq!(l.next(), Some(rows[row].as_str()), "sample {i} {ctrl}");
        // summary.json agrees with the row on the reported metrics.
        let json: serde_json::Value =
            serde_json::from_str(&read(&s.dir.join(&out).join("summary.json"))).unwrap();
        let header: Vec<&str> = rows[0].split(',').collect();
        let cells: Vec<&str> = rows[row].split(',').collect();
        for m in [
            "final_distance",
            "min_clearance",
            "max_abs_torque",
            "control_effort",
        ] {
            let k = header.iter().position(|h| *h == m).unwrap();
            let a: f64 = cells[k].parse().unwrap();
            let b = json[m].as_f64().unwrap();
            assert!((a - b).abs() <= 1e-12 * a.abs().max(1.0), "{m}: {a} vs {b}");
        }
        assert!(s.dir.join(&out).join("trajectory.csv").is_file());
        assert!(read(&s.dir.join(&out).join("scenario.toml")).contains("Sample"));
    }
    // The default controller is the campaign's first; an unknown one is refused.
    let r = asgism(
        &s.dir,
        &["run", "--from-sweep", "sw", "--sample", "2", "--no-figures"],
        &[],
    );
    r.ok();
    let mine = read(&s.dir.join("sw/sample-2-asg-ism-look-ahead/sample.csv"));
    assert_eq!(mine.lines().nth(1), Some(rows[5].as_str()));
    let r = asgism(&s.dir, &["run", "--from-sweep", "sw", "--sample", "9"], &[]);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    let r = asgism(
        &s.dir,
        &[
            "run",
            "--from-sweep",
            "sw",
            "--sample",
            "1",
            "--controller",
            "pid",
        ],
        &[],
    );
    assert_eq!(r.code, Some(2), "{}", r.stderr);
}

/// A campaign over a map scene (`scenarios/maps/office.toml`, whose `[map]` names
/// `office.yaml` relative to itself): `run --from-sweep` finds the map through the
/// base scenario's directory stored in `sweep.json`, not in the sweep directory where
/// `base-scenario.toml` lies (before, it failed with "cannot read"). The rerun's row is
/// the sweep's.
#[test]
fn run_from_sweep_of_a_map_campaign_finds_the_map() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    let office = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/maps/office.toml");
    std::fs::write(
        dir.join("map.toml"),
        format!(
            "name = \"map\"\nscenario = {:?}\ncontrollers = [\"asg-ism-safe\"]\nsamples = 1\nset = [\"simulation.duration=1\"]\n",
            office.display().to_string()
        ),
    )
    .unwrap();
    asgism(
        dir,
        &["sweep", "map.toml", "--out", "sw", "--no-figures"],
        &[],
    )
    .ok();
    let manifest = read(&dir.join("sw/sweep.json"));
    assert!(manifest.contains("\"base_dir\""), "{manifest}");
    let r = asgism(
        dir,
        &[
            "run",
            "--from-sweep",
            "sw",
            "--sample",
            "0",
            "--out",
            "rerun",
            "--no-figures",
        ],
        &[],
    );
    r.ok();
    let rows: Vec<String> = read(&dir.join("sw/samples.csv"))
        .lines()
        .map(String::from)
        .collect();
    let mine: Vec<String> = read(&dir.join("rerun/sample.csv"))
        .lines()
        .map(String::from)
        .collect();
    assert_eq!(mine, rows);
}

#[test]
fn bad_campaigns_exit_2_with_one_line_naming_file_field_and_value_and_write_nothing() {
    let s = setup(4, 1.0);
    let cases: [(&str, &[&str]); 12] = [
        ("samples = 0\n", &["bad.toml", "samples", "0"]),
        ("sampels = 4\n", &["bad.toml", "sampels"]),
        (
            "[plant]\nm_c = { rel = 1.5 }\n",
            &["bad.toml", "plant.m_c", "rel = 1.5"],
        ),
        (
            "[plant]\nm_w = { rel = 0.1, abs = 0.2 }\n",
            &["bad.toml", "plant.m_w", "rel = 0.1"],
        ),
        (
            "controllers = [\"asg-ism/sideways\"]\n",
            &["bad.toml", "controllers[0]", "sideways"],
        ),
        (
            "scenario = \"missing.toml\"\n",
            &["bad.toml", "scenario", "missing.toml"],
        ),
        (
            "[simulation]\ncontrol_period = { choice = [0.0015] }\n",
            &["bad.toml", "control_period", "0.0015"],
        ),
        (
            "[obstacles]\ncount = { value = 2 }\nradius = { uniform = [-1, 1] }\n",
            &["bad.toml", "obstacles.radius", "-1"],
        ),
        // The sampled unmodelled effects (issue 16).
        (
            "[plant.friction]\nwidth = { uniform = [-0.01, 0.02] }\n",
            &["bad.toml", "plant.friction.width", "-0.01", "> 0"],
        ),
        (
            "[plant.hysteresis]\ngamma = { uniform = [0, 20] }\n",
            &["bad.toml", "plant.hysteresis.gamma", "[0, 20]", "γ ≤ β"],
        ),
        (
            "[sensors.encoder]\ncounts = { value = 0 }\n",
            &["bad.toml", "sensors.encoder.counts", "0", "1..=1000000000"],
        ),
        (
            "[plant.actuator]\ntime_constant = { value = -0.001 }\n",
            &["bad.toml", "plant.actuator.time_constant", "-0.001", "≥ 0"],
        ),
    ];
    for (text, want) in cases {
        std::fs::write(s.dir.join("bad.toml"), text).unwrap();
        let r = asgism(&s.dir, &["sweep", "bad.toml", "--out", "never"], &[]);
        assert_eq!(r.code, Some(2), "{text}: {}", r.stderr);
        let msg = r.stderr.trim_end();
        assert_eq!(msg.lines().count(), 1, "{text}: {msg}");
        for w in want {
            assert!(msg.contains(w), "{text}: `{msg}` does not mention `{w}`");
        }
        assert!(!s.dir.join("never").exists(), "{text}: wrote output");
    }
    // Flags are checked before anything is written too.
    for args in [
        &["--shard", "3/3"][..],
        &["--jobs", "0"],
        &["--samples", "0"],
        &["--shards", "2"],
    ] {
        let mut a = vec!["sweep", "small.toml", "--out", "never"];
        a.extend_from_slice(args);
        let r = asgism(&s.dir, &a, &[]);
        assert_eq!(r.code, Some(2), "{args:?}: {}", r.stderr);
        assert_eq!(r.stderr.trim_end().lines().count(), 1, "{}", r.stderr);
        assert!(!s.dir.join("never").exists());
    }
}

#[test]
fn an_existing_sweep_is_continued_only_with_resume_and_only_for_the_same_campaign() {
    let s = setup(3, 0.5);
    sweep(&s, "sw", &[]).ok();
    let r = sweep(&s, "sw", &[]);
    assert_eq!(r.code, Some(2));
    assert!(r.stderr.contains("--resume"), "{}", r.stderr);
    std::fs::write(
        s.dir.join("small.toml"),
        campaign(3, 0.5).replace("seed = 11", "seed = 12"),
    )
    .unwrap();
    let r = sweep(&s, "sw", &["--resume"]);
    assert_eq!(r.code, Some(2));
    assert!(r.stderr.contains("campaign.toml differs"), "{}", r.stderr);
    std::fs::write(s.dir.join("small.toml"), campaign(3, 0.5)).unwrap();
    let r = sweep(&s, "sw", &["--resume", "--samples", "4"]);
    assert_eq!(r.code, Some(2));
    assert!(r.stderr.contains("3 samples"), "{}", r.stderr);
}

#[test]
fn sweep_writes_its_summary_and_figures() {
    let s = setup(6, 0.5);
    let r = asgism(&s.dir, &["sweep", "small.toml", "--out", "fig"], &[]);
    r.ok();
    let d = s.dir.join("fig");
    for f in [
        "success_vs_uncertainty.svg",
        "success_vs_uncertainty.png",
        "clearance_asg-ism-look-ahead.svg",
        "clearance_asg-ism-full-state.png",
    ] {
        assert!(d.join(f).is_file(), "{f}");
    }
    let md = read(&d.join("summary.md"));
    assert!(md.contains("| asg-ism/look-ahead | 6 |"), "{md}");
    assert!(md.contains("Samples that did not succeed"), "{md}");
    let json: serde_json::Value = serde_json::from_str(&read(&d.join("summary.json"))).unwrap();
    let c = &json["controllers"][0];
    assert_eq!(c["runs"], 6);
    let q = c["metrics"].as_array().unwrap();
    assert!(q
        .iter()
        .any(|m| m["metric"] == "min_clearance" && m["p50"].is_number()));
    assert_eq!(c["by_uncertainty"].as_array().unwrap().len(), 4);
}

/// README: `sweep merge` checks that the shards are of the same campaign. Shard 0/2 of
/// one campaign and shard 1/2 of the same campaign with another seed are refused (exit
/// 2, one line naming the odd shard), and nothing is written.
#[test]
fn merge_refuses_shards_of_a_different_campaign() {
    let s = setup(4, 0.5);
    sweep(&s, "a0", &["--shard", "0/2"]).ok();
    std::fs::write(
        s.dir.join("small.toml"),
        campaign(4, 0.5).replace("seed = 11", "seed = 12"),
    )
    .unwrap();
    sweep(&s, "b1", &["--shard", "1/2"]).ok();
    let r = asgism(
        &s.dir,
        &[
            "sweep",
            "merge",
            "a0",
            "b1",
            "--out",
            "merged",
            "--no-figures",
        ],
        &[],
    );
    assert_eq!(r.code, Some(2), "{}", r.describe());
    let msg = r.stderr.trim_end();
    assert_eq!(msg.lines().count(), 1, "{msg}");
    assert!(
        msg.contains("b1") && msg.contains("is not a shard of the same campaign"),
        "{msg}"
    );
    assert!(!s.dir.join("merged").exists());
    // The matching shard 1/2 of the first campaign merges.
    std::fs::write(s.dir.join("small.toml"), campaign(4, 0.5)).unwrap();
    sweep(&s, "a1", &["--shard", "1/2"]).ok();
    asgism(
        &s.dir,
        &[
            "sweep",
            "merge",
            "a0",
            "a1",
            "--out",
            "merged",
            "--no-figures",
        ],
        &[],
    )
    .ok();
    assert_eq!(data_rows(&s.dir.join("merged/samples.csv")), 8);
}
