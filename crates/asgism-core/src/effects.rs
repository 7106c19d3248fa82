//! Unmodelled plant effects (issue 16): Bouc–Wen hysteresis, dry friction and actuator
//! dynamics at each wheel. The plant holds them; no controller sees them (a controller
//! keeps its nominal [`DiffDriveParams`](crate::DiffDriveParams) and its measurements).
//!
//! With any effect on, the plant is integrated over the extended state
//! [`ExtStateVector`] `= (q, φ̇, z_R, z_L, τ_a,R, τ_a,L)` (11 components): the reduced
//! state of section 4, the Bouc–Wen internal variables `z` and the torques the
//! actuators apply. With every effect off the simulator keeps the 7-state path of
//! [`Plant::derivative`] untouched, so results are bit-identical to a plant without
//! this module. The reduced dynamics (28) become
//!
//! ```text
//! D φ̈ + V̄(q̇) φ̇ = τ_a + τ_h(φ, z) + τ_f(φ̇) + F̄(q, q̇)
//! ```
//!
//! with `τ_a` the applied (lagged) torque, `τ_h` the hysteretic torque and `τ_f` the
//! dry friction, each per wheel (all in N m).
//!
//! # Models
//!
//! * **Bouc–Wen** ([`BoucWen`], Bouc 1967, Wen 1976, in the form of Ikhouane & Rodellar
//!   2007): `τ_h,i = −(α k φ_i + (1 − α) k z_i)`,
//!   `ż_i = A φ̇_i − β |φ̇_i| |z_i|^{n−1} z_i − γ φ̇_i |z_i|^n`, driven by the wheel angle
//!   measured from its start. Bounded hysteresis (Ikhouane & Rodellar 2007, class I):
//!   `A > 0`, `β + γ > 0`, `β − γ ≥ 0`, `n ≥ 1`; then `|z(t)| ≤ z₀ = (A/(β + γ))^{1/n}`
//!   from `z(0) = 0` for every input, and the loop dissipates energy.
//! * **Dry friction** ([`DryFriction`], Coulomb + Stribeck + viscous,
//!   Armstrong-Hélouvry, Dupont, Canudas de Wit 1994):
//!   `τ_f,i = −[τ_C + (τ_S − τ_C) exp(−(φ̇_i/ω_S)²)] tanh(φ̇_i/ω_ε) − b φ̇_i`. The sign
//!   function of exact Coulomb friction is regularised by `tanh(φ̇/ω_ε)` of width `ω_ε`
//!   (rad/s): a fixed-step RK4 needs a Lipschitz right-hand side, and `tanh` is smooth
//!   with the known slope `1/ω_ε` at zero, so the step's stability can be checked
//!   before a run ([`DryFriction::stiffness`]). The price is stated: below breakaway a
//!   wheel does not stick exactly but creeps at `|φ̇| ≤ ω_ε atanh(|τ|/τ_S)`.
//! * **Actuator** ([`Actuator`]): `τ̇_a = sat_ρ((τ_c − τ_a)/T_a)`, a first-order lag of
//!   time constant `T_a` (a motor's current loop) from the commanded torque `τ_c`, its
//!   rate clipped to `±ρ` (N m/s) when a rate limit is set; `τ_a(0) = 0`. Chattering of
//!   sliding modes depends on `T_a` (Pérez-Ventura & Fridman 2017).
//!
//! # References
//!
//! * R. Bouc, "Forced vibration of mechanical systems with hysteresis", Proc. 4th Conf.
//!   on Nonlinear Oscillation, Prague, 1967.
//! * Y.-K. Wen, "Method for random vibration of hysteretic systems", J. Eng. Mech. Div.
//!   ASCE 102(2), 1976.
//! * F. Ikhouane, J. Rodellar, *Systems with Hysteresis: Analysis, Identification and
//!   Control using the Bouc–Wen Model*, Wiley, 2007.
//! * B. Armstrong-Hélouvry, P. Dupont, C. Canudas de Wit, "A survey of models, analysis
//!   tools and compensation methods for the control of machines with friction",
//!   Automatica 30(7), 1994.
//! * U. Pérez-Ventura, L. Fridman, "When is it reasonable to implement the
//!   discontinuous sliding-mode controllers instead of the continuous ones? Frequency
//!   domain criteria", Int. J. Robust Nonlinear Control 29(3), 2019 (online 2017).

use crate::disturbance::DisturbanceModel;
use crate::plant::Plant;
use crate::vehicle::{State, StateVector};
use nalgebra::{SVector, Vector2};

/// The extended plant state `(q, φ̇, z_R, z_L, τ_a,R, τ_a,L)`: rad/m, rad/s, rad, N m.
pub type ExtStateVector = SVector<f64, 11>;

/// Index of `z_R` in [`ExtStateVector`] (`z_L` follows).
pub const Z: usize = 7;
/// Index of `τ_a,R` in [`ExtStateVector`] (`τ_a,L` follows).
pub const TAU_A: usize = 9;

/// Bouc–Wen hysteretic torque at each wheel (the same parameters on both wheels).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct BoucWen {
    /// Stiffness `k` (N m/rad).
    pub k: f64,
    /// Ratio `α` of the elastic part `α k φ` (dimensionless, `0 ≤ α < 1`). `α > 0`
    /// ties the wheel to its start angle by a spring; `α = 0` is pure hysteresis.
    pub alpha: f64,
    /// `A` (dimensionless), > 0.
    pub a: f64,
    /// `β` (rad^−n), with `β + γ > 0` and `β ≥ γ`.
    pub beta: f64,
    /// `γ` (rad^−n).
    pub gamma: f64,
    /// Exponent `n ≥ 1` (dimensionless).
    pub n: f64,
}

impl Default for BoucWen {
    /// `k = 4 N m/rad`, `α = 0`, `A = 1`, `β = 15`, `γ = 5`, `n = 1`: `z₀ = 0.05 rad`
    /// of pre-sliding deflection, a hysteretic torque of at most `k z₀ = 0.2 N m`.
    fn default() -> Self {
        BoucWen {
            k: 4.0,
            alpha: 0.0,
            a: 1.0,
            beta: 15.0,
            gamma: 5.0,
            n: 1.0,
        }
    }
}

impl BoucWen {
    /// Whether the parameters are in the bounded-hysteresis region
    /// `A > 0, β + γ > 0, β − γ ≥ 0, n ≥ 1, k > 0, 0 ≤ α < 1` (all finite).
    pub fn is_bounded(&self) -> bool {
        let fin = [self.k, self.alpha, self.a, self.beta, self.gamma, self.n]
            .iter()
            .all(|v| v.is_finite());
        fin && self.k > 0.0
            && (0.0..1.0).contains(&self.alpha)
            && self.a > 0.0
            && self.beta + self.gamma > 0.0
            && self.beta - self.gamma >= 0.0
            && self.n >= 1.0
    }

    /// The bound `z₀ = (A/(β + γ))^{1/n}` of `|z|` (rad).
    pub fn z_bound(&self) -> f64 {
        libm::pow(self.a / (self.beta + self.gamma), 1.0 / self.n)
    }

    /// `ż` for wheel rate `dphi` and internal variable `z`.
    #[inline]
    pub fn z_dot(&self, dphi: f64, z: f64) -> f64 {
        let az = z.abs();
        let (p1, pn) = if self.n == 1.0 {
            (1.0, az)
        } else {
            let p1 = libm::pow(az, self.n - 1.0);
            (p1, p1 * az)
        };
        self.a * dphi - self.beta * dphi.abs() * p1 * z - self.gamma * dphi * pn
    }

    /// The torque on the wheel `τ_h = −(α k φ + (1 − α) k z)` (N m).
    #[inline]
    pub fn torque(&self, phi: f64, z: f64) -> f64 {
        -(self.alpha * self.k * phi + (1.0 - self.alpha) * self.k * z)
    }
}

/// Coulomb + Stribeck + viscous friction at each wheel, regularised near zero speed.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields, default))]
pub struct DryFriction {
    /// Coulomb (kinetic) torque `τ_C` (N m), ≥ 0.
    pub coulomb: f64,
    /// Breakaway (static) torque `τ_S ≥ τ_C` (N m).
    pub breakaway: f64,
    /// Stribeck speed `ω_S` (rad/s), > 0.
    pub stribeck_speed: f64,
    /// Viscous coefficient `b` (N m s/rad), ≥ 0.
    pub viscous: f64,
    /// Regularisation width `ω_ε` of `tanh(φ̇/ω_ε)` (rad/s), > 0.
    pub width: f64,
}

impl Default for DryFriction {
    /// `τ_C = 0.2`, `τ_S = 0.3 N m`, `ω_S = 0.5 rad/s` (5 cm/s at the rim of a 0.0975 m
    /// wheel), `b = 0.01 N m s/rad`, `ω_ε = 0.01 rad/s`.
    fn default() -> Self {
        DryFriction {
            coulomb: 0.2,
            breakaway: 0.3,
            stribeck_speed: 0.5,
            viscous: 0.01,
            width: 0.01,
        }
    }
}

impl DryFriction {
    /// The friction torque on a wheel turning at `dphi` (N m).
    #[inline]
    pub fn torque(&self, dphi: f64) -> f64 {
        let r = dphi / self.stribeck_speed;
        let level = self.coulomb + (self.breakaway - self.coulomb) * libm::exp(-r * r);
        -level * libm::tanh(dphi / self.width) - self.viscous * dphi
    }

    /// An upper bound of `|∂τ_f/∂φ̇|` (N m s/rad): `τ_S/ω_ε + b` (the slope at rest).
    pub fn stiffness(&self) -> f64 {
        self.breakaway / self.width + self.viscous
    }
}

/// First-order actuator lag with an optional rate limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuator {
    /// Time constant `T_a` (s), > 0.
    pub time_constant: f64,
    /// Rate limit `ρ` of the applied torque (N m/s); `None` = unlimited.
    pub rate_limit: Option<f64>,
}

impl Actuator {
    /// `τ̇_a` for commanded `tau_c` and applied `tau_a` (N m/s).
    #[inline]
    pub fn rate(&self, tau_c: f64, tau_a: f64) -> f64 {
        let r = (tau_c - tau_a) / self.time_constant;
        match self.rate_limit {
            Some(l) => r.clamp(-l, l),
            None => r,
        }
    }
}

/// The effects a plant has beyond its rigid-body model; all `None` = the paper's plant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Effects {
    /// Bouc–Wen hysteresis at each wheel.
    pub hysteresis: Option<BoucWen>,
    /// Dry friction at each wheel.
    pub friction: Option<DryFriction>,
    /// Actuator lag (and rate limit).
    pub actuator: Option<Actuator>,
}

impl Effects {
    /// No effect: the plant of section 4.
    pub const NONE: Effects = Effects {
        hysteresis: None,
        friction: None,
        actuator: None,
    };

    /// Whether every effect is off.
    pub fn is_none(&self) -> bool {
        self.hysteresis.is_none() && self.friction.is_none() && self.actuator.is_none()
    }

    /// The torque on the wheels from hysteresis and friction (N m) at extended state `x`.
    #[inline]
    pub fn wheel_torque(&self, x: &ExtStateVector) -> Vector2<f64> {
        let mut t = Vector2::zeros();
        if let Some(h) = &self.hysteresis {
            t.x += h.torque(x[3], x[Z]);
            t.y += h.torque(x[4], x[Z + 1]);
        }
        if let Some(f) = &self.friction {
            t.x += f.torque(x[5]);
            t.y += f.torque(x[6]);
        }
        t
    }

    /// The torque the actuators apply at extended state `x` under command `tau_c` (N m).
    #[inline]
    pub fn applied_torque(&self, x: &ExtStateVector, tau_c: &Vector2<f64>) -> Vector2<f64> {
        match self.actuator {
            Some(_) => Vector2::new(x[TAU_A], x[TAU_A + 1]),
            None => *tau_c,
        }
    }
}

/// The extended state of a reduced state at rest in the effects: `z = 0`, `τ_a = 0`.
pub fn extend(x: &StateVector) -> ExtStateVector {
    let mut e = ExtStateVector::zeros();
    e.fixed_rows_mut::<7>(0).copy_from(x);
    e
}

/// The reduced state `(q, φ̇)` of an extended state.
pub fn reduced(x: &ExtStateVector) -> State {
    State::from_vector(&x.fixed_rows::<7>(0).into_owned())
}

impl<D: DisturbanceModel> Plant<D> {
    /// `ẋ = f(t, x, τ_c)` of the extended state with `effects`, `tau_c` the commanded
    /// torque (see the [module](self) documentation). Components of effects that are
    /// off have zero derivative.
    #[inline]
    pub fn derivative_with(
        &self,
        effects: &Effects,
        t: f64,
        x: &ExtStateVector,
        tau_c: &Vector2<f64>,
    ) -> ExtStateVector {
        let st = reduced(x);
        let qd = self.params.qdot(&st);
        let f = self.disturbance.force(t, &st, &qd);
        let tau = effects.applied_torque(x, tau_c) + effects.wheel_torque(x);
        let acc = self.params.wheel_accel(&st, &tau, &f);
        let mut v = ExtStateVector::zeros();
        v.fixed_rows_mut::<5>(0).copy_from(&qd);
        v.fixed_rows_mut::<2>(5).copy_from(&acc);
        if let Some(h) = &effects.hysteresis {
            v[Z] = h.z_dot(st.dphi.x, x[Z]);
            v[Z + 1] = h.z_dot(st.dphi.y, x[Z + 1]);
        }
        if let Some(a) = &effects.actuator {
            v[TAU_A] = a.rate(tau_c.x, x[TAU_A]);
            v[TAU_A + 1] = a.rate(tau_c.y, x[TAU_A + 1]);
        }
        v
    }
}
