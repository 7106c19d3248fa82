//! Embeds every `scenarios/*.toml` and `scenarios/maps/*.toml` of the repository at
//! build time, so that the server reads no scenario file to answer a request (a map
//! scene's map is read from `scenarios/maps` of the source tree, see `MAPS_DIR`).

use std::fmt::Write as _;
use std::path::PathBuf;

fn main() {
    let dir = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"))
        .join("../../scenarios");
    println!("cargo:rerun-if-changed={}", dir.display());
    let maps = dir.join("maps");
    println!("cargo:rerun-if-changed={}", maps.display());
    let mut scenes = tomls(&dir, "");
    scenes.extend(tomls(&maps, "maps/"));
    scenes.sort();
    // The map scenes' directory, absolute: their `map.yaml` is taken relative to it.
    let maps_abs = maps.canonicalize().unwrap_or(maps.clone());
    let mut out = format!(
        "/// The directory of the bundled map scenes (`scenarios/maps`) in the source tree\n\
         /// this binary was built from.\npub const MAPS_DIR: &str = {:?};\n",
        maps_abs.display().to_string()
    );
    out.push_str(
        "/// The bundled scenes: `(name, TOML text)`, sorted by name (`maps/…`: the map scenes).\n",
    );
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

/// The `*.toml` files of `dir` with a plain name, as `(prefix + stem, path)`.
fn tomls(dir: &std::path::Path, prefix: &str) -> Vec<(String, PathBuf)> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .filter_map(|p| {
                    let stem = p.file_stem()?.to_str()?.to_string();
                    let ok = stem
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
                    ok.then_some((format!("{prefix}{stem}"), p))
                })
                .collect()
        })
        .unwrap_or_default()
}
