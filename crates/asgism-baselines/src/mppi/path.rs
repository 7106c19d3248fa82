//! The path critics (follow, align; step 3 of the law, see the module documentation
//! of [`super`]), which need the furthest reached path point of the whole batch, and the
//! path-align critic's arc-length index.

use super::field::min_f as min32;
use super::rollout::{sqrt_f32, BLOCK};
use super::Mppi;

impl Mppi {
    /// The path critics (follow, align), which need the furthest reached path point;
    /// in `f32`, relative to the pose.
    #[inline(never)]
    pub(super) fn score_path(&mut self, pose: (f64, f64, f64)) {
        let pr = self.params;
        let (k_n, n) = (pr.batch_size, pr.time_steps);
        if self.path.len() < 2 {
            return;
        }
        let left = self.path_left();
        let use_follow = left >= pr.path_follow_threshold;
        let use_align = left >= pr.path_align_threshold;
        if !use_follow && !use_align {
            return;
        }
        let start = self.progress;
        // The window of path points a rollout can reach.
        let reach = self.arc[start] + self.horizon_reach() + 1.0;
        let mut end = start + 1;
        while end < self.path.len() && self.arc[end] <= reach {
            end += 1;
        }
        let b = &mut self.batch;
        for i in start..end {
            b.path_x[i] = (self.path[i].x - pose.0) as f32;
            b.path_y[i] = (self.path[i].y - pose.1) as f32;
            b.arc[i] = (self.arc[i] - self.arc[start]) as f32;
        }
        let s_n = b.slots;
        let last = b.slot[n - 1];
        // The furthest path point that is the nearest to some sample's last point
        // (the first of equals for each sample).
        let (px, py) = (&b.path_x[start..end], &b.path_y[start..end]);
        let mut furthest = 0u32;
        for k0 in (0..k_n).step_by(BLOCK) {
            let m = BLOCK.min(k_n - k0);
            let row = k0 * s_n + last * m..k0 * s_n + (last + 1) * m;
            let (xs, ys) = (&b.x[row.clone()], &b.y[row]);
            let mut best_d = [f32::INFINITY; BLOCK];
            // The index as an f32 (exact below 2²⁴), blended arithmetically so that the
            // loop vectorises.
            let mut best = [0.0f32; BLOCK];
            let (best_d, best) = (&mut best_d[..m], &mut best[..m]);
            for (p, (&qx, &qy)) in px.iter().zip(py).enumerate() {
                let pf = p as f32;
                for l in 0..m {
                    let (ex, ey) = (xs[l] - qx, ys[l] - qy);
                    let d = ex * ex + ey * ey;
                    let closer = if d < best_d[l] { 1.0 } else { 0.0 };
                    best_d[l] = min32(d, best_d[l]);
                    best[l] += closer * (pf - best[l]);
                }
            }
            furthest = best.iter().fold(furthest, |a, &i| a.max(i as u32));
        }
        let furthest = start + furthest as usize;
        if use_follow {
            let target = (furthest + pr.path_follow_offset).min(self.path.len() - 1);
            let tx = (self.path[target].x - pose.0) as f32;
            let ty = (self.path[target].y - pose.1) as f32;
            for k0 in (0..k_n).step_by(BLOCK) {
                let m = BLOCK.min(k_n - k0);
                let row = k0 * s_n + last * m..k0 * s_n + (last + 1) * m;
                let (xs, ys) = (&b.x[row.clone()], &b.y[row]);
                for (c, (&x, &y)) in b.cost[k0..k0 + m].iter_mut().zip(xs.iter().zip(ys)) {
                    let (ex, ey) = (x - tx, y - ty);
                    *c += pr.path_follow_weight * sqrt_f32(ex * ex + ey * ey) as f64;
                }
            }
        }
        if use_align && furthest - start >= pr.path_align_offset {
            let arc = &b.arc[start..=furthest];
            let (px, py) = (&b.path_x[start..=furthest], &b.path_y[start..=furthest]);
            let len = arc.len();
            let n_bins = 2 * len;
            let inv_delta = arc_bins(arc, &mut b.mid[..len], &mut b.bins[..n_bins]);
            let (mid, first) = (&b.mid[..len], &b.bins[..n_bins]);
            let step = pr.path_align_point_step;
            let mut along = [0.0f32; BLOCK];
            let mut sum = [0.0f32; BLOCK];
            let mut qx = [0.0f32; BLOCK];
            let mut qy = [0.0f32; BLOCK];
            for k0 in (0..k_n).step_by(BLOCK) {
                let m = BLOCK.min(k_n - k0);
                let base = k0 * s_n;
                let (along, sum) = (&mut along[..m], &mut sum[..m]);
                let (qx, qy) = (&mut qx[..m], &mut qy[..m]);
                along.fill(0.0);
                sum.fill(0.0);
                let mut count = 0usize;
                let mut prev = b.slot[0];
                let mut t = step;
                while t < n {
                    let sl = b.slot[t];
                    let (r0, r1) = (base + prev * m, base + sl * m);
                    let (x0, y0) = (&b.x[r0..r0 + m], &b.y[r0..r0 + m]);
                    let (x1, y1) = (&b.x[r1..r1 + m], &b.y[r1..r1 + m]);
                    for l in 0..m {
                        let (dx, dy) = (x1[l] - x0[l], y1[l] - y0[l]);
                        along[l] += sqrt_f32(dx * dx + dy * dy);
                    }
                    for l in 0..m {
                        let j = arc_point(along[l], mid, first, inv_delta);
                        qx[l] = px[j];
                        qy[l] = py[j];
                    }
                    for l in 0..m {
                        let (ex, ey) = (qx[l] - x1[l], qy[l] - y1[l]);
                        sum[l] += sqrt_f32(ex * ex + ey * ey);
                    }
                    count += 1;
                    prev = sl;
                    t += step;
                }
                if count > 0 {
                    let scale = pr.path_align_weight / count as f64;
                    for (c, &s) in b.cost[k0..k0 + m].iter_mut().zip(sum.iter()) {
                        *c += scale * s as f64;
                    }
                }
            }
        }
    }
}

/// The path-align critic's index of the arc lengths `arc` (non-decreasing, from 0):
/// the path point at an arc length `a`, the nearer of the two that bracket it (the
/// first point below 0, the last beyond the end), is the number of midpoints
/// `(arc[i] + arc[i+1])/2` below `a`. Writes the midpoints (and `+∞` last) to `mid`
/// and to `bins[q]` how many lie below `q δ`, `δ` = `arc`'s end over `bins.len()`;
/// returns `1/δ` (0 for a path of length 0). [`arc_point`] reads it.
#[inline]
pub(super) fn arc_bins(arc: &[f32], mid: &mut [f32], bins: &mut [u32]) -> f32 {
    let len = arc.len();
    for i in 0..len - 1 {
        mid[i] = 0.5 * (arc[i] + arc[i + 1]);
    }
    mid[len - 1] = f32::INFINITY;
    let delta = arc[len - 1] / bins.len() as f32;
    let mut i = 0usize;
    for (q, f) in bins.iter_mut().enumerate() {
        let edge = q as f32 * delta;
        while mid[i] < edge {
            i += 1;
        }
        *f = i as u32;
    }
    if delta > 0.0 {
        1.0 / delta
    } else {
        0.0
    }
}

/// The index of the path point at the arc length `a` ([`arc_bins`]): from bin
/// `⌊a/δ⌋ − 1`, two branch-free steps over the midpoints (rarely more; the bins are
/// half the mean spacing).
#[inline(always)]
pub(super) fn arc_point(a: f32, mid: &[f32], bins: &[u32], inv_delta: f32) -> usize {
    let q = ((a * inv_delta) as usize)
        .saturating_sub(1)
        .min(bins.len() - 1);
    let mut j = bins[q] as usize;
    j += (mid[j] < a) as usize;
    j += (mid[j] < a) as usize;
    while mid[j] < a {
        j += 1;
    }
    j
}
