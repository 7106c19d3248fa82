//! Fixed-step RK4 over the reduced state, with the torque held constant over the step.
//!
//! Adaptive solvers stall on the switching of `sign(s)`; with a zero-order hold the
//! integrator never sees a discontinuity inside a step.

use asgism_core::disturbance::DisturbanceModel;
use asgism_core::{Plant, StateVector};
use nalgebra::Vector2;

/// One classical Runge–Kutta step of size `h` from `(t, x)` with torque `tau` held.
#[inline]
pub fn rk4_step<D: DisturbanceModel>(
    plant: &Plant<D>,
    t: f64,
    x: &StateVector,
    tau: &Vector2<f64>,
    h: f64,
) -> StateVector {
    let k1 = plant.derivative(t, x, tau);
    let k2 = plant.derivative(t + 0.5 * h, &(x + 0.5 * h * k1), tau);
    let k3 = plant.derivative(t + 0.5 * h, &(x + 0.5 * h * k2), tau);
    let k4 = plant.derivative(t + h, &(x + h * k3), tau);
    x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}
