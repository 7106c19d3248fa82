//! Reliability round 2, the output side: each case of `output_cases` (issue 15, items
//! 2, 5, 6, 8, 9, 11, 15) as its own test, named after the case. The same cases write
//! their rows into `docs/reliability.md` from `tests/reliability.rs`.

mod common;
#[path = "output_cases/mod.rs"]
mod output_cases;

use output_cases as case;

#[test]
fn item_02_run_into_a_closed_pipe_ends_quietly_with_exit_0() {
    case::closed_pipe("run");
}

#[test]
fn item_02_run_with_stdout_on_a_full_disk_is_one_line_exit_2() {
    case::full_disk("run");
}

#[test]
fn item_02_sweep_into_a_closed_pipe_ends_quietly_with_exit_0() {
    case::closed_pipe("sweep");
}

#[test]
fn item_02_sweep_with_stdout_on_a_full_disk_is_one_line_exit_2() {
    case::full_disk("sweep");
}

#[test]
fn item_02_sweep_merge_into_a_closed_pipe_ends_quietly_with_exit_0() {
    case::closed_pipe("sweep merge");
}

#[test]
fn item_02_sweep_merge_with_stdout_on_a_full_disk_is_one_line_exit_2() {
    case::full_disk("sweep merge");
}

#[test]
fn item_02_scenario_into_a_closed_pipe_ends_quietly_with_exit_0() {
    case::closed_pipe("scenario");
}

#[test]
fn item_02_scenario_with_stdout_on_a_full_disk_is_one_line_exit_2() {
    case::full_disk("scenario");
}

#[test]
fn item_02_compare_into_a_closed_pipe_ends_quietly_with_exit_0() {
    case::closed_pipe("compare");
}

#[test]
fn item_02_compare_with_stdout_on_a_full_disk_is_one_line_exit_2() {
    case::full_disk("compare");
}

#[test]
fn item_05_run_never_overwrites_its_input_scenario() {
    case::run_out_is_the_input_directory();
}

#[test]
fn item_06_merge_into_another_campaigns_sweep_is_refused_without_force() {
    case::merge_into_another_campaigns_sweep();
}

#[test]
fn item_06_run_into_a_sweep_directory_is_refused_without_force() {
    case::run_into_a_sweep_directory();
}

#[test]
fn item_08_jobs_above_the_cap_is_refused_at_once() {
    case::jobs_above_the_cap();
}

#[test]
fn item_09_a_second_sweep_into_one_directory_is_refused_with_the_holders_pid() {
    case::second_sweep_into_one_directory();
}

#[test]
fn item_09_the_lock_of_a_killed_sweep_never_blocks_resume() {
    case::stale_lock_of_a_killed_sweep();
}

#[test]
fn item_11_out_below_a_regular_file_is_exit_2_before_simulating() {
    case::out_below_a_file();
}

#[test]
fn item_11_out_as_a_dangling_symlink_is_exit_2_before_simulating() {
    case::out_is_a_dangling_symlink();
}

#[test]
fn item_11_a_directory_in_place_of_an_output_file_leaves_the_previous_set() {
    case::output_name_is_a_directory();
}

#[test]
fn item_15_resume_drops_corrupted_rows_and_runs_their_samples_again() {
    case::resume_with_corrupted_rows();
}

/// Item 11 for `report`: `--out` below a regular file is refused with one line and exit
/// 2 before any of the report's runs, and nothing is written.
#[test]
fn item_11_report_out_below_a_file_is_one_line_exit_2_before_running() {
    let t = common::tmp();
    std::fs::write(t.path().join("file"), "mine").unwrap();
    let r = common::asgism(t.path(), &["report", "--fast", "--out", "file/sub"], &[]);
    assert_eq!(r.code, Some(2), "{}", r.stderr);
    assert_eq!(r.errors().len(), 1, "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.errors()[0].contains("--out file/sub"), "{}", r.stderr);
    assert_eq!(
        std::fs::read_to_string(t.path().join("file")).unwrap(),
        "mine"
    );
    let names: Vec<_> = std::fs::read_dir(t.path()).unwrap().collect();
    assert_eq!(names.len(), 1, "wrote beside the file");
}

/// `run`, `compare` and `report` lock their directory as `sweep` does: with the lock
/// held (here by this test, as another process would), each refuses in one line, exit
/// 2, before anything runs, and writes nothing; once it is free the same command works.
#[test]
fn run_compare_and_report_refuse_a_directory_in_use() {
    let t = common::tmp();
    let d = t.path();
    let cases: [(&str, &[&str], &str); 3] = [
        (
            "r",
            &["run", "--no-figures", "--set", "simulation.duration=0.2"],
            "trajectory.csv",
        ),
        (
            "c",
            &[
                "compare",
                "--no-figures",
                "--controllers",
                "apf",
                "--set",
                "simulation.duration=0.2",
            ],
            "comparison.csv",
        ),
        ("p", &["report", "--fast"], "reproduction.md"),
    ];
    for (out, args, result) in cases {
        let dir = d.join(out);
        std::fs::create_dir(&dir).unwrap();
        let lock = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(dir.join(".asgism.lock"))
            .unwrap();
        lock.try_lock().unwrap();
        std::fs::write(dir.join(".asgism.lock"), "4242 sweep\n").unwrap();
        let mut a: Vec<&str> = args.to_vec();
        a.extend(["--out", out]);
        let r = common::asgism(d, &a, &[]);
        assert_eq!(r.code, Some(2), "{}", r.describe());
        assert_eq!(r.errors().len(), 1, "{}", r.describe());
        assert!(
            r.stderr
                .contains("in use by PID 4242 (another asgism sweep"),
            "{}",
            r.describe()
        );
        assert!(!dir.join(result).exists(), "{out}: wrote {result}");
        if out == "p" {
            // The report's runs take a while; that it is refused is enough.
            continue;
        }
        drop(lock);
        let r = common::asgism(d, &a, &[]);
        assert_eq!(r.code, Some(0), "{}", r.describe());
        assert!(dir.join(result).is_file());
    }
}

/// `compare` checks `--out` before it runs, as `run` does: never the input scenario's
/// own file (compare writes the effective scenario.toml), and not a run's directory
/// unless `--force`.
#[test]
fn compare_never_overwrites_its_input_nor_a_run_without_force() {
    let t = common::tmp();
    let d = t.path();
    std::fs::create_dir(d.join("d")).unwrap();
    let text = "# my notes\nname = \"mine\"\n[simulation]\nduration = 0.2\n";
    std::fs::write(d.join("d/scenario.toml"), text).unwrap();
    let args = [
        "compare",
        "d/scenario.toml",
        "--controllers",
        "apf",
        "--no-figures",
        "--out",
        "d",
    ];
    let r = common::asgism(d, &args, &[]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert_eq!(r.errors().len(), 1, "{}", r.describe());
    assert_eq!(
        std::fs::read_to_string(d.join("d/scenario.toml")).unwrap(),
        text
    );
    assert!(!d.join("d/comparison.csv").exists());
    let run = [
        "run",
        "--no-figures",
        "--set",
        "simulation.duration=0.2",
        "--out",
        "r",
    ];
    assert_eq!(common::asgism(d, &run, &[]).code, Some(0));
    let cmp = [
        "compare",
        "--controllers",
        "apf",
        "--no-figures",
        "--set",
        "simulation.duration=0.2",
        "--out",
        "r",
    ];
    let r = common::asgism(d, &cmp, &[]);
    assert_eq!(r.code, Some(2), "{}", r.describe());
    assert!(
        r.stderr.contains("holds the result of a run"),
        "{}",
        r.describe()
    );
    assert!(!d.join("r/comparison.csv").exists());
    let mut forced = cmp.to_vec();
    forced.push("--force");
    assert_eq!(common::asgism(d, &forced, &[]).code, Some(0));
    assert!(d.join("r/comparison.csv").is_file());
}
