//! Fixed-step RK4 over the reduced state, with the torque held constant over the step.
//!
//! Adaptive solvers stall on the switching of `sign(s)`; with a zero-order hold the
//! integrator never sees a discontinuity inside a step.
//!
//! [`Dynamics`] is what [`simulate`](crate::simulation::simulate) integrates: a
//! [`Plant`] over its 7-state `(q, φ̇)` (the paper's plant, [`rk4_step`]), or a
//! [`PlantWithEffects`] over the extended state of [`asgism_core::effects`]
//! ([`rk4_step_with`]). A scenario without effects runs the first, unchanged.

use asgism_core::disturbance::DisturbanceModel;
use asgism_core::effects::{self, Effects, ExtStateVector};
use asgism_core::{Plant, State, StateVector};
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

/// One classical Runge–Kutta step of the extended state with `effects`, the commanded
/// torque `tau` held.
#[inline]
pub fn rk4_step_with<D: DisturbanceModel>(
    plant: &Plant<D>,
    effects: &Effects,
    t: f64,
    x: &ExtStateVector,
    tau: &Vector2<f64>,
    h: f64,
) -> ExtStateVector {
    let f = |t: f64, x: &ExtStateVector| plant.derivative_with(effects, t, x, tau);
    let k1 = f(t, x);
    let k2 = f(t + 0.5 * h, &(x + 0.5 * h * k1));
    let k3 = f(t + 0.5 * h, &(x + 0.5 * h * k2));
    let k4 = f(t + h, &(x + h * k3));
    x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
}

/// A plant the closed loop can integrate: its state, one step with the torque held,
/// and the reduced state `(q, φ̇)` that sensors and observers see.
pub trait Dynamics {
    /// The integrated state.
    type X: Copy;
    /// The state at the start, at rest in any internal variable.
    fn initial(&self, x0: &State) -> Self::X;
    /// One RK4 step of size `h` from `(t, x)` with the commanded torque `tau` held.
    fn step(&self, t: f64, x: &Self::X, tau: &Vector2<f64>, h: f64) -> Self::X;
    /// The reduced state `(q, φ̇)`.
    fn reduced(&self, x: &Self::X) -> State;
}

impl<D: DisturbanceModel> Dynamics for Plant<D> {
    type X = StateVector;
    #[inline]
    fn initial(&self, x0: &State) -> StateVector {
        x0.to_vector()
    }
    #[inline]
    fn step(&self, t: f64, x: &StateVector, tau: &Vector2<f64>, h: f64) -> StateVector {
        rk4_step(self, t, x, tau, h)
    }
    #[inline]
    fn reduced(&self, x: &StateVector) -> State {
        State::from_vector(x)
    }
}

/// A plant with unmodelled effects, integrated over the extended state.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantWithEffects<D> {
    /// True parameters and disturbance.
    pub plant: Plant<D>,
    /// Hysteresis, friction, actuator.
    pub effects: Effects,
}

impl<D: DisturbanceModel> Dynamics for PlantWithEffects<D> {
    type X = ExtStateVector;
    #[inline]
    fn initial(&self, x0: &State) -> ExtStateVector {
        effects::extend(&x0.to_vector())
    }
    #[inline]
    fn step(&self, t: f64, x: &ExtStateVector, tau: &Vector2<f64>, h: f64) -> ExtStateVector {
        rk4_step_with(&self.plant, &self.effects, t, x, tau, h)
    }
    #[inline]
    fn reduced(&self, x: &ExtStateVector) -> State {
        effects::reduced(x)
    }
}
