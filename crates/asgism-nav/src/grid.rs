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
    /// The grid covering the bounding circles of `obstacles` and the points `include`,
    /// plus `padding` (m) on every side, at spacing `resolution` (m), coarsened if
    /// needed so that it has at most `max_nodes` nodes.
    pub fn covering(
        obstacles: &[Obstacle],
        include: &[Vector2<f64>],
        padding: f64,
        resolution: f64,
        max_nodes: usize,
    ) -> Self {
        let mut lo = Vector2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for ob in obstacles {
            let (c, r) = bounding_circle(ob);
            lo = lo.inf(&(c - Vector2::new(r, r)));
            hi = hi.sup(&(c + Vector2::new(r, r)));
        }
        for p in include {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if !(lo.x <= hi.x) {
            lo = Vector2::zeros();
            hi = Vector2::zeros();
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
pub fn clearance(obstacles: &[Obstacle], spec: &GridSpec, cap: f64) -> Vec<f64> {
    let bounds: Vec<(Vector2<f64>, f64)> = obstacles.iter().map(bounding_circle).collect();
    let mut out = vec![cap; spec.len()];
    let mut near: Vec<usize> = Vec::with_capacity(obstacles.len());
    for tj in (0..spec.ny).step_by(TILE) {
        for ti in (0..spec.nx).step_by(TILE) {
            let (i1, j1) = ((ti + TILE).min(spec.nx), (tj + TILE).min(spec.ny));
            let (lo, hi) = (spec.node(ti, tj), spec.node(i1 - 1, j1 - 1));
            let (centre, half) = ((lo + hi) / 2.0, (hi - lo).norm() / 2.0);
            near.clear();
            near.extend(
                (0..obstacles.len())
                    .filter(|&k| (centre - bounds[k].0).norm() - bounds[k].1 - half < cap + 1e-6),
            );
            for j in tj..j1 {
                for i in ti..i1 {
                    let x = spec.node(i, j);
                    let mut c = cap;
                    for &k in &near {
                        let (centre, r) = bounds[k];
                        if (x - centre).norm() - r >= c {
                            continue;
                        }
                        c = c.min(obstacles[k].signed_distance(&x));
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

#[cfg(test)]
mod tests {
    use super::*;
    use asgism_core::obstacle::Polygon;

    /// The tiled clearance equals the plain loop over every obstacle, bit for bit, on
    /// a scene of many small squares and circles (tiles cut by the grid's edges too).
    #[test]
    fn tiled_clearance_is_the_plain_loop() {
        let mut state = 3u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut obstacles = Vec::new();
        for k in 0..300 {
            let (x, y, s) = (next() * 20.0, next() * 15.0, 0.05 + next() * 0.5);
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
