//! `[map]` scenes (issue #26): the shipped map scenes run with asg-ism-safe (reached,
//! 0 collisions); the map's rectangles are exactly its cell squares (their least
//! signed distance is the exact distance of `asgism_map::Distance`); `map.yaml` is
//! relative to the scenario file; a bad map is a one-line error naming the file and
//! the field.

use asgism_map::{Distance, Unknown};
use asgism_sim::{run, scenario, RunOptions};
use nalgebra::Vector2;
use std::path::{Path, PathBuf};

fn maps_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/maps")
}

/// Every shipped map scene: asg-ism-safe reaches the goal without a collision.
#[test]
fn shipped_map_scenes_are_reached_without_collision() {
    for name in ["office", "maze", "warehouse"] {
        let sc = scenario::load(&maps_dir().join(format!("{name}.toml")), &[])
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(
            sc.scene.penalties.len() > 10,
            "{name}: the map gives its rectangles"
        );
        let r = run(
            &sc,
            RunOptions {
                record: false,
                ..RunOptions::default()
            },
        );
        let s = &r.summary;
        assert!(s.reached, "{name}: not reached: {s:?}");
        assert_eq!(s.collisions, 0, "{name}");
        assert!(s.min_clearance > 0.0, "{name}: {}", s.min_clearance);
    }
}

/// The rectangles handed to the controllers and the metrics are the map's blocked
/// squares: outside, their least signed distance is the exact distance to the squares
/// (`Distance`, itself tested against brute force); inside, both say "inside".
#[test]
fn map_rectangles_are_the_exact_cell_squares() {
    for name in ["office", "maze"] {
        let sc = scenario::load(&maps_dir().join(format!("{name}.toml")), &[]).unwrap();
        let map = asgism_map::load(&maps_dir().join(format!("{name}.yaml"))).unwrap();
        let exact = Distance::new(&map, Unknown::Occupied);
        let (w, h) = (
            map.width as f64 * map.resolution,
            map.height as f64 * map.resolution,
        );
        let mut state = 11u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut inside = 0;
        for _ in 0..4000 {
            let p = map.to_world(next() * w, next() * h);
            let d_rects = sc
                .scene
                .obstacles()
                .map(|o| o.signed_distance(&Vector2::new(p[0], p[1])))
                .fold(f64::INFINITY, f64::min);
            let q = exact.query(p, f64::INFINITY);
            if q.distance > 0.0 {
                assert!(
                    (d_rects - q.distance).abs() < 1e-9,
                    "{name} {p:?}: rectangles {d_rects}, exact {}",
                    q.distance
                );
            } else {
                inside += 1;
                assert!(d_rects <= 1e-12, "{name} {p:?}: {d_rects}");
            }
        }
        assert!(inside > 50, "{name}: {inside}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `map.yaml` is relative to the scenario file; the loaded file keeps it absolute, so
/// its effective text loads again from anywhere with the same scene.
#[test]
fn map_path_is_relative_to_the_scenario_and_round_trips() {
    let d = std::env::temp_dir().join(format!("asgism-maps-rel-{}", std::process::id()));
    let sub = d.join("maps");
    write(
        &sub,
        "m.pgm",
        "P2 4 3 255\n0 254 254 254\n254 254 254 254\n254 254 254 0\n",
    );
    write(
        &sub,
        "m.yaml",
        "image: m.pgm\nresolution: 1.0\norigin: [10.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    let toml = "obstacles = []\n[map]\nyaml = \"maps/m.yaml\"\n[start]\nx = 11.5\ny = 1.5\n[goal]\nx = 12.5\ny = 1.5\n";
    let scene_file = write(&d, "s.toml", toml);
    let sc = scenario::load(&scene_file, &[]).unwrap_or_else(|e| panic!("{e}"));
    // Cells (0, 2) (top-left) and (3, 0) (bottom-right): two unit squares.
    assert_eq!(sc.scene.penalties.len(), 2);
    let d0 = sc
        .scene
        .obstacles()
        .map(|o| o.signed_distance(&Vector2::new(10.5, 2.5)))
        .fold(f64::INFINITY, f64::min);
    assert!(d0 < 0.0);
    let yaml = &sc.file.map.as_ref().unwrap().yaml;
    assert!(Path::new(yaml).is_absolute(), "{yaml}");
    let text = toml::to_string(&sc.file).unwrap();
    let again = scenario::from_str(&text, "effective", &[]).unwrap();
    assert_eq!(again.scene, sc.scene);
    // From text alone, a relative path is relative to the working directory (the
    // crate's directory in tests), where there is no such map.
    let e = scenario::from_str(toml, "text.toml", &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("text.toml:3:8: map.yaml = \"maps/m.yaml\": cannot read:"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// A bad map or `[map]` table: one line naming the scenario, the field `map.*` and,
/// for a fault in the map itself, the map file and its key.
#[test]
fn bad_maps_are_one_line_errors_naming_file_and_field() {
    let d = std::env::temp_dir().join(format!("asgism-maps-bad-{}", std::process::id()));
    write(&d, "m.pgm", "P2 2 1 255\n0 254\n");
    write(
        &d,
        "bad.yaml",
        "image: m.pgm\nresolution: 0\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    write(
        &d,
        "good.yaml",
        "image: m.pgm\nresolution: 1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
    );
    let cases = [
        (
            "[map]\nyaml = \"none.yaml\"\n",
            "s.toml:2:8: map.yaml = \"",
            "none.yaml\": cannot read: No such file",
        ),
        (
            "[map]\nyaml = \"bad.yaml\"\n",
            "s.toml:2:8: map.yaml = \"",
            "bad.yaml: resolution = 0: must be positive",
        ),
        (
            "[map]\nyaml = \"good.yaml\"\nunknown = \"maybe\"\n",
            "s.toml:3:11: map.unknown = \"maybe\"",
            "must be one of",
        ),
        (
            "[map]\nyaml = \"good.yaml\"\nmu = -1\n",
            "s.toml:3:6: map.mu = -1",
            "",
        ),
        (
            "[map]\nyml = \"good.yaml\"\n",
            "s.toml:2:1: map.yml",
            "unknown field",
        ),
    ];
    for (text, head, tail) in cases {
        let f = write(&d, "s.toml", text);
        let e = scenario::load(&f, &[]).unwrap_err().to_string();
        let e = e.replace(&d.display().to_string(), "").replace("//", "/");
        let e = e.trim_start_matches('/').to_string();
        assert!(e.starts_with(head), "{text:?}: {e}");
        assert!(e.contains(tail), "{text:?}: {e}");
        assert!(!e.contains('\n'), "{e}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
