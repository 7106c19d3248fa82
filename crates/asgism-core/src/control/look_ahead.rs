//! The computed-torque inner loop on the look-ahead point, shared by the baselines.
//!
//! # Law
//!
//! With the look-ahead point `p = h(q)` of [`LookAhead`] (`ℓ ≠ 0`), `ṗ = J φ̇` and
//! `p̈ = J φ̈ + J̇ φ̇`, the nominal reduced dynamics (28) without the unknown force,
//! `D φ̈ + V̄ φ̇ = τ`, give the torque that produces a desired look-ahead acceleration
//! `u` on the nominal model:
//!
//! ```text
//! τ = D J⁻¹ (u − J̇ φ̇) + V̄ φ̇        ⇒  p̈ = u + J D⁻¹ F̄   on the true plant,
//! ```
//!
//! so that every outer law below designs `u` for the double integrator `p̈ = u`, and the
//! unknown force `F̄` (and any model mismatch) appears as the matched disturbance
//! `J D⁻¹ F̄`.
//!
//! # Assumptions
//! `q, φ̇` measured; the nominal `D, V̄` of [`DiffDriveParams`]; `ℓ ≠ 0` so that
//! `det J = −ℓR²/(2L) ≠ 0` (see [`crate::output`]).
//!
//! # Requirements on the plant
//! None beyond the reduced model (28): the loop cancels only the nominal terms.
//!
//! # Reference
//! Feedback linearisation of the look-ahead ("hand position") point of a
//! differential-drive robot: J. R. T. Lawton, R. W. Beard, B. J. Young, "A decentralized
//! approach to formation maneuvers", IEEE Trans. Robotics and Automation 19(6), 2003
//! (the "hand position" of a nonholonomic robot); computed torque in operational
//! space: O. Khatib, "Real-time obstacle avoidance for manipulators and mobile robots",
//! Int. J. Robotics Research 5(1), 1986.

use super::ControlError;
use crate::output::{LookAhead, SlidingOutput};
use crate::vehicle::{solve2, DiffDriveParams, State};
use libm::sqrt;
use nalgebra::Vector2;

/// Position `p` and velocity `ṗ = J φ̇` of the look-ahead point (m, m/s).
#[inline]
pub fn kinematics(
    model: &DiffDriveParams,
    la: &LookAhead,
    meas: &State,
) -> (Vector2<f64>, Vector2<f64>) {
    let p = la.value(model, &meas.q);
    let j = la.jacobian(model, &meas.q);
    (p, j * meas.dphi)
}

/// Torque `τ = D J⁻¹ (u − J̇φ̇) + V̄ φ̇` that gives the look-ahead acceleration `u`
/// (m/s²) on the nominal model. Fails with [`ControlError::Singular`] when `J` is
/// singular (`ℓ = 0`) and [`ControlError::NonFinite`] on a non-finite result.
#[inline]
pub fn torque(
    model: &DiffDriveParams,
    la: &LookAhead,
    meas: &State,
    u: &Vector2<f64>,
) -> Result<Vector2<f64>, ControlError> {
    let j = la.jacobian(model, &meas.q);
    let det = j.determinant();
    let scale = j.abs().max();
    if !(det.abs() > 1e-12 * scale * scale) {
        return Err(ControlError::Singular);
    }
    let drift = la.drift(model, &meas.q, &meas.dphi);
    let ddphi = solve2(&j, &(u - drift));
    let tau = model.d_matrix() * ddphi + model.v_bar(&meas.dphi) * meas.dphi;
    if tau.iter().all(|v| v.is_finite()) {
        Ok(tau)
    } else {
        Err(ControlError::NonFinite)
    }
}

/// Khatib's velocity-limited attraction to the goal (1986):
///
/// ```text
/// u = −k_v (ṗ − ν v_d),   v_d = (k_p / k_v)(p* − p),   ν = min(1, v_max / ‖v_d‖),
/// ```
///
/// a PD law `u = −k_p (p − p*) − k_v ṗ` wherever `‖v_d‖ ≤ v_max`, and a velocity
/// regulator at speed `v_max` towards the goal elsewhere (`k_p` in s⁻², `k_v` in s⁻¹,
/// `v_max` in m/s; `v_max = ∞` gives the plain PD law).
#[inline]
pub fn speed_limited_pd(
    p: &Vector2<f64>,
    pdot: &Vector2<f64>,
    goal: &Vector2<f64>,
    kp: f64,
    kv: f64,
    v_max: f64,
) -> Vector2<f64> {
    let vd = (goal - p) * (kp / kv);
    let n = sqrt(vd.norm_squared());
    let nu = if n > v_max { v_max / n } else { 1.0 };
    -(pdot - vd * nu) * kv
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Vector5;

    /// On the nominal plant without disturbance, the torque gives exactly p̈ = u.
    #[test]
    fn computed_torque_gives_the_desired_acceleration() {
        let m = DiffDriveParams::default();
        let la = LookAhead { l: 0.3 };
        let st = State {
            q: Vector5::new(1.0, -2.0, 0.7, 0.0, 0.0),
            dphi: Vector2::new(5.0, 2.0),
        };
        let u = Vector2::new(0.4, -1.3);
        let tau = torque(&m, &la, &st, &u).unwrap();
        let ddphi = m.wheel_accel(&st, &tau, &Vector2::zeros());
        let pdd = la.jacobian(&m, &st.q) * ddphi + la.drift(&m, &st.q, &st.dphi);
        assert_relative_eq!(pdd, u, epsilon = 1e-9);
    }

    #[test]
    fn zero_lookahead_is_singular() {
        let m = DiffDriveParams::default();
        let st = State::at_rest(0.0, 0.0, 0.0);
        assert_eq!(
            torque(&m, &LookAhead { l: 0.0 }, &st, &Vector2::zeros()),
            Err(ControlError::Singular)
        );
    }

    #[test]
    fn speed_limit_caps_the_reference_speed() {
        let u = speed_limited_pd(
            &Vector2::zeros(),
            &Vector2::zeros(),
            &Vector2::new(30.0, 40.0),
            1.0,
            2.0,
            1.0,
        );
        // v_d = 25 m/s towards the goal, capped at 1 m/s: u = k_v · 1 m/s along (0.6, 0.8).
        assert_relative_eq!(u, Vector2::new(1.2, 1.6), epsilon = 1e-12);
        let u = speed_limited_pd(
            &Vector2::zeros(),
            &Vector2::new(0.1, 0.0),
            &Vector2::new(0.3, 0.4),
            1.0,
            2.0,
            1.0,
        );
        assert_relative_eq!(u, Vector2::new(0.3 - 0.2, 0.4), epsilon = 1e-12);
    }
}
