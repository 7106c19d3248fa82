//! `asgism sweep` in a Slurm job array: without `--shard K/N`, a stepped (`0-15:4`),
//! listed (`0,3,5`) or single-index (`--array=2`) array is refused with a one-line
//! error naming the variable and the fix, exit status 2, and nothing is written; with
//! `--shard K/N` (what deploy/slurm/sweep.sbatch passes) the same environment runs
//! shard K of N. The environments are the ones Slurm 22.05 sets (seen on the test
//! cluster of deploy/slurm/test.sh).

use std::path::Path;
use std::process::Command;

/// Every variable the shard fallback reads; cleared for every child.
const VARS: [&str; 6] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_MIN",
    "SLURM_ARRAY_TASK_MAX",
    "SLURM_ARRAY_TASK_STEP",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
];

const CAMPAIGN: &str = r#"
name = "tiny"
scenario = "builtin:paper"
set = ["simulation.duration=0.2"]
controllers = ["asg-ism/look-ahead"]
samples = 8
seed = 3

[plant]
m_c = { rel = 0.3 }
"#;

/// The array task `id` of `sbatch --array=...` (MIN, MAX, STEP, COUNT as Slurm sets them).
fn task(id: u64, min: u64, max: u64, step: u64, count: u64) -> Vec<(&'static str, String)> {
    vec![
        ("SLURM_ARRAY_TASK_ID", id.to_string()),
        ("SLURM_ARRAY_TASK_MIN", min.to_string()),
        ("SLURM_ARRAY_TASK_MAX", max.to_string()),
        ("SLURM_ARRAY_TASK_STEP", step.to_string()),
        ("SLURM_ARRAY_TASK_COUNT", count.to_string()),
    ]
}

fn sweep(dir: &Path, out: &str, extra: &[&str], env: &[(&str, String)]) -> (Option<i32>, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_asgism"));
    cmd.args(["sweep", "tiny.toml", "--no-figures", "--out", out])
        .args(extra)
        .current_dir(dir);
    for v in VARS {
        cmd.env_remove(v);
    }
    for (k, v) in env {
        cmd.env(k, v);
    }
    let o = cmd.output().expect("cannot start asgism");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// The sample indices of a sweep's samples.csv.
fn indices(p: &Path) -> Vec<u64> {
    std::fs::read_to_string(p)
        .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect()
}

#[test]
fn stepped_listed_and_single_index_arrays_need_an_explicit_shard() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    std::fs::write(dir.join("tiny.toml"), CAMPAIGN).unwrap();
    for (what, env, word) in [
        ("--array=0-15:4", task(4, 0, 12, 4, 4), "stepped"),
        ("--array=0,3,5", task(3, 0, 5, 1, 3), "listed"),
        ("--array=2", task(2, 2, 2, 1, 1), "single task"),
    ] {
        for shards in [&[][..], &["--shards", "4"]] {
            let (code, err) = sweep(dir, "never", shards, &env);
            assert_eq!(code, Some(2), "{what} {shards:?}: {err}");
            let msg = err.trim_end();
            assert_eq!(msg.lines().count(), 1, "{what}: {msg}");
            let id = &env[0].1;
            for w in [&format!("SLURM_ARRAY_TASK_ID={id}"), word, "--shard "] {
                assert!(msg.contains(w), "{what}: `{msg}` does not say `{w}`");
            }
            assert!(!dir.join("never").exists(), "{what}: wrote output");
        }
        // The same task with the explicit shard of the job script runs that shard.
        let k = env[0].1.clone();
        let shard = format!("{k}/5");
        let out = format!("shard-{k}");
        let (code, err) = sweep(dir, &out, &["--shard", &shard], &env);
        assert_eq!(code, Some(0), "{what} --shard {shard}: {err}");
        let k: u64 = k.parse().unwrap();
        let want: Vec<u64> = (0..8).filter(|i| i % 5 == k).collect();
        assert_eq!(indices(&dir.join(&out).join("samples.csv")), want, "{what}");
        std::fs::remove_dir_all(dir.join(&out)).unwrap();
    }
    // A contiguous array still gives its shard from the environment alone.
    let (code, err) = sweep(dir, "c", &[], &task(5, 4, 7, 1, 4));
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(indices(&dir.join("c/samples.csv")), vec![1, 5]);
}
