//! Dense clutter of small circles (issue #23, "What it must show", item 2): hundreds of
//! circles of radius 0.05–0.1 m laid along walls with gaps, like the 300 published
//! cluttered worlds the issue names (cylinders of radius 0.075 m, 0.15 m apart: the
//! BARN worlds, Perille et al. 2020, of which `scenarios/hard/cylinder-field.toml` is
//! one).
//!
//! Two seeded generators, both at random offsets to the planning grid:
//!
//! * **cellular** — BARN-like: a box of cylinders on a 0.15 m lattice (closed at the
//!   bottom, open at the top, two or three columns thick at the sides), a free corridor
//!   at the start and a field of clutter grown by a cellular automaton (random fill,
//!   smoothing passes); the goal beyond the open top;
//! * **rooms** — a walled box of circles (gaps between them under 0.15 m), one to three
//!   internal walls of circles (tilted up to 0.25 rad) each with one or two gaps of
//!   0.3–1.3 m, and 10–40 loose circles.
//!
//! Whether a path exists is decided by an independent flood fill written here
//! ([`flood`]: a 0.02 m grid of nodes, exact circle distances, each 4-neighbour edge
//! tested exactly against every circle) for the body disc plus the design margin,
//! `r + m = 0.3 m`, and, for the planner's documented slack (a passage of width
//! `≥ 2(r + m) + h` is open, `h = 0.05 m`), for `0.325 m`. Asserted, per world:
//! asg-ism-safe and plan-track never collide; asg-ism-safe ends `no_path` only where the
//! 0.325 m fill finds no path; and it reaches at least 99.5 % of the worlds in which
//! the 0.325 m fill finds one. Worlds whose narrowest passage lies between the two
//! ("marginal": a path for 0.3 m but not for 0.325 m) may end either way and are
//! counted.
//!
//! `cargo test --release -p asgism-sim --test safe_clutter -- --nocapture` (24 worlds);
//! `cargo test --release -p asgism-sim --test safe_clutter -- --ignored --nocapture`
//! (300 worlds). The numbers are in `docs/safe-variant.md`, "Dense clutter".

mod safe_common;

use asgism_core::control::asg_ism_safe::NavField;
use asgism_core::control::asg_ism_safe::{safety_filter, AsgIsmSafeParams};
use asgism_core::Controller;
use asgism_core::Obstacle;
use asgism_sim::controllers::plan_track::{PlanTrackController, Spec};
use asgism_sim::metrics::{Status, Summary};
use asgism_sim::run::{run, RunOptions};
use asgism_sim::scenario;
use nalgebra::Vector2;
use safe_common::Lcg;
use std::collections::HashMap;
use std::f64::consts::{FRAC_PI_2, PI};
use std::fmt::Write;

/// A circle `(x, y, radius)` (m).
type Circle = (f64, f64, f64);

/// A world: circles, start `(x, y, heading)`, goal, horizon (s), label.
struct World {
    label: String,
    circles: Vec<Circle>,
    start: (f64, f64, f64),
    goal: (f64, f64),
    duration: f64,
}

/// Uniform integer in `lo..=hi`.
fn int(rng: &mut Lcg, lo: usize, hi: usize) -> usize {
    (lo + (rng.uniform(0.0, 1.0) * (hi - lo + 1) as f64) as usize).min(hi)
}

/// A BARN-like world: `30 × 64` lattice cells of 0.15 m, the side columns and the
/// bottom row walls, rows `0..30` a free corridor (the start), rows `30..64` clutter by
/// a cellular automaton; the goal 3.4 m above the open top.
fn cellular(rng: &mut Lcg) -> World {
    const NX: usize = 30;
    const NY: usize = 64;
    const FREE_ROWS: usize = 30;
    let pitch = 0.15;
    let radius = rng.uniform(0.05, 0.1);
    let fill = rng.uniform(0.08, 0.25);
    let passes = int(rng, 1, 4);
    let (ox, oy) = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
    let mut occ = vec![vec![false; NX]; NY];
    for row in occ.iter_mut().skip(FREE_ROWS) {
        for c in row.iter_mut() {
            *c = rng.uniform(0.0, 1.0) < fill;
        }
    }
    // Smoothing (cave generation): a cell with ≥ 5 of its 8 neighbours occupied fills,
    // one with ≤ 1 clears.
    for _ in 0..passes {
        let prev = occ.clone();
        for j in FREE_ROWS..NY {
            for i in 0..NX {
                let mut n = 0;
                for dj in -1i32..=1 {
                    for di in -1i32..=1 {
                        let (a, b) = (i as i32 + di, j as i32 + dj);
                        if (di, dj) != (0, 0)
                            && (0..NX as i32).contains(&a)
                            && (FREE_ROWS as i32..NY as i32).contains(&b)
                            && prev[b as usize][a as usize]
                        {
                            n += 1;
                        }
                    }
                }
                if n >= 5 {
                    occ[j][i] = true;
                } else if n <= 1 {
                    occ[j][i] = false;
                }
            }
        }
    }
    // The walls: the bottom row, one column at each side plus a second one in random
    // stretches (as in the published worlds).
    for (j, row) in occ.iter_mut().enumerate() {
        row[0] = true;
        row[NX - 1] = true;
        if j == 0 {
            row.iter_mut().for_each(|c| *c = true);
        }
    }
    for side in [1, NX - 2] {
        let mut j = 0;
        while j < NY {
            let len = int(rng, 2, 12);
            if rng.uniform(0.0, 1.0) < 0.4 {
                for row in occ.iter_mut().skip(j).take(len) {
                    row[side] = true;
                }
            }
            j += len;
        }
    }
    let mut circles = Vec::new();
    for (j, row) in occ.iter().enumerate() {
        for (i, &c) in row.iter().enumerate() {
            if c {
                circles.push((
                    ox + (i as f64 + 0.5) * pitch,
                    oy + (j as f64 + 0.5) * pitch,
                    radius,
                ));
            }
        }
    }
    let cx = ox + 0.5 * NX as f64 * pitch;
    World {
        label: format!(
            "cellular radius={radius:.3} fill={fill:.3} passes={passes} circles={} offset=({ox:.3},{oy:.3})",
            circles.len()
        ),
        circles,
        start: (cx, oy + 3.0, FRAC_PI_2 + rng.uniform(-0.5, 0.5)),
        goal: (cx, oy + NY as f64 * pitch + 3.4),
        duration: 80.0,
    }
}

/// Circles of radius `r` at pitch `p` along the segment `a → b`, leaving out the gaps
/// `(s, width)`: every circle whose disc comes within `width/2` of the point at arc
/// length `s` is dropped, so that the opening between the discs is at least `width`.
fn wall(a: (f64, f64), b: (f64, f64), r: f64, p: f64, gaps: &[(f64, f64)], out: &mut Vec<Circle>) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt();
    let n = (len / p).floor() as usize;
    for k in 0..=n {
        let s = k as f64 * p;
        if gaps.iter().any(|&(g, w)| (s - g).abs() < 0.5 * w + r) {
            continue;
        }
        out.push((a.0 + dx * s / len, a.1 + dy * s / len, r));
    }
}

/// A walled box of circles with internal walls with gaps and loose clutter.
fn rooms(rng: &mut Lcg) -> World {
    let (w, h) = (rng.uniform(4.0, 7.0), rng.uniform(6.0, 10.0));
    let (ox, oy) = (rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
    let rw = rng.uniform(0.05, 0.1);
    let pw = 2.0 * rw + rng.uniform(0.0, 0.15);
    let mut circles = Vec::new();
    let c = [(ox, oy), (ox + w, oy), (ox + w, oy + h), (ox, oy + h)];
    for k in 0..4 {
        wall(c[k], c[(k + 1) % 4], rw, pw, &[], &mut circles);
    }
    let walls = int(rng, 1, 3);
    let mut widths = Vec::new();
    // Centres of the gaps: the loose clutter keeps 0.5 m from them in most worlds, so
    // that the gaps' widths decide whether a path exists.
    let mut openings = Vec::new();
    for k in 0..walls {
        let y = oy + h * (k as f64 + 1.0) / (walls as f64 + 1.0) + rng.uniform(-0.3, 0.3);
        let tilt = rng.uniform(-0.25, 0.25);
        let r = rng.uniform(0.05, 0.1);
        let p = 2.0 * r + rng.uniform(0.0, 0.15);
        // From the left wall to the right one (through the tilt the ends stay inside).
        let half = 0.5 * w - 2.0 * pw;
        let (xm, dy) = (ox + 0.5 * w, half * tilt.tan());
        let (a, b) = ((xm - half, y - dy), (xm + half, y + dy));
        let len = 2.0 * half / tilt.cos();
        let ngaps = int(rng, 1, 2);
        let mut gaps = Vec::new();
        for _ in 0..ngaps {
            let g = rng.uniform(0.3, 1.3);
            // Away from the wall's ends, where the closing pieces would narrow it.
            let at = rng.uniform(0.5 * g + 0.3, len - 0.5 * g - 0.3);
            gaps.push((at, g));
            openings.push((a.0 + (b.0 - a.0) * at / len, a.1 + (b.1 - a.1) * at / len));
            widths.push(g);
        }
        wall(a, b, r, p, &gaps, &mut circles);
        // Close the ends against the side walls.
        wall((ox, a.1), a, rw, pw, &[], &mut circles);
        wall(b, (ox + w, b.1), rw, pw, &[], &mut circles);
    }
    let start = (
        rng.uniform(ox + 0.6, ox + w - 0.6),
        oy + rng.uniform(0.5, 0.8),
        rng.uniform(-PI, PI),
    );
    let goal = (
        rng.uniform(ox + 0.6, ox + w - 0.6),
        oy + h - rng.uniform(0.5, 0.8),
    );
    let loose = int(rng, 10, 40);
    let guard = rng.uniform(0.0, 1.0) < 0.8;
    let mut placed = 0;
    while placed < loose {
        let (x, y, r) = (
            rng.uniform(ox + 0.2, ox + w - 0.2),
            rng.uniform(oy + 0.2, oy + h - 0.2),
            rng.uniform(0.05, 0.1),
        );
        let far = |p: (f64, f64), k: f64| (x - p.0).hypot(y - p.1) - r > k;
        if far((start.0, start.1), 0.45)
            && far(goal, 0.45)
            && (!guard || openings.iter().all(|&o| far(o, 0.5)))
        {
            circles.push((x, y, r));
            placed += 1;
        }
    }
    // Internal walls may pass near the start or the goal: drop those circles (the
    // scenario check needs the start's disc plus margin clear, and a goal inside a wall
    // is not a test of the controller).
    circles.retain(|&(x, y, r)| {
        (x - start.0).hypot(y - start.1) - r > 0.4 && (x - goal.0).hypot(y - goal.1) - r > 0.4
    });
    World {
        label: format!(
            "rooms {w:.2}x{h:.2} walls={walls} gaps={:?} circles={} offset=({ox:.3},{oy:.3})",
            widths
                .iter()
                .map(|g| (g * 1000.0).round() / 1000.0)
                .collect::<Vec<_>>(),
            circles.len()
        ),
        circles,
        start,
        goal,
        duration: 100.0,
    }
}

fn toml(wd: &World, kind: &str) -> String {
    let mut s = String::new();
    writeln!(
        s,
        "name = \"clutter\"\n[start]\nx = {}\ny = {}\nheading = {}\n[goal]\nx = {}\ny = {}\ntolerance = 0.5\n\
         [cost]\nchi = 0.0\n[simulation]\nduration = {}\nfootprint_radius = 0.2\nstop_at_goal = true\n\
         [controller]\nkind = \"{kind}\"",
        wd.start.0, wd.start.1, wd.start.2, wd.goal.0, wd.goal.1, wd.duration
    )
    .unwrap();
    for &(x, y, r) in &wd.circles {
        writeln!(
            s,
            "[[obstacles]]\nkind = \"circle\"\ncenter = [{x}, {y}]\nradius = {r}"
        )
        .unwrap();
    }
    s
}

/// Squared distance from `c` to the segment `a b`.
fn seg_dist2(a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((c.0 - a.0) * dx + (c.1 - a.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (px, py) = (a.0 + t * dx - c.0, a.1 + t * dy - c.1);
    px * px + py * py
}

/// Whether a disc of radius `rad` can move from `start` to `goal` among `circles`:
/// written here apart from the planner. Nodes of a grid of spacing `h` over the scene
/// (1 m around); two 4-neighbours are joined when the disc clears the whole segment
/// between them (its exact distance to every circle's centre `≥ rad + radius`); the
/// start and the goal are joined to their nearest node the same way. Sound for "a path
/// exists"; "none" can be wrong only for a passage narrower than about `2 rad + h`.
fn flood(circles: &[Circle], start: (f64, f64), goal: (f64, f64), rad: f64, h: f64) -> bool {
    let (mut lo, mut hi) = (
        (start.0.min(goal.0), start.1.min(goal.1)),
        (start.0.max(goal.0), start.1.max(goal.1)),
    );
    for &(x, y, r) in circles {
        lo = (lo.0.min(x - r), lo.1.min(y - r));
        hi = (hi.0.max(x + r), hi.1.max(y + r));
    }
    let (x0, y0) = (lo.0 - 1.0, lo.1 - 1.0);
    let nx = ((hi.0 + 1.0 - x0) / h).ceil() as usize + 1;
    let ny = ((hi.1 + 1.0 - y0) / h).ceil() as usize + 1;
    // Buckets of 0.5 m holding every circle whose grown disc (rad + radius) meets them.
    let b = 0.5;
    let key = |p: (f64, f64)| {
        (
            ((p.0 - x0) / b).floor() as i64,
            ((p.1 - y0) / b).floor() as i64,
        )
    };
    let mut buckets: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (k, &(x, y, r)) in circles.iter().enumerate() {
        let g = rad + r;
        let (a, c) = (key((x - g, y - g)), key((x + g, y + g)));
        for i in a.0..=c.0 {
            for j in a.1..=c.1 {
                buckets.entry((i, j)).or_default().push(k);
            }
        }
    }
    let clears = |p: (f64, f64), q: (f64, f64)| {
        let mut near: Vec<usize> = Vec::new();
        for k in [key(p), key(q)] {
            if let Some(v) = buckets.get(&k) {
                near.extend(v);
            }
        }
        near.iter().all(|&k| {
            let (x, y, r) = circles[k];
            seg_dist2(p, q, (x, y)) >= (rad + r) * (rad + r)
        })
    };
    let node = |i: usize, j: usize| (x0 + i as f64 * h, y0 + j as f64 * h);
    let nearest = |p: (f64, f64)| {
        (
            (((p.0 - x0) / h).round() as usize).min(nx - 1),
            (((p.1 - y0) / h).round() as usize).min(ny - 1),
        )
    };
    let (si, sj) = nearest(start);
    let (gi, gj) = nearest(goal);
    if !clears(start, node(si, sj)) || !clears(goal, node(gi, gj)) {
        return false;
    }
    let mut seen = vec![false; nx * ny];
    let mut queue = std::collections::VecDeque::from([(si, sj)]);
    seen[sj * nx + si] = true;
    while let Some((i, j)) = queue.pop_front() {
        if (i, j) == (gi, gj) {
            return true;
        }
        let p = node(i, j);
        let mut next = Vec::with_capacity(4);
        if i > 0 {
            next.push((i - 1, j));
        }
        if i + 1 < nx {
            next.push((i + 1, j));
        }
        if j > 0 {
            next.push((i, j - 1));
        }
        if j + 1 < ny {
            next.push((i, j + 1));
        }
        for (a, c) in next {
            if !seen[c * nx + a] && clears(p, node(a, c)) {
                seen[c * nx + a] = true;
                queue.push_back((a, c));
            }
        }
    }
    false
}

/// The outcome of one world.
struct Row {
    /// A path for the disc `r + m = 0.3 m`, and for `0.325 m` (the planner's slack).
    path: (bool, bool),
    safe: Summary,
    plan_track: Summary,
    line: String,
}

fn check(wd: &World) -> Row {
    let s = (wd.start.0, wd.start.1);
    let path = (
        flood(&wd.circles, s, wd.goal, 0.3, 0.02),
        flood(&wd.circles, s, wd.goal, 0.325, 0.02),
    );
    let go = |kind: &str| {
        let sc = scenario::from_str(&toml(wd, kind), "clutter", &[])
            .unwrap_or_else(|e| panic!("{}: {e}", wd.label));
        run(&sc, RunOptions::default()).summary
    };
    let safe = go("asg-ism-safe");
    let plan_track = go("plan-track");
    let line = format!(
        "{}: path 0.3 {} 0.325 {}; asg-ism-safe {:?} reached {} t {:?} clearance {:.3} collisions {}; plan-track {:?} reached {} clearance {:.3} collisions {}",
        wd.label,
        path.0,
        path.1,
        safe.status,
        safe.reached,
        safe.time_to_goal.map(|t| (t * 100.0).round() / 100.0),
        safe.min_clearance,
        safe.collisions,
        plan_track.status,
        plan_track.reached,
        plan_track.min_clearance,
        plan_track.collisions
    );
    Row {
        path,
        safe,
        plan_track,
        line,
    }
}

/// `n` worlds of each generator from `seed`; the assertions of the module
/// documentation, `min_rate` the share of worlds with a path that must be reached.
fn campaign(n: usize, seed: u64, min_rate: f64) {
    let mut rng = Lcg(seed);
    let mut worlds = Vec::new();
    for _ in 0..n {
        worlds.push(cellular(&mut rng));
        worlds.push(rooms(&mut rng));
    }
    let rows: Vec<Row> = safe_common::on_two_threads(&worlds, check);
    let mut bad = Vec::new();
    let (mut with_path, mut reached, mut marginal, mut marginal_reached) = (0, 0, 0, 0);
    let (mut circles, mut least_safe, mut least_pt) = (0usize, f64::INFINITY, f64::INFINITY);
    for (wd, r) in worlds.iter().zip(&rows) {
        println!("{}", r.line);
        circles = circles.max(wd.circles.len());
        least_safe = least_safe.min(r.safe.min_clearance);
        least_pt = least_pt.min(r.plan_track.min_clearance);
        let collided =
            |s: &Summary| s.collisions > 0 || s.min_clearance.is_nan() || s.min_clearance <= 0.0;
        if collided(&r.safe) {
            bad.push(format!("collision: {}", r.line));
        }
        if collided(&r.plan_track) {
            bad.push(format!("plan-track collision: {}", r.line));
        }
        if r.path.1 {
            with_path += 1;
            reached += r.safe.reached as usize;
            if r.safe.status == Status::NoPath {
                bad.push(format!("false no_path: {}", r.line));
            }
        } else if r.path.0 {
            marginal += 1;
            marginal_reached += r.safe.reached as usize;
        } else if r.safe.reached {
            bad.push(format!("reached without a path: {}", r.line));
        }
    }
    println!(
        "{} worlds (up to {circles} circles): {with_path} with a path for 0.325 m, asg-ism-safe reached {reached}; \
         {marginal} marginal (a path for 0.3 m only), reached {marginal_reached}; \
         least body clearance asg-ism-safe {least_safe:.3} m, plan-track {least_pt:.3} m",
        rows.len()
    );
    if (reached as f64) < min_rate * with_path as f64 {
        bad.push(format!("reached {reached} of {with_path}"));
    }
    assert!(bad.is_empty(), "failures:\n{}", bad.join("\n"));
}

#[test]
fn dense_clutter() {
    campaign(30, 2026, 1.0);
}

#[test]
#[ignore]
fn dense_clutter_300() {
    campaign(150, 300, 0.995);
}

/// The world of [`dense_clutter_300`] whose label starts with `label`.
fn world_of_the_300(label: &str) -> World {
    let mut rng = Lcg(300);
    (0..150)
        .flat_map(|_| [cellular(&mut rng), rooms(&mut rng)])
        .find(|w| w.label.starts_with(label))
        .expect("the world is generated")
}

/// The world of the 300 (seed 300) in which plan-track's path orbited a gap: the
/// descent of the interpolated upwind gradient of `T` circulated near a 0.6 m gap for
/// 110 m of its 122 m (plan-track then wandered there for 100 s, 0.016 m from a
/// circle; on an earlier plan 0.019 m inside one). [`asgism_nav::Plan::extract_path`]
/// now lowers `T` strictly at every point. Premise apart: the path ends at the goal,
/// `T` falls along it, and it is at most twice as long as `T` at the start says; then
/// the result: plan-track reaches the goal without collision.
#[test]
fn the_orbiting_path_world() {
    let wd = world_of_the_300("rooms 6.82x8.16 walls=2 gaps=[1.172, 0.599, 1.057]");
    let sc = scenario::from_str(&toml(&wd, "plan-track"), "clutter", &[]).unwrap();
    let spec = *sc.controller.get::<Spec>().unwrap();
    let obs: Vec<Obstacle> = sc.scene.obstacles().copied().collect();
    let mut c = PlanTrackController::new(
        spec.params,
        sc.nominal,
        &obs,
        sc.scene.goal,
        &[sc.scene.start],
        &spec.plan_params_for(&sc),
    );
    c.reset(0.0, &sc.initial_state());
    let path = c.path();
    assert_eq!(
        path.last(),
        Some(&c.plan().goal()),
        "the path ends at the goal"
    );
    let t: Vec<f64> = path.iter().map(|p| c.plan().eval(p).0).collect();
    // (The goal, joined last, is not a node: its interpolated `T` need not be below
    // the node of its cell that the path reached.)
    let rise = t[..t.len() - 1].windows(2).position(|w| w[1] >= w[0]);
    assert!(
        rise.is_none(),
        "T rises after point {rise:?}: {:?}",
        rise.map(|i| &t[i..i + 2])
    );
    let length: f64 = path.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    println!(
        "path {} points, {length:.2} m, T at the start {:.2}",
        path.len(),
        t[0]
    );
    assert!(length <= 2.0 * t[0], "path {length:.2} m, T {:.2}", t[0]);
    let r = check(&wd);
    println!("{}", r.line);
    assert!(
        r.plan_track.reached && r.plan_track.collisions == 0 && r.plan_track.min_clearance > 0.0
    );
}

/// `(∇d(a)·e, d(a))` by central differences, written here apart from the law.
fn slope(ob: &Obstacle, a: &Vector2<f64>, e: &Vector2<f64>) -> (f64, f64) {
    let h = 1e-6;
    (
        (ob.signed_distance(&(a + e * h)) - ob.signed_distance(&(a - e * h))) / (2.0 * h),
        ob.signed_distance(a),
    )
}

/// The premise of the soundness argument for many simultaneous constraints
/// (`docs/safe-variant.md`, "Dense clutter"), on its own: at poses in dense clutter
/// where every barrier is `≥ 0`, many of them near zero, the filter's output
/// satisfies `c_i·v_cmd ≥ −α h_i` for every obstacle (recomputed here), whatever their
/// number, and its norm stays within `√(1 + κ²) ‖v_ref‖` — a bound that does not
/// grow with the number of clamping constraints (the circulation's sum, unclipped,
/// asked for up to ten times the cruise speed in `cylinder-field.toml`), so the
/// nominal's premise (A2) does not depend on how many constraints are active.
#[test]
fn many_active_constraints_keep_the_filter_sound_and_bounded() {
    let p = AsgIsmSafeParams::default();
    let (k, alpha, infl, kappa) = (p.keep_out(), p.alpha, p.influence(), p.circulation);
    let mut rng = Lcg(77);
    let (mut poses, mut most_clamping, mut most_evaluated, mut second_pass) = (0, 0, 0, 0);
    let mut worst_ratio: f64 = 0.0;
    for w in 0..20 {
        let wd = if w % 2 == 0 {
            cellular(&mut rng)
        } else {
            rooms(&mut rng)
        };
        let obs: Vec<Obstacle> = wd
            .circles
            .iter()
            .map(|&(x, y, r)| Obstacle::Circle {
                center: Vector2::new(x, y),
                radius: r,
                chi: 0.0,
            })
            .collect();
        // Poses next to a circle, on the keep-out or up to 0.05 m outside it, kept
        // where every barrier is ≥ 0.
        let mut tries = 0;
        let mut here = 0;
        while here < 300 && tries < 20_000 {
            tries += 1;
            let &(cx, cy, r) = &wd.circles
                [(rng.uniform(0.0, 1.0) * wd.circles.len() as f64) as usize % wd.circles.len()];
            let ang = rng.uniform(-PI, PI);
            let d = r + k + rng.uniform(0.0, 0.05);
            let a = Vector2::new(cx + d * ang.cos(), cy + d * ang.sin());
            let hs: Vec<f64> = obs.iter().map(|o| o.signed_distance(&a) - k).collect();
            if hs.iter().any(|&h| h < 0.0) {
                continue;
            }
            let th = rng.uniform(-PI, PI);
            let e = Vector2::new(th.cos(), th.sin());
            let sp = rng.uniform(0.0, p.v_max);
            let dir = rng.uniform(-PI, PI);
            let v_ref = Vector2::new(dir.cos(), dir.sin()) * sp;
            let f = safety_filter(&obs, &a, &e, &v_ref, k, alpha, infl, kappa);
            assert!(f.feasible);
            let sigma = e.dot(&f.v);
            let mut clamping = 0;
            for ob in &obs {
                let (gamma, dist) = slope(ob, &a, &e);
                let h = dist - k;
                assert!(
                    gamma * sigma + alpha * h >= -1e-7,
                    "{}: a constraint violated at {a:?}",
                    wd.label
                );
                if h <= infl && gamma * e.dot(&v_ref) + alpha * h < 0.0 {
                    clamping += 1;
                }
            }
            let ratio = f.v.norm() / v_ref.norm().max(1e-12);
            assert!(
                ratio <= (1.0 + kappa * kappa).sqrt() + 1e-9,
                "{}: ‖v_cmd‖/‖v_ref‖ = {ratio} with {clamping} clamping constraints",
                wd.label
            );
            worst_ratio = worst_ratio.max(ratio);
            most_clamping = most_clamping.max(clamping);
            most_evaluated = most_evaluated.max(f.evaluated);
            second_pass += (f.evaluated > 16) as usize;
            here += 1;
            poses += 1;
        }
    }
    println!(
        "{poses} poses: up to {most_clamping} constraints clamping at once, up to {most_evaluated} evaluated \
         ({second_pass} poses past the 16 kept); max ‖v_cmd‖/‖v_ref‖ = {worst_ratio:.4} ≤ √(1 + κ²) = {:.4}",
        (1.0 + kappa * kappa).sqrt()
    );
    // Not vacuous: many constraints at once, and the second pass exercised.
    assert!(most_clamping >= 5 && second_pass > 0);
}

/// The reduced-order nominal `ṗ = v` from an axle pose `(x, y, θ)` over `plan` (look-ahead
/// `ℓ = 0.25 m`, `ȧ = (e·ṗ)e`, `θ̇ = (e⊥·ṗ)/ℓ`, 1 ms Euler steps, no barrier filter),
/// `v` the law's `v_des` or, with `rate`, its rate-limited reference (`A_ref = 1.5 m/s²`):
/// the time to within 0.3 m of the goal (`None` in 60 s) and the least body clearance.
fn reduced_nominal(
    plan: &asgism_nav::Plan,
    obs: &[Obstacle],
    (x, y, th): (f64, f64, f64),
    rate: bool,
) -> (Option<f64>, f64) {
    let p = AsgIsmSafeParams::default();
    let (dt, mut a, mut th) = (1e-3, Vector2::new(x, y), th);
    let mut v_ref = Vector2::new(th.cos(), th.sin()) * 0.5;
    let mut least = f64::INFINITY;
    for k in 0..60_000 {
        let (t, g) = plan.eval(&a);
        let speed = (p.k_goal * t.min(plan.remaining(&a))).min(p.v_max);
        let v_des = -g / g.norm().max(p.grad_floor) * speed;
        let dv = v_des - v_ref;
        let lim = p.ref_accel * dt;
        v_ref += dv * (lim / dv.norm().max(lim));
        let v = if rate { v_ref } else { v_des };
        let (e, en) = (
            Vector2::new(th.cos(), th.sin()),
            Vector2::new(-th.sin(), th.cos()),
        );
        a += e * e.dot(&v) * dt;
        th += en.dot(&v) / p.lookahead * dt;
        let c = obs
            .iter()
            .map(|o| o.signed_distance(&a))
            .fold(f64::INFINITY, f64::min);
        least = least.min(c - p.body_radius);
        if (a - plan.goal()).norm() < 0.3 {
            return (Some(k as f64 * dt), least);
        }
    }
    (None, least)
}

/// The world of the 300 in which asg-ism-safe circles in front of a gap (not fixed;
/// `docs/safe-variant.md`, "Dense clutter"): the field is not the cause — its reduced
/// nominal reaches the goal from the start and from two poses on the cycle — but the
/// rate-limited reference is: with it the same reduction is more than twice as slow
/// and its axle leaves the free set (no filter here), since the reference cannot turn
/// with the field's funnel into the 0.21 m wide free strip of the 0.81 m gap. In
/// closed loop the filter holds it off the circles, it circles, and reaches late.
#[test]
#[ignore]
fn the_circling_world() {
    let wd = world_of_the_300("rooms 6.52x9.85 walls=1 gaps=[0.454]");
    let sc = scenario::from_str(&toml(&wd, "asg-ism-safe"), "clutter", &[]).unwrap();
    let plan = safe_common::plan(&sc, &[]);
    let obs = safe_common::obstacles(&sc);
    // The start, and two poses of the closed loop's cycle (16 s and 10 s into the run).
    for pose in [wd.start, (3.7, 7.598, 7.55), (3.012, 4.325, 6.05)] {
        let (free, free_c) = reduced_nominal(&plan, &obs, pose, false);
        let (rated, rated_c) = reduced_nominal(&plan, &obs, pose, true);
        println!(
            "from {pose:?}: v_des {free:?} s, least body clearance {free_c:.3} m; rate-limited {rated:?} s, {rated_c:.3} m"
        );
        let free = free.expect("the field's reduced nominal reaches");
        assert!(free_c > 0.0);
        assert!(rated.is_none_or(|r| r > 2.0 * free) && rated_c < free_c);
    }
    let r = check(&wd);
    println!("{}", r.line);
    assert!(r.safe.collisions == 0 && r.safe.min_clearance > 0.0);
}
