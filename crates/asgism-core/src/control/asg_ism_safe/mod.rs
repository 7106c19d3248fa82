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
//!
//! # Files
//! `params.rs` the tuning and its checks; `filter.rs` the barrier filter with its
//! circulation ([`safety_filter`], [`bounding_circle`]); `mod.rs` the law (nominal,
//! ISM, anti-windup, torque) and [`NavField`]; `tests.rs` the unit tests.

mod filter;
mod params;
#[cfg(test)]
mod tests;

pub use filter::{bounding_circle, safety_filter, Filtered};
pub use params::AsgIsmSafeParams;

use super::look_ahead::torque;
use super::{ControlError, Controller, Diagnostics};
use crate::obstacle::Obstacle;
use crate::output::{LookAhead, SlidingOutput};
use crate::vehicle::{DiffDriveParams, State};
use libm::{sincos, sqrt};
use nalgebra::{Matrix2, Vector2};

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
