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
