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
//!
//! The rollouts read an `f32` copy of the nodes from grid coordinates
//! ([`DistanceField::at2_grid`]): the same interpolation, rounded to `f32` (node values
//! within half an ulp, ≤ 10⁻⁶ m and 10⁻⁵ cost units at the scenes' ranges, the
//! interpolation within a few ulps).

use asgism_core::control::asg_ism_safe::bounding_circle;
use asgism_core::Obstacle;
use nalgebra::Vector2;

/// `2²³` and its representation.
const TWO23: f32 = 8_388_608.0;
const TWO23_BITS: u32 = 0x4B00_0000;

/// `max(a, b)` as the instruction computes it (`b` if either is NaN); it vectorises
/// as `maxps` (`f32::max` does not: it handles NaN).
#[inline(always)]
pub(crate) fn max_f(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// `min(a, b)` as the instruction computes it (`b` if either is NaN).
#[inline(always)]
pub(crate) fn min_f(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// `⌊x⌋` for `0 ≤ x < 2²²` without a conversion to an integer (vectorises): `x`
/// rounded to an integer by adding and removing `2²³`, minus 1 if that rounded up.
#[inline(always)]
fn floor_small(x: f32) -> f32 {
    let r = (x + TWO23) - TWO23;
    if r > x {
        r - 1.0
    } else {
        r
    }
}

/// Most points [`DistanceField::gather`] reads at once.
pub const GATHER: usize = 64;

/// The nodes of the cells of up to [`GATHER`] points and their fractions in the cell
/// ([`DistanceField::gather`]), struct of arrays: `[node][channel][point]`, the nodes
/// in the order `(i, j)`, `(i + 1, j)`, `(i, j + 1)`, `(i + 1, j + 1)`.
#[derive(Clone, Debug)]
pub struct Nodes {
    v: [[[f32; GATHER]; 2]; 4],
    fx: [f32; GATHER],
    fy: [f32; GATHER],
}

impl Default for Nodes {
    fn default() -> Self {
        Self::new()
    }
}

impl Nodes {
    /// Zeroed.
    pub fn new() -> Self {
        Nodes {
            v: [[[0.0; GATHER]; 2]; 4],
            fx: [0.0; GATHER],
            fy: [0.0; GATHER],
        }
    }

    /// The bilinear interpolants `(d̃, cost)` of point `l` (the arithmetic of
    /// [`DistanceField::at2_grid`]).
    #[inline(always)]
    pub fn lerp(&self, l: usize) -> (f32, f32) {
        let (fx, fy) = (self.fx[l], self.fy[l]);
        let v = &self.v;
        let ch = |c: usize| {
            let a = v[0][c][l] + (v[1][c][l] - v[0][c][l]) * fx;
            let b = v[2][c][l] + (v[3][c][l] - v[2][c][l]) * fx;
            a + (b - a) * fy
        };
        (ch(0), ch(1))
    }

    /// The smallest distance among the nodes of point `l`'s cell (m).
    #[inline(always)]
    pub fn min_distance(&self, l: usize) -> f32 {
        let v = &self.v;
        let min = |a: f32, b: f32| if a < b { a } else { b };
        min(min(v[0][0][l], v[1][0][l]), min(v[2][0][l], v[3][0][l]))
    }
}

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
    /// `values` rounded to `f32` (the rollouts' copy).
    values32: Vec<[f32; 2]>,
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
        // The f32 lookups ([`DistanceField::gather`]) index rows and columns below 2²².
        assert!(
            nx < 1 << 22 && ny < 1 << 22,
            "distance grid of {nx} × {ny} nodes: at most 2²² a side"
        );
        let mut values = vec![[f64::INFINITY, 0.0]; nx * ny];
        // The exact distance to an ellipse, a circle or a polygon is at least the
        // distance to its bounding disc, `|p − c| − r` (outside the disc the obstacle
        // is farther; inside, a ray from `p` leaves the obstacle within `r − |p − c|`),
        // so an obstacle whose bound is not below the nearest distance found cannot
        // lower the minimum: it is skipped (the nearest bound first), and the minimum
        // is the same value (test `field_skips_change_no_value`). Maps are always
        // queried. 10⁻⁹ m covers the bound's rounding.
        let discs: Vec<Option<(Vector2<f64>, f64)>> = obstacles
            .iter()
            .map(|o| match o {
                Obstacle::Map(_) => None,
                _ => Some(bounding_circle(o)),
            })
            .collect();
        let mut bound = vec![0.0; obstacles.len()];
        for j in 0..ny {
            for i in 0..nx {
                let p = lo + Vector2::new(i as f64 * h, j as f64 * h);
                values[j * nx + i][0] = nearest(obstacles, &discs, &mut bound, &p);
            }
        }
        let values32 = values.iter().map(|v| [v[0] as f32, v[1] as f32]).collect();
        DistanceField {
            origin: lo,
            h,
            inv_h: 1.0 / h,
            nx,
            ny,
            values,
            values32,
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
        for (v, w) in self.values.iter_mut().zip(&mut self.values32) {
            v[1] = cost(v[0]);
            w[1] = v[1] as f32;
        }
    }

    /// The grid coordinates `((x − x₀)/h, (y − y₀)/h)` of the point `(x, y)` (m).
    pub fn grid_coords(&self, x: f64, y: f64) -> (f64, f64) {
        (
            (x - self.origin.x) * self.inv_h,
            (y - self.origin.y) * self.inv_h,
        )
    }

    /// `1/h` (1/m).
    pub fn inv_spacing(&self) -> f64 {
        self.inv_h
    }

    /// [`DistanceField::at2`] in `f32` from the grid coordinates `(gx, gy)`
    /// ([`DistanceField::grid_coords`]): the cell index computed once, one bounds
    /// check per row of the cell.
    #[inline(always)]
    pub fn at2_grid(&self, gx: f32, gy: f32) -> (f32, f32) {
        let gx = gx.clamp(0.0, (self.nx - 1) as f32);
        let gy = gy.clamp(0.0, (self.ny - 1) as f32);
        let i = (gx as usize).min(self.nx.saturating_sub(2));
        let j = (gy as usize).min(self.ny.saturating_sub(2));
        let (fx, fy) = (gx - i as f32, gy - j as f32);
        let k = j * self.nx + i;
        let v = &self.values32;
        let (low, high) = (&v[k..k + 2], &v[k + self.nx..k + self.nx + 2]);
        let lerp = |ch: usize| {
            let a = low[0][ch] + (low[1][ch] - low[0][ch]) * fx;
            let b = high[0][ch] + (high[1][ch] - high[0][ch]) * fx;
            a + (b - a) * fy
        };
        (lerp(0), lerp(1))
    }

    /// Reads the cells of the points of grid coordinates `(gx[l], gy[l])` (at most
    /// [`GATHER`]) into `out`: the clamping and the fractions in a loop the compiler
    /// vectorises, then the nodes, each cell's index computed once.
    #[inline(always)]
    pub fn gather(&self, gx: &[f32], gy: &[f32], out: &mut Nodes) {
        let m = gx.len().min(gy.len()).min(GATHER);
        let (hx, hy) = ((self.nx - 1) as f32, (self.ny - 1) as f32);
        let (ix, iy) = (
            self.nx.saturating_sub(2) as f32,
            self.ny.saturating_sub(2) as f32,
        );
        let mut ci = [0u32; GATHER];
        let mut cj = [0u32; GATHER];
        for l in 0..m {
            // clamp as max then min (a NaN becomes 0); the cell's corner by rounding
            // (adding and removing 2²³) then stepping down if it rounded up, at most
            // the last cell: all of it in f32 lanes. An integer-valued f32 below 2²³
            // plus 2²³ has that integer as the low bits of its representation.
            let x = min_f(max_f(gx[l], 0.0), hx);
            let y = min_f(max_f(gy[l], 0.0), hy);
            let i = min_f(floor_small(x), ix);
            let j = min_f(floor_small(y), iy);
            out.fx[l] = x - i;
            out.fy[l] = y - j;
            ci[l] = (i + TWO23).to_bits() - TWO23_BITS;
            cj[l] = (j + TWO23).to_bits() - TWO23_BITS;
        }
        let v = &self.values32;
        let nx = self.nx;
        for l in 0..m {
            let k = cj[l] as usize * nx + ci[l] as usize;
            let (low, high) = (&v[k..k + 2], &v[k + nx..k + nx + 2]);
            for c in 0..2 {
                out.v[0][c][l] = low[0][c];
                out.v[1][c][l] = low[1][c];
                out.v[2][c][l] = high[0][c];
                out.v[3][c][l] = high[1][c];
            }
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

/// `min_j d_j(p)` over `obstacles` with the bounding-disc skip of [`DistanceField::new`]
/// (`discs[j]`: obstacle `j`'s bounding disc, `None` for a map; `bound`: scratch).
fn nearest(
    obstacles: &[Obstacle],
    discs: &[Option<(Vector2<f64>, f64)>],
    bound: &mut [f64],
    p: &Vector2<f64>,
) -> f64 {
    let mut best = f64::INFINITY;
    let mut first = None;
    for (k, (o, d)) in obstacles.iter().zip(discs).enumerate() {
        match d {
            None => {
                best = best.min(o.signed_distance(p));
                bound[k] = f64::INFINITY;
            }
            Some((c, r)) => {
                let b = (p - c).norm() - r - 1e-9;
                bound[k] = b;
                if first.is_none_or(|f: usize| b < bound[f]) {
                    first = Some(k);
                }
            }
        }
    }
    if let Some(f) = first {
        best = best.min(obstacles[f].signed_distance(p));
        bound[f] = f64::INFINITY;
    }
    for (k, o) in obstacles.iter().enumerate() {
        if bound[k] < best {
            best = best.min(o.signed_distance(p));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix2;

    /// The bounding-disc skip gives every node the value of the plain minimum over all
    /// obstacles, to the bit: ellipses (one rotated), circles with and without a
    /// margin `χ`, a triangle, overlapping and far apart.
    #[test]
    fn field_skips_change_no_value() {
        let tri = asgism_core::Polygon::from_half_planes(
            &[
                (Vector2::new(0.0, -1.0), 0.0),
                (Vector2::new(1.0, 1.0), 4.0),
                (Vector2::new(-1.0, 1.0), 0.0),
            ],
            0.0,
        )
        .unwrap();
        let mut obs = vec![
            Obstacle::Ellipse {
                center: Vector2::new(1.0, -2.0),
                a: Matrix2::new(0.25, 0.0, 0.0, 1.0),
                chi: 0.0,
            },
            Obstacle::Ellipse {
                center: Vector2::new(-3.0, 3.0),
                a: Matrix2::new(0.5, 0.3, 0.3, 0.4),
                chi: 0.01,
            },
            Obstacle::Polygon(tri),
        ];
        for k in 0..12 {
            let t = k as f64 * 0.7;
            obs.push(Obstacle::Circle {
                center: Vector2::new(5.0 * t.cos(), 4.0 * (1.3 * t).sin()),
                radius: 0.2 + 0.05 * k as f64,
                chi: if k % 2 == 0 { 0.0 } else { 0.3 },
            });
        }
        let f = DistanceField::new(&obs, &[Vector2::new(-6.0, -6.0)], 0.1, 1.0);
        let mut skipped_somewhere = false;
        for j in 0..f.ny {
            for i in 0..f.nx {
                let p = f.origin + Vector2::new(i as f64 * f.h, j as f64 * f.h);
                let all = obs
                    .iter()
                    .map(|o| o.signed_distance(&p))
                    .fold(f64::INFINITY, f64::min);
                let got = f.values[j * f.nx + i][0];
                assert_eq!(
                    got.to_bits(),
                    all.to_bits(),
                    "node ({i}, {j}): {got} against {all}"
                );
                let near = obs
                    .iter()
                    .filter(|o| {
                        let (c, r) = bounding_circle(o);
                        (p - c).norm() - r - 1e-9 < all
                    })
                    .count();
                skipped_somewhere |= near < obs.len();
            }
        }
        assert!(skipped_somewhere);
    }
}
