//! Obstacle shapes of the seed paper, section 8.1, eqs. (34), (49).
//!
//! Every shape carries the paper's constraint function `g` whose forbidden area is
//! `g ≤ 0` (eq. (34)), the margin `χ` being part of `g` exactly as printed in (49).
//! For the penalty (33) each shape exposes a *level* `h(p) ≥ 0`, zero on the forbidden
//! area and growing outside it:
//!
//! * ellipse and circle: `h = [g]_+` with `g = (p − c)ᵀA(p − c) − 1 + χ`;
//! * convex polygon: `h = κ = Σ_i [g_i]_+²` with `g_i = n_iᵀp − b_i + χ`, the paper's
//!   triangle construction.
//!
//! [`Obstacle::signed_distance`] is the exact Euclidean distance from a point to the
//! boundary of the forbidden area, negative inside; it is used by metrics, never by a
//! controller.

use libm::{fabs, sqrt};
use nalgebra::{Matrix2, Vector2};

/// Largest number of half-planes of a [`Obstacle::Polygon`] (no allocation in the core).
pub const MAX_HALF_PLANES: usize = 8;

/// A convex obstacle in the plane (positions in m, matrices in m⁻²).
/// (`Polygon` is larger than the other variants; boxing it would cost `Copy` and the
/// allocation-free core.)
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Obstacle {
    /// Ellipse `g(p) = (p − c)ᵀA(p − c) − 1 + χ`, `A` symmetric positive definite (eq. (49)).
    Ellipse {
        /// Centre `c` (m).
        center: Vector2<f64>,
        /// Shape matrix `A` (m⁻²), symmetric positive definite.
        a: Matrix2<f64>,
        /// Margin `χ` (dimensionless), `0 ≤ χ < 1`.
        chi: f64,
    },
    /// Circle: the ellipse with `A = I / r²`.
    Circle {
        /// Centre `c` (m).
        center: Vector2<f64>,
        /// Radius `r` (m), positive.
        radius: f64,
        /// Margin `χ` (dimensionless), `0 ≤ χ < 1`.
        chi: f64,
    },
    /// Convex polygon `{p : n_iᵀp ≤ b_i}`, with `g_i = n_iᵀp − b_i + χ` and
    /// `κ = Σ [g_i]_+²` as the paper's triangle (section 8.1).
    Polygon(Polygon),
    /// A whole occupancy-grid map: the union of its blocked cell squares, answered by
    /// its exact distance field (`obstacle_map.rs`; an extension of the paper).
    Map(crate::obstacle_map::MapObstacle),
}

/// A convex polygon given by half-planes, with its vertices precomputed for exact
/// distances and drawing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polygon {
    /// Outward normals `n_i` (not necessarily unit: the paper's `g_1` has `|n| = √2`).
    pub normals: [Vector2<f64>; MAX_HALF_PLANES],
    /// Offsets `b_i` (m·|n_i|).
    pub offsets: [f64; MAX_HALF_PLANES],
    /// Number of half-planes in use.
    pub len: usize,
    /// Margin `χ`.
    pub chi: f64,
    /// Vertices of the forbidden area `{g_i ≤ 0 ∀i}`, counter-clockwise.
    pub vertices: [Vector2<f64>; MAX_HALF_PLANES],
    /// Number of vertices.
    pub n_vertices: usize,
}

/// Why a polygon could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolygonError {
    /// Fewer than 3 or more than [`MAX_HALF_PLANES`] half-planes.
    Count,
    /// A normal is zero or not finite.
    BadNormal,
    /// The half-planes do not bound a polygon with non-empty interior.
    Unbounded,
    /// The half-planes bound a polygon, but it is too thin for the margin: shrunk by
    /// `χ` (every face moved in by `χ/|n_i|`, the forbidden area `{g_i ≤ 0}` of
    /// section 8.1) it has no interior — e.g. a wall thinner than `2χ` for unit normals.
    ThinnerThanMargin,
}

impl core::fmt::Display for PolygonError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PolygonError::Count => write!(f, "needs 3 to {MAX_HALF_PLANES} half-planes"),
            PolygonError::BadNormal => f.write_str("every normal must be finite and non-zero"),
            PolygonError::Unbounded => {
                f.write_str("the half-planes must bound a convex polygon with an interior")
            }
            PolygonError::ThinnerThanMargin => f.write_str(
                "the polygon is thinner than twice the penalty margin chi (cost.chi): shrunk by \
                 chi it has no interior; lower cost.chi or make the polygon thicker",
            ),
        }
    }
}

impl core::error::Error for PolygonError {}

impl Polygon {
    /// Builds a polygon from half-planes `n_iᵀp ≤ b_i` with margin `χ`.
    ///
    /// The vertices of `{n_iᵀp ≤ b_i − χ}` are found by intersecting every pair of
    /// boundary lines and keeping the feasible points.
    pub fn from_half_planes(
        planes: &[(Vector2<f64>, f64)],
        chi: f64,
    ) -> Result<Self, PolygonError> {
        if planes.len() < 3 || planes.len() > MAX_HALF_PLANES {
            return Err(PolygonError::Count);
        }
        let mut normals = [Vector2::zeros(); MAX_HALF_PLANES];
        let mut offsets = [0.0; MAX_HALF_PLANES];
        for (i, (n, b)) in planes.iter().enumerate() {
            if !(n.norm() > 0.0) || !n.iter().all(|v| v.is_finite()) || !b.is_finite() {
                return Err(PolygonError::BadNormal);
            }
            normals[i] = *n;
            offsets[i] = *b;
        }
        let len = planes.len();
        let mut vertices = [Vector2::zeros(); MAX_HALF_PLANES];
        let mut n_vertices = 0;
        let mut candidates = [Vector2::zeros(); MAX_HALF_PLANES * MAX_HALF_PLANES];
        let mut n_cand = 0;
        for i in 0..len {
            for j in (i + 1)..len {
                let m = Matrix2::new(normals[i].x, normals[i].y, normals[j].x, normals[j].y);
                let det = m.determinant();
                if fabs(det) < 1e-12 * normals[i].norm() * normals[j].norm() {
                    continue;
                }
                let rhs = Vector2::new(offsets[i] - chi, offsets[j] - chi);
                let p = Vector2::new(
                    (rhs.x * m[(1, 1)] - m[(0, 1)] * rhs.y) / det,
                    (m[(0, 0)] * rhs.y - rhs.x * m[(1, 0)]) / det,
                );
                let feasible = (0..len).all(|k| {
                    normals[k].dot(&p) - offsets[k] + chi <= 1e-9 * (1.0 + fabs(offsets[k]))
                });
                let dup = candidates[..n_cand]
                    .iter()
                    .any(|c: &Vector2<f64>| (c - p).norm() < 1e-9);
                if feasible && !dup {
                    candidates[n_cand] = p;
                    n_cand += 1;
                }
            }
        }
        if !(3..=MAX_HALF_PLANES).contains(&n_cand) {
            return Err(Self::without_interior(planes, chi));
        }
        // Order counter-clockwise around the centroid (insertion sort by angle).
        let mut centroid = Vector2::zeros();
        for c in &candidates[..n_cand] {
            centroid += c;
        }
        centroid /= n_cand as f64;
        let mut angles = [0.0; MAX_HALF_PLANES * MAX_HALF_PLANES];
        for k in 0..n_cand {
            let d = candidates[k] - centroid;
            angles[k] = libm::atan2(d.y, d.x);
        }
        for k in 1..n_cand {
            let mut j = k;
            while j > 0 && angles[j - 1] > angles[j] {
                angles.swap(j - 1, j);
                candidates.swap(j - 1, j);
                j -= 1;
            }
        }
        // A polygon with empty interior (all vertices collinear) is rejected.
        let mut area2 = 0.0;
        for k in 0..n_cand {
            let a = candidates[k];
            let b = candidates[(k + 1) % n_cand];
            area2 += a.x * b.y - a.y * b.x;
        }
        if !(area2 > 1e-12) {
            return Err(Self::without_interior(planes, chi));
        }
        vertices[..n_cand].copy_from_slice(&candidates[..n_cand]);
        n_vertices = n_vertices.max(n_cand);
        Ok(Polygon {
            normals,
            offsets,
            len,
            chi,
            vertices,
            n_vertices,
        })
    }

    /// Why the planes with margin `chi` bound no polygon: [`PolygonError::ThinnerThanMargin`]
    /// when they do with no margin, else [`PolygonError::Unbounded`].
    fn without_interior(planes: &[(Vector2<f64>, f64)], chi: f64) -> PolygonError {
        if chi != 0.0 && Self::from_half_planes(planes, 0.0).is_ok() {
            PolygonError::ThinnerThanMargin
        } else {
            PolygonError::Unbounded
        }
    }

    /// Half-planes in use, as `(n_i, b_i)`.
    pub fn half_planes(&self) -> impl Iterator<Item = (Vector2<f64>, f64)> + '_ {
        (0..self.len).map(move |i| (self.normals[i], self.offsets[i]))
    }

    /// Vertices of the forbidden area, counter-clockwise.
    pub fn vertex_slice(&self) -> &[Vector2<f64>] {
        &self.vertices[..self.n_vertices]
    }
}

impl Obstacle {
    /// The paper's constraint `g(p)`; for a polygon, the largest `g_i(p)`.
    pub fn g(&self, p: &Vector2<f64>) -> f64 {
        match self {
            Obstacle::Ellipse { center, a, chi } => {
                let e = p - center;
                e.dot(&(a * e)) - 1.0 + chi
            }
            Obstacle::Circle {
                center,
                radius,
                chi,
            } => {
                let e = p - center;
                e.norm_squared() / (radius * radius) - 1.0 + chi
            }
            Obstacle::Polygon(poly) => poly
                .half_planes()
                .map(|(n, b)| n.dot(p) - b + poly.chi)
                .fold(f64::NEG_INFINITY, f64::max),
            Obstacle::Map(m) => m.distance_and_gradient(p).0,
        }
    }

    /// Penalty level `h(p) ≥ 0` and its gradient `∇h(p)` (one element of the
    /// subdifferential; at `h = 0` the zero vector, the choice of eq. (51) whose
    /// indicator `χ̄(g)` vanishes for `g ≤ 0`).
    #[inline]
    pub fn level_and_gradient(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        match self {
            Obstacle::Ellipse { center, a, chi } => {
                let e = p - center;
                let ae = a * e;
                let g = e.dot(&ae) - 1.0 + chi;
                if g > 0.0 {
                    (g, 2.0 * ae)
                } else {
                    (0.0, Vector2::zeros())
                }
            }
            Obstacle::Circle {
                center,
                radius,
                chi,
            } => {
                let e = p - center;
                let inv = 1.0 / (radius * radius);
                let g = e.norm_squared() * inv - 1.0 + chi;
                if g > 0.0 {
                    (g, 2.0 * inv * e)
                } else {
                    (0.0, Vector2::zeros())
                }
            }
            Obstacle::Polygon(poly) => {
                let mut kappa = 0.0;
                let mut grad = Vector2::zeros();
                for i in 0..poly.len {
                    let gi = poly.normals[i].dot(p) - poly.offsets[i] + poly.chi;
                    if gi > 0.0 {
                        kappa += gi * gi;
                        grad += 2.0 * gi * poly.normals[i];
                    }
                }
                (kappa, grad)
            }
            Obstacle::Map(m) => m.level_and_gradient(p),
        }
    }

    /// Penalty level `h(p)` alone (see [`Obstacle::level_and_gradient`]).
    pub fn level(&self, p: &Vector2<f64>) -> f64 {
        self.level_and_gradient(p).0
    }

    /// Exact signed Euclidean distance (m) from `p` to the boundary of the forbidden
    /// area `{g ≤ 0}`: positive outside, negative inside.
    pub fn signed_distance(&self, p: &Vector2<f64>) -> f64 {
        match self {
            Obstacle::Ellipse { center, a, chi } => {
                ellipse_signed_distance(p - center, a, 1.0 - chi)
            }
            Obstacle::Circle {
                center,
                radius,
                chi,
            } => (p - center).norm() - radius * sqrt(1.0 - chi),
            Obstacle::Polygon(poly) => polygon_signed_distance(p, poly),
            Obstacle::Map(m) => m.distance_and_gradient(p).0,
        }
    }
}

/// The principal frame of the ellipse `eᵀAe = level`: everything a distance query
/// needs that depends only on the obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
struct EllipseFrame {
    a: Matrix2<f64>,
    level: f64,
    /// Unit major and minor axis directions.
    v0: Vector2<f64>,
    v1: Vector2<f64>,
    /// Semi-axes `e0 ≥ e1`.
    e0: f64,
    e1: f64,
}

impl EllipseFrame {
    fn new(a: &Matrix2<f64>, level: f64) -> Self {
        // Eigen-decomposition of the symmetric 2×2 A: A = Q diag(λ0, λ1) Qᵀ, λ0 ≤ λ1.
        let (p, q, r) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
        let mean = 0.5 * (p + r);
        let rad = sqrt(0.25 * (p - r) * (p - r) + q * q);
        let l0 = mean - rad; // smaller eigenvalue: major axis
        let l1 = mean + rad;
        let v0 = if fabs(q) > 1e-300 {
            Vector2::new(q, l0 - p).normalize()
        } else if p <= r {
            Vector2::new(1.0, 0.0)
        } else {
            Vector2::new(0.0, 1.0)
        };
        let v1 = Vector2::new(-v0.y, v0.x);
        EllipseFrame {
            a: *a,
            level,
            v0,
            v1,
            e0: sqrt(level / l0),
            e1: sqrt(level / l1),
        }
    }

    /// Signed distance from `e` (relative to the centre), with Newton started at
    /// `start` when that lies in the bracket; also the Lagrange parameter found (NaN
    /// when none was needed).
    fn signed_distance(&self, e: Vector2<f64>, start: f64) -> (f64, f64) {
        let y0 = fabs(e.dot(&self.v0));
        let y1 = fabs(e.dot(&self.v1));
        let inside = e.dot(&(self.a * e)) < self.level;
        let (d, s) = distance_point_ellipse(self.e0, self.e1, y0, y1, start);
        (if inside { -d } else { d }, s)
    }
}

/// Signed distance from `e` (relative to the centre) to the ellipse `eᵀAe = level`.
fn ellipse_signed_distance(e: Vector2<f64>, a: &Matrix2<f64>, level: f64) -> f64 {
    EllipseFrame::new(a, level).signed_distance(e, f64::NAN).0
}

/// What [`Obstacle::signed_distance_hinted`] keeps between queries of one obstacle:
/// the ellipse's principal frame (computed once) and the last Lagrange parameter
/// (Newton's starting point for the next, nearby, query). `Default` is empty.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DistanceHint {
    frame: Option<EllipseFrame>,
    s: Option<f64>,
}

impl Obstacle {
    /// [`Obstacle::signed_distance`] for repeated queries of this obstacle at nearby
    /// points (a trajectory), reusing `hint` (one per obstacle; a hint given another
    /// ellipse notices and starts afresh). The frame is computed exactly as there and
    /// Newton converges to the same root from its warm start, so the value is the same
    /// to rounding (pinned by a test); circles and polygons ignore the hint.
    pub fn signed_distance_hinted(&self, p: &Vector2<f64>, hint: &mut DistanceHint) -> f64 {
        match self {
            Obstacle::Ellipse { center, a, chi } => {
                let level = 1.0 - chi;
                let frame = match hint.frame {
                    Some(f) if f.a == *a && f.level == level => f,
                    _ => {
                        let f = EllipseFrame::new(a, level);
                        *hint = DistanceHint {
                            frame: Some(f),
                            s: None,
                        };
                        f
                    }
                };
                let (d, s) = frame.signed_distance(p - center, hint.s.unwrap_or(f64::NAN));
                if s.is_finite() {
                    hint.s = Some(s);
                }
                d
            }
            _ => self.signed_distance(p),
        }
    }
}

/// Distance from `(y0, y1)` (first quadrant) to the ellipse with semi-axes `e0 ≥ e1`
/// (D. Eberly, "Distance from a point to an ellipse", root of the Lagrange parameter),
/// and that parameter (NaN when the closed form needs none).
fn distance_point_ellipse(e0: f64, e1: f64, y0: f64, y1: f64, start: f64) -> (f64, f64) {
    let d = if y1 > 0.0 {
        if y0 > 0.0 {
            let z0 = y0 / e0;
            let z1 = y1 / e1;
            let g = z0 * z0 + z1 * z1 - 1.0;
            if g != 0.0 {
                let r0 = (e0 / e1) * (e0 / e1);
                let sbar = root_newton(r0, z0, z1, g, start);
                let x0 = r0 * y0 / (sbar + r0);
                let x1 = y1 / (sbar + 1.0);
                return (sqrt((x0 - y0) * (x0 - y0) + (x1 - y1) * (x1 - y1)), sbar);
            } else {
                0.0
            }
        } else {
            fabs(y1 - e1)
        }
    } else {
        let numer0 = e0 * y0;
        let denom0 = e0 * e0 - e1 * e1;
        if numer0 < denom0 {
            let xde0 = numer0 / denom0;
            let x0 = e0 * xde0;
            let x1 = e1 * sqrt((1.0 - xde0 * xde0).max(0.0));
            sqrt((x0 - y0) * (x0 - y0) + x1 * x1)
        } else {
            fabs(y0 - e0)
        }
    };
    (d, f64::NAN)
}

/// The root `s̄` of `G(s) = (r₀z₀/(s + r₀))² + (z₁/(s + 1))² − 1` on Eberly's bracket
/// `[z₁ − 1, s₁]` (`s₁ = 0` inside, `√(r₀²z₀² + z₁²) − 1` outside), by Newton's method
/// safeguarded with bisection. `G` is convex and decreasing on the bracket, so a Newton
/// step from the right lands left of the root and Newton converges monotonically from
/// there; any step that leaves the bracket is replaced by a bisection. It reaches the
/// root of the plain bisection [`root_bisect`] to rounding (pinned by a test) in about
/// 5–10 iterations instead of 50–60: this is the metrics' and the APF/DWA laws' hot
/// path. Newton starts at `start` when it lies strictly inside the bracket (a warm
/// start from a nearby query: from either side of the root convexity makes it
/// converge as above), else at `s₁`.
fn root_newton(r0: f64, z0: f64, z1: f64, g: f64, start: f64) -> f64 {
    let n0 = r0 * z0;
    let mut lo = z1 - 1.0;
    let mut hi = if g < 0.0 {
        0.0
    } else {
        sqrt(n0 * n0 + z1 * z1) - 1.0
    };
    let mut s = if start > lo && start < hi { start } else { hi };
    for _ in 0..200 {
        let (a, b) = (s + r0, s + 1.0);
        let ratio0 = n0 / a;
        let ratio1 = z1 / b;
        let (q0, q1) = (ratio0 * ratio0, ratio1 * ratio1);
        let gs = q0 + q1 - 1.0;
        if gs > 0.0 {
            lo = s;
        } else if gs < 0.0 {
            hi = s;
        } else {
            return s;
        }
        // G'(s) = −2 (q₀/(s + r₀) + q₁/(s + 1)) < 0.
        let dg = -2.0 * (q0 / a + q1 / b);
        let mut next = s - gs / dg;
        // Left of the root Newton moves right; if it does not, s is the root to rounding.
        if gs > 0.0 && !(next > s) {
            return s;
        }
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
            if next == lo || next == hi {
                return next;
            }
        }
        if fabs(next - s) <= f64::EPSILON * fabs(next) {
            return next;
        }
        s = next;
    }
    s
}

/// The plain bisection of Eberly's paper, kept as the reference of [`root_newton`].
#[cfg(test)]
fn root_bisect(r0: f64, z0: f64, z1: f64, g: f64) -> f64 {
    let n0 = r0 * z0;
    let mut s0 = z1 - 1.0;
    let mut s1 = if g < 0.0 {
        0.0
    } else {
        sqrt(n0 * n0 + z1 * z1) - 1.0
    };
    let mut s = 0.0;
    for _ in 0..200 {
        s = 0.5 * (s0 + s1);
        if s == s0 || s == s1 {
            break;
        }
        let ratio0 = n0 / (s + r0);
        let ratio1 = z1 / (s + 1.0);
        let gs = ratio0 * ratio0 + ratio1 * ratio1 - 1.0;
        if gs > 0.0 {
            s0 = s;
        } else if gs < 0.0 {
            s1 = s;
        } else {
            break;
        }
    }
    s
}

fn polygon_signed_distance(p: &Vector2<f64>, poly: &Polygon) -> f64 {
    let inside = poly
        .half_planes()
        .all(|(n, b)| n.dot(p) - b + poly.chi <= 0.0);
    if inside {
        // Distance to the nearest supporting line.
        let d = poly
            .half_planes()
            .map(|(n, b)| (b - poly.chi - n.dot(p)) / n.norm())
            .fold(f64::INFINITY, f64::min);
        -d
    } else {
        let v = poly.vertex_slice();
        let mut best = f64::INFINITY;
        for k in 0..v.len() {
            let a = v[k];
            let b = v[(k + 1) % v.len()];
            let ab = b - a;
            let t = ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
            best = best.min((p - (a + t * ab)).norm());
        }
        best
    }
}

#[cfg(test)]
mod tests;
