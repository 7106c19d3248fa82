//! `asgism report` is deterministic and names the seed's claims.

use std::process::Command;

fn report(dir: &std::path::Path) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_asgism"))
        .args(["report", "--fast", "--out"])
        .arg(dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(dir.join("reproduction.md")).unwrap()
}

#[test]
fn report_is_deterministic_and_complete() {
    let tmp = tempfile::tempdir().unwrap();
    let a = report(&tmp.path().join("a"));
    let b = report(&tmp.path().join("b"));
    assert_eq!(a, b, "two runs of asgism report differ");
    for needle in [
        "Fig. 2",
        "Fig. 4",
        "Fig. 5",
        "Fig. 6",
        "Thm 1",
        "(39)",
        "Lemma 1",
        "(22) → (28)",
        "ρ₀",
        "F⁺",
    ] {
        assert!(a.contains(needle), "the report does not mention {needle}");
    }
    for f in [
        "paths.png",
        "lemma1_ratio.png",
        "full-state/fig2_trajectory.png",
        "look-ahead/fig6_cost.svg",
    ] {
        assert!(tmp.path().join("a").join(f).exists(), "missing {f}");
    }
}
