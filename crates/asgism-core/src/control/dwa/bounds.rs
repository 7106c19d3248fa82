//! Cheap lower bounds on the distance to an obstacle, so that exact distances are
//! computed only where a bound cannot already decide (see the module documentation of
//! [`super`]).

use super::Dwa;
use crate::obstacle::Obstacle;
use libm::sqrt;
use nalgebra::{Matrix2, Vector2};

/// A circle containing the forbidden area of `ob`: `(centre, radius)`.
///
/// Tighter than its twin `asg_ism_safe::bounding_circle` (a circle by
/// `radius·√(1 − χ)`, an ellipse's eigenvalue in the symmetric form); kept apart because
/// the DWA's bounds are pinned bit for bit by the `dwa_parity` tests, and the twin's
/// users (the planner's grid among them) by the committed plans (see the twin's doc).
pub(super) fn bounding_circle(ob: &Obstacle) -> (Vector2<f64>, f64) {
    match ob {
        Obstacle::Circle {
            center,
            radius,
            chi,
        } => (*center, radius * sqrt(1.0 - chi)),
        Obstacle::Ellipse { center, a, chi } => {
            let (p, q, r) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
            let l_min = 0.5 * (p + r) - sqrt(0.25 * (p - r) * (p - r) + q * q);
            (*center, sqrt((1.0 - chi) / l_min))
        }
        Obstacle::Polygon(poly) => {
            let v = poly.vertex_slice();
            let mut c = Vector2::zeros();
            for x in v {
                c += x;
            }
            c /= v.len().max(1) as f64;
            let r = v.iter().map(|x| (x - c).norm()).fold(0.0, f64::max);
            (c, r)
        }
        Obstacle::Map(m) => m.field.bounding_circle(),
    }
}

/// A cheap lower bound of an obstacle's signed distance, computed once per re-plan.
///
/// * The bounding circle `(c, r)`: `d(p) ≥ ‖p − c‖ − r`.
/// * For an ellipse `eᵀAe ≤ ℓ` (`e = p − c`, `ℓ = 1 − χ`) with smallest semi-axis
///   `b = √(ℓ/λ_max(A))`, outside it: `p` lies on the boundary of the homothetic
///   ellipse `E(s) = s E(1)` of scale `s = √(eᵀAe/ℓ) ≥ 1`, and `E(s) = E(1) +
///   (s − 1) E(1)` contains `E(1)` plus the open disc of radius `(s − 1) b` in its
///   interior; so no point of the forbidden ellipse `E(1)` is nearer to `p` than
///   `(s − 1) b`, `d(p) ≥ (s − 1) b` (much tighter than the circle across an elongated
///   ellipse).
///
/// The bound is lowered by `10⁻⁹ (1 + |bound|)` so that rounding can never make it
/// exceed the computed exact distance: an obstacle is skipped only when its exact
/// distance could not have changed the minimum, so the minimum is bit for bit that of
/// evaluating every obstacle.
#[derive(Clone, Copy, Debug)]
pub(super) struct Bound {
    center: Vector2<f64>,
    radius: f64,
    /// `A/ℓ` and `b` of an ellipse.
    ellipse: Option<(Matrix2<f64>, f64)>,
}

impl Bound {
    pub(super) fn new(ob: &Obstacle) -> Self {
        let (center, radius) = bounding_circle(ob);
        let ellipse = match ob {
            Obstacle::Ellipse { a, chi, .. } => {
                let level = 1.0 - chi;
                let (p, q, r) = (a[(0, 0)], a[(0, 1)], a[(1, 1)]);
                let l_max = 0.5 * (p + r) + sqrt(0.25 * (p - r) * (p - r) + q * q);
                let b = sqrt(level / l_max);
                if level > 0.0 && b.is_finite() {
                    Some((a / level, b))
                } else {
                    None
                }
            }
            _ => None,
        };
        Bound {
            center,
            radius,
            ellipse,
        }
    }

    #[inline]
    pub(super) fn lower(&self, p: &Vector2<f64>) -> f64 {
        let e = p - self.center;
        let mut lb = e.norm() - self.radius;
        if let Some((a, b)) = &self.ellipse {
            let s2 = e.dot(&(a * e));
            if s2 > 1.0 {
                lb = lb.max((sqrt(s2) - 1.0) * b);
            }
        }
        lb - 1e-9 * (1.0 + lb.abs())
    }
}

/// The bounds of up to this many obstacles are kept on the stack for one re-plan; the
/// others are computed at each query.
pub(super) const CACHED_BOUNDS: usize = 32;

/// Rollouts of up to this many points are scored nearest-bound first
/// ([`Dwa::cost`]); longer ones point by point.
pub(super) const ROLLOUT_BUFFER: usize = 64;

/// Windows of up to this many samples are searched bound first
/// ([`Dwa::search_bounded`]); larger ones sample by sample.
pub(super) const MAX_SAMPLES: usize = 1024;

/// The headings' `(cos θ, sin θ)` of up to this many rollout points (over all yaw
/// rates of a window) are kept for one bound-first search.
pub(super) const TRIG_TABLE: usize = 2048;

/// The [`Bound`]s of the first [`CACHED_BOUNDS`] obstacles.
pub(super) struct Bounds {
    pub(super) n: usize,
    b: [Bound; CACHED_BOUNDS],
}

impl Bounds {
    pub(super) fn new(obstacles: &[Obstacle]) -> Self {
        let empty = Bound {
            center: Vector2::zeros(),
            radius: 0.0,
            ellipse: None,
        };
        let mut b = [empty; CACHED_BOUNDS];
        let n = obstacles.len().min(CACHED_BOUNDS);
        for (slot, ob) in b.iter_mut().zip(obstacles) {
            *slot = Bound::new(ob);
        }
        Bounds { n, b }
    }

    #[inline]
    pub(super) fn lower(&self, i: usize, ob: &Obstacle, p: &Vector2<f64>) -> f64 {
        if i < self.n {
            self.b[i].lower(p)
        } else {
            Bound::new(ob).lower(p)
        }
    }
}

impl<S: AsRef<[Obstacle]>> Dwa<S> {
    /// Clearance `min(c, min_j d_j(p) − m)` at `p` (m), `c` the cap (`fox1997`).
    pub fn clearance(&self, p: &Vector2<f64>) -> f64 {
        self.clearance_with(&Bounds::new(self.obstacles.as_ref()), p)
    }

    pub(super) fn clearance_with(&self, bounds: &Bounds, p: &Vector2<f64>) -> f64 {
        let cap = self.params.clearance_cap;
        let m = self.params.margin;
        let mut best = cap;
        for (i, ob) in self.obstacles.as_ref().iter().enumerate() {
            if bounds.lower(i, ob, p) - m >= best {
                continue;
            }
            best = best.min(ob.signed_distance(p) - m);
        }
        best
    }

    /// Smallest exact signed distance from `p` to an obstacle, if it is below `bound`
    /// (m); otherwise some value `≥ bound` (`+∞` without obstacles).
    pub fn distance_below(&self, p: &Vector2<f64>, bound: f64) -> f64 {
        self.distance_below_with(&Bounds::new(self.obstacles.as_ref()), p, bound)
    }

    pub(super) fn distance_below_with(&self, bounds: &Bounds, p: &Vector2<f64>, bound: f64) -> f64 {
        let mut best = bound;
        for (i, ob) in self.obstacles.as_ref().iter().enumerate() {
            if bounds.lower(i, ob, p) >= best {
                continue;
            }
            best = best.min(ob.signed_distance_below(p, best));
        }
        best
    }
}
