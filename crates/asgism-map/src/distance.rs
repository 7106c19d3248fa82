//! Exact signed distance from a point to the union of a map's blocked cell squares,
//! and its gradient.
//!
//! # Method
//! 1. **Distance transform** (Felzenszwalb & Huttenlocher, "Distance transforms of
//!    sampled functions", Theory of Computing 8, 2012: the lower envelope of parabolas,
//!    one pass per column then one per row, O(n)) of the cell centres: `D(q)`, the
//!    exact Euclidean distance from the centre of cell `q` to the nearest blocked
//!    centre (and, for points inside obstacles, to the nearest free centre, the cells
//!    around the map counting as free).
//! 2. **Exact local refinement.** For a point `p` in cell `q`, the nearest square is
//!    at most `U = D(q) + √2/2 − 1/2` cells away (the square of that centre) and at
//!    least `D(q) − √2`. The distance to a square is separable,
//!    `dist² = dx² + dy²` with `dx` the distance along x to its column and `dy` along
//!    y to its row; within one column the nearest blocked row is the next blocked
//!    cell up or down, kept in two index arrays. The columns are scanned outwards
//!    from `p` and the scan stops as soon as a column's `dx` alone exceeds the best
//!    distance found: every square is accounted for, so the result is the exact
//!    distance to the nearest square (to floating-point rounding, ~1e-15 relative),
//!    not to a cell centre or an interpolated field. The cost is one visit per
//!    column within the distance, `O(d / h)`.
//! 3. **Cap.** A query with a cap returns early, marked not exact, once the lower
//!    bound `D(q) − √2` (in cells) exceeds the cap: the true distance is then at least
//!    the value returned. A point inside an obstacle is always answered exactly.
//!
//! Inside an obstacle the distance is negative: minus the exact distance to the
//! nearest free square or to the outside of the map (the map's surroundings are free
//! space). The gradient is the unit vector from the nearest point of the nearest
//! square to `p` (outside) or from `p` to the nearest free point (inside): the
//! gradient of the signed distance wherever the nearest point is unique; zero on the
//! boundary itself.

use crate::{OccupancyMap, Unknown};

const NONE: i32 = i32::MIN;

/// The result of a distance query.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Query {
    /// Signed distance (m): positive outside the blocked cells, negative inside.
    pub distance: f64,
    /// Its gradient (a unit vector, world frame; zero on the boundary or when
    /// there is no obstacle).
    pub gradient: [f64; 2],
    /// The nearest point of the boundary (world frame, m); `p` itself when none.
    pub nearest: [f64; 2],
    /// False when the query stopped at its cap: then `distance` is a lower bound
    /// (outside) of the true distance and at least the cap.
    pub exact: bool,
}

/// The exact distance structure of a map (see the module documentation).
#[derive(Clone, Debug)]
pub struct Distance {
    w: usize,
    h: usize,
    res: f64,
    origin: [f64; 3],
    sin: f64,
    cos: f64,
    blocked: Vec<bool>,
    /// Squared distance (cells²) from each centre to the nearest blocked centre.
    edt_blocked: Vec<f64>,
    /// Squared distance from each centre to the nearest free centre, on the grid
    /// padded by one free cell on each side (`(w + 2) × (h + 2)`).
    edt_free: Vec<f64>,
    /// Per cell: the nearest blocked row at or above / at or below in its column.
    up_blocked: Vec<i32>,
    down_blocked: Vec<i32>,
    /// The same for free rows (`h` above and `-1` below mean the outside of the map).
    up_free: Vec<i32>,
    down_free: Vec<i32>,
}

/// One-dimensional distance transform of `f` (squared distances; `INFINITY` = no
/// site) into `d`, by the lower envelope of parabolas (Felzenszwalb & Huttenlocher
/// 2012, algorithm DT(f)). `v`, `z` are work buffers of `f.len()` and `f.len() + 1`.
fn dt1(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k: isize = -1;
    for q in 0..n {
        if !f[q].is_finite() {
            continue;
        }
        let fq = f[q] + (q * q) as f64;
        let mut s = f64::NEG_INFINITY;
        while k >= 0 {
            let p = v[k as usize];
            s = (fq - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64));
            if s <= z[k as usize] {
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k as usize] = q;
        z[k as usize] = if k == 0 { f64::NEG_INFINITY } else { s };
        z[k as usize + 1] = f64::INFINITY;
    }
    if k < 0 {
        d.fill(f64::INFINITY);
        return;
    }
    let mut j = 0;
    for q in 0..n {
        while z[j + 1] < q as f64 {
            j += 1;
        }
        let p = v[j];
        let dq = q as f64 - p as f64;
        d[q] = dq * dq + f[p];
    }
}

/// Two-dimensional exact squared Euclidean distance transform of the sites
/// `site[j·w + i]` (columns first, then rows).
pub fn edt(w: usize, h: usize, site: &[bool]) -> Vec<f64> {
    let n = w.max(h);
    let mut f = vec![0.0; n];
    let mut d = vec![0.0; n];
    let mut v = vec![0usize; n];
    let mut z = vec![0.0; n + 1];
    let mut g: Vec<f64> = site
        .iter()
        .map(|&s| if s { 0.0 } else { f64::INFINITY })
        .collect();
    for i in 0..w {
        for j in 0..h {
            f[j] = g[j * w + i];
        }
        dt1(&f[..h], &mut d[..h], &mut v, &mut z);
        for j in 0..h {
            g[j * w + i] = d[j];
        }
    }
    for j in 0..h {
        f[..w].copy_from_slice(&g[j * w..(j + 1) * w]);
        dt1(&f[..w], &mut d[..w], &mut v, &mut z);
        g[j * w..(j + 1) * w].copy_from_slice(&d[..w]);
    }
    g
}

/// Per cell, the nearest row at or above (`up`) and at or below (`down`) in the same
/// column whose `site` is set; `none_up` / `none_down` where there is none.
fn column_index(
    w: usize,
    h: usize,
    site: &[bool],
    none_up: i32,
    none_down: i32,
) -> (Vec<i32>, Vec<i32>) {
    let mut up = vec![none_up; w * h];
    let mut down = vec![none_down; w * h];
    for i in 0..w {
        let mut last = none_down;
        for j in 0..h {
            if site[j * w + i] {
                last = j as i32;
            }
            down[j * w + i] = last;
        }
        let mut next = none_up;
        for j in (0..h).rev() {
            if site[j * w + i] {
                next = j as i32;
            }
            up[j * w + i] = next;
        }
    }
    (up, down)
}

/// The distance (cells) from the coordinate `c` to the cell interval `[lo, lo + 1]`
/// (zero inside it): along x to a column, along y to a row.
#[inline]
fn gap(c: f64, lo: f64) -> f64 {
    if c < lo {
        lo - c
    } else if c > lo + 1.0 {
        c - lo - 1.0
    } else {
        0.0
    }
}

/// The distance along x (cells) from `u` to the column `x`.
#[inline]
fn column_gap(u: f64, x: usize) -> f64 {
    gap(u, x as f64)
}

/// The least squared distance along y (cells²) from `v` to the rows `up` and `down`
/// of a column (`NONE` or outside `0..h`: none), as [`Distance::query`] computes it.
#[inline]
fn row_gap2(v: f64, h: usize, up: i32, down: i32) -> f64 {
    let mut best = f64::INFINITY;
    for row in [up, down] {
        if row == NONE || row < 0 || row >= h as i32 {
            continue;
        }
        let dy = gap(v, row as f64);
        best = best.min(dy * dy);
    }
    best
}

/// The lower envelope over the nodes `us` (increasing) of the functions
/// `u ↦ column_gap(u, x)² + g[x]` of the columns with a finite `g[x]`, as
/// `(column, g, first node where it is the least)` (see [`Distance::grid`]).
fn lower_envelope(g: &[f64], us: &[f64], stack: &mut Vec<(usize, f64, usize)>) {
    let nx = us.len();
    stack.clear();
    if nx == 0 {
        return;
    }
    let du = us.get(1).map_or(1.0, |u1| u1 - us[0]);
    for (x, &gx) in g.iter().enumerate() {
        if !gx.is_finite() {
            continue;
        }
        let f = |i: usize| {
            let d = column_gap(us[i], x);
            d * d + gx
        };
        loop {
            let Some(&(p, gp, sp)) = stack.last() else {
                stack.push((x, gx, 0));
                break;
            };
            let pred = |i: usize| {
                let d = column_gap(us[i], p);
                f(i) <= d * d + gp
            };
            // The first node from `sp` where column x is at most column p (the
            // predicate is monotone in the node index): from where the two parabolas
            // between the columns cross, gallop outwards, then bisect.
            let gap = (x - p) as f64 - 1.0;
            let cross = if gap > 0.0 {
                let (a, b) = ((p + 1) as f64, x as f64);
                (b * b - a * a + gx - gp) / (2.0 * gap)
            } else {
                x as f64
            };
            let at = (cross - us[0]) / du;
            let guess = if at.is_nan() {
                sp
            } else {
                at.clamp(sp as f64, (nx - 1) as f64) as usize
            };
            let (mut lo, mut hi);
            if pred(guess) {
                // The answer is in [sp, guess].
                (lo, hi) = (guess, guess);
                let mut d = 1;
                while lo > sp {
                    let next = lo.saturating_sub(d).max(sp);
                    if !pred(next) {
                        lo = next + 1;
                        break;
                    }
                    (lo, hi) = (next, next);
                    d *= 2;
                }
            } else {
                // The answer is in (guess, nx].
                lo = guess;
                hi = nx;
                let mut d = 1;
                while lo < nx {
                    let next = (lo + d).min(nx);
                    if next == nx || pred(next) {
                        hi = next;
                        lo += 1;
                        break;
                    }
                    lo = next;
                    d *= 2;
                }
            }
            while lo < hi {
                let mid = (lo + hi) / 2;
                if pred(mid) {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            if lo == sp {
                stack.pop();
                continue;
            }
            if lo < nx {
                stack.push((x, gx, lo));
            }
            break;
        }
    }
}

/// The envelope's value (cells²) at node `i`, the nodes visited in increasing order
/// with the cursor `s` (`INFINITY` for an empty envelope).
#[inline]
fn envelope_at(stack: &[(usize, f64, usize)], us: &[f64], i: usize, s: &mut usize) -> f64 {
    if stack.is_empty() {
        return f64::INFINITY;
    }
    while *s + 1 < stack.len() && stack[*s + 1].2 <= i {
        *s += 1;
    }
    let (x, gx, _) = stack[*s];
    let d = column_gap(us[i], x);
    d * d + gx
}

impl Distance {
    /// The structure for `map` with unknown cells as `unknown` says.
    pub fn new(map: &OccupancyMap, unknown: Unknown) -> Self {
        let (w, h) = (map.width, map.height);
        let blocked = map.blocked(unknown);
        let edt_blocked = edt(w, h, &blocked);
        let (pw, ph) = (w + 2, h + 2);
        let mut free_padded = vec![true; pw * ph];
        for j in 0..h {
            for i in 0..w {
                free_padded[(j + 1) * pw + i + 1] = !blocked[j * w + i];
            }
        }
        let edt_free = edt(pw, ph, &free_padded);
        let (up_blocked, down_blocked) = column_index(w, h, &blocked, NONE, NONE);
        let free: Vec<bool> = blocked.iter().map(|b| !b).collect();
        let (up_free, down_free) = column_index(w, h, &free, h as i32, -1);
        let (sin, cos) = map.origin[2].sin_cos();
        Distance {
            w,
            h,
            res: map.resolution,
            origin: map.origin,
            sin,
            cos,
            blocked,
            edt_blocked,
            edt_free,
            up_blocked,
            down_blocked,
            up_free,
            down_free,
        }
    }

    /// Whether cell `(i, j)` is blocked.
    pub fn is_blocked(&self, i: usize, j: usize) -> bool {
        self.blocked[j * self.w + i]
    }

    fn local(&self, p: [f64; 2]) -> (f64, f64) {
        let (dx, dy) = (p[0] - self.origin[0], p[1] - self.origin[1]);
        (
            (self.cos * dx + self.sin * dy) / self.res,
            (-self.sin * dx + self.cos * dy) / self.res,
        )
    }

    fn world(&self, u: f64, v: f64) -> [f64; 2] {
        let (u, v) = (u * self.res, v * self.res);
        [
            self.origin[0] + self.cos * u - self.sin * v,
            self.origin[1] + self.sin * u + self.cos * v,
        ]
    }

    /// Whether the world point `p` lies in (or on) a blocked square: a collision of
    /// the point, exact against the squares.
    pub fn collides(&self, p: [f64; 2]) -> bool {
        self.query(p, f64::INFINITY).distance <= 0.0
    }

    /// Exact signed distance (m) at the world point `p`, its gradient and nearest
    /// point. With a finite `cap` (m) a point farther than the cap from every blocked
    /// square may return early with `exact = false` and a distance `≥ cap`.
    pub fn query(&self, p: [f64; 2], cap: f64) -> Query {
        let (u, v) = self.local(p);
        let (fi, fj) = (u.floor(), v.floor());
        let in_grid = fi >= 0.0 && fj >= 0.0 && fi < self.w as f64 && fj < self.h as f64;
        let (ci, cj) = (
            fi.clamp(-1.0, self.w as f64) as i64,
            fj.clamp(-1.0, self.h as f64) as i64,
        );
        let cap_cells = cap / self.res;
        let inside = in_grid && self.blocked[cj as usize * self.w + ci as usize];
        let slack = |b: f64| b * (1.0 + 1e-12) + 1e-12;
        let mut best2 = f64::INFINITY;
        let mut near = (u, v);
        if inside {
            // The outside of the map is free: its distance is exact.
            let (x, y) = (u, v);
            for (d, pt) in [
                (x, (0.0, y)),
                (self.w as f64 - x, (self.w as f64, y)),
                (y, (x, 0.0)),
                (self.h as f64 - y, (x, self.h as f64)),
            ] {
                if d * d < best2 {
                    best2 = d * d;
                    near = pt;
                }
            }
            let pw = self.w + 2;
            let dq = self.edt_free[(cj as usize + 1) * pw + ci as usize + 1].sqrt();
            // (No early return inside: a negative distance is below any cap, exact.)
            let upper = slack(dq + std::f64::consts::FRAC_1_SQRT_2 - 0.5);
            let mut bound2 = best2.min(upper * upper);
            self.scan(u, v, ci, cj, true, &mut best2, &mut bound2, &mut near);
            return self.finish(p, -best2.sqrt(), near, true, true);
        }
        let mut bound2 = f64::INFINITY;
        if in_grid {
            let dq = self.edt_blocked[cj as usize * self.w + ci as usize].sqrt();
            if !dq.is_finite() {
                return self.finish(p, f64::INFINITY, (u, v), true, false);
            }
            let lower = dq - std::f64::consts::SQRT_2;
            if lower > cap_cells {
                return self.finish(p, lower, (u, v), false, false);
            }
            let upper = slack(dq + std::f64::consts::FRAC_1_SQRT_2 - 0.5);
            bound2 = upper * upper;
        }
        self.scan(u, v, ci, cj, false, &mut best2, &mut bound2, &mut near);
        if !best2.is_finite() {
            return self.finish(p, f64::INFINITY, (u, v), true, false);
        }
        self.finish(p, best2.sqrt(), near, true, false)
    }

    /// The exact signed distance (m) at every node of a regular grid of `nx × ny` points
    /// `(x0 + i·step, y0 + j·step)` (world frame), into `out[j·nx + i]`, when the map's
    /// yaw is 0 (its rows along the world's x axis); `false` (and `out` untouched) for
    /// a rotated map, whose nodes must be queried one by one ([`Distance::query`]).
    ///
    /// The same separable distance as [`Distance::query`], computed for a whole row of
    /// nodes at once: for a row at `v`, each map column `x` holding a blocked cell has
    /// its nearest blocked row (the two index arrays), `g_x = dy²`; the squared
    /// distance of a node at `u` is `min_x (dx_x(u)² + g_x)`, the lower envelope of
    /// translates of the one convex function `t ↦ ((|t| − ½)_+)²` plus constants. Two
    /// such functions cross at most once (their difference is monotone in `u`), so the
    /// envelope is built as Felzenszwalb & Huttenlocher (2012) build theirs of parabolas,
    /// the crossing found by bisection among the row's nodes: `O(w log nx + nx)` a row
    /// instead of `O(d/h)` columns scanned per node. A node inside a blocked square gets
    /// the same envelope over the free squares, with the four edges of the map (its
    /// outside is free), negated. The values are those of [`Distance::query`] with no
    /// cap, to rounding (the bisection could pick, at a tie of two columns, the one
    /// whose value is an ulp larger; on the random maps of `tests/distance.rs` and the
    /// shipped maps every node is equal bit for bit).
    pub fn grid(&self, x0: f64, y0: f64, step: f64, nx: usize, ny: usize, out: &mut [f64]) -> bool {
        if !(self.sin == 0.0 && self.cos == 1.0) || out.len() < nx * ny {
            return false;
        }
        // Node coordinates as `query` computes them (the rotation terms are ±0 here).
        let us: Vec<f64> = (0..nx)
            .map(|i| self.local([x0 + i as f64 * step, y0]).0)
            .collect();
        let (w, h) = (self.w, self.h);
        let mut g = vec![f64::INFINITY; w];
        let mut stack: Vec<(usize, f64, usize)> = Vec::with_capacity(w);
        let mut inside = Vec::with_capacity(nx);
        for j in 0..ny {
            let v = self.local([x0, y0 + j as f64 * step]).1;
            let cj = v.floor().clamp(-1.0, h as f64) as i64;
            // Outside: the nearest blocked square.
            for (x, gx) in g.iter_mut().enumerate() {
                let (row_up, row_down) = if cj < 0 {
                    (self.up_blocked[x], NONE)
                } else if cj >= h as i64 {
                    (NONE, self.down_blocked[(h - 1) * w + x])
                } else {
                    let c = cj as usize * w + x;
                    (self.up_blocked[c], self.down_blocked[c])
                };
                *gx = row_gap2(v, h, row_up, row_down);
            }
            lower_envelope(&g, &us, &mut stack);
            let row = &mut out[j * nx..(j + 1) * nx];
            inside.clear();
            let in_rows = cj >= 0 && cj < h as i64;
            let mut s = 0;
            for (i, o) in row.iter_mut().enumerate() {
                let best2 = envelope_at(&stack, &us, i, &mut s);
                *o = best2.sqrt() * self.res;
                if best2 == 0.0 && in_rows {
                    let fi = us[i].floor();
                    if fi >= 0.0 && fi < w as f64 && self.blocked[cj as usize * w + fi as usize] {
                        inside.push(i);
                    }
                }
            }
            if inside.is_empty() {
                continue;
            }
            // Inside: the nearest free square (the rows outside the map are free
            // through the four edges, as in `query`).
            let cj = cj as usize;
            for (x, gx) in g.iter_mut().enumerate() {
                let c = cj * w + x;
                *gx = row_gap2(v, h, self.up_free[c], self.down_free[c]);
            }
            lower_envelope(&g, &us, &mut stack);
            let mut s = 0;
            for &i in &inside {
                let u = us[i];
                let mut best2 = f64::INFINITY;
                for d in [u, w as f64 - u, v, h as f64 - v] {
                    if d * d < best2 {
                        best2 = d * d;
                    }
                }
                best2 = best2.min(envelope_at(&stack, &us, i, &mut s));
                row[i] = -best2.sqrt() * self.res;
            }
        }
        true
    }

    /// Scans the columns outwards from `ci` for the nearest blocked (or, `free`, free)
    /// square to `(u, v)` (cells), updating `best2` and `near`; stops when a column's
    /// own x distance alone exceeds `min(best2, bound2)`.
    #[allow(clippy::too_many_arguments)]
    fn scan(
        &self,
        u: f64,
        v: f64,
        ci: i64,
        cj: i64,
        free: bool,
        best2: &mut f64,
        bound2: &mut f64,
        near: &mut (f64, f64),
    ) {
        let (w, h) = (self.w as i64, self.h as i64);
        let (up, down) = if free {
            (&self.up_free, &self.down_free)
        } else {
            (&self.up_blocked, &self.down_blocked)
        };
        let mut k = 0i64;
        loop {
            let reach = (k - 1).max(0) as f64;
            if reach * reach > best2.min(*bound2) {
                break;
            }
            let (left, right) = (ci - k, ci + k);
            if left < 0 && right >= w {
                break;
            }
            let pair = [left, right];
            for &x in &pair[..if k == 0 { 1 } else { 2 }] {
                if x < 0 || x >= w {
                    continue;
                }
                let xf = x as f64;
                let dx = gap(u, xf);
                if dx * dx > *best2 {
                    continue;
                }
                let xi = x as usize;
                // Nearest site row in column x from row cj.
                let (row_up, row_down) = if cj < 0 {
                    (up[xi], NONE)
                } else if cj >= h {
                    (NONE, down[(h as usize - 1) * self.w + xi])
                } else {
                    let c = cj as usize * self.w + xi;
                    (up[c], down[c])
                };
                for row in [row_up, row_down] {
                    if row == NONE || row < 0 || row >= h as i32 {
                        continue;
                    }
                    let yf = row as f64;
                    let (dy, ny) = if v < yf {
                        (yf - v, yf)
                    } else if v > yf + 1.0 {
                        (v - yf - 1.0, yf + 1.0)
                    } else {
                        (0.0, v)
                    };
                    let d2 = dx * dx + dy * dy;
                    if d2 < *best2 {
                        *best2 = d2;
                        *near = (u.clamp(xf, xf + 1.0), ny);
                    }
                }
            }
            k += 1;
        }
    }

    fn finish(
        &self,
        p: [f64; 2],
        d_cells: f64,
        near: (f64, f64),
        exact: bool,
        inside: bool,
    ) -> Query {
        let nearest = self.world(near.0, near.1);
        let (gx, gy) = (p[0] - nearest[0], p[1] - nearest[1]);
        let n = gx.hypot(gy);
        let gradient = if n > 0.0 && exact {
            if inside {
                [-gx / n, -gy / n]
            } else {
                [gx / n, gy / n]
            }
        } else {
            [0.0, 0.0]
        };
        Query {
            distance: d_cells * self.res,
            gradient,
            nearest: if exact { nearest } else { p },
            exact,
        }
    }
}
