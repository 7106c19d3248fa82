//! The geodesic distance field `T` to the goal by fast marching, and its evaluation.
//!
//! `T` solves the eikonal equation `|∇T| = S(x)` with `T(goal) = 0` by Sethian's fast
//! marching method (first-order upwind; J. A. Sethian, "A fast marching level set
//! method for monotonically advancing fronts", PNAS 93(4), 1996). [`fast_march`]
//! orders its front with the untidy priority queue of Yatziv, Bartesaghi & Sapiro ("O(N)
//! implementation of the fast marching algorithm", J. Comput. Phys. 212, 2006):
//! buckets of width `δ = h·S_min / BUCKETS_PER_STEP` of `T`, first in first out within
//! a bucket, so a node may be accepted before one up to `δ` smaller; the exact
//! binary-heap order is [`fast_march_exact`]. Both accept every node once and compute it
//! by the same upwind update from its neighbours, so both fields have the property the
//! plan relies on (below); they differ by the queue's error, measured against each
//! other in `tests/nav.rs` (`untidy_queue_stays_within_its_bound_of_the_exact_order`). The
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

/// Buckets of the untidy queue per grid step of `T` at the least slowness: the
/// bucket width is `δ = h·S_min / BUCKETS_PER_STEP`.
pub const BUCKETS_PER_STEP: usize = 2;

/// Buckets kept in the ring of the untidy queue (`δ·RING` of `T` ahead of the front;
/// entries farther ahead, e.g. inside obstacles, wait in an exact heap).
const RING: usize = 4096;

/// The untidy priority queue (Yatziv, Bartesaghi & Sapiro 2006): a ring of [`RING`]
/// buckets of width `delta`, the bucket `⌊T/δ⌋` of an entry taken modulo the ring,
/// first in first out within a bucket; entries beyond the ring wait in a binary heap
/// and enter the ring as the front comes within its reach. Pops never go back in `T`
/// by more than one bucket: a pushed value below the current bucket (only by rounding:
/// an upwind update is never below the accepted value it came from) joins the current
/// bucket.
struct UntidyQueue {
    delta: f64,
    ring: Vec<Vec<u32>>,
    /// Read position in the current bucket.
    read: usize,
    /// Absolute index of the current bucket.
    cur: u64,
    in_ring: usize,
    /// One bit per ring slot: whether it holds an entry (to skip empty buckets).
    occupied: [u64; RING / 64],
    overflow: BinaryHeap<Entry>,
}

impl UntidyQueue {
    fn new(delta: f64) -> Self {
        UntidyQueue {
            delta,
            ring: vec![Vec::new(); RING],
            read: 0,
            cur: 0,
            in_ring: 0,
            occupied: [0; RING / 64],
            overflow: BinaryHeap::new(),
        }
    }

    #[inline]
    fn bucket(&self, v: f64) -> u64 {
        // `as` saturates: an infinite or huge value goes to the overflow heap.
        ((v / self.delta) as u64).max(self.cur)
    }

    #[inline]
    fn push(&mut self, v: f64, k: usize) {
        let b = self.bucket(v);
        if b < self.cur + RING as u64 {
            self.put(b, k);
        } else {
            self.overflow.push(Entry(v, k));
        }
    }

    #[inline]
    fn put(&mut self, b: u64, k: usize) {
        let slot = (b % RING as u64) as usize;
        self.ring[slot].push(k as u32);
        self.occupied[slot / 64] |= 1 << (slot % 64);
        self.in_ring += 1;
    }

    /// Distance (in buckets, `1..RING`) from slot `from` to the next occupied slot,
    /// cyclically; there must be one.
    #[inline]
    fn next_occupied(&self, from: usize) -> u64 {
        let words = RING / 64;
        for step in 0..=words {
            let w = (from / 64 + step) % words;
            let mut bits = self.occupied[w];
            if step == 0 {
                // Only slots after `from` in its own word.
                bits &= (!0u64).checked_shl((from % 64 + 1) as u32).unwrap_or(0);
            }
            if bits != 0 {
                let slot = w * 64 + bits.trailing_zeros() as usize;
                return ((slot + RING - from) % RING) as u64;
            }
        }
        // Wrapped round to `from`'s own word: the slots before it.
        let w = from / 64;
        let bits = self.occupied[w] & ((1u64 << (from % 64)) - 1);
        let slot = w * 64 + bits.trailing_zeros() as usize;
        ((slot + RING - from) % RING) as u64
    }

    /// Moves the heap's entries that the ring now reaches into it.
    #[inline]
    fn pull(&mut self) {
        while let Some(&Entry(v, k)) = self.overflow.peek() {
            let b = self.bucket(v);
            if b >= self.cur + RING as u64 {
                break;
            }
            self.overflow.pop();
            self.put(b, k);
        }
    }

    #[inline]
    fn pop(&mut self) -> Option<usize> {
        loop {
            let slot = (self.cur % RING as u64) as usize;
            if let Some(&k) = self.ring[slot].get(self.read) {
                self.read += 1;
                self.in_ring -= 1;
                return Some(k as usize);
            }
            // The current bucket is spent: on to the next occupied one, or to the heap.
            self.ring[slot].clear();
            self.read = 0;
            self.occupied[slot / 64] &= !(1 << (slot % 64));
            if self.in_ring == 0 {
                let &Entry(v, _) = self.overflow.peek()?;
                self.cur = self.bucket(v);
            } else {
                self.cur += self.next_occupied(slot);
            }
            self.pull();
        }
    }
}

/// The front of fast marching: the nodes whose value has been lowered, in the order
/// they are accepted.
trait Front {
    /// Node `k` has the new tentative value `v`.
    fn push(&mut self, v: f64, k: usize);
    /// The next node to accept (an entry of a node already accepted is skipped by the
    /// caller).
    fn pop(&mut self) -> Option<usize>;
}

impl Front for UntidyQueue {
    #[inline]
    fn push(&mut self, v: f64, k: usize) {
        UntidyQueue::push(self, v, k)
    }
    #[inline]
    fn pop(&mut self) -> Option<usize> {
        UntidyQueue::pop(self)
    }
}

/// The exact order: a binary heap of `(T, index)`. An entry superseded by a smaller
/// value of its node is popped after that one, when the node is already accepted.
impl Front for BinaryHeap<Entry> {
    #[inline]
    fn push(&mut self, v: f64, k: usize) {
        BinaryHeap::push(self, Entry(v, k))
    }
    #[inline]
    fn pop(&mut self) -> Option<usize> {
        BinaryHeap::pop(self).map(|Entry(_, k)| k)
    }
}

/// Fast marching from `goal` over the slowness `slow` (one value per node, `≥ 1`
/// where free), its front ordered by the untidy queue (see the module documentation):
/// `O(1)` per node instead of a heap's `O(log n)`. The four nodes of the goal's cell
/// start at their straight-line distance (times their slowness). Deterministic.
///
/// Every node but those four is accepted with the value of the upwind update from a
/// neighbour accepted before it, which exceeds that neighbour's value, and no accepted
/// value changes afterwards: every other node has a 4-neighbour of smaller `T`, so `T`
/// has no local minimum but the goal's cell, whatever the order of acceptance.
pub fn fast_march(spec: &GridSpec, slow: &[f64], goal: &nalgebra::Vector2<f64>) -> Vec<f64> {
    let s_min = slow.iter().copied().fold(f64::INFINITY, f64::min);
    let s_min = if s_min > 0.0 && s_min.is_finite() {
        s_min
    } else {
        1.0
    };
    let queue = UntidyQueue::new(spec.h * s_min / BUCKETS_PER_STEP as f64);
    march(spec, slow, goal, queue)
}

/// Fast marching as [`fast_march`], its front ordered exactly by a binary heap
/// (increasing `T`, ties by node index): the reference the untidy queue is measured
/// against.
pub fn fast_march_exact(spec: &GridSpec, slow: &[f64], goal: &nalgebra::Vector2<f64>) -> Vec<f64> {
    march(spec, slow, goal, BinaryHeap::new())
}

/// Fast marching from `goal` with the front `front`.
fn march(
    spec: &GridSpec,
    slow: &[f64],
    goal: &nalgebra::Vector2<f64>,
    mut front: impl Front,
) -> Vec<f64> {
    let n = spec.len();
    let mut t = vec![f64::INFINITY; n];
    let mut known = vec![false; n];
    let (gi, gj, _, _) = spec.cell(goal);
    for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let (i, j) = (gi + di, gj + dj);
        if i < spec.nx && j < spec.ny {
            let k = j * spec.nx + i;
            t[k] = (spec.node(i, j) - goal).norm() * slow[k];
            front.push(t[k], k);
        }
    }
    while let Some(k) = front.pop() {
        if known[k] {
            continue;
        }
        known[k] = true;
        for m in spec.neighbours(k) {
            if m == usize::MAX || known[m] {
                continue;
            }
            let cand = local_solve(spec, &t, m, slow[m]);
            if cand < t[m] {
                t[m] = cand;
                front.push(cand, m);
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
