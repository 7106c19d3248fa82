//! Embeds every `scenarios/*.toml` of the repository at build time, so that the
//! server never reads the file system to answer a request.

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"))
        .join("../../scenarios");
    println!("cargo:rerun-if-changed={}", dir.display());
    let mut scenes: Vec<(String, PathBuf)> = std::fs::read_dir(&dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .filter_map(|p| {
                    let stem = p.file_stem()?.to_str()?.to_string();
                    let ok = stem
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
                    ok.then_some((stem, p))
                })
                .collect()
        })
        .unwrap_or_default();
    scenes.sort();
    let mut out = String::from("/// The bundled scenes: `(name, TOML text)`, sorted by name.\n");
    out.push_str("pub const BUNDLED: &[(&str, &str)] = &[\n");
    for (name, path) in &scenes {
        let path = path.canonicalize().unwrap_or(path.clone());
        println!("cargo:rerun-if-changed={}", path.display());
        let _ = writeln!(
            out,
            "    ({name:?}, include_str!({:?})),",
            path.display().to_string()
        );
    }
    out.push_str("];\n");
    let dest = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets it")).join("scenes.rs");
    std::fs::write(dest, out).expect("cannot write scenes.rs");
}
