//! Whether a disc of radius `r` can move from one point to another among the obstacles:
//! a flood fill over grid nodes, written independently of the distance field so that
//! a campaign can report "a path exists" without trusting the controller's planner.
//!
//! A node is *free* when its exact clearance is at least `r + h/2`. Every point of the
//! segment between two 4-neighbour nodes (length `h`) lies within `h/2` of one of them,
//! and the clearance is 1-Lipschitz, so a chain of free nodes is a polyline along
//! which the disc's clearance is `≥ 0`. A point `x` is joined to a node `n` of its
//! neighbourhood when `c(n) ≥ r + |x − n|` (then the segment `x n` has clearance `≥ r`).
//! The answer "a path exists" is therefore sound; "no path" can be wrong only for a
//! passage whose width is within about `h` of the disc's diameter.

use crate::grid::{clearance, GridSpec};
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

    /// Labels the free nodes (`clearance ≥ radius + h/2`) of `spec` by 4-connected
    /// flood fill; `clear` holds the exact clearance of every node (capped above
    /// `radius + 2h` at least).
    pub fn new(spec: GridSpec, clear: Vec<f64>, radius: f64) -> Self {
        let thr = radius + 0.5 * spec.h;
        let mut label = vec![u32::MAX; spec.len()];
        let mut next = 0u32;
        let mut queue = VecDeque::new();
        for start in 0..spec.len() {
            if label[start] != u32::MAX || clear[start] < thr {
                continue;
            }
            label[start] = next;
            queue.push_back(start);
            while let Some(k) = queue.pop_front() {
                let (i, j) = (k % spec.nx, k / spec.nx);
                let mut visit = |m: usize| {
                    if label[m] == u32::MAX && clear[m] >= thr {
                        label[m] = next;
                        queue.push_back(m);
                    }
                };
                if i > 0 {
                    visit(k - 1);
                }
                if i + 1 < spec.nx {
                    visit(k + 1);
                }
                if j > 0 {
                    visit(k - spec.nx);
                }
                if j + 1 < spec.ny {
                    visit(k + spec.nx);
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

    /// The components the point `x` joins: labels of the nodes `n` of the 4×4 block
    /// around its cell with `c(n) ≥ r + |x − n|` (at most 16, duplicates removed).
    /// Empty when `x` lies outside the grid.
    fn joined(&self, x: &Vector2<f64>) -> Vec<u32> {
        let s = &self.spec;
        if (s.clamp(x) - x).norm() > 0.0 {
            return Vec::new();
        }
        let (ci, cj, _, _) = s.cell(x);
        let mut out = Vec::new();
        for j in cj.saturating_sub(1)..(cj + 3).min(s.ny) {
            for i in ci.saturating_sub(1)..(ci + 3).min(s.nx) {
                let k = j * s.nx + i;
                let l = self.label[k];
                if l != u32::MAX
                    && self.clear[k] >= self.radius + (s.node(i, j) - x).norm()
                    && !out.contains(&l)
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
        let a = self.joined(start);
        if a.is_empty() {
            return Reach::StartBlocked;
        }
        let b = self.joined(goal);
        if b.is_empty() {
            return Reach::GoalBlocked;
        }
        if a.iter().any(|l| b.contains(l)) {
            Reach::Exists
        } else {
            Reach::Enclosed
        }
    }

    /// The grid.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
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
