//! `asg-ism-safe`: the seed's integral sliding mode carrying a deadlock-free,
//! barrier-filtered nominal motion of the look-ahead point to the uncertain vehicle.
//!
//! # Law
//!
//! `a = (x_a, y_a)` is the axle midpoint, `e = (cos θ, sin θ)`, `e⊥ = (−sin θ, cos θ)`,
//! `p = a + ℓe` the look-ahead point, `ṗ = Jφ̇` (see [`crate::output::LookAhead`]).
//! Each control update (period `T_c`, index `k`) computes, in this order:
//!
//! ```text
//! nominal     v_des = −min(v_max, k_g min(T(a), ρ(a))) ∇T(a) / max(|∇T(a)|, g₀)
//!             (navigation field at the axle; ρ = NavField::remaining, a lower bound
//!             of the remaining path, e.g. the distance to the goal: arrival)
//! rate limit  v_ref,k = v_ref,k−1 + clip(v_des − v_ref,k−1, A_ref T_c)   (‖v̇_ref‖ ≤ A_ref)
//! filter      v_qp = argmin ‖v − v_ref‖²  s.t.  c_i·v ≥ −α h_i  ∀i        (reduced-order CBF)
//!             h_i = d_i(a) − r − m,   c_i = (∇d_i(a)·e) e
//!             v_cmd = v_qp + clip(κ Σ_i Δσ_i τ_i, κ max_i Δσ_i) e⊥              (circulation)
//! nominal u   u_nom = sat_{a_max}(−k_v (ṗ − v_cmd))
//! ISM         s_k = ṗ_k − ṗ_{t0} − Σ_{j<k} u_nom,j (t_{j+1} − t_j)        (s_{t0} = 0)
//!             k_t = ‖J D⁻¹‖ F⁺ + δ_M ‖u_nom‖ + ρ₀,   φ = k_t T_c / λ
//!             u = u_nom − k_t sat(s/φ)      (sat: radial, sat(z) = z / max(1, ‖z‖))
//! torque      τ = D J⁻¹ (u − J̇φ̇) + V̄ φ̇, clipped to ±τ_max
//! ```
//!
//! *Anti-windup* (`anti_windup`, default on): where the clip binds, the integral
//! advances by `u_nom + (u_sat − u)` with `u_sat = J D⁻¹(τ_clipped − V̄φ̇) + J̇φ̇`, the
//! acceleration the clipped torque gives on the nominal model (back-calculation), and
//! whenever `‖s‖ > φ` (an actuator that did not deliver) the integral is shifted so that
//! `s = φ s/‖s‖`; `docs/safe-variant.md`, Proposition 1″.
//!
//! `T` is a geodesic distance to the goal supplied through [`NavField`] (the crate
//! `asgism-nav` computes it by fast marching over the obstacles inflated by the body
//! radius and margins); `d_i` is [`Obstacle::signed_distance`], the exact distance of
//! the axle midpoint to obstacle `i`, and `∇d_i` its central difference (step 10⁻⁶ m).
//!
//! *The filter is exact and always feasible.* With the look-ahead kinematics
//! `ȧ = (e·ṗ) e`, `θ̇ = (e⊥·ṗ)/ℓ`, the barrier rate is `ḣ_i = ∇d_i·ȧ = c_i·ṗ`: linear
//! in the reduced-order input `ṗ`, and every `c_i` is parallel to `e`. The QP therefore
//! leaves the lateral part `e⊥·v_ref` untouched and clamps the forward part `σ = e·v`
//! to the interval `[σ_lo, σ_hi]` cut out by the constraints
//! (`γ_i = ∇d_i·e`; `γ_i > 0`: `σ ≥ −αh_i/γ_i`; `γ_i < 0`: `σ ≤ −αh_i/γ_i`), which
//! contains `σ = 0` whenever every `h_i ≥ 0`. Obstacles with `h_i > v_max/α` cannot
//! constrain `σ` (since `‖v_ref‖ ≤ v_max`, `|γ_i| ≤ 1`) and are skipped on a bounding
//! circle, so the filter's output satisfies *every* constraint, not only the near ones.
//!
//! *Circulation.* A CBF-QP has equilibria of its own where the reference is blocked
//! head-on (Reis, Aguiar, Tabuada 2021): here, wherever `v_ref ∥ e` points into the
//! binding obstacle. The lateral direction `e⊥` enters no constraint, so for each
//! constraint `i` that would clamp `σ` by `Δσ_i > 0` the filter adds `κΔσ_i τ_i` along
//! it, `τ_i ∈ [−1, 1]` turning the heading to shrink `|γ_i|` (`τ_i = 1` when
//! `−sign(γ_i)(∇d_i·e⊥) ≥ 0` or head-on, `−1` below `−δ`, linear in between, so that
//! `v_cmd` is continuous): safety is unchanged, and the clamped axle turns along the
//! obstacle. Where the reference itself has a lateral part (`|e⊥·v_ref| ≥ ½‖v_ref‖`,
//! blended linearly below), `τ_i` is its sign instead: the heading turns towards
//! `v_ref`, which ends the clamp, rather than balancing the reference's own turn (an
//! equilibrium found backed against a corridor wall). The sum is clipped to
//! `κ max_i Δσ_i`, so that many simultaneous constraints (dense clutter) cannot ask
//! for a lateral speed that saturates the nominal (premise (A2)); past 16 constraints
//! the slopes are evaluated in a second pass, so circulation never switches off.
//!
//! *The sliding band.* With `w_k = (ṗ_{k+1} − ṗ_k)/T_c − u_k` (everything the nominal
//! double integrator `p̈ = u` does not know: `J D⁻¹F̄`, the model mismatch, the hold),
//! `s_{k+1} = s_k − T_c k_t sat(s_k/φ) + T_c w_k`. Inside the layer this is
//! `s_{k+1} = (1 − λ) s_k + T_c w_k`, so from `s_{t0} = 0` and `‖w‖ ≤ W < k_t`:
//! `‖s_k‖ ≤ s̄ := W T_c / λ  (≤ φ)` at every update, and the layer is never left
//! (see `docs/safe-variant.md`, Proposition 1, for the velocity-tracking bound
//! `‖ṗ − v_cmd‖ ≤ 2s̄ + A/k_v` and the clearance `m − ε/α` it gives).
//!
//! When the planner reports that no path exists ([`AsgIsmSafe::stop`]), `v_des = 0`:
//! the vehicle is braked to rest and the update then fails with
//! [`ControlError::NoPath`] (at once if it is already at rest).
//!
//! # Assumptions
//! `q, φ̇` measured; the obstacles known (convex, exact distances); the field `T` has
//! no local minimum but the goal in the free space it was built for; `‖w‖ ≤ W < k_t`
//! (which `F⁺ ≥ ‖F̄‖`, `δ_M` bounding the inertia mismatch and `ρ₀ > 0` are meant to
//! ensure); `0 < λ ≤ 1`, `0 < k_v T_c ≤ 1`.
//!
//! # Requirements on the plant
//! The nominal model [`AsgIsmSafe::model`]; the plant may differ from it and carry the
//! unknown force `F̄` (both end up in `w`). `ℓ ≠ 0`. The start must satisfy
//! `h_i ≥ 0` (body disc plus margin clear of every obstacle).
//!
//! # Reference
//! Integral sliding mode: V. Utkin, J. Shi, "Integral sliding mode in systems operating
//! under uncertainty conditions", Proc. 35th IEEE CDC, 1996; the seed paper (Vargas,
//! Meda, Poznyak), eq. (36), (45). Boundary layer: J.-J. E. Slotine, W. Li, *Applied
//! Nonlinear Control*, Prentice Hall, 1991, ch. 7. Control barrier functions: A. D.
//! Ames, X. Xu, J. W. Grizzle, P. Tabuada, "Control barrier function based quadratic
//! programs for safety critical systems", IEEE TAC 62(8), 2017; on a reduced-order
//! model: T. G. Molnar, R. K. Cosner, A. W. Singletary, W. Ubellacker, A. D. Ames,
//! "Model-free safety-critical control for robotic systems", IEEE RA-L 7(2), 2022, and
//! M. H. Cohen, T. G. Molnar, A. D. Ames, "Safety-critical control for autonomous
//! systems: control barrier functions via reduced-order models", Annual Reviews in
//! Control 57, 2024. Equilibria of CBF-QPs: M. F. Reis, A. P. Aguiar, P. Tabuada,
//! "Control barrier function-based quadratic programs introduce undesirable
//! asymptotically stable equilibria", IEEE Control Systems Letters 5(2), 2021.
//! Geodesic distance by fast marching: J. A. Sethian, "A fast
//! marching level set method for monotonically advancing fronts", PNAS 93(4), 1996.

use super::look_ahead::torque;
use super::{ControlError, Controller, Diagnostics};
use crate::obstacle::Obstacle;
use crate::output::{LookAhead, SlidingOutput};
use crate::vehicle::{DiffDriveParams, State};
use libm::{sincos, sqrt};
use nalgebra::{Matrix2, Vector2};

/// Central-difference step of `∇d_i` (m).
const GRADIENT_STEP: f64 = 1e-6;
/// Width `δ` of the blend of the circulation's turn direction in `∇d·e⊥` (between
/// "away from the obstacle" and "left" for a head-on block).
const CIRCULATION_BLEND: f64 = 0.2;
/// Lateral share `|e⊥·v_ref|/‖v_ref‖` of the reference above which the circulation
/// turns the way the reference turns (linear blend below it).
const FOLLOW_BLEND: f64 = 0.5;

/// Speed (m/s) below which a vehicle told to stop counts as at rest.
const REST_SPEED: f64 = 1e-3;

/// A navigation cost over the plane: `T(p)` (m) and a (sub)gradient `∇T(p)`.
///
/// The safe law descends it. It is meant to be a geodesic distance to the goal,
/// defined everywhere (high inside obstacles) with no local minimum but the goal.
pub trait NavField {
    /// `(T(p), ∇T(p))` at `p` (m, dimensionless).
    fn eval(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>);

    /// A lower bound (m) of the length of the remaining path from `p` to the goal,
    /// e.g. the straight-line distance; the nominal's speed is
    /// `min(v_max, k_g · min(T, remaining))`, so that it slows down to the goal even
    /// where `T` (a weighted cost) is much larger than the distance. Default: no
    /// bound (`+∞`; the speed then follows `T` alone).
    fn remaining(&self, p: &Vector2<f64>) -> f64 {
        let _ = p;
        f64::INFINITY
    }
}

impl<F: NavField + ?Sized> NavField for &F {
    fn eval(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        (**self).eval(p)
    }
    fn remaining(&self, p: &Vector2<f64>) -> f64 {
        (**self).remaining(p)
    }
}

/// Tuning of `asg-ism-safe` (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AsgIsmSafeParams {
    /// Look-ahead distance `ℓ` (m), `≠ 0`. Default 0.25.
    pub lookahead: f64,
    /// Body radius `r` (m): the disc centred on the axle midpoint kept out of every
    /// obstacle. Default 0.2.
    pub body_radius: f64,
    /// Design margin `m` of the barrier `h_i = d_i(a) − r − m` (m), `> 0`; the
    /// guaranteed body clearance is `m − ε/α`. Default 0.1.
    pub margin: f64,
    /// Barrier rate `α` of `ḣ ≥ −αh` (s⁻¹), `> 0`. Default 2.
    pub alpha: f64,
    /// Cruise speed `v_max` of the look-ahead point (m/s), `> 0`. Default 1.
    pub v_max: f64,
    /// Goal gain `k_g` of `v = min(v_max, k_g T)` (s⁻¹), `> 0`. Default 1.
    pub k_goal: f64,
    /// Floor `g₀` of `|∇T|` in the normalisation (dimensionless, `> 0`): where the
    /// interpolated gradient is short (a ridge of `T` between two equally long routes)
    /// the speed drops instead of the direction jumping. Default 0.5.
    pub grad_floor: f64,
    /// Rate limit `A_ref` of the reference velocity (m/s²), `> 0`. Default 1.5.
    pub ref_accel: f64,
    /// Circulation `κ ≥ 0` (dimensionless): when the filter clamps the forward speed by
    /// `Δσ`, it adds the lateral speed `κ|Δσ|` that turns the heading away from the
    /// binding obstacle (no constraint involves the lateral part, so safety is
    /// untouched; it removes the filter's equilibria where `v_ref ∥ e`). Default 1.
    pub circulation: f64,
    /// Velocity-tracking gain `k_v` of the nominal (s⁻¹), `0 < k_v T_c ≤ 1`. Default 20.
    pub k_v: f64,
    /// Saturation `a_max` of the nominal acceleration (m/s²), `> 0`. Default 5.
    pub a_max: f64,
    /// Bound `F⁺` on the unknown wheel force `‖F̄‖` (N m), `≥ 0`. Default 10.
    pub f_plus: f64,
    /// Bound `δ_M ≥ 0` of the inertia mismatch, entering the gain as `δ_M ‖u_nom‖`
    /// (dimensionless). Default 0.
    pub mismatch: f64,
    /// Margin `ρ₀ > 0` of the switching gain (m/s²). Default 1.
    pub rho0: f64,
    /// Boundary-layer ratio `λ ∈ (0, 1]`: `φ = k_t T_c / λ`, so that the sampled loop
    /// inside the layer, `s ← (1 − λ) s + T_c w`, does not oscillate. Default 0.5.
    pub lambda: f64,
    /// Control period `T_c` (s) the boundary layer is sized for, `> 0`. Default 0.001.
    pub control_period: f64,
    /// Torque limit `|τ_i| ≤ τ_max` (N m); 0 = none. Default 0.
    pub torque_limit: f64,
    /// Anti-windup of the integral sliding variable under the torque limit: when the
    /// torque is clipped, the integral advances by what the clipped torque achieves on
    /// the nominal model, `u_nom + (u_sat − u)`, instead of `u_nom` (back-calculation),
    /// so `s` keeps the unsaturated recursion and cannot wind up against the limit.
    /// `false` = the literal integral `∫u_nom` (the behaviour before). Default true.
    pub anti_windup: bool,
}

impl Default for AsgIsmSafeParams {
    fn default() -> Self {
        AsgIsmSafeParams {
            lookahead: 0.25,
            body_radius: 0.2,
            margin: 0.1,
            alpha: 2.0,
            v_max: 1.0,
            k_goal: 1.0,
            grad_floor: 0.5,
            ref_accel: 1.5,
            circulation: 1.0,
            k_v: 20.0,
            a_max: 5.0,
            f_plus: 10.0,
            mismatch: 0.0,
            rho0: 1.0,
            lambda: 0.5,
            control_period: 0.001,
            torque_limit: 0.0,
            anti_windup: true,
        }
    }
}

impl AsgIsmSafeParams {
    /// Checks every field; on failure the field's name, its value and the valid range.
    pub fn validate(&self) -> Result<(), (&'static str, f64, &'static str)> {
        let pos: [(&'static str, f64); 11] = [
            ("body_radius", self.body_radius),
            ("margin", self.margin),
            ("alpha", self.alpha),
            ("v_max", self.v_max),
            ("k_goal", self.k_goal),
            ("grad_floor", self.grad_floor),
            ("ref_accel", self.ref_accel),
            ("k_v", self.k_v),
            ("a_max", self.a_max),
            ("rho0", self.rho0),
            ("control_period", self.control_period),
        ];
        for (name, v) in pos {
            if !(v > 0.0 && v.is_finite()) {
                return Err((name, v, "must be positive and finite"));
            }
        }
        if !(self.lookahead != 0.0 && self.lookahead.is_finite()) {
            return Err(("lookahead", self.lookahead, "must be non-zero and finite"));
        }
        for (name, v) in [
            ("f_plus", self.f_plus),
            ("circulation", self.circulation),
            ("mismatch", self.mismatch),
            ("torque_limit", self.torque_limit),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err((name, v, "must be non-negative and finite"));
            }
        }
        if !(self.lambda > 0.0 && self.lambda <= 1.0) {
            return Err(("lambda", self.lambda, "must be in (0, 1]"));
        }
        if !(self.k_v * self.control_period <= 1.0) {
            return Err(("k_v", self.k_v, "must satisfy k_v * control_period <= 1"));
        }
        Ok(())
    }

    /// Distance `r + m` (m) the barrier keeps between the axle midpoint and every
    /// obstacle.
    pub fn keep_out(&self) -> f64 {
        self.body_radius + self.margin
    }

    /// Barrier level above which an obstacle cannot constrain the filter, `v_max/α` (m).
    pub fn influence(&self) -> f64 {
        self.v_max / self.alpha
    }
}

/// The output of the safety filter at one update.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Filtered {
    /// The filtered velocity `v_cmd` (m/s).
    pub v: Vector2<f64>,
    /// Smallest barrier `min_i h_i` over the obstacles evaluated (m); `+∞` if none was
    /// within the influence distance (then every `h_i > v_max/α`).
    pub h_min: f64,
    /// Smallest constraint slack `min_i (c_i·v_cmd + α h_i)` over the obstacles
    /// evaluated (m/s), `+∞` if none: premise (a) of Proposition 1 is `slack ≥ 0`.
    pub slack: f64,
    /// Number of obstacles evaluated exactly.
    pub evaluated: usize,
    /// Whether the constraints had a common solution (always, when every `h_i ≥ 0`).
    pub feasible: bool,
}

/// A disc containing the obstacle's forbidden area: centre and radius (m).
///
/// A twin of `dwa::bounds::bounding_circle`, kept apart on purpose: this one bounds a
/// circle by its full `radius` (not `radius·√(1 − χ)`, the forbidden area) and
/// computes an ellipse's smallest eigenvalue as `tr/2 − √(tr²/4 − det)`, so it is a
/// little looser and rounds differently. Both are sound (each disc contains the
/// forbidden area), but they decide which obstacles are skipped: the planner's grid
/// (`asgism-nav`, per-tile pre-filter), the barrier filter, plan-track's arc check
/// and the report's random starts use this one, and DWA's distance bounds the other,
/// under its bit-for-bit parity tests (`dwa_parity`). Unifying them would change
/// which obstacles the planner evaluates near the rounding limit, and so possibly
/// the plans and every number derived from them; it was left undone.
#[inline]
pub fn bounding_circle(ob: &Obstacle) -> (Vector2<f64>, f64) {
    match ob {
        Obstacle::Circle { center, radius, .. } => (*center, *radius),
        Obstacle::Ellipse { center, a, chi } => {
            let tr = 0.5 * (a[(0, 0)] + a[(1, 1)]);
            let det = a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)];
            let lmin = tr - sqrt((tr * tr - det).max(0.0));
            (*center, sqrt((1.0 - chi).max(0.0) / lmin))
        }
        Obstacle::Polygon(poly) => {
            let v = poly.vertex_slice();
            let mut c = Vector2::zeros();
            for x in v {
                c += x;
            }
            c /= v.len() as f64;
            let mut r2: f64 = 0.0;
            for x in v {
                r2 = r2.max((x - c).norm_squared());
            }
            (c, sqrt(r2))
        }
        Obstacle::Map(m) => m.field.bounding_circle(),
    }
}

/// Exact signed distance `d(a)` and the directional derivative `∇d(a)·e` (central
/// difference along `e`, step 10⁻⁶ m; a map's exact gradient).
#[inline]
fn distance_and_slope(ob: &Obstacle, a: &Vector2<f64>, e: &Vector2<f64>) -> (f64, f64) {
    // A map: its exact gradient (one query instead of three; `obstacle_map.rs`).
    if let Obstacle::Map(m) = ob {
        let (d, g) = m.distance_and_gradient(a);
        return (d, g.dot(e));
    }
    let d = ob.signed_distance(a);
    let hp = ob.signed_distance(&(a + e * GRADIENT_STEP));
    let hm = ob.signed_distance(&(a - e * GRADIENT_STEP));
    (d, (hp - hm) / (2.0 * GRADIENT_STEP))
}

/// The exact solution of the reduced-order CBF QP
/// `min ‖v − v_ref‖² s.t. (∇d_i(a)·e)(e·v) ≥ −α (d_i(a) − keep_out)` over `obstacles`
/// (see the module documentation). Obstacles whose bounding circle shows
/// `h_i > v_max/α` are skipped: they cannot bind for `‖v_ref‖ ≤ v_max`. When the
/// constraints contradict each other (possible only if some `h_i < 0`) the forward
/// speed is the middle of the two bounds and `feasible` is false. A violated barrier's
/// demand `−αh_i/γ_i` is capped at `±α·influence` (the cruise speed).
pub fn safety_filter(
    obstacles: &[Obstacle],
    a: &Vector2<f64>,
    e: &Vector2<f64>,
    v_ref: &Vector2<f64>,
    keep_out: f64,
    alpha: f64,
    influence: f64,
    circulation: f64,
) -> Filtered {
    // ‖v_ref‖ ≤ v_max = α · influence.
    let cap = alpha * influence;
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    let mut h_min = f64::INFINITY;
    let mut evaluated = 0;
    // Up to this many exact constraints are kept for the slack (more than any scene has
    // near one point; beyond it the slack is still checked by the bounds lo/hi).
    const KEEP: usize = 16;
    let mut kept = [(0usize, 0.0f64, 0.0f64); KEEP];
    for (idx, ob) in obstacles.iter().enumerate() {
        let (c, rad) = bounding_circle(ob);
        if (a - c).norm() - rad - keep_out > influence {
            continue;
        }
        let (d, gamma) = distance_and_slope(ob, a, e);
        let h = d - keep_out;
        if h > influence {
            continue;
        }
        if evaluated < KEEP {
            kept[evaluated] = (idx, gamma, h);
        }
        evaluated += 1;
        h_min = h_min.min(h);
        // A violated barrier (h < 0, reachable only through the tracking error) asks
        // for a recovery speed −αh/γ that grows without bound as γ → 0: it is capped
        // at the cruise speed.
        if gamma > 0.0 {
            lo = lo.max((-alpha * h / gamma).min(cap));
        } else if gamma < 0.0 {
            hi = hi.min((-alpha * h / gamma).max(-cap));
        }
    }
    let sigma0 = e.dot(v_ref);
    let feasible = lo <= hi;
    let sigma = if feasible {
        sigma0.clamp(lo, hi)
    } else {
        0.5 * (lo + hi)
    };
    let mut v = v_ref + e * (sigma - sigma0);
    // Circulation on the free lateral direction: each constraint that would clamp the
    // forward speed by Δσ_i = (σ0 − b_i)₊ (ahead) or (b_i − σ0)₊ (behind) adds κΔσ_i
    // along τ_i e⊥, turning the heading so that its |γ_i| shrinks. The constraints
    // involve σ only, so this changes no constraint's satisfaction; each term is
    // continuous in the state.
    //
    // With many constraints at once (dense clutter) the sum is capped at κ·max_i Δσ_i
    // (≤ 2κ·cap): a sum over ten touching cylinders would otherwise ask for a lateral
    // speed ten times the cruise speed, saturate the nominal acceleration and break
    // the tracking premise (A2) the barrier's guarantee rests on. Past KEEP
    // constraints the slopes are evaluated again in a second pass.
    if circulation > 0.0 {
        let en = Vector2::new(-e.y, e.x);
        let mut lateral = 0.0;
        let mut widest: f64 = 0.0;
        let lat_ref = en.dot(v_ref);
        let ref_speed = sqrt(v_ref.norm_squared());
        // follow ∈ [0, 1]: 1 once |e⊥·v_ref| ≥ δ‖v_ref‖; lat_sign · follow is continuous.
        let (follow, lat_sign) = if ref_speed > 0.0 {
            let f = (lat_ref / (FOLLOW_BLEND * ref_speed)).clamp(-1.0, 1.0);
            (f.abs(), f.signum())
        } else {
            (0.0, 0.0)
        };
        let second = evaluated > KEEP;
        let n = if second { obstacles.len() } else { evaluated };
        for q in 0..n {
            let (idx, gamma, h) = if second {
                let ob = &obstacles[q];
                let (c, rad) = bounding_circle(ob);
                if (a - c).norm() - rad - keep_out > influence {
                    continue;
                }
                let (d, gamma) = distance_and_slope(ob, a, e);
                if d - keep_out > influence {
                    continue;
                }
                (q, gamma, d - keep_out)
            } else {
                kept[q]
            };
            if gamma == 0.0 {
                continue;
            }
            let b = (-alpha * h / gamma).clamp(-cap, cap);
            let clamp = if gamma < 0.0 { sigma0 - b } else { b - sigma0 };
            if !(clamp > 0.0) {
                continue;
            }
            let ob = &obstacles[idx];
            // dγ/dθ = ∇d·e⊥: turn to raise γ when γ < 0 (blocked ahead), to lower it
            // when γ > 0 (blocked behind); x > 0 means "turn left" does that.
            let lat = if let Obstacle::Map(m) = ob {
                m.distance_and_gradient(a).1.dot(&en)
            } else {
                (ob.signed_distance(&(a + en * GRADIENT_STEP))
                    - ob.signed_distance(&(a - en * GRADIENT_STEP)))
                    / (2.0 * GRADIENT_STEP)
            };
            let x = -gamma.signum() * lat;
            // Left when x ≥ 0 or head-on, right when x ≤ −δ, linear in between.
            let shrink = (1.0 + 2.0 * x / CIRCULATION_BLEND).clamp(-1.0, 1.0);
            // Where the reference itself turns the heading (its lateral part is not
            // small), turn its way: the vehicle then rotates towards v_ref, which ends
            // the clamp (blocked behind: the reference comes ahead; blocked ahead: it
            // comes along the face) instead of balancing the reference's own turn — an
            // equilibrium the random mazes showed, backed against a corridor wall.
            let turn = follow * lat_sign + (1.0 - follow) * shrink;
            lateral += circulation * clamp * turn;
            widest = widest.max(clamp);
        }
        let bound = circulation * widest;
        v += en * lateral.clamp(-bound, bound);
    }
    let mut slack = f64::INFINITY;
    for &(_, gamma, h) in &kept[..evaluated.min(KEEP)] {
        slack = slack.min(gamma * sigma + alpha * h);
    }
    Filtered {
        v,
        h_min,
        slack,
        evaluated,
        feasible,
    }
}

/// Radial saturation `z · min(1, limit/‖z‖)`.
#[inline]
fn sat_norm(z: Vector2<f64>, limit: f64) -> Vector2<f64> {
    let n = sqrt(z.norm_squared());
    if n > limit {
        z * (limit / n)
    } else {
        z
    }
}

/// Everything one update computed (for tests, recordings and the proposition's
/// premises).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SafeStep {
    /// Update time (s).
    pub t: f64,
    /// Look-ahead point `p` (m).
    pub p: Vector2<f64>,
    /// Its measured velocity `ṗ` (m/s).
    pub pdot: Vector2<f64>,
    /// Navigation cost `T(p)` (m).
    pub cost: f64,
    /// Nominal velocity `v_des` (m/s).
    pub v_des: Vector2<f64>,
    /// Rate-limited reference `v_ref` (m/s).
    pub v_ref: Vector2<f64>,
    /// The filter's output.
    pub filtered: Filtered,
    /// Nominal acceleration `u_nom` (m/s²).
    pub u_nom: Vector2<f64>,
    /// Applied look-ahead acceleration `u` (m/s²).
    pub u: Vector2<f64>,
    /// Sliding variable `s` (m/s).
    pub s: Vector2<f64>,
    /// Switching gain `k_t` (m/s²).
    pub gain: f64,
    /// Boundary-layer width `φ` (m/s).
    pub phi: f64,
    /// Torque sent (after the controller's own clip) (N m).
    pub tau: Vector2<f64>,
    /// The look-ahead acceleration the sent torque gives on the nominal model (m/s²):
    /// `u` when the torque was not clipped.
    pub u_sat: Vector2<f64>,
}

/// The `asg-ism-safe` controller over a navigation field `F` and obstacles stored in
/// `S` (a slice, an array or, with `std`, a `Vec<Obstacle>`: the core never allocates).
#[derive(Clone, Debug)]
pub struct AsgIsmSafe<F, S> {
    /// Tuning.
    pub params: AsgIsmSafeParams,
    /// The nominal vehicle model the controller believes.
    pub model: DiffDriveParams,
    /// The navigation field `T`.
    pub field: F,
    /// Obstacles (exact shapes) of the barrier.
    pub obstacles: S,
    /// Brake to rest and report [`ControlError::NoPath`] (set by a planner that found no
    /// collision-free path).
    pub stop: bool,
    output: LookAhead,
    /// `‖J D⁻¹‖₂`, constant (J is a rotation times a constant matrix).
    jd_norm: f64,
    pdot0: Vector2<f64>,
    integral: Vector2<f64>,
    last: Option<(f64, Vector2<f64>)>,
    v_ref: Vector2<f64>,
    step: SafeStep,
    diag: Diagnostics,
}

impl<F: NavField, S: AsRef<[Obstacle]>> AsgIsmSafe<F, S> {
    /// A controller; call [`Controller::reset`] before the first update.
    pub fn new(params: AsgIsmSafeParams, model: DiffDriveParams, field: F, obstacles: S) -> Self {
        let output = LookAhead {
            l: params.lookahead,
        };
        let j = output.jacobian(&model, &nalgebra::Vector5::zeros());
        let d = model.d_matrix();
        let det = d.determinant();
        let d_inv = Matrix2::new(d[(1, 1)], -d[(0, 1)], -d[(1, 0)], d[(0, 0)]) / det;
        let m = j * d_inv;
        // ‖M‖₂² = λ_max(MᵀM).
        let g = m.transpose() * m;
        let tr = 0.5 * g.trace();
        let jd_norm = sqrt(tr + sqrt((tr * tr - g.determinant()).max(0.0)));
        AsgIsmSafe {
            params,
            model,
            field,
            obstacles,
            stop: false,
            output,
            jd_norm,
            pdot0: Vector2::zeros(),
            integral: Vector2::zeros(),
            last: None,
            v_ref: Vector2::zeros(),
            step: SafeStep::default(),
            diag: Diagnostics {
                n: 2,
                ..Diagnostics::default()
            },
        }
    }

    /// `‖J D⁻¹‖₂` of the nominal model (m/(kg m²)·…): the gain per N m of `F⁺`.
    pub fn jd_norm(&self) -> f64 {
        self.jd_norm
    }

    /// The look-ahead output.
    pub fn output(&self) -> LookAhead {
        self.output
    }

    /// What the last update computed.
    pub fn last_step(&self) -> &SafeStep {
        &self.step
    }

    /// The nominal velocity `v_des` at `p` (zero when told to stop).
    #[inline]
    pub fn desired_velocity(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
        let (t, g) = self.field.eval(p);
        if self.stop {
            return (t, Vector2::zeros());
        }
        // Arrival: the speed follows the smaller of T and the remaining distance, so it
        // brakes at k_g·(remaining) ≤ k_g² · remaining (≤ A_ref for the defaults) and
        // settles at the goal instead of overshooting where T is steep.
        let to_go = t.min(self.field.remaining(p));
        let speed = (self.params.k_goal * to_go).min(self.params.v_max).max(0.0);
        let n = sqrt(g.norm_squared()).max(self.params.grad_floor);
        (t, -g * (speed / n))
    }

    /// One step of the nominal, reduced-order loop at the pose `(a, θ)`: `v_des`, the
    /// rate limiter over `dt` (advanced) and the filter. Returns `(T, v_des, v_ref,
    /// filtered)`. [`Controller::update`] calls it; a test can integrate
    /// `ṗ = v_cmd` with it alone.
    pub fn nominal_command(
        &mut self,
        dt: f64,
        a: &Vector2<f64>,
        theta: f64,
    ) -> (f64, Vector2<f64>, Vector2<f64>, Filtered) {
        let (s, c) = sincos(theta);
        let e = Vector2::new(c, s);
        // The field is evaluated at the axle midpoint: its free space is the set of
        // axle positions whose body disc plus margin clears every obstacle, so its
        // descent direction is the way the axle can go (around a corner it leads the
        // axle out of the corner's keep-out first); the look-ahead point, |ℓ| ahead,
        // may lie in the keep-out band, where the field only points out of the band —
        // evaluating it there held the vehicle at inner corners of narrow spirals.
        // The look-ahead point then takes the velocity v_des: the heading turns to it
        // and the axle follows (ȧ = (e·ṗ)e).
        let (t, v_des) = self.desired_velocity(a);
        self.v_ref += sat_norm(v_des - self.v_ref, self.params.ref_accel * dt);
        let f = safety_filter(
            self.obstacles.as_ref(),
            a,
            &e,
            &self.v_ref,
            self.params.keep_out(),
            self.params.alpha,
            self.params.influence(),
            self.params.circulation,
        );
        (t, v_des, self.v_ref, f)
    }

    /// Starts the reduced-order loop alone at rest (for integrating the nominal without
    /// the plant): the reference velocity is set to `v0`.
    pub fn reset_nominal(&mut self, v0: Vector2<f64>) {
        self.v_ref = v0;
    }
}

impl<F: NavField, S: AsRef<[Obstacle]>> Controller for AsgIsmSafe<F, S> {
    fn reset(&mut self, _t0: f64, meas: &State) {
        let j = self.output.jacobian(&self.model, &meas.q);
        self.pdot0 = j * meas.dphi;
        self.integral = Vector2::zeros();
        self.last = None;
        // The reference starts at the measured velocity, so the tracking error starts at 0.
        self.v_ref = self.pdot0;
        self.step = SafeStep::default();
        self.diag = Diagnostics {
            n: 2,
            ..Diagnostics::default()
        };
    }

    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let prm = self.params;
        let (p, j, _) = self.output.evaluate(&self.model, &meas.q, &meas.dphi);
        let pdot = j * meas.dphi;
        let dt = match self.last {
            Some((tp, u_prev)) => {
                // ∫ u_nom dτ at the controller's own rate (left rectangle rule).
                self.integral += u_prev * (t - tp);
                t - tp
            }
            None => prm.control_period,
        };
        let mut s = pdot - self.pdot0 - self.integral;
        let a = Vector2::new(meas.q[0], meas.q[1]);
        let (cost, v_des, v_ref, filtered) = self.nominal_command(dt, &a, meas.q[2]);
        if self.stop
            && sqrt(pdot.norm_squared()) <= REST_SPEED
            && sqrt(v_ref.norm_squared()) <= REST_SPEED
        {
            return Err(ControlError::NoPath);
        }
        let u_nom = sat_norm(-(pdot - filtered.v) * prm.k_v, prm.a_max);
        let gain = self.jd_norm * prm.f_plus + prm.mismatch * sqrt(u_nom.norm_squared()) + prm.rho0;
        let phi = gain * prm.control_period / prm.lambda;
        if prm.anti_windup {
            // Outside the layer the premise ‖w‖ < k_t has failed (an actuator that did
            // not deliver: a rate limit or lag the law does not know): re-anchor the
            // integral so that s stays on the layer's edge instead of winding up.
            let n = sqrt(s.norm_squared());
            if n > phi {
                let edge = s * (phi / n);
                self.integral += s - edge;
                s = edge;
            }
        }
        let u = u_nom - sat_norm(s / phi, 1.0) * gain;
        let mut tau = torque(&self.model, &self.output, meas, &u)?;
        let mut u_sat = u;
        if prm.torque_limit > 0.0 {
            let l = prm.torque_limit;
            let clipped = tau.map(|v| v.clamp(-l, l));
            if clipped != tau {
                // ṗ̈ = J D⁻¹(τ − V̄φ̇) + J̇φ̇ on the nominal model, for the clipped τ.
                let rhs = clipped - self.model.v_bar(&meas.dphi) * meas.dphi;
                let ddphi = crate::vehicle::solve2(&self.model.d_matrix(), &rhs);
                u_sat = j * ddphi + self.output.drift(&self.model, &meas.q, &meas.dphi);
            }
            tau = clipped;
        }
        // ∫ of what the nominal asks, less what the actuator could not deliver.
        let advance = if prm.anti_windup {
            u_nom + (u_sat - u)
        } else {
            u_nom
        };
        self.last = Some((t, advance));
        self.step = SafeStep {
            t,
            p,
            pdot,
            cost,
            v_des,
            v_ref,
            filtered,
            u_nom,
            u,
            s,
            gain,
            phi,
            tau,
            u_sat,
        };
        let mut sd = [0.0; 5];
        sd[0] = s.x;
        sd[1] = s.y;
        self.diag = Diagnostics {
            s: sd,
            n: 2,
            cost,
            gain,
        };
        Ok(tau)
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// A straight-line field towards a goal (no obstacle in the way).
    struct Straight(Vector2<f64>);
    impl NavField for Straight {
        fn eval(&self, p: &Vector2<f64>) -> (f64, Vector2<f64>) {
            let d = p - self.0;
            let n = d.norm();
            (n, if n > 0.0 { d / n } else { Vector2::zeros() })
        }
    }

    fn wall() -> [Obstacle; 1] {
        [Obstacle::Circle {
            center: Vector2::new(2.0, 0.0),
            radius: 1.0,
            chi: 0.0,
        }]
    }

    /// Facing the obstacle with h = 0 the forward speed is clamped to 0 but the
    /// lateral part passes; backing away is left alone; far obstacles are skipped.
    #[test]
    fn filter_clamps_only_the_forward_speed() {
        let obs = wall();
        let a = Vector2::new(0.7, 0.0);
        let e = Vector2::new(1.0, 0.0);
        let f = safety_filter(&obs, &a, &e, &Vector2::new(0.8, 0.3), 0.3, 2.0, 0.5, 0.0);
        assert!(f.feasible);
        assert_relative_eq!(f.h_min, 0.0, epsilon = 1e-9);
        assert_relative_eq!(f.v, Vector2::new(0.0, 0.3), epsilon = 1e-6);
        assert!(f.slack >= -1e-9);
        let f = safety_filter(&obs, &a, &e, &Vector2::new(-0.5, 0.3), 0.3, 2.0, 0.5, 0.0);
        assert_relative_eq!(f.v, Vector2::new(-0.5, 0.3), epsilon = 1e-12);
        // h = 0.2: σ ≤ α h / |γ| = 0.4.
        let a = Vector2::new(0.5, 0.0);
        let f = safety_filter(&obs, &a, &e, &Vector2::new(1.0, 0.0), 0.3, 2.0, 0.5, 0.0);
        assert_relative_eq!(f.v.x, 0.4, epsilon = 1e-6);
        let far = Vector2::new(-5.0, 0.0);
        let f = safety_filter(&obs, &far, &e, &Vector2::new(1.0, 0.0), 0.3, 2.0, 0.5, 0.0);
        assert_eq!((f.evaluated, f.v), (0, Vector2::new(1.0, 0.0)));
    }

    /// Blocked head-on, the circulation turns the clamped forward speed into a lateral
    /// one (left by default); blocked at an angle, it turns away from the obstacle.
    /// The forward part is the QP's either way.
    #[test]
    fn circulation_turns_a_blocked_vehicle() {
        let obs = wall();
        let e = Vector2::new(1.0, 0.0);
        let a = Vector2::new(0.7, 0.0);
        let f = safety_filter(&obs, &a, &e, &Vector2::new(0.8, 0.0), 0.3, 2.0, 0.5, 1.0);
        assert_relative_eq!(f.v, Vector2::new(0.0, 0.8), epsilon = 1e-6);
        assert!(f.slack >= -1e-9);
        // The obstacle ahead and to the left (+y): turn right (−e⊥).
        let a = Vector2::new(2.0 - 1.3 * 0.8, -1.3 * 0.6);
        let f = safety_filter(&obs, &a, &e, &Vector2::new(0.8, 0.0), 0.3, 2.0, 0.5, 1.0);
        assert!(f.v.x.abs() < 1e-6 && f.v.y < -0.5, "{:?}", f.v);
    }

    #[test]
    fn bounding_circles_contain_the_shapes() {
        let e = Obstacle::Ellipse {
            center: Vector2::new(1.0, 2.0),
            a: Matrix2::new(0.3, 0.4, 0.4, 0.9),
            chi: 0.01,
        };
        let (c, r) = bounding_circle(&e);
        for k in 0..3600 {
            let t = k as f64 * core::f64::consts::TAU / 3600.0;
            let p = c + Vector2::new(libm::cos(t), libm::sin(t)) * (r + 1e-9);
            assert!(e.signed_distance(&p) >= 0.0);
        }
        assert!(e.signed_distance(&(c + Vector2::new(0.0, 0.0))) < 0.0);
    }

    #[test]
    fn default_params_are_valid_and_bad_ones_named() {
        assert_eq!(AsgIsmSafeParams::default().validate(), Ok(()));
        let p = AsgIsmSafeParams {
            lambda: 1.5,
            ..AsgIsmSafeParams::default()
        };
        assert_eq!(p.validate().unwrap_err().0, "lambda");
        let p = AsgIsmSafeParams {
            margin: 0.0,
            ..AsgIsmSafeParams::default()
        };
        assert_eq!(p.validate().unwrap_err().0, "margin");
    }

    /// s = 0 at the first update after a reset, whatever the initial velocity.
    #[test]
    fn sliding_variable_starts_at_zero() {
        let obs = wall();
        let mut c = AsgIsmSafe::new(
            AsgIsmSafeParams::default(),
            DiffDriveParams::default(),
            Straight(Vector2::new(-10.0, 3.0)),
            &obs[..],
        );
        let st = State {
            q: nalgebra::Vector5::new(-1.0, 0.0, 0.3, 0.0, 0.0),
            dphi: Vector2::new(4.0, 2.0),
        };
        c.reset(0.0, &st);
        c.update(0.0, &st).unwrap();
        assert_eq!(c.last_step().s, Vector2::zeros());
        assert!(c.last_step().tau.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn stop_at_rest_reports_no_path() {
        let obs = wall();
        let mut c = AsgIsmSafe::new(
            AsgIsmSafeParams::default(),
            DiffDriveParams::default(),
            Straight(Vector2::new(-10.0, 3.0)),
            &obs[..],
        );
        c.stop = true;
        let st = State::at_rest(-1.0, 0.0, 0.0);
        c.reset(0.0, &st);
        assert_eq!(c.update(0.0, &st), Err(ControlError::NoPath));
    }
}
