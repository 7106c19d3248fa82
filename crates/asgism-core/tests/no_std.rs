//! `asgism-core` is `no_std` and allocation-free by construction: `#![no_std]` is
//! unconditional in `lib.rs` and no source file brings `std` or `alloc` back with
//! `extern crate`, so neither the standard library nor a heap can be reached. Its
//! dependencies are used without their `std` features (the workspace declares nalgebra
//! with `default-features = false, features = ["libm"]`).
//!
//! That the dependency tree really builds without `std` is checked by compiling for a
//! bare-metal target, which `.ci/run` does when the target is installed:
//! `cargo build -p asgism-core --target thumbv7em-none-eabihf`.
//! The counting-allocator test `crates/asgism-sim/tests/no_alloc.rs` checks at run time
//! that a control update and a closed-loop step allocate nothing.

use std::path::{Path, PathBuf};

fn sources(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            sources(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// Source lines without comments (`//…`), so that docs may mention `std`.
fn code_lines(text: &str) -> impl Iterator<Item = &str> {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or("").trim())
        .filter(|l| !l.is_empty())
}

#[test]
fn lib_is_no_std_unconditionally() {
    let lib =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    assert!(
        code_lines(&lib).any(|l| l == "#![no_std]"),
        "src/lib.rs lacks an unconditional #![no_std]"
    );
    assert!(
        !lib.contains("cfg_attr(not(test), no_std)") && !lib.contains("cfg_attr(not(feature"),
        "no_std must not be conditional"
    );
}

#[test]
fn no_source_brings_back_std_or_alloc() {
    let mut files = Vec::new();
    sources(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        &mut files,
    );
    assert!(files.len() >= 5, "found only {files:?}");
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for l in code_lines(&text) {
            let squeezed: String = l.split_whitespace().collect::<Vec<_>>().join(" ");
            for banned in [
                "extern crate std",
                "extern crate alloc",
                "extern crate core as std",
            ] {
                assert!(!squeezed.contains(banned), "{}: `{l}`", f.display());
            }
        }
    }
}

#[test]
fn dependencies_are_declared_without_std() {
    let ws =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../Cargo.toml"))
            .unwrap();
    let line = ws
        .lines()
        .find(|l| l.trim_start().starts_with("nalgebra"))
        .expect("nalgebra in [workspace.dependencies]");
    assert!(line.contains("default-features = false"), "{line}");
    assert!(!line.contains("\"std\""), "{line}");
    let own =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml")).unwrap();
    let deps = own
        .split("[dependencies]")
        .nth(1)
        .unwrap()
        .split("\n[")
        .next()
        .unwrap();
    for l in deps.lines().filter(|l| !l.trim().is_empty()) {
        assert!(
            l.contains(".workspace = true") || l.contains("default-features = false"),
            "asgism-core dependency may pull in std: {l}"
        );
    }
}
