//! Section 4 of `tests/cli.rs`: bad input exits 2 with one line on stderr naming the
//! file, the field and the value, and writes nothing.

use super::*;

// ---------------------------------------------------------------------------------------
// 4. Bad input: exit 2, one line on stderr naming file, field and value, nothing written.
// ---------------------------------------------------------------------------------------

/// Runs `run <extra> --out <tmp>/nonexistent_sub` and checks the bad-input contract.
/// `needles` must each appear in the message, in order (so a value is named after its
/// field). Returns the message.
fn assert_bad_input(t: &Path, extra: &[&str], needles: &[&str]) -> String {
    let out = t.join("nonexistent_sub");
    let mut args = run_args(&out, extra);
    args.extend_from_slice(&FAST);
    let r = asgism_in(t, &args);
    r.assert_code(2);
    assert!(
        r.stderr.ends_with('\n') && r.stderr.lines().count() == 1,
        "stderr is not exactly one line:\n{}",
        r.describe()
    );
    let msg = r.stderr.trim_end().to_string();
    assert!(
        msg.starts_with("error:"),
        "stderr does not start with `error:`: {msg}"
    );
    let mut rest = msg.as_str();
    for needle in needles {
        match rest.find(needle) {
            Some(i) => rest = &rest[i + needle.len()..],
            None => {
                panic!("the message does not name `{needle}` (after {needles:?} so far): {msg}")
            }
        }
    }
    assert!(
        !out.exists(),
        "bad input created the output directory {}",
        out.display()
    );
    msg
}

/// Writes `contents` to `<t>/<name>` and checks that running it is bad input whose
/// message names the file path and then every one of `needles`.
fn assert_bad_file(name: &str, contents: &str, needles: &[&str]) {
    let t = tmp();
    let file = t.path().join(name);
    std::fs::write(&file, contents).unwrap();
    let path = s(&file).to_string();
    let mut all = vec![path.as_str()];
    all.extend_from_slice(needles);
    assert_bad_input(t.path(), &[&path], &all);
}

#[test]
fn bad_missing_scenario_file() {
    let t = tmp();
    let file = t.path().join("no_such_scenario.toml");
    assert_bad_input(t.path(), &[s(&file)], &[s(&file)]);
}

#[test]
fn bad_malformed_toml() {
    // The location (line 2) stands in for the field of a syntax error.
    assert_bad_file("malformed.toml", "name = \"x\"\n[vehicle\n", &[":2:"]);
}

#[test]
fn bad_unknown_top_level_field() {
    assert_bad_file(
        "unknown_top.toml",
        "frobnicate = 12345\n",
        &["frobnicate", "12345"],
    );
}

#[test]
fn bad_unknown_vehicle_field() {
    assert_bad_file(
        "unknown_vehicle.toml",
        "[vehicle]\nwheels = 7777\n",
        &["vehicle.wheels", "7777"],
    );
}

#[test]
fn bad_wrong_type() {
    assert_bad_file(
        "wrong_type.toml",
        "[vehicle]\nm_c = \"heavy\"\n",
        &["vehicle.m_c", "heavy"],
    );
}

#[test]
fn bad_negative_mass() {
    assert_bad_file("mass.toml", "[vehicle]\nm_c = -1\n", &["vehicle.m_c", "-1"]);
}

#[test]
fn bad_zero_radius() {
    assert_bad_file("radius.toml", "[vehicle]\nr = 0\n", &["vehicle.r", "0"]);
}

#[test]
fn bad_zero_inertia() {
    assert_bad_file(
        "inertia.toml",
        "[vehicle]\ni_w = 0\n",
        &["vehicle.i_w", "0"],
    );
}

#[test]
fn bad_zero_time_step() {
    assert_bad_file(
        "dt0.toml",
        "[simulation]\ndt = 0\n",
        &["simulation.dt", "0"],
    );
}

#[test]
fn bad_negative_time_step() {
    assert_bad_file(
        "dtneg.toml",
        "[simulation]\ndt = -0.001\n",
        &["simulation.dt", "-0.001"],
    );
}

#[test]
fn bad_ellipse_not_positive_definite() {
    assert_bad_file(
        "ellipse_pd.toml",
        "[[obstacles]]\nkind = \"ellipse\"\ncenter = [0.0, 0.0]\na = [[1, 0], [0, -1]]\n",
        &["obstacles[0].a", "-1"],
    );
}

#[test]
fn bad_ellipse_not_symmetric() {
    assert_bad_file(
        "ellipse_sym.toml",
        "[[obstacles]]\nkind = \"ellipse\"\ncenter = [0.0, 0.0]\na = [[1, 0.25], [0, 1]]\n",
        &["obstacles[0].a", "0.25"],
    );
}

#[test]
fn bad_control_period_not_a_multiple_of_dt() {
    assert_bad_file(
        "control_period.toml",
        "[simulation]\ncontrol_period = 0.0015\n",
        &["simulation.control_period", "0.0015"],
    );
}

#[test]
fn bad_set_unknown_controller_field() {
    let t = tmp();
    assert_bad_input(
        t.path(),
        &["--set", "controller.nope=1"],
        &["--set", "controller.nope", "1"],
    );
}

#[test]
fn bad_set_unknown_table() {
    let t = tmp();
    assert_bad_input(
        t.path(),
        &["--set", "nosuchtable.x=1"],
        &["--set", "nosuchtable.x", "1"],
    );
}

#[test]
fn bad_set_value_of_wrong_type() {
    let t = tmp();
    assert_bad_input(
        t.path(),
        &["--set", "simulation.dt=fast"],
        &["--set", "simulation.dt", "fast"],
    );
}

#[test]
fn bad_set_without_equals() {
    let t = tmp();
    assert_bad_input(
        t.path(),
        &["--set", "simulation.dt"],
        &["--set", "simulation.dt"],
    );
}

#[test]
fn bad_set_out_of_range_value() {
    let t = tmp();
    assert_bad_input(
        t.path(),
        &["--set", "vehicle.m_c=-1"],
        &["--set", "vehicle.m_c", "-1"],
    );
}

#[test]
fn bad_set_control_period_not_a_multiple_of_dt() {
    let t = tmp();
    assert_bad_input(
        t.path(),
        &["--set", "simulation.control_period=0.0015"],
        &["--set", "simulation.control_period", "0.0015"],
    );
}

#[test]
fn bad_set_array_index_out_of_range() {
    let t = tmp();
    assert_bad_input(
        t.path(),
        &["--set", "obstacles.7.mu=1"],
        &["--set", "obstacles.7.mu", "1"],
    );
}

#[test]
fn bad_set_names_the_override_that_failed() {
    // `controller.rho0` is a string prefix of `controller.rho` but a different field:
    // the message must blame `--set controller.rho=x`, not the valid `controller.rho0=1`.
    let t = tmp();
    let msg = assert_bad_input(
        t.path(),
        &["--set", "controller.rho0=1", "--set", "controller.rho=x"],
        &["--set", "controller.rho", "x"],
    );
    assert!(
        msg.starts_with("error: --set controller.rho=x"),
        "the message blames the wrong override: {msg}"
    );
}

#[test]
fn bad_out_is_an_existing_file() {
    let t = tmp();
    let file = t.path().join("a_file");
    std::fs::write(&file, "mine").unwrap();
    let r = asgism_in(t.path(), &run_args(&file, &FAST));
    r.assert_code(2);
    assert!(r.stderr.starts_with("error:") && r.stderr.contains("--out"));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "mine");
}
