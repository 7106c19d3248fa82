//! `asgism run` writes `replay.html` and `asgism compare` writes `compare.html`, both
//! self-contained; `--no-figures` skips them.

use std::path::Path;
use std::process::Command;

fn asgism(args: &[&str], out: &Path) {
    let st = Command::new(env!("CARGO_BIN_EXE_asgism"))
        .args(args)
        .arg("--out")
        .arg(out)
        .args(["--set", "simulation.duration=2"])
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
}

#[test]
fn run_and_compare_write_their_replay_unless_no_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c, d) = (
        tmp.path().join("run"),
        tmp.path().join("run-nofig"),
        tmp.path().join("cmp"),
        tmp.path().join("cmp-nofig"),
    );
    asgism(&["run"], &a);
    asgism(&["run", "--no-figures"], &b);
    asgism(&["compare", "--controllers", "smc,apf"], &c);
    asgism(&["compare", "--controllers", "smc,apf", "--no-figures"], &d);
    let html = std::fs::read_to_string(a.join("replay.html")).unwrap();
    assert!(html.contains("asg-replay-data") && !html.contains("http"));
    let html = std::fs::read_to_string(c.join("compare.html")).unwrap();
    assert!(html.contains("\"label\":\"smc\"") && html.contains("\"label\":\"apf\""));
    assert!(!b.join("replay.html").exists());
    assert!(!d.join("compare.html").exists());
}
