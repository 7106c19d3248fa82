//! The exact distance of a map against brute force over every cell square, on random
//! maps with random resolution, origin and yaw.

use asgism_map::{distance::edt, Cell, Distance, OccupancyMap, Unknown};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Distance from `p` to the segment `a b`.
fn seg(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / (abx * abx + aby * aby)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * abx).hypot(p[1] - a[1] - t * aby)
}

/// Distance from `p` to the world-frame square of cell `(i, j)` (0 inside), from its
/// four rotated corners: independent of the structure's map-frame arithmetic.
fn square_distance(m: &OccupancyMap, i: usize, j: usize, p: [f64; 2]) -> f64 {
    let h = m.resolution;
    let (u0, v0) = (i as f64 * h, j as f64 * h);
    let c = [
        m.to_world(u0, v0),
        m.to_world(u0 + h, v0),
        m.to_world(u0 + h, v0 + h),
        m.to_world(u0, v0 + h),
    ];
    let inside = (0..4).all(|k| {
        let (a, b) = (c[k], c[(k + 1) % 4]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) >= 0.0
    });
    if inside {
        return 0.0;
    }
    (0..4)
        .map(|k| seg(p, c[k], c[(k + 1) % 4]))
        .fold(f64::INFINITY, f64::min)
}

/// Brute force: outside, the least distance to a blocked square; inside, minus the
/// least distance to a free square or to the outside of the map's rectangle.
fn brute(m: &OccupancyMap, blocked: &[bool], p: [f64; 2]) -> f64 {
    let mut to_blocked = f64::INFINITY;
    let mut to_free = f64::INFINITY;
    for j in 0..m.height {
        for i in 0..m.width {
            let d = square_distance(m, i, j, p);
            if blocked[j * m.width + i] {
                to_blocked = to_blocked.min(d);
            } else {
                to_free = to_free.min(d);
            }
        }
    }
    if to_blocked > 0.0 {
        return to_blocked;
    }
    // Inside: the outside of the map's rectangle is free.
    let [u, v] = m.to_map(p);
    let (w, h) = (
        m.width as f64 * m.resolution,
        m.height as f64 * m.resolution,
    );
    let outside = u.min(w - u).min(v).min(h - v);
    -to_free.min(outside)
}

#[test]
fn exact_distance_matches_brute_force_on_random_maps() {
    let mut r = Rng(0x5eed);
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for trial in 0..120 {
        let (w, h) = (
            1 + (r.next() * 30.0) as usize,
            1 + (r.next() * 30.0) as usize,
        );
        let res = [0.05, 0.1, 0.37, 1.0][trial % 4];
        let origin = [
            r.next() * 10.0 - 5.0,
            r.next() * 10.0 - 5.0,
            if trial % 3 == 0 {
                0.0
            } else {
                r.next() * 6.3 - 3.15
            },
        ];
        let density = [0.02, 0.2, 0.6, 0.95][(trial / 4) % 4];
        let cells: Vec<Cell> = (0..w * h)
            .map(|_| {
                let x = r.next();
                if x < density * 0.9 {
                    Cell::Occupied
                } else if x < density {
                    Cell::Unknown
                } else {
                    Cell::Free
                }
            })
            .collect();
        let m = OccupancyMap::new(w, h, res, origin, cells);
        let unknown = if trial % 2 == 0 {
            Unknown::Occupied
        } else {
            Unknown::Free
        };
        let blocked = m.blocked(unknown);
        let dist = Distance::new(&m, unknown);
        for _ in 0..60 {
            // Points over the map and a margin around it.
            let (u, v) = (
                (r.next() * 1.4 - 0.2) * w as f64 * res,
                (r.next() * 1.4 - 0.2) * h as f64 * res,
            );
            let p = m.to_world(u, v);
            let q = dist.query(p, f64::INFINITY);
            let b = brute(&m, &blocked, p);
            if !b.is_finite() {
                assert!(q.distance.is_infinite(), "no obstacle: {q:?}");
                continue;
            }
            assert!(q.exact);
            let err = (q.distance - b).abs();
            worst = worst.max(err / res);
            assert!(
                err <= 1e-9 * res,
                "trial {trial} p {p:?}: {} vs brute {b}",
                q.distance
            );
            // The nearest point is at that distance from p and the gradient is a unit
            // vector pointing away from it (outside) or towards it (inside).
            let dn = (p[0] - q.nearest[0]).hypot(p[1] - q.nearest[1]);
            assert!((dn - b.abs()).abs() <= 1e-9 * res);
            if b.abs() > 1e-9 {
                let g = q.gradient;
                assert!((g[0].hypot(g[1]) - 1.0).abs() < 1e-9);
                // Finite-difference check of the gradient along it.
                let s = 1e-7 * res;
                let pp = [p[0] + s * g[0], p[1] + s * g[1]];
                let slope = (brute(&m, &blocked, pp) - b) / s;
                assert!(
                    (slope - 1.0).abs() < 1e-3 || b.abs() < 1e-6,
                    "slope {slope}"
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 5000, "{checked}");
    assert!(worst < 1e-9, "worst error {worst} cells");
}

/// A capped query is exact below the cap and otherwise a lower bound that is at
/// least the cap.
#[test]
fn capped_queries_are_exact_below_the_cap_and_bounds_above() {
    let mut r = Rng(42);
    let (w, h) = (60, 40);
    let cells: Vec<Cell> = (0..w * h)
        .map(|_| {
            if r.next() < 0.01 {
                Cell::Occupied
            } else {
                Cell::Free
            }
        })
        .collect();
    let m = OccupancyMap::new(w, h, 0.1, [0.0, 0.0, 0.3], cells);
    let d = Distance::new(&m, Unknown::Occupied);
    let blocked = m.blocked(Unknown::Occupied);
    let cap = 0.4;
    let mut capped = 0;
    for _ in 0..3000 {
        let p = m.to_world(r.next() * 6.0, r.next() * 4.0);
        let q = d.query(p, cap);
        let b = brute(&m, &blocked, p);
        if q.exact {
            assert!((q.distance - b).abs() < 1e-9, "{q:?} vs {b}");
        } else {
            capped += 1;
            assert!(q.distance >= cap && q.distance <= b + 1e-12, "{q:?} vs {b}");
        }
    }
    assert!(capped > 100, "{capped}");
}

/// The distance transform of cell centres against brute force.
#[test]
fn edt_matches_brute_force() {
    let mut r = Rng(9);
    for _ in 0..50 {
        let (w, h) = (
            1 + (r.next() * 25.0) as usize,
            1 + (r.next() * 25.0) as usize,
        );
        let site: Vec<bool> = (0..w * h).map(|_| r.next() < 0.1).collect();
        let g = edt(w, h, &site);
        for j in 0..h {
            for i in 0..w {
                let mut best = f64::INFINITY;
                for jj in 0..h {
                    for ii in 0..w {
                        if site[jj * w + ii] {
                            let (dx, dy) = (i as f64 - ii as f64, j as f64 - jj as f64);
                            best = best.min(dx * dx + dy * dy);
                        }
                    }
                }
                assert_eq!(g[j * w + i], best, "({i}, {j}) of {w}×{h}");
            }
        }
    }
}

/// Inside an obstacle a capped query is exact: a negative distance is below any cap
/// (a dense map, points deep inside blocks).
#[test]
fn capped_queries_inside_obstacles_are_exact() {
    let mut r = Rng(7);
    let (w, h) = (40, 30);
    let cells: Vec<Cell> = (0..w * h)
        .map(|_| {
            if r.next() < 0.97 {
                Cell::Occupied
            } else {
                Cell::Free
            }
        })
        .collect();
    let m = OccupancyMap::new(w, h, 0.1, [1.0, -2.0, 0.7], cells);
    let d = Distance::new(&m, Unknown::Occupied);
    let blocked = m.blocked(Unknown::Occupied);
    let mut inside = 0;
    for _ in 0..2000 {
        let p = m.to_world(r.next() * 4.0, r.next() * 3.0);
        let q = d.query(p, 0.01);
        let b = brute(&m, &blocked, p);
        if b < 0.0 {
            inside += 1;
            assert!(q.exact && (q.distance - b).abs() < 1e-9, "{q:?} vs {b}");
        }
    }
    assert!(inside > 1000, "{inside}");
}

/// [`Distance::grid`] (a whole grid of nodes by the lower envelope of each row) gives
/// the value of [`Distance::query`] at every node of random grids over random maps of
/// yaw 0 (to 1e-12 relative; the counts of nodes equal bit for bit and not are
/// printed), and refuses a rotated map.
#[test]
fn grid_distance_is_the_query_at_every_node() {
    let mut r = Rng(0x9e1d);
    let (mut equal, mut differ, mut inside) = (0usize, 0usize, 0usize);
    for trial in 0..80 {
        let (w, h) = (
            1 + (r.next() * 40.0) as usize,
            1 + (r.next() * 40.0) as usize,
        );
        let res = [0.05, 0.1, 0.37, 1.0][trial % 4];
        let origin = [r.next() * 10.0 - 5.0, r.next() * 10.0 - 5.0, 0.0];
        let density = [0.02, 0.2, 0.6, 0.95][(trial / 4) % 4];
        let cells: Vec<Cell> = (0..w * h)
            .map(|_| {
                if r.next() < density {
                    Cell::Occupied
                } else {
                    Cell::Free
                }
            })
            .collect();
        let m = OccupancyMap::new(w, h, res, origin, cells);
        let dist = Distance::new(&m, Unknown::Occupied);
        // A grid over the map and a margin, at a step unrelated to the cells.
        let step = res * [1.0, 0.37, 1.9, 0.5][(trial / 2) % 4];
        let (x0, y0) = (
            origin[0] - (0.3 + r.next()) * w as f64 * res,
            origin[1] - (0.3 + r.next()) * h as f64 * res,
        );
        let nx = (2.0 * w as f64 * res / step) as usize + 2;
        let ny = (2.0 * h as f64 * res / step) as usize + 2;
        let mut out = vec![f64::NAN; nx * ny];
        assert!(dist.grid(x0, y0, step, nx, ny, &mut out));
        for j in 0..ny {
            for i in 0..nx {
                let p = [x0 + i as f64 * step, y0 + j as f64 * step];
                let q = dist.query(p, f64::INFINITY).distance;
                let g = out[j * nx + i];
                if q == g {
                    equal += 1;
                } else {
                    differ += 1;
                    assert!(
                        (q - g).abs() <= 1e-12 * q.abs().max(res),
                        "trial {trial} node ({i}, {j}) {p:?}: grid {g} vs query {q}"
                    );
                }
                inside += usize::from(q < 0.0);
            }
        }
    }
    println!("{equal} equal, {differ} within rounding, {inside} inside");
    assert!(inside > 1000 && equal > 100_000, "{equal} {inside}");
    let rotated = OccupancyMap::new(2, 2, 0.1, [0.0, 0.0, 0.2], vec![Cell::Occupied; 4]);
    let mut out = vec![0.0; 4];
    assert!(!Distance::new(&rotated, Unknown::Occupied).grid(0.0, 0.0, 0.1, 2, 2, &mut out));
}
