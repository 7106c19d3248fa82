//! A regular grid over the scene and the clearance of its nodes.

use asgism_core::control::asg_ism_safe::bounding_circle;
use asgism_core::Obstacle;
use nalgebra::Vector2;

/// A regular grid of `nx × ny` nodes at spacing `h` (m) from `origin` (the node
/// `(0, 0)`); node `(i, j)` is at `origin + h (i, j)` and has index `j·nx + i`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSpec {
    /// Position of node `(0, 0)` (m).
    pub origin: Vector2<f64>,
    /// Node spacing (m).
    pub h: f64,
    /// Nodes along x.
    pub nx: usize,
    /// Nodes along y.
    pub ny: usize,
}

impl GridSpec {
    /// The grid covering the points `include` and every obstacle that matters for a
    /// path between them, plus `padding` (m) on every side, at spacing `resolution` (m).
    ///
    /// The box starts at the bounding box of `include` and grows by the bounding box of
    /// every obstacle whose bounding circle comes within `padding` of it, until no
    /// more does; an obstacle farther than `padding` from the final box is left out (it
    /// cannot change a path inside the box: the ring of width `padding` inside the box's
    /// edge is free of obstacles, so a path that leaves the box can be rerouted along
    /// it whenever `padding` exceeds the disc's diameter). Far, isolated obstacles
    /// therefore no longer coarsen the grid.
    ///
    /// If the grid would still have more than `max_nodes` nodes, the spacing is
    /// multiplied by 1.25 until it fits ([`GridSpec::h`] then exceeds `resolution`;
    /// [`crate::Plan::new`] warns about it on stderr).
    pub fn covering(
        obstacles: &[Obstacle],
        include: &[Vector2<f64>],
        padding: f64,
        resolution: f64,
        max_nodes: usize,
    ) -> Self {
        let mut lo = Vector2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for p in include {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let boxes: Vec<(Vector2<f64>, Vector2<f64>)> = obstacles
            .iter()
            .map(|ob| ob.bounding_box(bounding_circle(ob)))
            .collect();
        if !(lo.x <= hi.x) {
            // No point to cover: the obstacles' box (or the origin).
            for (a, b) in &boxes {
                lo = lo.inf(a);
                hi = hi.sup(b);
            }
        }
        if !(lo.x <= hi.x) {
            lo = Vector2::zeros();
            hi = Vector2::zeros();
        }
        let mut taken = vec![false; boxes.len()];
        loop {
            let mut grew = false;
            for (k, (a, b)) in boxes.iter().enumerate() {
                if taken[k] {
                    continue;
                }
                let near = a.x <= hi.x + padding
                    && b.x >= lo.x - padding
                    && a.y <= hi.y + padding
                    && b.y >= lo.y - padding;
                if near {
                    taken[k] = true;
                    lo = lo.inf(a);
                    hi = hi.sup(b);
                    grew = true;
                }
            }
            if !grew {
                break;
            }
        }
        lo -= Vector2::new(padding, padding);
        hi += Vector2::new(padding, padding);
        let ext = hi - lo;
        let mut h = resolution;
        let nodes = |h: f64| ((ext.x / h).ceil() as usize + 1) * ((ext.y / h).ceil() as usize + 1);
        while nodes(h) > max_nodes {
            h *= 1.25;
        }
        GridSpec {
            origin: lo,
            h,
            nx: (ext.x / h).ceil() as usize + 1,
            ny: (ext.y / h).ceil() as usize + 1,
        }
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// Whether the grid has no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Position of node `(i, j)` (m).
    #[inline]
    pub fn node(&self, i: usize, j: usize) -> Vector2<f64> {
        self.origin + Vector2::new(i as f64, j as f64) * self.h
    }

    /// The indices of the 4-neighbours of node `k` (left, right, down, up), `usize::MAX`
    /// where the grid ends.
    #[inline]
    pub fn neighbours(&self, k: usize) -> [usize; 4] {
        let (i, j) = (k % self.nx, k / self.nx);
        let mut nb = [usize::MAX; 4];
        if i > 0 {
            nb[0] = k - 1;
        }
        if i + 1 < self.nx {
            nb[1] = k + 1;
        }
        if j > 0 {
            nb[2] = k - self.nx;
        }
        if j + 1 < self.ny {
            nb[3] = k + self.nx;
        }
        nb
    }

    /// Position of the node with index `k` (m).
    #[inline]
    pub fn node_at(&self, k: usize) -> Vector2<f64> {
        self.node(k % self.nx, k / self.nx)
    }

    /// The cell containing `p` (lower-left node, clamped to the grid) and the local
    /// coordinates `(fx, fy) ∈ [0, 1]²` of `p` in it (after clamping `p` to the grid).
    #[inline]
    pub fn cell(&self, p: &Vector2<f64>) -> (usize, usize, f64, f64) {
        let x = ((p.x - self.origin.x) / self.h).clamp(0.0, (self.nx - 1) as f64);
        let y = ((p.y - self.origin.y) / self.h).clamp(0.0, (self.ny - 1) as f64);
        let i = (x as usize).min(self.nx.saturating_sub(2));
        let j = (y as usize).min(self.ny.saturating_sub(2));
        (i, j, x - i as f64, y - j as f64)
    }

    /// `p` clamped to the rectangle the grid covers.
    #[inline]
    pub fn clamp(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let hi = self.node(self.nx - 1, self.ny - 1);
        Vector2::new(
            p.x.clamp(self.origin.x, hi.x),
            p.y.clamp(self.origin.y, hi.y),
        )
    }
}

/// Clearance `c(x) = min_i d_i(x)` of every node: the smallest exact signed distance
/// ([`Obstacle::signed_distance`]) to an obstacle, capped at `cap` (m). Values below
/// `cap` are exact; an obstacle whose bounding circle is farther than `cap` is not
/// evaluated. `+cap` everywhere when there is no obstacle.
///
/// The nodes are visited in tiles of [`TILE`] × [`TILE`]; each tile first keeps the
/// obstacles whose bounding circle comes within `cap` of the tile (its centre's
/// distance less the tile's half-diagonal), so that a scene of thousands of obstacles
/// (an occupancy map's rectangles, `docs/maps.md`) costs per node only the obstacles
/// near it. An obstacle left out of a tile is one every node of the tile would skip,
/// so the values are those of the plain loop over all obstacles, bit for bit.
///
/// A map obstacle whose field answers a whole grid at once
/// ([`asgism_core::obstacle_map::MapField::distance_grid`]: a map of yaw 0, by the
/// lower envelope of each row of nodes, `docs/maps.md`) is computed that way first,
/// instead of one capped query per node; its values are the queries' to rounding
/// (equal bit for bit on the shipped maps, `tests/maps.rs` of `asgism-sim`).
pub fn clearance(obstacles: &[Obstacle], spec: &GridSpec, cap: f64) -> Vec<f64> {
    let bounds: Vec<(Vector2<f64>, f64)> = obstacles.iter().map(bounding_circle).collect();
    let mut out = vec![cap; spec.len()];
    let mut per_node: Vec<usize> = Vec::with_capacity(obstacles.len());
    let mut whole = Vec::new();
    for (k, ob) in obstacles.iter().enumerate() {
        if let Obstacle::Map(m) = ob {
            whole.resize(spec.len(), 0.0);
            if m.field
                .distance_grid(&spec.origin, spec.h, spec.nx, spec.ny, &mut whole)
            {
                for (o, &d) in out.iter_mut().zip(&whole) {
                    *o = o.min(d);
                }
                continue;
            }
        }
        per_node.push(k);
    }
    drop(whole);
    let mut near: Vec<usize> = Vec::with_capacity(obstacles.len());
    for tj in (0..spec.ny).step_by(TILE) {
        for ti in (0..spec.nx).step_by(TILE) {
            let (i1, j1) = ((ti + TILE).min(spec.nx), (tj + TILE).min(spec.ny));
            let (lo, hi) = (spec.node(ti, tj), spec.node(i1 - 1, j1 - 1));
            let (centre, half) = ((lo + hi) / 2.0, (hi - lo).norm() / 2.0);
            near.clear();
            near.extend(
                per_node
                    .iter()
                    .copied()
                    .filter(|&k| (centre - bounds[k].0).norm() - bounds[k].1 - half < cap + 1e-6),
            );
            if near.is_empty() {
                continue;
            }
            for j in tj..j1 {
                for i in ti..i1 {
                    let x = spec.node(i, j);
                    let mut c = out[j * spec.nx + i];
                    for &k in &near {
                        let (centre, r) = bounds[k];
                        if (x - centre).norm() - r >= c {
                            continue;
                        }
                        c = c.min(obstacles[k].signed_distance_below(&x, c));
                    }
                    out[j * spec.nx + i] = c;
                }
            }
        }
    }
    out
}

/// Side of the tiles of [`clearance`] (nodes).
pub const TILE: usize = 16;

/// Whether the disc of radius `r` centred anywhere on the segment `a b` clears every
/// obstacle: `min_i min_{s ∈ [0, 1]} d_i(a + s(b − a)) ≥ r`, decided without sampling.
///
/// Every obstacle of asgism is convex, so its signed distance `d_i` is a convex
/// function along the segment and lies above its supporting lines at both ends; a
/// backward difference at `a` (a forward one at `b`) is a slope between the one-sided
/// derivatives' bounds, so `d_i(s) ≥ max(d_a + g_a s, d_b − g_b (L − s))` on the whole
/// segment, and the smallest value of that maximum is a rigorous lower bound. It is
/// exact when `d_i` is affine along the segment (a segment parallel to a face), which
/// is what lets a disc through a passage exactly one grid step wider than its
/// diameter. Obstacles whose bounding circle is `≥ r` from the segment are skipped.
pub fn segment_clears(obstacles: &[Obstacle], a: &Vector2<f64>, b: &Vector2<f64>, r: f64) -> bool {
    let ab = b - a;
    let len = ab.norm();
    if !(len > 0.0) {
        return obstacles.iter().all(|o| o.signed_distance(a) >= r);
    }
    let u = ab / len;
    // A step small against the grid, large against rounding.
    let step = 1e-6 * len.max(1e-3);
    for ob in obstacles {
        let (c, rad) = bounding_circle(ob);
        let s = (c - a).dot(&u).clamp(0.0, len);
        if (a + u * s - c).norm() - rad >= r {
            continue;
        }
        let da = ob.signed_distance(a);
        let db = ob.signed_distance(b);
        if da < r || db < r {
            return false;
        }
        let ga = (da - ob.signed_distance(&(a - u * step))) / step;
        let gb = (ob.signed_distance(&(b + u * step)) - db) / step;
        // Lines l1(s) = da + ga s (increasing in s when ga > 0) and l2(s) = db − gb (len − s).
        let l1 = |s: f64| da + ga * s;
        let l2 = |s: f64| db - gb * (len - s);
        let mut m = l1(0.0).max(l2(0.0)).min(l1(len).max(l2(len)));
        if (ga - gb).abs() > 1e-12 {
            let s = (db - gb * len - da) / (ga - gb);
            if (0.0..=len).contains(&s) {
                m = m.min(l1(s));
            }
        }
        // Rounding of the differences: demand a hair more than r.
        if m < r + 1e-9 {
            return false;
        }
    }
    true
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use asgism_core::obstacle::Polygon;

    /// `count` pseudo-random axis-aligned squares and circles (alternating) in
    /// `[0, 20] × [0, 15]` m, of side or radius `0.05 + U(0, 1) · spread` m, from `seed`.
    pub(crate) fn random_scene(seed: u64, count: usize, spread: f64) -> Vec<Obstacle> {
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut obstacles = Vec::new();
        for k in 0..count {
            let (x, y, s) = (next() * 20.0, next() * 15.0, 0.05 + next() * spread);
            obstacles.push(if k % 2 == 0 {
                Obstacle::Polygon(
                    Polygon::from_half_planes(
                        &[
                            (Vector2::new(1.0, 0.0), x + s),
                            (Vector2::new(-1.0, 0.0), -x),
                            (Vector2::new(0.0, 1.0), y + s),
                            (Vector2::new(0.0, -1.0), -y),
                        ],
                        0.0,
                    )
                    .unwrap(),
                )
            } else {
                Obstacle::Circle {
                    center: Vector2::new(x, y),
                    radius: s,
                    chi: 0.0,
                }
            });
        }
        obstacles
    }

    /// The tiled clearance equals the plain loop over every obstacle, bit for bit, on
    /// a scene of many small squares and circles (tiles cut by the grid's edges too).
    #[test]
    fn tiled_clearance_is_the_plain_loop() {
        let obstacles = random_scene(3, 300, 0.5);
        let spec = GridSpec::covering(&obstacles, &[], 1.0, 0.07, 1_000_000);
        for cap in [0.3, 1.0, 4.0] {
            let tiled = clearance(&obstacles, &spec, cap);
            for (k, &v) in tiled.iter().enumerate() {
                let x = spec.node_at(k);
                let plain = obstacles
                    .iter()
                    .map(|o| o.signed_distance(&x))
                    .fold(cap, f64::min);
                assert_eq!(v, plain, "node {k}, cap {cap}");
            }
        }
    }
}
