//! One obstacle for a whole occupancy-grid map (issue #26, `docs/maps.md`).
//!
//! A map's blocked cells are the closed squares of its grid; their union `B` is one
//! obstacle, [`Obstacle::Map`](crate::Obstacle::Map), answered by a [`MapField`]: the
//! exact signed Euclidean distance `d(p)` to the boundary of `B` (positive outside,
//! negative inside) and its gradient, the unit vector away from the nearest boundary
//! point. The core cannot own a map (no allocation), so the obstacle borrows the field
//! for `'static` as a trait object: the simulator builds the field once per distinct
//! map and keeps it for the life of the process (`asgism_sim::scenario::map`), so a
//! [`MapObstacle`] is `Copy` like every other obstacle and a control update on a map
//! touches no heap.
//!
//! **What each query means for a map** (the paper's obstacles are analytic; the map
//! term is an extension):
//!
//! * `g(p) = d(p)` (m): the forbidden area `g ≤ 0` is `B` itself (margin `χ = 0`, the
//!   squares are not shrunk);
//! * the penalty level of (33) is `h = [d]_+²` with `∇h = 2 d ∇d`: for a map of one
//!   rectangle exactly the polygon level `κ = Σ [g_i]_+²` of that rectangle with unit
//!   normals (outside a rectangle `κ` is its squared distance), for a map the same
//!   function of the distance to the union — one term of (33) for the whole map;
//! * [`Obstacle::signed_distance`](crate::Obstacle::signed_distance) is `d(p)`: exact
//!   (to floating-point rounding) against the cell squares, not interpolated, so the
//!   barrier of asg-ism-safe, the baselines and the metrics' collisions and clearances
//!   see no approximation error.
//!
//! The gradient is exact wherever the nearest boundary point is unique; on the ridges
//! where two are equally near (a set of measure zero) it is one of the candidates.

use crate::obstacle::Polygon;
use nalgebra::Vector2;

/// The exact distance of a map, as the core needs it.
///
/// Implementations must be exact: `distance(p, cap).0` is the signed distance from `p`
/// to the boundary of the blocked set whenever its value is below `cap`, and otherwise
/// some value `≥ cap` (a lower bound of the true distance).
pub trait MapField: core::fmt::Debug + Send + Sync {
    /// Signed distance `d(p)` (m) and its gradient (unit vector, world frame; zero on
    /// the boundary or when the map has no blocked cell). A value `≥ cap` may be a
    /// lower bound only (with an arbitrary unit gradient); pass `f64::INFINITY` for the
    /// exact value everywhere.
    fn distance(&self, p: &Vector2<f64>, cap: f64) -> (f64, Vector2<f64>);

    /// A circle `(centre, radius)` (m) containing every blocked square.
    fn bounding_circle(&self) -> (Vector2<f64>, f64);

    /// The axis-aligned box `(lower, upper)` (m) of the blocked squares.
    fn bounding_box(&self) -> (Vector2<f64>, Vector2<f64>);

    /// Calls `f` with each rectangle of a set of disjoint rectangles whose union is the
    /// blocked set (for drawing and export; never on the control path).
    fn for_each_rectangle(&self, f: &mut dyn FnMut(&Polygon));

    /// A 64-bit fingerprint of the map's content (grid, resolution, origin, blocked
    /// cells): two fields with the same fingerprint describe the same blocked set.
    fn fingerprint(&self) -> u64;

    /// The signed distance (m) at every node of the regular grid of `nx × ny` points
    /// `origin + step·(i, j)`, into `out[j·nx + i]` (`out.len() ≥ nx·ny`), for a field
    /// that computes a whole grid faster than node by node (the planner's clearance
    /// grid); the values are those of [`MapField::distance`] without a cap, to
    /// rounding. Returns `false`, leaving `out` untouched, when the field cannot (the
    /// default; then query the nodes one by one).
    fn distance_grid(
        &self,
        _origin: &Vector2<f64>,
        _step: f64,
        _nx: usize,
        _ny: usize,
        _out: &mut [f64],
    ) -> bool {
        false
    }
}

/// An occupancy-grid map as one obstacle: a `'static` borrow of its [`MapField`].
#[derive(Clone, Copy, Debug)]
pub struct MapObstacle {
    /// The map's exact distance.
    pub field: &'static dyn MapField,
}

impl PartialEq for MapObstacle {
    /// Same map content (by [`MapField::fingerprint`]).
    fn eq(&self, other: &Self) -> bool {
        self.field.fingerprint() == other.field.fingerprint()
    }
}

impl MapObstacle {
    /// The signed distance `d(p)` (m) and its gradient (see [`MapField::distance`]).
    #[inline]
    pub fn distance_and_gradient(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        self.field.distance(p, f64::INFINITY)
    }

    /// The penalty level `h = [d]_+²` and `∇h = 2 d ∇d` (module documentation).
    #[inline]
    pub fn level_and_gradient(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let (d, g) = self.distance_and_gradient(p);
        if d > 0.0 {
            (d * d, 2.0 * d * g)
        } else {
            (0.0, Vector2::zeros())
        }
    }
}

impl crate::Obstacle {
    /// An axis-aligned box `(lower, upper)` (m) containing the forbidden area: a map's
    /// own box, else the box of `circle`, the shape's bounding circle.
    pub fn bounding_box(&self, circle: (Vector2<f64>, f64)) -> (Vector2<f64>, Vector2<f64>) {
        match self {
            crate::Obstacle::Map(m) => m.field.bounding_box(),
            _ => {
                let (c, r) = circle;
                (c - Vector2::new(r, r), c + Vector2::new(r, r))
            }
        }
    }

    /// [`signed_distance`](crate::Obstacle::signed_distance) where it is below `cap`
    /// (m), otherwise some value `≥ cap`: a map stops its exact search early far from
    /// its walls; every other shape returns its exact distance.
    #[inline]
    pub fn signed_distance_below(&self, p: &Vector2<f64>, cap: f64) -> f64 {
        match self {
            crate::Obstacle::Map(m) => m.field.distance(p, cap).0,
            other => other.signed_distance(p),
        }
    }

    /// Calls `f` with the convex pieces of this obstacle: the obstacle itself, or a
    /// map's rectangles as polygons (for drawing and export).
    pub fn for_each_part(&self, f: &mut dyn FnMut(&crate::Obstacle)) {
        match self {
            crate::Obstacle::Map(m) => m
                .field
                .for_each_rectangle(&mut |poly| f(&crate::Obstacle::Polygon(*poly))),
            other => f(other),
        }
    }
}
