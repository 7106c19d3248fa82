//! The plant: the true vehicle parameters and the unknown disturbance.
//!
//! Kept apart from every controller, which holds only its nominal model.

use crate::disturbance::DisturbanceModel;
use crate::vehicle::{DiffDriveParams, State, StateVector};
use nalgebra::Vector2;

/// The true vehicle and the disturbance acting on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Plant<D> {
    /// True physical parameters.
    pub params: DiffDriveParams,
    /// Unknown reduced force `F̄`.
    pub disturbance: D,
}

impl<D: DisturbanceModel> Plant<D> {
    /// `ẋ = f(t, x, τ)` of the reduced dynamics (28) with the disturbance.
    #[inline]
    pub fn derivative(&self, t: f64, x: &StateVector, tau: &Vector2<f64>) -> StateVector {
        let st = State::from_vector(x);
        let qd = self.params.qdot(&st);
        let f = self.disturbance.force(t, &st, &qd);
        // `state_derivative` with q̇ computed once (one sin/cos per evaluation).
        let acc = self.params.wheel_accel(&st, tau, &f);
        let mut v = StateVector::zeros();
        v.fixed_rows_mut::<5>(0).copy_from(&qd);
        v.fixed_rows_mut::<2>(5).copy_from(&acc);
        v
    }
}
