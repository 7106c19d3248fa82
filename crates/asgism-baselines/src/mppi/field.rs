//! The obstacle distance of `mppi`'s cost critic: the exact signed distance to the
//! nearest obstacle, sampled once on a grid and read back by bilinear interpolation.
//!
//! # Error
//! The exact distance `d` is 1-Lipschitz, so each node value differs from `d(p)` by at
//! most the node's distance to `p`; the interpolant is a convex combination of the four
//! nodes of `p`'s cell, hence `|d̃(p) − d(p)| ≤ Σ wᵢ ‖p − cᵢ‖ ≤ h/√2` at the cell
//! centre and `≤ h√2` anywhere (`h` the spacing; 0.035 m / 0.071 m at the default
//! 0.05 m). It is exact where `d` is affine on the cell (one flat edge nearest); it
//! errs most near corners and near the medial axis between obstacles, where `d` has a
//! kink. The test `field_error_is_within_the_bound` measures it. Outside the grid the
//! nearest border node's value is used (the grid covers the scene with a border).

use asgism_core::control::asg_ism_safe::bounding_circle;
use asgism_core::Obstacle;
use nalgebra::Vector2;

/// A distance field on a regular grid.
#[derive(Clone, Debug)]
pub struct DistanceField {
    origin: Vector2<f64>,
    h: f64,
    inv_h: f64,
    nx: usize,
    ny: usize,
    /// Per node: the distance and a cost of it ([`DistanceField::set_cost`]).
    values: Vec<[f64; 2]>,
}

impl DistanceField {
    /// Samples `min_j d_j` of `obstacles` on the nodes of spacing `h` over the box
    /// spanned by `include` and the obstacles' bounding discs, grown by `padding` (m).
    /// Without obstacles every value is `f64::INFINITY`.
    pub fn new(obstacles: &[Obstacle], include: &[Vector2<f64>], h: f64, padding: f64) -> Self {
        let mut lo = Vector2::new(f64::INFINITY, f64::INFINITY);
        let mut hi = -lo;
        for p in include {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        for o in obstacles {
            let (c, r) = bounding_circle(o);
            lo = lo.inf(&(c - Vector2::new(r, r)));
            hi = hi.sup(&(c + Vector2::new(r, r)));
        }
        if !lo.x.is_finite() {
            lo = Vector2::zeros();
            hi = Vector2::zeros();
        }
        lo -= Vector2::new(padding, padding);
        hi += Vector2::new(padding, padding);
        let nx = ((hi.x - lo.x) / h).ceil() as usize + 1;
        let ny = ((hi.y - lo.y) / h).ceil() as usize + 1;
        let mut values = vec![[f64::INFINITY, 0.0]; nx * ny];
        for j in 0..ny {
            for i in 0..nx {
                let p = lo + Vector2::new(i as f64 * h, j as f64 * h);
                values[j * nx + i][0] = obstacles
                    .iter()
                    .map(|o| o.signed_distance(&p))
                    .fold(f64::INFINITY, f64::min);
            }
        }
        DistanceField {
            origin: lo,
            h,
            inv_h: 1.0 / h,
            nx,
            ny,
            values,
        }
    }

    /// The grid spacing `h` (m).
    pub fn spacing(&self) -> f64 {
        self.h
    }

    /// Stores `cost(d)` of each node's distance `d` as the second channel (the
    /// costmap of the cost critic: Nav2 reads the inflation cost of a cell, here it is
    /// interpolated between the nodes).
    pub fn set_cost(&mut self, cost: impl Fn(f64) -> f64) {
        for v in &mut self.values {
            v[1] = cost(v[0]);
        }
    }

    /// The bilinear interpolants of the distance `d̃(x, y)` (m) and of the cost.
    #[inline(always)]
    pub fn at2(&self, x: f64, y: f64) -> (f64, f64) {
        let gx = ((x - self.origin.x) * self.inv_h).clamp(0.0, (self.nx - 1) as f64);
        let gy = ((y - self.origin.y) * self.inv_h).clamp(0.0, (self.ny - 1) as f64);
        let i = (gx as usize).min(self.nx.saturating_sub(2));
        let j = (gy as usize).min(self.ny.saturating_sub(2));
        let (fx, fy) = (gx - i as f64, gy - j as f64);
        let k = j * self.nx + i;
        let v = &self.values;
        let (a, b) = (v[k], v[k + 1]);
        let (c, d) = (v[k + self.nx], v[k + self.nx + 1]);
        let mut out = [0.0; 2];
        for (ch, o) in out.iter_mut().enumerate() {
            let low = a[ch] + (b[ch] - a[ch]) * fx;
            let high = c[ch] + (d[ch] - c[ch]) * fx;
            *o = low + (high - low) * fy;
        }
        (out[0], out[1])
    }

    /// The bilinear interpolant `d̃(x, y)` (m).
    #[inline]
    pub fn at(&self, x: f64, y: f64) -> f64 {
        self.at2(x, y).0
    }
}
