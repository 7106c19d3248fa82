//! The one atomic writer (`asgism_plot::atomic`) as the binary uses it: every command
//! that writes a directory removes the temporaries of processes that are gone and keeps
//! those of live ones, and a run killed while it writes figures is repaired by the
//! next run into the same directory.

mod common;

use asgism_plot::atomic::{host_tag, parse_temp_name};
use common::{asgism, command, s, tmp};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// The names of the temporaries (of either scheme) in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| parse_temp_name(n).is_some())
        .collect();
    v.sort();
    v
}

/// Every file name in `dir`, sorted.
fn names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect()
}

/// A live process, killed on drop.
struct Live(Child);

impl Drop for Live {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A PID of a process that has exited (and been reaped).
fn dead_pid() -> u32 {
    let mut c = Command::new("true").spawn().expect("cannot run `true`");
    let pid = c.id();
    c.wait().unwrap();
    pid
}

/// Plants, in `dir`, temporaries of a live process, of a dead one (both schemes), of a
/// dead PID on another host, and a hidden file that is no temporary.
struct Planted {
    live: Vec<PathBuf>,
    dead: Vec<PathBuf>,
    foreign: PathBuf,
    other: PathBuf,
}

fn plant(dir: &Path, live: u32, dead: u32) -> Planted {
    std::fs::create_dir_all(dir).unwrap();
    let host = host_tag();
    let p = |n: String| {
        let path = dir.join(n);
        std::fs::write(&path, "partial").unwrap();
        path
    };
    Planted {
        live: vec![
            p(format!(".summary.tmp-{host}-{live}-0.json")),
            p(format!(".paths.tmp-{host}-{live}-3.svg")),
        ],
        dead: vec![
            p(format!(".summary.tmp-{host}-{dead}-0.json")),
            p(format!(".trajectory.tmp-{host}-{dead}-7.csv")),
            p(format!(".samples.csv.tmp{dead}")),
        ],
        foreign: p(format!(".summary.tmp-elsewhere{host}-{dead}-1.json")),
        other: p(".notes.tmp".to_string()),
    }
}

fn check(planted: &Planted, what: &str) {
    for f in &planted.live {
        assert!(
            f.exists(),
            "{what}: removed a live process's temporary {f:?}"
        );
    }
    for f in &planted.dead {
        assert!(!f.exists(), "{what}: kept a dead process's temporary {f:?}");
    }
    assert!(
        planted.foreign.exists(),
        "{what}: removed a temporary of another host"
    );
    assert!(
        planted.other.exists(),
        "{what}: removed a file that is no temporary"
    );
}

const CAMPAIGN: &str = r#"
name = "atomic"
scenario = "builtin:paper"
set = ["simulation.duration=0.3"]
controllers = ["asg-ism/look-ahead", "apf"]
samples = 4
seed = 7
"#;

#[test]
fn every_command_removes_only_temporaries_of_processes_that_are_gone() {
    let t = tmp();
    let root = t.path();
    let sleeper = Live(
        Command::new("sleep")
            .arg("30")
            .stdout(Stdio::null())
            .spawn()
            .expect("cannot run `sleep`"),
    );
    let live = sleeper.0.id();
    let dead = dead_pid();
    assert!(Path::new(&format!("/proc/{live}")).exists());
    assert!(!Path::new(&format!("/proc/{dead}")).exists());
    std::fs::write(root.join("c.toml"), CAMPAIGN).unwrap();
    let short = ["--set", "simulation.duration=0.3"];

    let cases: Vec<(&str, Vec<String>, PathBuf)> = vec![
        (
            "run",
            ["run", "--no-figures"]
                .iter()
                .chain(&short)
                .map(|x| x.to_string())
                .collect(),
            root.join("run"),
        ),
        (
            "compare",
            ["compare", "--no-figures", "--controllers", "apf,smc"]
                .iter()
                .chain(&short)
                .map(|x| x.to_string())
                .collect(),
            root.join("compare"),
        ),
        (
            "sweep",
            vec!["sweep".into(), "c.toml".into(), "--no-figures".into()],
            root.join("sweep"),
        ),
        (
            "sweep shard 0/2",
            vec![
                "sweep".into(),
                "c.toml".into(),
                "--no-figures".into(),
                "--shard".into(),
                "0/2".into(),
            ],
            root.join("shard-0"),
        ),
        (
            "sweep shard 1/2",
            vec![
                "sweep".into(),
                "c.toml".into(),
                "--no-figures".into(),
                "--shard".into(),
                "1/2".into(),
            ],
            root.join("shard-1"),
        ),
        (
            "sweep merge",
            vec![
                "sweep".into(),
                "merge".into(),
                s(&root.join("shard-0")).into(),
                s(&root.join("shard-1")).into(),
                "--no-figures".into(),
            ],
            root.join("merged"),
        ),
        (
            "run --from-sweep",
            vec![
                "run".into(),
                "--from-sweep".into(),
                s(&root.join("sweep")).into(),
                "--sample".into(),
                "1".into(),
                "--no-figures".into(),
            ],
            root.join("rerun"),
        ),
    ];
    for (what, args, out) in &cases {
        let planted = plant(out, live, dead);
        let mut a: Vec<&str> = args.iter().map(String::as_str).collect();
        a.extend(["--out", s(out)]);
        asgism(root, &a, &[]).ok();
        check(&planted, what);
    }
    // The sweep and the merge also repair a directory that held a finished sweep.
    let planted = plant(&root.join("sweep"), live, dead);
    asgism(
        root,
        &[
            "sweep",
            "c.toml",
            "--no-figures",
            "--resume",
            "--out",
            s(&root.join("sweep")),
        ],
        &[],
    )
    .ok();
    check(&planted, "sweep --resume");
    drop(sleeper);
}

#[test]
fn a_run_killed_while_it_writes_figures_is_repaired_by_the_next_run() {
    let t = tmp();
    let dir = t.path().join("out");
    let args = |out: &Path| {
        vec![
            "run".to_string(),
            "--set".into(),
            "simulation.duration=0.5".into(),
            "--out".into(),
            s(out).into(),
        ]
    };
    // Killed for certain while a figure's temporary exists: the test hook makes the
    // run sleep right after its first figure temporary is written.
    let mut child = command()
        .args(args(&dir))
        .env(asgism_plot::PAUSE_VAR, "60")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    let figure_temp = |dir: &Path| temporaries(dir).iter().any(|n| n.ends_with(".svg"));
    while !figure_temp(&dir) {
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "no figure temporary appeared in {dir:?}"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before it wrote a figure temporary");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let left = temporaries(&dir);
    assert!(!left.is_empty());
    assert!(
        left.iter().any(|n| n.ends_with(".svg")),
        "the kill landed while a figure was written: {left:?}"
    );

    // The next run into the same directory.
    let run = common::Run::from_output(&command().args(args(&dir)).output().unwrap());
    run.ok();
    assert_eq!(
        temporaries(&dir),
        Vec::<String>::new(),
        "temporaries left behind"
    );
    // The complete set: what a fresh run writes.
    let fresh = t.path().join("fresh");
    common::Run::from_output(&command().args(args(&fresh)).output().unwrap()).ok();
    assert_eq!(names(&dir), names(&fresh));
    assert!(names(&dir).contains("replay.html") && names(&dir).contains("fig6_cost.png"));
    // The lock file holds the process id of the run that wrote it.
    for n in names(&fresh).into_iter().filter(|n| n != ".asgism.lock") {
        assert_eq!(
            std::fs::read(dir.join(&n)).unwrap(),
            std::fs::read(fresh.join(&n)).unwrap(),
            "{n} differs from a fresh run's"
        );
    }
}
