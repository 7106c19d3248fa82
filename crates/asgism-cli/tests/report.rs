//! `asgism report` reproduces the committed `docs/reproduction.md` byte for byte (the
//! file the README quotes), so the report is deterministic and the committed numbers
//! are the ones the code gives. `ASGISM_BLESS=1 cargo test --release -p asgism-cli
//! --test report` rewrites the committed file from this run (its figures come from
//! `asgism report --out docs`). The full report (its 200-starts section and the
//! campaign) runs only with `ASGISM_FULL_CHECKS=1` (`.ci/run` sets it) or
//! `ASGISM_BLESS=1` ([`common::full_checks`]); a plain `cargo test` runs the fast report.

mod common;

use std::path::Path;

fn report(dir: &Path, fast: bool) -> String {
    let mut args = vec!["report", "--out", common::s(dir)];
    if fast {
        args.push("--fast");
    }
    common::asgism(Path::new("."), &args, &[]).ok();
    std::fs::read_to_string(dir.join("reproduction.md")).unwrap()
}

/// The claims the report must name (headings and symbols of its sections).
const NEEDLES: [&str; 11] = [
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
    "Robustness to unmodelled effects",
];

#[test]
fn report_reproduces_the_committed_docs() {
    if !common::full_checks() {
        eprintln!("skipped: the full report runs with ASGISM_FULL_CHECKS=1 (.ci/run)");
        return;
    }
    let tmp = common::tmp();
    let md = report(&tmp.path().join("full"), false);
    let path = common::workspace_path("docs/reproduction.md");
    if std::env::var_os("ASGISM_BLESS").is_some() {
        std::fs::write(&path, &md).unwrap();
    } else {
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        if committed != md {
            let line = committed
                .lines()
                .zip(md.lines())
                .position(|(a, b)| a != b)
                .map(|i| i + 1)
                .unwrap_or(committed.lines().count().min(md.lines().count()) + 1);
            panic!(
                "docs/reproduction.md differs from `asgism report` from line {line} on: \
                 rerun with ASGISM_BLESS=1 (and `asgism report --out docs` for its figures)"
            );
        }
    }
    for needle in NEEDLES {
        assert!(md.contains(needle), "the report does not mention {needle}");
    }
    for f in [
        "paths.png",
        "lemma1_ratio.png",
        "full-state/fig2_trajectory.png",
        "look-ahead/fig6_cost.svg",
    ] {
        assert!(tmp.path().join("full").join(f).exists(), "missing {f}");
    }
}

/// `--fast` (fewer control periods) still writes a complete report.
#[test]
fn fast_report_is_complete() {
    let tmp = common::tmp();
    let md = report(&tmp.path().join("fast"), true);
    for needle in NEEDLES {
        assert!(
            md.contains(needle),
            "the fast report does not mention {needle}"
        );
    }
}
