//! The geodesic distance field `T` to the goal by fast marching, and its evaluation.
//!
//! `T` solves the eikonal equation `|∇T| = S(x)` with `T(goal) = 0` by Sethian's fast
//! marching method (first-order upwind, a binary heap; J. A. Sethian, "A fast marching
//! level set method for monotonically advancing fronts", PNAS 93(4), 1996). The
//! slowness `S` ([`crate::PlanParams::slowness`]) is between 1 and `1 + clearance_cost`
//! in the free space of the keep-out, and high in the keep-out band (`band_slowness`)
//! and in the obstacles and the grid cells they touch (`obstacle_slowness`): the field
//! is defined everywhere, and in the band it points out of it. `T` is the value function of a minimum-time problem, so it has no local
//! minimum but the goal (on a connected grid); its descent cannot deadlock in front of
//! a face or inside a bay.
//!
//! The node gradient is the upwind difference the scheme itself used (one side per
//! axis, the side the front came from), which has `|∇T| = S` and does not cancel on a
//! ridge of `T`; `T` and the gradient are interpolated bilinearly between nodes, so the
//! evaluated gradient is continuous.

use crate::grid::GridSpec;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// A heap entry ordered by increasing `T` (a min-heap through `BinaryHeap`).
#[derive(Clone, Copy, PartialEq)]
struct Entry(f64, usize);

impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// First-order upwind update of node `k` from its neighbours' values.
#[inline]
fn local_solve(spec: &GridSpec, t: &[f64], k: usize, f: f64) -> f64 {
    let (i, j) = (k % spec.nx, k / spec.nx);
    let a = {
        let l = if i > 0 { t[k - 1] } else { f64::INFINITY };
        let r = if i + 1 < spec.nx {
            t[k + 1]
        } else {
            f64::INFINITY
        };
        l.min(r)
    };
    let b = {
        let d = if j > 0 { t[k - spec.nx] } else { f64::INFINITY };
        let u = if j + 1 < spec.ny {
            t[k + spec.nx]
        } else {
            f64::INFINITY
        };
        d.min(u)
    };
    let hf = spec.h * f;
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    if hi - lo >= hf {
        lo + hf
    } else {
        0.5 * (lo + hi + (2.0 * hf * hf - (hi - lo) * (hi - lo)).sqrt())
    }
}

/// Fast marching from `goal` over the slowness `slow` (one value per node, `≥ 1`
/// where free). The four nodes of the goal's cell start at their straight-line
/// distance (times their slowness). Deterministic: ties are broken by node index.
pub fn fast_march(spec: &GridSpec, slow: &[f64], goal: &nalgebra::Vector2<f64>) -> Vec<f64> {
    let n = spec.len();
    let mut t = vec![f64::INFINITY; n];
    let mut known = vec![false; n];
    let mut heap = BinaryHeap::new();
    let (gi, gj, _, _) = spec.cell(goal);
    for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let (i, j) = (gi + di, gj + dj);
        if i < spec.nx && j < spec.ny {
            let k = j * spec.nx + i;
            t[k] = (spec.node(i, j) - goal).norm() * slow[k];
            heap.push(Entry(t[k], k));
        }
    }
    while let Some(Entry(v, k)) = heap.pop() {
        if known[k] || v > t[k] {
            continue;
        }
        known[k] = true;
        let (i, j) = (k % spec.nx, k / spec.nx);
        let mut nb = [usize::MAX; 4];
        if i > 0 {
            nb[0] = k - 1;
        }
        if i + 1 < spec.nx {
            nb[1] = k + 1;
        }
        if j > 0 {
            nb[2] = k - spec.nx;
        }
        if j + 1 < spec.ny {
            nb[3] = k + spec.nx;
        }
        for m in nb {
            if m == usize::MAX || known[m] {
                continue;
            }
            let cand = local_solve(spec, &t, m, slow[m]);
            if cand < t[m] {
                t[m] = cand;
                heap.push(Entry(cand, m));
            }
        }
    }
    t
}

/// Upwind gradient of `t` at every node: per axis, the one-sided difference towards
/// the smaller neighbour (zero where both neighbours are larger).
pub fn upwind_gradient(spec: &GridSpec, t: &[f64]) -> Vec<[f64; 2]> {
    (0..spec.len()).map(|k| gradient_at(spec, t, k)).collect()
}

/// The upwind gradient of `t` at node `k` ([`upwind_gradient`] at one node).
#[inline]
pub fn gradient_at(spec: &GridSpec, t: &[f64], k: usize) -> [f64; 2] {
    let (i, j) = (k % spec.nx, k / spec.nx);
    let h = spec.h;
    let tk = t[k];
    let l = if i > 0 { t[k - 1] } else { f64::INFINITY };
    let r = if i + 1 < spec.nx {
        t[k + 1]
    } else {
        f64::INFINITY
    };
    let d = if j > 0 { t[k - spec.nx] } else { f64::INFINITY };
    let u = if j + 1 < spec.ny {
        t[k + spec.nx]
    } else {
        f64::INFINITY
    };
    let gx = if l.min(r) >= tk {
        0.0
    } else if l <= r {
        (tk - l) / h
    } else {
        (r - tk) / h
    };
    let gy = if d.min(u) >= tk {
        0.0
    } else if d <= u {
        (tk - d) / h
    } else {
        (u - tk) / h
    };
    [gx, gy]
}
