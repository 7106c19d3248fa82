//! Unknown forces `F̄(q, q̇)` acting on the plant in the reduced dynamics (28).
//!
//! The controller never sees these: they belong to the plant.

use crate::vehicle::State;
use libm::sin;
use nalgebra::{SMatrix, Vector2, Vector5};

/// A model of the unknown reduced force `F̄(t, q, q̇) ∈ R²` (N m at the wheels).
pub trait DisturbanceModel {
    /// `F̄` at time `t` (s) in state `state` with generalised velocity `qdot`.
    fn force(&self, t: f64, state: &State, qdot: &Vector5<f64>) -> Vector2<f64>;
}

/// The paper's `Θ` of section 8.1.
pub const PAPER_THETA: SMatrix<f64, 2, 5> = SMatrix::<f64, 2, 5>::new(
    1.0, 1.0, 0.0, 1.0, 1.0, //
    3.0, 2.0, 0.0, 2.0, 2.0,
);

/// Built-in disturbance models.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Disturbance {
    /// No disturbance.
    None,
    /// The paper's viscous term `F̄ = −gain · Θ q̇` (section 8.1: gain 0.1, `Θ` =
    /// [`PAPER_THETA`]). Units: N m per (m/s or rad/s).
    Viscous {
        /// Scalar gain (the paper's 0.1).
        gain: f64,
        /// The 2×5 matrix `Θ`.
        theta: SMatrix<f64, 2, 5>,
    },
    /// `F̄ = amplitude ⊙ sin(2π f t + phase)` (N m, Hz, rad).
    Sinusoidal {
        /// Amplitude per wheel (N m).
        amplitude: Vector2<f64>,
        /// Frequency (Hz).
        frequency: f64,
        /// Phase per wheel (rad).
        phase: Vector2<f64>,
    },
}

impl Disturbance {
    /// The paper's `−0.1 Θ q̇`.
    pub fn paper() -> Self {
        Disturbance::Viscous {
            gain: 0.1,
            theta: PAPER_THETA,
        }
    }
}

impl DisturbanceModel for Disturbance {
    #[inline]
    fn force(&self, t: f64, _state: &State, qdot: &Vector5<f64>) -> Vector2<f64> {
        match self {
            Disturbance::None => Vector2::zeros(),
            Disturbance::Viscous { gain, theta } => -*gain * (theta * qdot),
            Disturbance::Sinusoidal {
                amplitude,
                frequency,
                phase,
            } => {
                let w = core::f64::consts::TAU * frequency * t;
                Vector2::new(
                    amplitude.x * sin(w + phase.x),
                    amplitude.y * sin(w + phase.y),
                )
            }
        }
    }
}

impl<D: DisturbanceModel + ?Sized> DisturbanceModel for &D {
    fn force(&self, t: f64, state: &State, qdot: &Vector5<f64>) -> Vector2<f64> {
        (**self).force(t, state, qdot)
    }
}
