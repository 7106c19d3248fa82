//! Whether a disc of radius `r` can move from one point to another among the obstacles:
//! a flood fill over grid nodes, written independently of the distance field so that
//! a campaign can report "a path exists" without trusting the controller's planner.
//!
//! Two 4-neighbour nodes `n, n'` (distance `h`) are *joined* when the disc clears the
//! whole segment between them. The clearance `c` is 1-Lipschitz, so
//! `c(n) + c(n') − h ≥ 2r` suffices (every node of clearance `≥ r + h/2` is joined to
//! every such neighbour); [`Connectivity::with_exact_edges`] also joins nodes of
//! clearance `≥ r` whose segment passes the exact test [`segment_clears`] (convex
//! obstacles), so that a passage of width `≥ 2r + h` is open whatever its offset to the
//! grid. A point `x` is joined to a node `n` of its neighbourhood when
//! `c(n) ≥ r + |x − n|` (then the segment `x n` has clearance `≥ r`), or, with the
//! obstacles at hand, when the segment passes the exact test. The answer "a path
//! exists" is therefore sound; "no path" can be wrong only for a passage narrower than
//! `2r + h` (the plain test: `2r + 2h`).

use crate::grid::{clearance, segment_clears, GridSpec, TILE};
use asgism_core::control::asg_ism_safe::bounding_circle;
use asgism_core::Obstacle;
use nalgebra::Vector2;
use std::collections::VecDeque;

/// The outcome of a path-existence check.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reach {
    /// A collision-free path of the disc joins the two points.
    Exists,
    /// The start point itself is not clear of the obstacles for the disc (or joins no
    /// free node).
    StartBlocked,
    /// The goal point is not clear of the obstacles for the disc (or joins no free node).
    GoalBlocked,
    /// Both points are clear, but in different connected components: the goal (or the
    /// start) is enclosed.
    Enclosed,
}

impl Reach {
    /// Whether a path exists.
    pub fn exists(&self) -> bool {
        *self == Reach::Exists
    }
    /// Short name (`exists`, `start_blocked`, `goal_blocked`, `enclosed`).
    pub fn name(&self) -> &'static str {
        match self {
            Reach::Exists => "exists",
            Reach::StartBlocked => "start_blocked",
            Reach::GoalBlocked => "goal_blocked",
            Reach::Enclosed => "enclosed",
        }
    }
}

/// Connected components of the free nodes of a grid for a disc of radius `radius`.
#[derive(Clone, Debug)]
pub struct Connectivity {
    spec: GridSpec,
    radius: f64,
    clear: Vec<f64>,
    /// Component label per node, `u32::MAX` for a blocked node.
    label: Vec<u32>,
}

impl Connectivity {
    /// The component label of every node (`u32::MAX` for a blocked node).
    pub fn labels(&self) -> &[u32] {
        &self.label
    }

    /// Labels the nodes of clearance `≥ radius` of `spec` by 4-connected flood fill
    /// over the joined pairs (the Lipschitz test only); `clear` holds the exact
    /// clearance of every node (capped above `radius + 2h` at least).
    pub fn new(spec: GridSpec, clear: Vec<f64>, radius: f64) -> Self {
        Self::build(spec, clear, radius, &[])
    }

    /// As [`Connectivity::new`], and joins two neighbours of clearance `≥ radius` that
    /// the Lipschitz test does not join when the segment between them passes the exact
    /// test among `obstacles` ([`segment_clears`]; only nodes within `h/2` of the
    /// threshold need it).
    pub fn with_exact_edges(
        spec: GridSpec,
        clear: Vec<f64>,
        radius: f64,
        obstacles: &[Obstacle],
    ) -> Self {
        Self::build(spec, clear, radius, obstacles)
    }

    fn build(spec: GridSpec, clear: Vec<f64>, radius: f64, obstacles: &[Obstacle]) -> Self {
        let h = spec.h;
        let mut near = TileObstacles::new(&spec, obstacles, radius);
        let mut joined = |k: usize, m: usize| {
            if clear[m] < radius {
                return false;
            }
            if clear[k] + clear[m] - h >= 2.0 * radius {
                return true;
            }
            !obstacles.is_empty()
                && segment_clears(near.of(k), &spec.node_at(k), &spec.node_at(m), radius)
        };
        let mut label = vec![u32::MAX; spec.len()];
        let mut next = 0u32;
        let mut queue = VecDeque::new();
        for start in 0..spec.len() {
            if label[start] != u32::MAX || clear[start] < radius {
                continue;
            }
            label[start] = next;
            queue.push_back(start);
            while let Some(k) = queue.pop_front() {
                for m in spec.neighbours(k) {
                    if m != usize::MAX && label[m] == u32::MAX && joined(k, m) {
                        label[m] = next;
                        queue.push_back(m);
                    }
                }
            }
            next += 1;
        }
        Connectivity {
            spec,
            radius,
            clear,
            label,
        }
    }

    /// Number of connected components of free nodes.
    pub fn components(&self) -> usize {
        self.label
            .iter()
            .filter(|&&l| l != u32::MAX)
            .map(|&l| l as usize + 1)
            .max()
            .unwrap_or(0)
    }

    /// The components the point `x` joins: labels of the nodes `n` of the block
    /// around its cell with `c(n) ≥ r + |x − n|`, or, when `obstacles` is not empty,
    /// whose segment to `x` passes the exact test (duplicates removed). Empty when `x`
    /// lies outside the grid.
    fn joined(&self, x: &Vector2<f64>, obstacles: &[Obstacle]) -> Vec<u32> {
        let s = &self.spec;
        if (s.clamp(x) - x).norm() > 0.0 {
            return Vec::new();
        }
        let (ci, cj, _, _) = s.cell(x);
        let reach = if obstacles.is_empty() { 1 } else { 2 };
        let mut out = Vec::new();
        for j in cj.saturating_sub(reach)..(cj + 2 + reach).min(s.ny) {
            for i in ci.saturating_sub(reach)..(ci + 2 + reach).min(s.nx) {
                let k = j * s.nx + i;
                let l = self.label[k];
                if l == u32::MAX || out.contains(&l) {
                    continue;
                }
                let n = s.node(i, j);
                if self.clear[k] >= self.radius + (n - x).norm()
                    || (!obstacles.is_empty() && segment_clears(obstacles, x, &n, self.radius))
                {
                    out.push(l);
                }
            }
        }
        out
    }

    /// Whether the disc can move from `start` to `goal` (both must have clearance
    /// `≥ radius` to be joined to the grid at all).
    pub fn reach(&self, start: &Vector2<f64>, goal: &Vector2<f64>) -> Reach {
        self.reach_among(start, goal, &[])
    }

    /// [`Connectivity::reach`], joining the two points to the grid by the exact
    /// segment test among `obstacles` too (a point on the edge of the free set, e.g.
    /// a start whose body disc plus margin just clears an obstacle, is then joined).
    pub fn reach_among(
        &self,
        start: &Vector2<f64>,
        goal: &Vector2<f64>,
        obstacles: &[Obstacle],
    ) -> Reach {
        let a = self.joined(start, obstacles);
        if a.is_empty() {
            return Reach::StartBlocked;
        }
        let b = self.joined(goal, obstacles);
        if b.is_empty() {
            return Reach::GoalBlocked;
        }
        if a.iter().any(|l| b.contains(l)) {
            Reach::Exists
        } else {
            Reach::Enclosed
        }
    }

    /// The clearance of node `k` (capped).
    pub fn clearance(&self, k: usize) -> f64 {
        self.clear[k]
    }

    /// The grid.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }
}

/// The obstacles that can matter to [`segment_clears`] for a segment from a node of a
/// tile ([`TILE`] × [`TILE`] nodes) to one of its 4-neighbours, per tile, found when a
/// tile first needs them: the obstacles whose bounding circle comes within the disc's
/// radius (plus 10⁻⁶ m) of the tile's nodes grown by one grid step. [`segment_clears`]
/// skips every other obstacle for such a segment (its bounding circle is `≥ r` from
/// the segment), so the answer over the tile's list is the answer over all obstacles;
/// a scene of thousands of obstacles (a map's rectangles) costs per segment only the
/// ones near it.
struct TileObstacles<'a> {
    spec: GridSpec,
    obstacles: &'a [Obstacle],
    bounds: Vec<(Vector2<f64>, f64)>,
    radius: f64,
    tiles_x: usize,
    tiles: Vec<Option<Vec<Obstacle>>>,
}

impl<'a> TileObstacles<'a> {
    fn new(spec: &GridSpec, obstacles: &'a [Obstacle], radius: f64) -> Self {
        let tiles_x = spec.nx.div_ceil(TILE);
        let tiles_y = spec.ny.div_ceil(TILE);
        TileObstacles {
            spec: *spec,
            obstacles,
            bounds: obstacles.iter().map(bounding_circle).collect(),
            radius,
            tiles_x,
            tiles: if obstacles.is_empty() {
                Vec::new()
            } else {
                vec![None; tiles_x * tiles_y]
            },
        }
    }

    /// The obstacles near the tile of node `k`.
    fn of(&mut self, k: usize) -> &[Obstacle] {
        let s = &self.spec;
        let (ti, tj) = ((k % s.nx) / TILE, (k / s.nx) / TILE);
        let t = tj * self.tiles_x + ti;
        if self.tiles[t].is_none() {
            let (i0, j0) = (ti * TILE, tj * TILE);
            let (i1, j1) = ((i0 + TILE).min(s.nx) - 1, (j0 + TILE).min(s.ny) - 1);
            let (lo, hi) = (s.node(i0, j0), s.node(i1, j1));
            let centre = (lo + hi) / 2.0;
            let half = (hi - lo).norm() / 2.0 + s.h * std::f64::consts::SQRT_2;
            let list = self
                .obstacles
                .iter()
                .zip(&self.bounds)
                .filter(|(_, (c, r))| (centre - c).norm() - r - half < self.radius + 1e-6)
                .map(|(o, _)| *o)
                .collect();
            self.tiles[t] = Some(list);
        }
        self.tiles[t].as_deref().unwrap_or(&[])
    }
}

/// Whether a disc of radius `radius` (m) can move from `start` to `goal` among
/// `obstacles`, checked on its own grid of spacing `resolution` (m) covering the scene
/// with `padding` (m) around it (see the module documentation for what the answer
/// guarantees).
pub fn path_exists(
    obstacles: &[Obstacle],
    start: &Vector2<f64>,
    goal: &Vector2<f64>,
    radius: f64,
    resolution: f64,
    padding: f64,
) -> Reach {
    let spec = GridSpec::covering(obstacles, &[*start, *goal], padding, resolution, 4_000_000);
    let cap = radius + 4.0 * spec.h;
    let clear = clearance(obstacles, &spec, cap);
    Connectivity::new(spec, clear, radius).reach(start, goal)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The per-tile lists of [`TileObstacles`] give [`segment_clears`] the answer of the
    /// whole obstacle list on every grid edge, on a scene of many small squares and
    /// circles with the disc radius near their spacing (so that both answers occur).
    #[test]
    fn tile_lists_decide_segments_as_all_obstacles() {
        let obstacles = crate::grid::tests::random_scene(7, 200, 0.4);
        let spec = GridSpec::covering(&obstacles, &[], 1.0, 0.13, 1_000_000);
        let radius = 0.3;
        let mut near = TileObstacles::new(&spec, &obstacles, radius);
        let (mut open, mut shut) = (0, 0);
        for k in 0..spec.len() {
            let (i, j) = (k % spec.nx, k / spec.nx);
            let mut nb = vec![];
            if i + 1 < spec.nx {
                nb.push(k + 1);
            }
            if j + 1 < spec.ny {
                nb.push(k + spec.nx);
            }
            if i > 0 {
                nb.push(k - 1);
            }
            for m in nb {
                let (a, b) = (spec.node_at(k), spec.node_at(m));
                let all = segment_clears(&obstacles, &a, &b, radius);
                assert_eq!(segment_clears(near.of(k), &a, &b, radius), all, "{k}-{m}");
                if all {
                    open += 1;
                } else {
                    shut += 1;
                }
            }
        }
        assert!(open > 1000 && shut > 1000, "{open} open, {shut} shut");
    }
}
