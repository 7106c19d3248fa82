//! Artificial potential field (Khatib 1986) on the look-ahead point, with a
//! computed-torque inner loop. A baseline for the ASG-ISM law.
//!
//! # Law
//!
//! On the look-ahead point `p` (see [`crate::output::LookAhead`]) the desired
//! acceleration is the sum of Khatib's velocity-limited attraction to the goal `p*`
//! and his FIRAS repulsion from every obstacle `j`:
//!
//! ```text
//! u_att = −k_v (ṗ − ν v_d),   v_d = (k_p/k_v)(p* − p),   ν = min(1, v_max/‖v_d‖)
//! ρ_j   = d_j(p) − m                       (d_j: exact signed distance, m: margin)
//! u_rep = Σ_{ρ_j < ρ₀} η (1/ρ_j − 1/ρ₀) (1/ρ_j²) ∇ρ_j
//! u     = u_att + u_rep
//! τ     = D J⁻¹ (u − J̇φ̇) + V̄ φ̇                                (computed torque)
//! ```
//!
//! `d_j` is [`Obstacle::signed_distance`], the exact Euclidean distance to the boundary
//! of the forbidden area `{g_j ≤ 0}`; its gradient `∇ρ_j` is taken by central
//! differences with step 10⁻⁶ m (`d_j` is C¹ outside a convex set). To keep the torque
//! finite if the point is ever pushed into an inflated obstacle, `ρ_j` is floored at
//! 10⁻³ m in the repulsion (the push is then very large, not infinite).
//!
//! The margin `m` inflates every obstacle: since the axle midpoint trails `p` by `ℓ`,
//! `ρ_j ≥ 0` at `p` keeps a disc of radius `m − ℓ` around the axle midpoint out of the
//! obstacle (0.35 m with the scenario defaults `m = 0.5 m`, `ℓ = 0.15 m`).
//!
//! The diagnostics report the potential `U = ½k_p‖p − p*‖² + Σ ½η(1/ρ_j − 1/ρ₀)²` as the
//! cost; there is no sliding variable (`n = 0`).
//!
//! # Assumptions
//! `q, φ̇` measured; obstacles known; the goal is the only minimum of `U` on the way.
//! That last assumption is the method's known weakness: the sum of an attractive and
//! repulsive field has local minima (e.g. in front of a face normal to the goal
//! direction, or at the mouth of a passage narrower than about `2ρ₀`), where the vehicle
//! stops short of the goal (Koren and Borenstein 1991). No escape strategy is added.
//!
//! # Requirements on the plant
//! The nominal model [`Apf::model`]; the unknown force `F̄` is not compensated and acts
//! as a matched disturbance `J D⁻¹ F̄` on `p̈` (see [`super::look_ahead`]). `ℓ ≠ 0`.
//!
//! # Reference
//! O. Khatib, "Real-time obstacle avoidance for manipulators and mobile robots",
//! Int. J. Robotics Research 5(1):90–98, 1986. Y. Koren, J. Borenstein, "Potential field
//! methods and their inherent limitations for mobile robot navigation", IEEE ICRA 1991.

use super::look_ahead::{kinematics, speed_limited_pd, torque};
use super::{ControlError, Controller, Diagnostics};
use crate::obstacle::Obstacle;
use crate::output::LookAhead;
use crate::vehicle::{DiffDriveParams, State};
use nalgebra::Vector2;

/// Central-difference step for `∇d_j` (m).
const GRADIENT_STEP: f64 = 1e-6;
/// Floor of `ρ_j` in the repulsion (m).
const RHO_FLOOR: f64 = 1e-3;

/// Tuning of the potential field (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ApfParams {
    /// Attractive stiffness `k_p` (s⁻²). Default 1.
    pub kp: f64,
    /// Attractive damping `k_v` (s⁻¹). Default 2.
    pub kv: f64,
    /// Speed limit `v_max` of the attraction (m/s). Default 1.
    pub v_max: f64,
    /// Repulsive gain `η` (m⁴/s²). Default 0.5.
    pub eta: f64,
    /// Influence distance `ρ₀` (m), beyond which an obstacle does not repel. Default 1.5.
    pub influence: f64,
    /// Margin `m` by which every obstacle is inflated (m). Default 0.5.
    pub margin: f64,
}

impl ApfParams {
    /// Checks `k_p, k_v, v_max, ρ₀ > 0` and `η, m ≥ 0`, naming the first field that
    /// breaks its rule.
    pub fn validate(&self) -> Result<(), crate::params::ParamError> {
        use crate::params::{check, Rule};
        check("kp", self.kp, Rule::Positive)?;
        check("kv", self.kv, Rule::Positive)?;
        check("v_max", self.v_max, Rule::Positive)?;
        check("eta", self.eta, Rule::NonNegative)?;
        check("influence", self.influence, Rule::Positive)?;
        check("margin", self.margin, Rule::NonNegative)
    }
}

impl Default for ApfParams {
    fn default() -> Self {
        ApfParams {
            kp: 1.0,
            kv: 2.0,
            v_max: 1.0,
            eta: 0.5,
            influence: 1.5,
            margin: 0.5,
        }
    }
}

/// The potential-field controller over obstacles stored in `S` (a slice, an array or,
/// with `std`, a `Vec<Obstacle>`: the core never allocates).
#[derive(Clone, Debug)]
pub struct Apf<S> {
    /// Tuning.
    pub params: ApfParams,
    /// The nominal vehicle model.
    pub model: DiffDriveParams,
    /// The controlled point.
    pub output: LookAhead,
    /// Goal of the look-ahead point `p*` (m).
    pub goal: Vector2<f64>,
    /// Obstacles.
    pub obstacles: S,
    diag: Diagnostics,
}

impl<S: AsRef<[Obstacle]>> Apf<S> {
    /// A controller.
    pub fn new(
        params: ApfParams,
        model: DiffDriveParams,
        output: LookAhead,
        goal: Vector2<f64>,
        obstacles: S,
    ) -> Self {
        Apf {
            params,
            model,
            output,
            goal,
            obstacles,
            diag: Diagnostics::default(),
        }
    }

    /// The repulsive acceleration `u_rep` at `p` and the repulsive potential.
    pub fn repulsion(&self, p: &Vector2<f64>) -> (Vector2<f64>, f64) {
        let ApfParams {
            eta,
            influence: rho0,
            margin,
            ..
        } = self.params;
        let mut u = Vector2::zeros();
        let mut pot = 0.0;
        for ob in self.obstacles.as_ref() {
            let rho = ob.signed_distance(p) - margin;
            if rho >= rho0 {
                continue;
            }
            let h = GRADIENT_STEP;
            let gx = (ob.signed_distance(&(p + Vector2::new(h, 0.0)))
                - ob.signed_distance(&(p - Vector2::new(h, 0.0))))
                / (2.0 * h);
            let gy = (ob.signed_distance(&(p + Vector2::new(0.0, h)))
                - ob.signed_distance(&(p - Vector2::new(0.0, h))))
                / (2.0 * h);
            let r = rho.max(RHO_FLOOR);
            let w = 1.0 / r - 1.0 / rho0;
            u += Vector2::new(gx, gy) * (eta * w / (r * r));
            pot += 0.5 * eta * w * w;
        }
        (u, pot)
    }
}

impl<S: AsRef<[Obstacle]>> Controller for Apf<S> {
    fn reset(&mut self, _t0: f64, _meas: &State) {
        self.diag = Diagnostics::default();
    }

    fn update(&mut self, _t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        let ApfParams { kp, kv, v_max, .. } = self.params;
        let (p, pdot) = kinematics(&self.model, &self.output, meas);
        let u_att = speed_limited_pd(&p, &pdot, &self.goal, kp, kv, v_max);
        let (u_rep, pot) = self.repulsion(&p);
        self.diag = Diagnostics {
            cost: 0.5 * kp * (p - self.goal).norm_squared() + pot,
            ..Diagnostics::default()
        };
        torque(&self.model, &self.output, meas, &(u_att + u_rep))
    }

    fn diagnostics(&self) -> Diagnostics {
        self.diag
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn repulsion_points_away_and_vanishes_beyond_the_influence_distance() {
        let obs = [Obstacle::Circle {
            center: Vector2::zeros(),
            radius: 1.0,
            chi: 0.0,
        }];
        let apf = Apf::new(
            ApfParams::default(),
            DiffDriveParams::default(),
            LookAhead { l: 0.3 },
            Vector2::new(5.0, 0.0),
            obs,
        );
        // ρ = 2 − 1 − 0.5 = 0.5 m: η(1/0.5 − 1/1.5)/0.25 = 2.6667 m/s² along +x.
        let (u, _) = apf.repulsion(&Vector2::new(2.0, 0.0));
        assert_relative_eq!(
            u,
            Vector2::new(0.5 * (2.0 - 1.0 / 1.5) / 0.25, 0.0),
            epsilon = 1e-6
        );
        let (u, pot) = apf.repulsion(&Vector2::new(0.0, 3.1));
        assert_eq!((u, pot), (Vector2::zeros(), 0.0));
    }
}
