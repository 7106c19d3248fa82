//! The tuning of `asg-ism-safe` ([`AsgIsmSafeParams`]) and its checks.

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
