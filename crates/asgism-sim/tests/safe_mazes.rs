//! No deadlock in passages a little wider than the body disc plus margin (issue #23,
//! item 2; the argument: `docs/safe-variant.md`, "Passages").
//!
//! Random layouts — perfect mazes (corridors 0.7–1.2 m, walls 0.02–0.5 m thick),
//! square spirals, and rooms whose only way in is a door or a channel (0.65–1.0 m wide,
//! 0.02–3 m deep) — all at random offsets to the planning grid. Among the layouts in
//! which the independent flood fill (`asgism_nav::reach::path_exists`, 0.02 m grid)
//! finds a path for the disc `r + m = 0.3 m`, asg-ism-safe must never collide and never
//! end `no_path`, and reach the goal in all of them (the 36) or at least 99.5 % (the
//! 360: issue #23's criterion); plan-track (its own disc 0.35 m) must never collide.
//!
//! `cargo test --release -p asgism-sim --test safe_mazes -- --nocapture` (36 layouts);
//! `cargo test --release -p asgism-sim --test safe_mazes -- --ignored --nocapture`
//! (360 layouts).

mod safe_common;

use asgism_nav::reach::path_exists;
use asgism_sim::metrics::Status;
use asgism_sim::run::{run, RunOptions};
use asgism_sim::scenario;
use nalgebra::Vector2;
use std::fmt::Write;

/// Half-range of the random start headings (rad): 3.14, the range the numbers in
/// `docs/safe-variant.md` were drawn with (not π, which would redraw every layout).
#[allow(clippy::approx_constant)]
const HEADING: f64 = 3.14;

/// A small deterministic generator (64-bit LCG, top 53 bits).
struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
    fn below(&mut self, n: usize) -> usize {
        ((self.uniform(0.0, 1.0) * n as f64) as usize).min(n - 1)
    }
}

/// An axis-aligned rectangle `[x0, x1] × [y0, y1]` (m).
type Rect = [f64; 4];

/// A layout: walls, start `(x, y, heading)`, goal, horizon (s), and a label.
struct Layout {
    label: String,
    walls: Vec<Rect>,
    start: (f64, f64, f64),
    goal: (f64, f64),
    duration: f64,
}

/// The walls of an `n × n` maze of pitch `c + w` from `origin` whose open passages
/// join the consecutive cells of `order` (cell = `j·n + i`) or, for `None`, of a
/// random spanning tree (depth-first backtracker).
fn maze_walls(n: usize, c: f64, w: f64, o: (f64, f64), rng: &mut Lcg, spiral: bool) -> Vec<Rect> {
    let pitch = c + w;
    // open_v[j][i]: no wall at x = i·pitch between cells (i−1, j) and (i, j).
    let mut open_v = vec![vec![false; n + 1]; n];
    let mut open_h = vec![vec![false; n]; n + 1];
    let join = |a: usize, b: usize, ov: &mut Vec<Vec<bool>>, oh: &mut Vec<Vec<bool>>| {
        let (ai, aj, bi, bj) = (a % n, a / n, b % n, b / n);
        if aj == bj {
            ov[aj][ai.max(bi)] = true;
        } else {
            oh[aj.max(bj)][ai] = true;
        }
    };
    if spiral {
        // Cells in spiral order from (0, 0) inwards.
        let (mut lo, mut hi) = (0isize, n as isize - 1);
        let mut order = Vec::new();
        while lo <= hi {
            for i in lo..=hi {
                order.push((i, lo));
            }
            for j in lo + 1..=hi {
                order.push((hi, j));
            }
            if lo < hi {
                for i in (lo..hi).rev() {
                    order.push((i, hi));
                }
                for j in (lo + 1..hi).rev() {
                    order.push((lo, j));
                }
            }
            lo += 1;
            hi -= 1;
        }
        for k in 1..order.len() {
            let a = order[k - 1].1 as usize * n + order[k - 1].0 as usize;
            let b = order[k].1 as usize * n + order[k].0 as usize;
            join(a, b, &mut open_v, &mut open_h);
        }
    } else {
        let mut seen = vec![false; n * n];
        let mut stack = vec![0usize];
        seen[0] = true;
        while let Some(&k) = stack.last() {
            let (i, j) = (k % n, k / n);
            let mut nb = Vec::new();
            if i > 0 && !seen[k - 1] {
                nb.push(k - 1);
            }
            if i + 1 < n && !seen[k + 1] {
                nb.push(k + 1);
            }
            if j > 0 && !seen[k - n] {
                nb.push(k - n);
            }
            if j + 1 < n && !seen[k + n] {
                nb.push(k + n);
            }
            if nb.is_empty() {
                stack.pop();
                continue;
            }
            let m = nb[rng.below(nb.len())];
            seen[m] = true;
            join(k, m, &mut open_v, &mut open_h);
            stack.push(m);
        }
    }
    let mut walls = Vec::new();
    let h = w / 2.0;
    for (j, row) in open_v.iter().enumerate() {
        for (i, &open) in row.iter().enumerate() {
            if !open {
                let x = o.0 + i as f64 * pitch;
                let y = o.1 + j as f64 * pitch;
                walls.push([x - h, x + h, y - h, y + pitch + h]);
            }
        }
    }
    for (j, row) in open_h.iter().enumerate() {
        for (i, &open) in row.iter().enumerate() {
            if !open {
                let x = o.0 + i as f64 * pitch;
                let y = o.1 + j as f64 * pitch;
                walls.push([x - h, x + pitch + h, y - h, y + h]);
            }
        }
    }
    walls
}

fn maze(rng: &mut Lcg, spiral: bool) -> Layout {
    let n = if spiral { 4 } else { 4 + rng.below(2) };
    let c = rng.uniform(0.7, 1.2);
    let w = rng.uniform(0.02, 0.5);
    let o = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
    let walls = maze_walls(n, c, w, o, rng, spiral);
    let pitch = c + w;
    let centre = |i: usize, j: usize| {
        (
            o.0 + (i as f64 + 0.5) * pitch,
            o.1 + (j as f64 + 0.5) * pitch,
        )
    };
    let s = centre(0, 0);
    let g = if spiral {
        centre(n / 2 - (1 - n % 2), n / 2)
    } else {
        centre(n - 1, n - 1)
    };
    Layout {
        label: format!(
            "{} n={n} corridor={c:.3} wall={w:.3} offset=({:.3},{:.3})",
            if spiral { "spiral" } else { "maze" },
            o.0,
            o.1
        ),
        walls,
        start: (s.0, s.1, rng.uniform(-HEADING, HEADING)),
        goal: g,
        duration: 40.0 + 4.0 * (n * n) as f64,
    }
}

/// A closed box of two rooms joined only by a door of width `g` in a dividing wall of
/// thickness `t` (a channel when thick); the start in the left room, the goal in the
/// right one.
fn door(rng: &mut Lcg) -> Layout {
    let g = rng.uniform(0.65, 1.0);
    let t = if rng.uniform(0.0, 1.0) < 0.5 {
        rng.uniform(0.02, 0.5)
    } else {
        rng.uniform(0.5, 3.0)
    };
    let o = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
    let (wl, wr, hgt) = (
        rng.uniform(2.0, 4.0),
        rng.uniform(2.0, 4.0),
        rng.uniform(3.0, 5.0),
    );
    let b = 0.2;
    let (x0, y0) = o;
    let xd = x0 + wl;
    let x1 = xd + t + wr;
    let y1 = y0 + hgt;
    let yd = rng.uniform(y0 + 0.4, y1 - 0.4 - g);
    let walls = vec![
        [x0 - b, x1 + b, y0 - b, y0],
        [x0 - b, x1 + b, y1, y1 + b],
        [x0 - b, x0, y0, y1],
        [x1, x1 + b, y0, y1],
        [xd, xd + t, y0, yd],
        [xd, xd + t, yd + g, y1],
    ];
    let s = (
        rng.uniform(x0 + 0.5, xd - 0.5),
        rng.uniform(y0 + 0.5, y1 - 0.5),
    );
    let gl = (
        rng.uniform(xd + t + 0.5, x1 - 0.5),
        rng.uniform(y0 + 0.5, y1 - 0.5),
    );
    Layout {
        label: format!(
            "door width={g:.3} depth={t:.3} at y={yd:.3} offset=({:.3},{:.3})",
            o.0, o.1
        ),
        walls,
        start: (s.0, s.1, rng.uniform(-HEADING, HEADING)),
        goal: gl,
        duration: 90.0,
    }
}

fn toml(l: &Layout, kind: &str) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "name = \"layout\"\n[start]\nx = {}\ny = {}\nheading = {}\n[goal]\nx = {}\ny = {}\ntolerance = 0.5\n\
         [cost]\nchi = 0.0\n[simulation]\nduration = {}\nfootprint_radius = 0.2\nstop_at_goal = true\n\
         [controller]\nkind = \"{kind}\"",
        l.start.0, l.start.1, l.start.2, l.goal.0, l.goal.1, l.duration
    )
    .unwrap();
    for r in &l.walls {
        writeln!(
            s,
            "[[obstacles]]\nkind = \"polygon\"\nhalf_planes = [[1.0, 0.0, {}], [-1.0, 0.0, {}], [0.0, 1.0, {}], [0.0, -1.0, {}]]",
            r[1], -r[0], r[3], -r[2]
        )
        .unwrap();
    }
    s
}

/// One layout for both controllers: `(path exists, safe collision-free and no false
/// no_path, safe reached, plan-track ok, line)`.
fn check(l: &Layout) -> (bool, bool, bool, bool, String) {
    let sc = scenario::from_str(&toml(l, "asg-ism-safe"), "layout", &[]).unwrap();
    let obs: Vec<_> = sc.scene.obstacles().copied().collect();
    let s = Vector2::new(l.start.0, l.start.1);
    let g = Vector2::new(l.goal.0, l.goal.1);
    let exists = path_exists(&obs, &s, &g, 0.3, 0.02, 3.0).exists();
    let safe = run(&sc, RunOptions::default()).summary;
    let sc = scenario::from_str(&toml(l, "plan-track"), "layout", &[]).unwrap();
    let pt = run(&sc, RunOptions::default()).summary;
    let safe_ok = safe.collisions == 0
        && safe.min_clearance > 0.0
        && (!exists || safe.status != Status::NoPath);
    let pt_ok = pt.collisions == 0 && pt.min_clearance > 0.0;
    let line = format!(
        "{}: path {exists}; asg-ism-safe {:?} reached {} clearance {:.3} collisions {}; plan-track {:?} reached {} clearance {:.3} collisions {}",
        l.label,
        safe.status,
        safe.reached,
        safe.min_clearance,
        safe.collisions,
        pt.status,
        pt.reached,
        pt.min_clearance,
        pt.collisions
    );
    (exists, safe_ok, safe.reached, pt_ok, line)
}

/// `per_kind` layouts of each kind from `seed`: no collision of either controller, no
/// false `no_path`, and asg-ism-safe reaches at least `min_rate` of the layouts with a
/// path.
fn campaign(per_kind: usize, seed: u64, min_rate: f64) {
    let mut rng = Lcg(seed);
    let mut layouts = Vec::new();
    for _ in 0..per_kind {
        layouts.push(maze(&mut rng, false));
        layouts.push(maze(&mut rng, true));
        layouts.push(door(&mut rng));
    }
    let results: Vec<(bool, bool, bool, bool, String)> =
        safe_common::on_two_threads(&layouts, check);
    let with_path = results.iter().filter(|r| r.0).count();
    let reached = results.iter().filter(|r| r.0 && r.2).count();
    let mut bad = Vec::new();
    for r in &results {
        println!("{}", r.4);
        if !r.1 || !r.3 {
            bad.push(r.4.clone());
        } else if r.0 && !r.2 {
            println!("not reached: {}", r.4);
        }
    }
    println!(
        "{} layouts, {with_path} with a path for the 0.3 m disc, asg-ism-safe reached {reached}; failures: {}",
        results.len(),
        bad.len()
    );
    if (reached as f64) < min_rate * with_path as f64 {
        bad.push(format!("reached {reached} of {with_path}"));
    }
    assert!(bad.is_empty(), "failures:\n{}", bad.join("\n"));
}

#[test]
fn mazes_spirals_and_doors() {
    campaign(12, 23, 1.0);
}

#[test]
#[ignore]
fn mazes_spirals_and_doors_360() {
    campaign(120, 2323, 0.995);
}

/// The layout of the 360 in which plan-track's fixed 0.6 m look-ahead cut a U-turn
/// around a wall's end (round 2: body clearance −0.016 m): with the regulated pure
/// pursuit it keeps clear, and asg-ism-safe still reaches.
#[test]
fn the_u_turn_plan_track_cut() {
    let mut rng = Lcg(2323);
    let mut found = None;
    for _ in 0..120 {
        let l = maze(&mut rng, false);
        let _ = maze(&mut rng, true);
        let _ = door(&mut rng);
        if l.label.contains("corridor=0.881 wall=0.136") {
            found = Some(l);
            break;
        }
    }
    let l = found.expect("the layout is among the 360");
    let run_with = |sets: &[(&str, &str)]| {
        let sets: Vec<(String, String)> = sets
            .iter()
            .map(|(k, v)| (format!("controller.plan_track.{k}"), v.to_string()))
            .collect();
        let sc = scenario::from_str(&toml(&l, "plan-track"), "layout", &sets).unwrap();
        run(&sc, RunOptions::default()).summary
    };
    // Round 1's law: a fixed 0.6 m look-ahead, no regulation (the arc check cannot
    // shorten a look-ahead whose bounds coincide). Printed, not asserted: whether it
    // collides depends on the plan too.
    let fixed = run_with(&[
        ("min_look_ahead", "0.6"),
        ("min_turn_radius", "0"),
        ("proximity_distance", "0"),
        ("min_speed", "0"),
    ]);
    let s = run_with(&[]);
    println!(
        "{}: plan-track, fixed 0.6 m look-ahead: clearance {:.3} collisions {}; regulated: {:?} reached {} clearance {:.3} collisions {}",
        l.label, fixed.min_clearance, fixed.collisions, s.status, s.reached, s.min_clearance, s.collisions
    );
    assert!(s.collisions == 0 && s.min_clearance > 0.0);
}
