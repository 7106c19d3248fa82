//! Checks of an output directory, made before anything is simulated or written
//! (issue 15, items 5, 6, 11):
//!
//! * **usable**: `--out` is a directory or can be created (not below a regular file,
//!   not a dangling symbolic link), is writable (a probe file is created and removed),
//!   and no output name in it is taken by something other than a regular file (a
//!   directory named `summary.json`): otherwise a one-line error, exit status 2, before
//!   the simulation, and the previous results stay as they were;
//! * **never an input**: a run does not write its `scenario.toml` (the effective
//!   scenario, comments lost) over the scenario file it reads: `asgism run
//!   d/scenario.toml --out d` is refused;
//! * **one kind of result**: a directory holding a sweep (`sweep.json`) takes no run,
//!   one holding a run (`trajectory.csv`) takes no sweep, and a sweep of another
//!   campaign is not replaced by a merge, unless `--force`.

use crate::UserError;
use std::path::{Path, PathBuf};

/// What an output directory holds already.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Holds {
    /// Nothing asgism wrote (missing, empty, or other files only).
    Nothing,
    /// The result of `asgism run` (or `run --from-sweep`): `trajectory.csv`.
    Run,
    /// A sweep or merged sweep: `sweep.json`, with the campaign text it stores.
    Sweep(Option<String>),
    /// The result of `asgism compare`: `comparison.csv`.
    Compare,
    /// The result of `asgism report`: `reproduction.md`.
    Report,
}

impl Holds {
    /// How a message names it.
    pub fn describe(&self) -> &'static str {
        match self {
            Holds::Nothing => "nothing",
            Holds::Run => "the result of a run (trajectory.csv)",
            Holds::Sweep(_) => "a sweep (sweep.json)",
            Holds::Compare => "a comparison (comparison.csv)",
            Holds::Report => "a report (reproduction.md)",
        }
    }
}

/// What `dir` holds.
pub fn holds(dir: &Path) -> Holds {
    let is = |n: &str| dir.join(n).is_file();
    if is("sweep.json") {
        Holds::Sweep(std::fs::read_to_string(dir.join("campaign.toml")).ok())
    } else if is("trajectory.csv") {
        Holds::Run
    } else if is("comparison.csv") {
        Holds::Compare
    } else if is("reproduction.md") {
        Holds::Report
    } else {
        Holds::Nothing
    }
}

/// Refuses to write a result of kind `want` (`Holds::Run` or `Holds::Sweep(Some(campaign
/// text))`) into `dir` when it holds another kind, or another campaign's sweep, unless
/// `force`.
pub fn check_kind(dir: &Path, want: &Holds, force: bool) -> Result<(), UserError> {
    if force {
        return Ok(());
    }
    let has = holds(dir);
    let clash = match (&has, want) {
        (Holds::Nothing, _) => None,
        (Holds::Run, Holds::Run) => None,
        (Holds::Compare, Holds::Compare) => None,
        (Holds::Sweep(a), Holds::Sweep(b)) if a == b => None,
        (Holds::Sweep(_), Holds::Sweep(_)) => Some("a sweep of another campaign".to_string()),
        (h, _) => Some(h.describe().to_string()),
    };
    match clash {
        None => Ok(()),
        Some(what) => Err(UserError(format!(
            "--out {}: holds {what}; writing {} there would replace it: choose another --out, or pass --force",
            dir.display(),
            match want {
                Holds::Run => "a run",
                Holds::Compare => "a comparison",
                _ => "this sweep",
            }
        ))),
    }
}

/// Refuses an output directory whose `names` would replace one of the `inputs` (files
/// the command reads).
pub fn check_not_input(dir: &Path, names: &[&str], inputs: &[&Path]) -> Result<(), UserError> {
    for n in names {
        let out = dir.join(n);
        for i in inputs {
            if same_file(&out, i) {
                return Err(UserError(format!(
                    "--out {}: would replace the input {} with {n}: choose another --out",
                    dir.display(),
                    i.display()
                )));
            }
        }
    }
    Ok(())
}

/// Whether two paths name one existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// Makes `dir` ready for the files `names`: creates it if needed, checks that it is
/// writable and that none of `names` is taken by something other than a regular file.
/// Every failure is one line naming `--out`.
pub fn prepare<S: AsRef<str>>(dir: &Path, names: &[S]) -> Result<(), UserError> {
    let fail = |why: String| UserError(format!("--out {}: {why}", dir.display()));
    match std::fs::symlink_metadata(dir) {
        Ok(m) if m.file_type().is_symlink() && std::fs::metadata(dir).is_err() => {
            return Err(fail(format!(
                "is a symbolic link to {}, which does not exist",
                std::fs::read_link(dir)
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|_| "?".into())
            )));
        }
        Ok(_) if !dir.is_dir() => return Err(fail("exists and is not a directory".into())),
        Ok(_) => {}
        Err(_) => {
            if let Some(f) = file_ancestor(dir) {
                return Err(fail(format!(
                    "cannot be created: {} is not a directory",
                    f.display()
                )));
            }
            std::fs::create_dir_all(dir).map_err(|e| fail(format!("cannot be created: {e}")))?;
        }
    }
    // A temporary of the one naming scheme, so a probe left by a killed process is
    // removed by the stale-temporary cleanup like any other.
    let probe = asgism_plot::atomic::temp_path(&dir.join("asgism-probe"));
    std::fs::write(&probe, b"")
        .map_err(|e| fail(format!("cannot write into the directory: {e}")))?;
    let _ = std::fs::remove_file(&probe);
    for n in names {
        let p = dir.join(n.as_ref());
        if let Ok(m) = std::fs::symlink_metadata(&p) {
            let file = if m.file_type().is_symlink() {
                // Renaming replaces the link itself, whatever it points to.
                true
            } else {
                m.is_file()
            };
            if !file {
                return Err(fail(format!(
                    "{} is in the way of an output file (it is not a regular file): move it, or choose another --out",
                    p.display()
                )));
            }
        }
    }
    Ok(())
}

/// The nearest existing ancestor of `dir`, if it is not a directory.
fn file_ancestor(dir: &Path) -> Option<PathBuf> {
    let mut p = dir.parent();
    while let Some(a) = p {
        if a.as_os_str().is_empty() {
            return None;
        }
        if let Ok(m) = std::fs::metadata(a) {
            return (!m.is_dir()).then(|| a.to_path_buf());
        }
        p = a.parent();
    }
    None
}

/// The files `asgism run` writes into its directory, and `extra` ones.
pub fn run_names(extra: &[&str]) -> Vec<String> {
    let mut names: Vec<String> = [
        "trajectory.csv",
        "summary.json",
        "scenario.toml",
        "replay.html",
    ]
    .iter()
    .chain(extra)
    .map(|s| s.to_string())
    .collect();
    for s in asgism_plot::PAPER_FIGURE_STEMS {
        names.push(format!("{s}.svg"));
        names.push(format!("{s}.png"));
    }
    names
}

/// Files written together: each is written in full under a temporary name first
/// ([`FileSet::stage`]), and only when all are written are they renamed into place
/// ([`FileSet::commit`]). A failure while writing (a full disk) leaves the previous
/// files as they were, and the temporaries are removed.
#[derive(Debug, Default)]
pub struct FileSet {
    staged: Vec<(PathBuf, PathBuf)>,
}

impl FileSet {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// Writes `path`'s content through `f` to its temporary
    /// ([`asgism_plot::atomic::stage`], the name the stale-temporary cleanup knows).
    pub fn stage(
        &mut self,
        path: &Path,
        f: impl FnOnce(&mut dyn std::io::Write) -> std::io::Result<()>,
    ) -> anyhow::Result<()> {
        use anyhow::Context;
        let tmp = asgism_plot::atomic::stage(path, f)
            .with_context(|| format!("cannot write {}", path.display()))?;
        self.staged.push((tmp, path.to_path_buf()));
        Ok(())
    }

    /// Renames every staged file into place, in the order staged. Should a rename fail
    /// (only if something replaced an output name by a directory after
    /// [`prepare`]), the temporaries not renamed are removed.
    pub fn commit(mut self) -> anyhow::Result<()> {
        use anyhow::Context;
        self.staged.reverse();
        while let Some((tmp, path)) = self.staged.pop() {
            if let Err(e) = asgism_plot::atomic::commit(&tmp, &path) {
                return Err(e).with_context(|| format!("cannot write {}", path.display()));
            }
        }
        Ok(())
    }
}

impl Drop for FileSet {
    fn drop(&mut self) {
        for (tmp, _) in &self.staged {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn listing(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    /// A set whose third file fails to write replaces none of the previous files and
    /// leaves no temporary; a set written in full replaces them all.
    #[test]
    fn a_file_set_is_replaced_whole_or_not_at_all() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        for n in ["a", "b", "c"] {
            std::fs::write(d.join(n), "old").unwrap();
        }
        let mut set = FileSet::new();
        set.stage(&d.join("a"), |w| w.write_all(b"new")).unwrap();
        set.stage(&d.join("b"), |w| w.write_all(b"new")).unwrap();
        let e = set.stage(&d.join("c"), |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(e.is_err());
        drop(set);
        for n in ["a", "b", "c"] {
            assert_eq!(std::fs::read_to_string(d.join(n)).unwrap(), "old", "{n}");
        }
        assert_eq!(listing(d), ["a", "b", "c"]);

        let mut set = FileSet::new();
        for n in ["a", "b", "c"] {
            set.stage(&d.join(n), |w| w.write_all(b"new")).unwrap();
        }
        set.commit().unwrap();
        for n in ["a", "b", "c"] {
            assert_eq!(std::fs::read_to_string(d.join(n)).unwrap(), "new", "{n}");
        }
        assert_eq!(listing(d), ["a", "b", "c"]);
    }

    /// The checks of `prepare`, each on its own: a directory in place of an output
    /// name, `--out` below a file, a dangling link; a missing directory is created.
    #[test]
    fn prepare_refuses_each_unusable_directory_and_creates_a_missing_one() {
        let t = tempfile::tempdir().unwrap();
        let d = t.path();
        std::fs::create_dir_all(d.join("r/summary.json")).unwrap();
        let e = prepare(&d.join("r"), &["summary.json"]).unwrap_err();
        assert!(e.0.contains("in the way"), "{}", e.0);
        std::fs::write(d.join("f"), "").unwrap();
        let e = prepare(&d.join("f/sub"), &["x"]).unwrap_err();
        assert!(e.0.contains("is not a directory"), "{}", e.0);
        std::os::unix::fs::symlink(d.join("nowhere"), d.join("link")).unwrap();
        let e = prepare(&d.join("link"), &["x"]).unwrap_err();
        assert!(e.0.contains("does not exist"), "{}", e.0);
        prepare(&d.join("new/deeper"), &["x"]).unwrap();
        assert!(d.join("new/deeper").is_dir());
        assert!(
            listing(&d.join("new/deeper")).is_empty(),
            "the probe stayed"
        );
    }
}
