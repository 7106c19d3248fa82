//! Shard arithmetic of `asgism sweep`: which shard `K` of `N` a process runs.
//!
//! A shard `K` of `N` runs the samples `i` with `i mod N = K`. The shard comes, first
//! match wins, from
//!
//! 1. `--shard K/N` (what `deploy/slurm/sweep.sbatch` passes: `--shard
//!    $SLURM_ARRAY_TASK_ID/N`, so that a re-run of one array index is the same shard);
//! 2. a Slurm job array: `K = SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN`, `N =
//!    SLURM_ARRAY_TASK_COUNT` (or `--shards N`). This holds only for a contiguous array
//!    `MIN-MAX` of step 1 with more than one task, or a one-task array `0`; a stepped
//!    array (`--array=0-15:2`), a listed one (`--array=0,3,5`) or a single task other
//!    than 0 (`--array=2`, a re-run of one index, which Slurm reports as `MIN = 2`,
//!    `COUNT = 1`) does not number its tasks `0..N`, and is refused with a one-line
//!    error asking for `--shard K/N`;
//! 3. a Kubernetes Indexed Job: `K = JOB_COMPLETION_INDEX`, `N = --shards N`;
//! 4. otherwise the whole campaign, shard `0` of `1`.
//!
//! The Slurm variables are those `sbatch(1)` of Slurm 22.05 sets for an array task
//! (`SLURM_ARRAY_TASK_ID`, `_MIN`, `_MAX`, `_STEP`, `_COUNT`); `JOB_COMPLETION_INDEX`
//! is the index of a pod of a Kubernetes Job with `completionMode: Indexed`.

/// Reads a scheduler variable: `Some(value)` when it is set (and not blank).
pub type Env<'a> = &'a dyn Fn(&str) -> Option<String>;

/// Whether sample `i` belongs to shard `k` of `n`: `i mod n = k`.
pub fn in_shard(i: u64, k: u64, n: u64) -> bool {
    i % n == k
}

/// Parses `--shard K/N`: `K` and `N` whole numbers with `0 ≤ K < N`.
pub fn parse(s: &str) -> Result<(u64, u64), String> {
    let bad = || format!("--shard {s}: expected K/N with 0 ≤ K < N, e.g. --shard 0/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k = whole(k).ok_or_else(bad)?;
    let n = whole(n).ok_or_else(bad)?;
    if n == 0 {
        return Err(format!("--shard {s}: the shard count N must be ≥ 1"));
    }
    if k >= n {
        return Err(format!("--shard {s}: shard {k} is not in 0..{n}"));
    }
    Ok((k, n))
}

fn whole(v: &str) -> Option<u64> {
    let v = v.trim();
    if v.is_empty() || !v.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    v.parse().ok()
}

fn var(env: Env, name: &str) -> Result<Option<u64>, String> {
    match env(name) {
        None => Ok(None),
        Some(v) => whole(&v)
            .map(Some)
            .ok_or_else(|| format!("{name}={v}: expected a whole number ≥ 0")),
    }
}

/// The shard `(K, N)` from `--shard`, `--shards` and the scheduler's environment (see
/// the module documentation); `Err` holds a one-line message.
pub fn resolve(shard: Option<&str>, shards: Option<u64>, env: Env) -> Result<(u64, u64), String> {
    if shards == Some(0) {
        return Err("--shards 0: expected N ≥ 1".into());
    }
    if let Some(s) = shard {
        let (k, n) = parse(s)?;
        if let Some(m) = shards.filter(|m| *m != n) {
            return Err(format!(
                "--shard {s} and --shards {m}: the shard counts differ"
            ));
        }
        return Ok((k, n));
    }
    if let Some(id) = var(env, "SLURM_ARRAY_TASK_ID")? {
        return from_slurm(id, shards, env);
    }
    if let Some(k) = var(env, "JOB_COMPLETION_INDEX")? {
        let n = shards.ok_or_else(|| {
            format!("JOB_COMPLETION_INDEX={k} is set but --shards N is not (the Job's completions)")
        })?;
        if k >= n {
            return Err(format!(
                "JOB_COMPLETION_INDEX={k}: shard {k} is not in 0..{n} (--shards {n})"
            ));
        }
        return Ok((k, n));
    }
    if let Some(n) = shards {
        return Err(format!(
            "--shards {n} needs the shard index: --shard K/{n}, SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX"
        ));
    }
    Ok((0, 1))
}

/// The shard of a Slurm array task `id`: the array must number its tasks `MIN..=MAX`.
fn from_slurm(id: u64, shards: Option<u64>, env: Env) -> Result<(u64, u64), String> {
    let min = var(env, "SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
    let max = var(env, "SLURM_ARRAY_TASK_MAX")?;
    let step = var(env, "SLURM_ARRAY_TASK_STEP")?;
    let count = var(env, "SLURM_ARRAY_TASK_COUNT")?;
    let fix =
        format!("pass the shard explicitly, --shard {id}/N, as deploy/slurm/sweep.sbatch does");
    if let Some(step) = step.filter(|s| *s != 1) {
        return Err(format!(
            "SLURM_ARRAY_TASK_ID={id}: a stepped job array (SLURM_ARRAY_TASK_STEP={step}) does not number its shards 0..N; {fix}"
        ));
    }
    if id < min || max.is_some_and(|m| id > m) {
        return Err(format!(
            "SLURM_ARRAY_TASK_ID={id} is outside SLURM_ARRAY_TASK_MIN={min}..SLURM_ARRAY_TASK_MAX={}",
            max.map_or("?".into(), |m| m.to_string())
        ));
    }
    if let (Some(max), Some(count)) = (max, count) {
        if max - min + 1 != count {
            return Err(format!(
                "SLURM_ARRAY_TASK_ID={id}: a listed job array (SLURM_ARRAY_TASK_COUNT={count} tasks between SLURM_ARRAY_TASK_MIN={min} and SLURM_ARRAY_TASK_MAX={max}) does not number its shards 0..N; {fix}"
            ));
        }
    }
    if count == Some(1) && min > 0 {
        return Err(format!(
            "SLURM_ARRAY_TASK_ID={id}: a job array of the single task {id} (a re-run of one index?) does not say which shard of how many it is; {fix}"
        ));
    }
    let n = match (shards, count) {
        (Some(n), _) => n,
        (None, Some(c)) => c,
        (None, None) => {
            return Err(
                "SLURM_ARRAY_TASK_ID is set but neither SLURM_ARRAY_TASK_COUNT nor --shards N"
                    .into(),
            )
        }
    };
    let k = id - min;
    if n == 0 || k >= n {
        return Err(format!(
            "SLURM_ARRAY_TASK_ID={id} (task {k} of the array): shard {k} is not in 0..{n}"
        ));
    }
    Ok((k, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env_of<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| {
            vars.iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.to_string())
        }
    }

    /// The variables Slurm 22.05 sets for task `id` of `sbatch --array=SPEC`, as seen
    /// in the jobs' environments on the test cluster of deploy/slurm/test.sh.
    fn slurm(
        id: &str,
        min: &str,
        max: &str,
        step: &str,
        count: &str,
    ) -> Vec<(&'static str, String)> {
        vec![
            ("SLURM_ARRAY_TASK_ID", id.into()),
            ("SLURM_ARRAY_TASK_MIN", min.into()),
            ("SLURM_ARRAY_TASK_MAX", max.into()),
            ("SLURM_ARRAY_TASK_STEP", step.into()),
            ("SLURM_ARRAY_TASK_COUNT", count.into()),
        ]
    }

    fn resolve_in(
        vars: &[(&'static str, String)],
        shards: Option<u64>,
    ) -> Result<(u64, u64), String> {
        let env = |k: &str| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| v.clone());
        resolve(None, shards, &env)
    }

    #[test]
    fn explicit_shard() {
        let none = env_of(&[]);
        assert_eq!(resolve(None, None, &none), Ok((0, 1)));
        assert_eq!(resolve(Some("2/4"), None, &none), Ok((2, 4)));
        assert_eq!(resolve(Some("0/1"), Some(1), &none), Ok((0, 1)));
        for bad in ["4/4", "x", "1", "-1/4", "1/0", "1/+4", "/4", "1/", "1/4/5"] {
            let e = resolve(Some(bad), None, &none).unwrap_err();
            assert!(e.starts_with(&format!("--shard {bad}:")), "{bad}: {e}");
        }
        assert!(resolve(Some("1/4"), Some(3), &none).is_err());
        assert!(resolve(None, Some(3), &none).is_err());
        assert!(resolve(None, Some(0), &none).is_err());
    }

    #[test]
    fn explicit_shard_wins_over_any_environment() {
        let stepped = slurm("8", "0", "12", "4", "4");
        let env = |k: &str| {
            stepped
                .iter()
                .find(|(n, _)| *n == k)
                .map(|(_, v)| v.clone())
        };
        assert_eq!(resolve(Some("2/4"), None, &env), Ok((2, 4)));
        let k8s = env_of(&[("JOB_COMPLETION_INDEX", "3")]);
        assert_eq!(resolve(Some("1/2"), None, &k8s), Ok((1, 2)));
    }

    #[test]
    fn contiguous_slurm_arrays() {
        // --array=0-3
        assert_eq!(
            resolve_in(&slurm("2", "0", "3", "1", "4"), None),
            Ok((2, 4))
        );
        // --array=1-8: the tasks are numbered from MIN.
        assert_eq!(
            resolve_in(&slurm("5", "1", "8", "1", "8"), None),
            Ok((4, 8))
        );
        assert_eq!(
            resolve_in(&slurm("5", "1", "8", "1", "8"), Some(10)),
            Ok((4, 10))
        );
        // --array=0: one task, the whole campaign.
        assert_eq!(
            resolve_in(&slurm("0", "0", "0", "1", "1"), None),
            Ok((0, 1))
        );
        // Only ID, MIN and COUNT (another engine setting Slurm's names).
        let env = env_of(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_MIN", "1"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
        ]);
        assert_eq!(resolve(None, None, &env), Ok((4, 8)));
    }

    #[test]
    fn stepped_listed_and_single_index_arrays_are_refused() {
        for (what, vars) in [
            // --array=0-15:4 gives the tasks 0, 4, 8, 12.
            ("stepped", slurm("8", "0", "12", "4", "4")),
            // --array=0,3,5
            ("listed", slurm("3", "0", "5", "1", "3")),
            ("listed", slurm("5", "0", "5", "1", "3")),
            // --array=2 (a re-run of index 2 of a 4-task array)
            ("single task 2", slurm("2", "2", "2", "1", "1")),
        ] {
            for shards in [None, Some(4)] {
                let e = resolve_in(&vars, shards).unwrap_err();
                assert_eq!(e.lines().count(), 1, "{what}: {e}");
                assert!(e.contains("--shard "), "{what}: {e}");
                let id = &vars[0].1;
                assert!(
                    e.starts_with(&format!("SLURM_ARRAY_TASK_ID={id}:")),
                    "{what}: {e}"
                );
            }
        }
        let e = resolve_in(&slurm("8", "0", "12", "4", "4"), None).unwrap_err();
        assert!(
            e.contains("stepped") && e.contains("SLURM_ARRAY_TASK_STEP=4"),
            "{e}"
        );
        let e = resolve_in(&slurm("3", "0", "5", "1", "3"), None).unwrap_err();
        assert!(
            e.contains("listed") && e.contains("SLURM_ARRAY_TASK_COUNT=3"),
            "{e}"
        );
    }

    #[test]
    fn inconsistent_slurm_variables_are_refused() {
        assert!(resolve_in(&slurm("9", "0", "3", "1", "4"), None).is_err());
        assert!(resolve_in(&slurm("0", "1", "4", "1", "4"), None).is_err());
        assert!(resolve_in(&slurm("x", "0", "3", "1", "4"), None).is_err());
        assert!(resolve_in(&slurm("1", "0", "3", "one", "4"), None).is_err());
        // --shards smaller than the array.
        assert!(resolve_in(&slurm("3", "0", "3", "1", "4"), Some(2)).is_err());
        let env = env_of(&[("SLURM_ARRAY_TASK_ID", "1")]);
        assert!(resolve(None, None, &env).is_err());
    }

    #[test]
    fn kubernetes_indexed_job() {
        let k8s = env_of(&[("JOB_COMPLETION_INDEX", "3")]);
        assert_eq!(resolve(None, Some(4), &k8s), Ok((3, 4)));
        assert!(resolve(None, None, &k8s).is_err());
        assert!(resolve(None, Some(3), &k8s).is_err());
    }
}
