//! `[map]` scenes (issue #26): the shipped map scenes run with asg-ism-safe (reached,
//! 0 collisions); the map is one obstacle whose distance is the exact distance of
//! `asgism_map::Distance`, and its rectangles (for drawing) are exactly its cell
//! squares; its penalty level is `d_+²` with that gradient; `map.yaml` is
//! relative to the scenario file; a bad map is a one-line error naming the file and
//! the field.

use asgism_core::{Obstacle, Penalty};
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
            matches!(
                sc.scene.penalties[..],
                [Penalty {
                    obstacle: Obstacle::Map(_),
                    ..
                }]
            ),
            "{name}: the map is one obstacle"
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

/// The map obstacle handed to the controllers and the metrics answers the exact
/// distance to the squares (`Distance`, itself tested against brute force), and its
/// rectangles (drawn, exported) are the blocked squares: outside, their least signed
/// distance is that distance; inside, all say "inside". Its penalty level is `d_+²`
/// and its gradient `2 d ∇d` matches central differences.
#[test]
fn map_obstacle_and_rectangles_are_the_exact_cell_squares() {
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
        let mut ridges = 0;
        for _ in 0..4000 {
            let p = map.to_world(next() * w, next() * h);
            let pv = Vector2::new(p[0], p[1]);
            let mut d_rects = f64::INFINITY;
            let ob = sc.scene.obstacles().next().unwrap();
            ob.for_each_part(&mut |r| d_rects = d_rects.min(r.signed_distance(&pv)));
            let q = exact.query(p, f64::INFINITY);
            assert_eq!(ob.signed_distance(&pv), q.distance, "{name} {p:?}");
            assert_eq!(
                ob.signed_distance_below(&pv, 0.5).min(0.5),
                q.distance.min(0.5)
            );
            let (level, grad) = ob.level_and_gradient(&pv);
            assert_eq!(level, q.distance.max(0.0).powi(2));
            if q.distance > 1e-3 {
                let s = 1e-7;
                let fd = Vector2::new(
                    ob.level(&(pv + Vector2::x() * s)) - ob.level(&(pv - Vector2::x() * s)),
                    ob.level(&(pv + Vector2::y() * s)) - ob.level(&(pv - Vector2::y() * s)),
                ) / (2.0 * s);
                // Off the ridges (two nearest points) the gradient is the derivative.
                if (fd - grad).norm() > 1e-4 * (1.0 + grad.norm()) {
                    ridges += 1;
                }
            }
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
        assert!(
            ridges < 20,
            "{name}: gradient off at {ridges} of 4000 points"
        );
    }
}

/// The planner's clearance grid over each shipped map (the office and the warehouse of
/// yaw 0 by the map's whole-grid distance, the maze of yaw 0.5 node by node) equals
/// the plain loop of capped queries, node by node, bit for bit.
#[test]
fn plan_clearance_of_a_map_is_the_per_node_query() {
    use asgism_nav::grid::{clearance, GridSpec};
    for name in ["office", "maze", "warehouse"] {
        let sc = scenario::load(&maps_dir().join(format!("{name}.toml")), &[]).unwrap();
        let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
        let spec = GridSpec::covering(&obs, &[sc.scene.start, sc.scene.goal], 3.0, 0.05, 4_000_000);
        let cap = 0.95;
        let grid = clearance(&obs, &spec, cap);
        let mut below = 0;
        for (k, &c) in grid.iter().enumerate() {
            let x = spec.node_at(k);
            let plain = obs
                .iter()
                .fold(cap, |c, o| c.min(o.signed_distance_below(&x, c)));
            assert_eq!(c.to_bits(), plain.to_bits(), "{name}: node {k} at {x:?}");
            below += usize::from(c < cap);
        }
        assert!(
            below > spec.len() / 10,
            "{name}: {below} of {} below the cap",
            spec.len()
        );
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
    // Cells (0, 2) (top-left) and (3, 0) (bottom-right): two unit squares, one map.
    assert_eq!(sc.scene.penalties.len(), 1);
    let mut parts = 0;
    sc.scene.penalties[0]
        .obstacle
        .for_each_part(&mut |_| parts += 1);
    assert_eq!(parts, 2);
    let d0 = sc.scene.penalties[0]
        .obstacle
        .signed_distance(&Vector2::new(10.5, 2.5));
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

/// 50 random start/goal pairs per shipped map, drawn in the free space (the body disc
/// plus asg-ism-safe's margin, 0.3 m, clears every blocked square; the goal at least
/// 2 m from the start): a path exists when an independent 4-connected flood fill over
/// the cell centres with that clearance (exact, `asgism_map::Distance`) joins them.
/// asg-ism-safe must reach the goal in ≥ 99 % of the pairs with a path, report
/// `no_path` for the others, and never collide. About a minute of CPU:
/// `cargo test --release -p asgism-sim --test maps -- --ignored`.
#[test]
#[ignore]
fn random_pairs_on_maps() {
    use rayon::prelude::*;
    let keep_out = 0.3;
    let mut lines = Vec::new();
    let (mut with_path, mut reached, mut no_path_ok, mut none, mut collisions) = (0, 0, 0, 0, 0);
    for name in ["office", "maze", "warehouse"] {
        let base = scenario::load(&maps_dir().join(format!("{name}.toml")), &[]).unwrap();
        let map = asgism_map::load(&maps_dir().join(format!("{name}.yaml"))).unwrap();
        let dist = Distance::new(&map, Unknown::Occupied);
        let (w, h) = (map.width, map.height);
        let ok: Vec<bool> = (0..w * h)
            .map(|k| {
                dist.query(map.centre(k % w, k / w), keep_out + 0.1)
                    .distance
                    >= keep_out
            })
            .collect();
        // Flood-fill components over the cell centres that clear keep_out.
        let mut comp = vec![usize::MAX; w * h];
        let mut n_comp = 0;
        for s in 0..w * h {
            if !ok[s] || comp[s] != usize::MAX {
                continue;
            }
            let mut stack = vec![s];
            comp[s] = n_comp;
            while let Some(k) = stack.pop() {
                let (i, j) = (k % w, k / w);
                let mut push = |n: usize| {
                    if ok[n] && comp[n] == usize::MAX {
                        comp[n] = n_comp;
                        stack.push(n);
                    }
                };
                if i > 0 {
                    push(k - 1)
                }
                if i + 1 < w {
                    push(k + 1)
                }
                if j > 0 {
                    push(k - w)
                }
                if j + 1 < h {
                    push(k + w)
                }
            }
            n_comp += 1;
        }
        // Cells whose centre clears keep_out + 0.05 m (a start must clear keep_out).
        let cand: Vec<usize> = (0..w * h)
            .filter(|&k| dist.query(map.centre(k % w, k / w), 1.0).distance >= keep_out + 0.05)
            .collect();
        let mut state = 0x26u64 ^ name.len() as u64;
        let mut pick = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            cand[((state >> 11) as usize) % cand.len()]
        };
        let mut pairs = Vec::new();
        while pairs.len() < 50 {
            let (a, b) = (pick(), pick());
            let (pa, pb) = (map.centre(a % w, a / w), map.centre(b % w, b / w));
            if (pa[0] - pb[0]).hypot(pa[1] - pb[1]) >= 2.0 {
                pairs.push((pa, pb, comp[a] == comp[b]));
            }
        }
        let results: Vec<_> = pairs
            .par_iter()
            .map(|&(pa, pb, path)| {
                let mut f = base.file.clone();
                f.start.x = pa[0];
                f.start.y = pa[1];
                f.goal.x = pb[0];
                f.goal.y = pb[1];
                f.simulation.duration = 200.0;
                let sc = scenario::validate(f, name).unwrap();
                let s = run(
                    &sc,
                    RunOptions {
                        record: false,
                        ..RunOptions::default()
                    },
                )
                .summary;
                (path, s.reached, s.status, s.collisions, pa, pb)
            })
            .collect();
        for (path, r, status, c, pa, pb) in results {
            collisions += c;
            if path {
                with_path += 1;
                reached += usize::from(r);
                if !r {
                    lines.push(format!("{name}: not reached {pa:?} -> {pb:?}: {status:?}"));
                }
            } else {
                none += 1;
                if status == asgism_sim::Status::NoPath {
                    no_path_ok += 1;
                } else {
                    lines.push(format!("{name}: no path but {status:?} {pa:?} -> {pb:?}"));
                }
            }
        }
    }
    eprintln!(
        "pairs with a path {with_path}, reached {reached}; without {none}, no_path {no_path_ok}; collisions {collisions}\n{}",
        lines.join("\n")
    );
    assert_eq!(collisions, 0);
    assert!(
        reached as f64 >= 0.99 * with_path as f64,
        "{reached} of {with_path}"
    );
    assert_eq!(no_path_ok, none);
}

/// A campaign whose base scenario has a map: `map.yaml` is relative to the scenario's
/// file, not to the campaign's or the working directory.
#[test]
fn a_campaign_may_use_a_map_scene() {
    let d = std::env::temp_dir().join(format!("asgism-maps-sweep-{}", std::process::id()));
    let scene = maps_dir().join("maze.toml");
    let f = write(
        &d,
        "c.toml",
        &format!(
            "scenario = \"{}\"\ncontrollers = [\"asg-ism-safe\"]\nsamples = 2\n[plant]\nm_c = {{ rel = 0.3 }}\n",
            scene.display()
        ),
    );
    let c = asgism_sim::sweep::Campaign::load(&f).unwrap_or_else(|e| panic!("{e}"));
    let direct = scenario::load(&scene, &[]).unwrap();
    assert_eq!(c.base.scene, direct.scene);
    assert!(matches!(
        c.base.scene.penalties[..],
        [Penalty {
            obstacle: Obstacle::Map(_),
            ..
        }]
    ));
    let _ = std::fs::remove_dir_all(&d);
}

/// `[free_space]`: a campaign over a map scene draws each sample's start and goal in
/// the scene's free space (exact distance to every cell square ≥ the clearance, ≥
/// `min_distance` apart, different in every sample, in the `samples.csv` columns and
/// in the sample's scenario), and asg-ism-safe reaches the goal of each sample that
/// has a path without a collision. Conflicting or bad settings are one-line errors.
#[test]
fn a_campaign_draws_starts_and_goals_in_a_map_free_space() {
    let d = std::env::temp_dir().join(format!("asgism-maps-free-{}", std::process::id()));
    let scene = maps_dir().join("office.toml");
    let text = |extra: &str| {
        format!(
            "scenario = \"{}\"\ncontrollers = [\"asg-ism-safe\"]\nsamples = 4\n{extra}",
            scene.display()
        )
    };
    let f = write(
        &d,
        "c.toml",
        &text("[free_space]\nclearance = 0.35\nmin_distance = 3.0\n"),
    );
    let c = asgism_sim::sweep::Campaign::load(&f).unwrap_or_else(|e| panic!("{e}"));
    let cols = c.value_columns();
    for k in ["start.x", "start.y", "goal.x", "goal.y"] {
        assert!(cols.iter().any(|n| n == k), "{k} in {cols:?}");
    }
    let obs: Vec<Obstacle> = c.base.scene.obstacles().copied().collect();
    let mut seen = Vec::new();
    let mut reached = 0;
    for i in 0..4 {
        let s = c.sample(i);
        let (a, b) = (s.start.0, s.goal);
        for p in [a, b] {
            let clear = obs
                .iter()
                .map(|o| o.signed_distance(&p))
                .fold(f64::INFINITY, f64::min);
            assert!(clear >= 0.35, "sample {i}: {p:?} clears by {clear}");
        }
        assert!((a - b).norm() >= 3.0, "sample {i}: {a:?} {b:?}");
        assert!(!seen.contains(&(a, b)), "sample {i} repeats");
        seen.push((a, b));
        let value = |k: &str| s.values.iter().find(|(n, _)| n == k).unwrap().1;
        assert_eq!([value("start.x"), value("start.y")], [a.x, a.y]);
        assert_eq!([value("goal.x"), value("goal.y")], [b.x, b.y]);
        let sc = c.scenario_for(&s, 0);
        assert_eq!((sc.scene.start, sc.scene.goal), (a, b));
        if s.path.exists() {
            let r = run(
                &sc,
                RunOptions {
                    record: false,
                    ..RunOptions::default()
                },
            );
            assert!(r.summary.reached, "sample {i}: {:?}", r.summary.status);
            assert_eq!(r.summary.collisions, 0, "sample {i}");
            reached += 1;
        }
    }
    assert!(reached >= 2, "{reached} samples with a path");
    for (extra, field) in [
        ("[free_space]\nclearance = 0\n", "free_space.clearance"),
        (
            "[free_space]\nmin_distance = -1\n",
            "free_space.min_distance",
        ),
        (
            "[free_space]\nregion = [[1, 0], [0, 1]]\n",
            "free_space.region",
        ),
        (
            "[start]\nx = { uniform = [0, 1] }\n[free_space]\n",
            "free_space",
        ),
    ] {
        let f = write(&d, "bad.toml", &text(extra));
        let e = asgism_sim::sweep::Campaign::load(&f)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field) && !e.contains('\n'), "{extra}: {e}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
