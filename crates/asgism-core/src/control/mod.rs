//! Sampled-data control laws. One law per file.
//!
//! * [`asg_ism`] — the seed paper's ASG-ISM law (36), (43)–(45);
//! * [`asg_ism_safe`] — the variant `asg-ism-safe`: the seed's integral sliding mode
//!   carrying a deadlock-free, barrier-filtered nominal to the uncertain plant;
//! * baselines on the same vehicle: [`apf`] (artificial potential field, Khatib 1986),
//!   [`smc`] (conventional sliding mode with a reaching phase), [`dwa`] (dynamic
//!   window approach, Fox, Burgard, Thrun 1997). The CBF safety filter needs a QP
//!   solver and lives in the `asgism-baselines` crate (std);
//! * [`look_ahead`] — the computed-torque inner loop on the look-ahead point shared by
//!   the baselines.

pub mod apf;
pub mod asg_ism;
pub mod asg_ism_safe;
pub mod dwa;
pub mod look_ahead;
pub mod smc;

use crate::vehicle::State;
use nalgebra::Vector2;

/// Why a control update could not produce a torque.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ControlError {
    /// A matrix the law must invert is singular (e.g. `J Jᵀ + ρI` with `ρ = 0`).
    Singular,
    /// The law produced a non-finite torque.
    NonFinite,
    /// The law's optimisation problem has no solution (e.g. the constraints of a
    /// control-barrier-function QP contradict each other or the input bounds). Reported
    /// instead of silently falling back to another input.
    Infeasible,
    /// A numerical solver inside the law stopped without a solution or an
    /// infeasibility certificate (iteration limit, numerical error).
    SolverFailed,
    /// No collision-free path joins the start to the goal for the vehicle's footprint
    /// (and margin): the law has stopped the vehicle instead of trying (see
    /// [`asg_ism_safe`]).
    NoPath,
}

impl core::fmt::Display for ControlError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ControlError::Singular => f.write_str("singular matrix in the control law"),
            ControlError::NonFinite => f.write_str("non-finite control torque"),
            ControlError::Infeasible => {
                f.write_str("the control law's optimisation problem is infeasible")
            }
            ControlError::SolverFailed => f.write_str("the control law's solver failed"),
            ControlError::NoPath => {
                f.write_str("no collision-free path from the start to the goal for the footprint")
            }
        }
    }
}

/// What a controller reports about its last update (for recording and plots).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// Sliding variable `s_t` (eq. (36)); only the first `n` entries are used.
    pub s: [f64; 5],
    /// Dimension of the sliding variable (0 for laws without one).
    pub n: usize,
    /// Cost `F(δ_t)` at the controller's output point.
    pub cost: f64,
    /// Switching gain `k_t` (eq. (43)), 0 for laws without one.
    pub gain: f64,
}

impl Diagnostics {
    /// `V = ½‖s‖²` (the Lyapunov function of eq. (46)).
    pub fn lyapunov(&self) -> f64 {
        0.5 * self.s[..self.n].iter().map(|v| v * v).sum::<f64>()
    }
}

/// A sampled-data control law, held (zero-order hold) until the next update.
///
/// The controller sees only its nominal model and the measured state.
pub trait Controller {
    /// Starts the law at time `t0` from the measured state (ASG-ISM sets `η` of eq. (45)
    /// here so that `s_{t0} = 0`).
    fn reset(&mut self, t0: f64, meas: &State);
    /// One control update at time `t`; `&mut` because laws carry state (the averaged
    /// subgradient integral of eq. (36)).
    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError>;
    /// Diagnostics of the last update.
    fn diagnostics(&self) -> Diagnostics;
}

impl<C: Controller + ?Sized> Controller for &mut C {
    fn reset(&mut self, t0: f64, meas: &State) {
        (**self).reset(t0, meas)
    }
    fn update(&mut self, t: f64, meas: &State) -> Result<Vector2<f64>, ControlError> {
        (**self).update(t, meas)
    }
    fn diagnostics(&self) -> Diagnostics {
        (**self).diagnostics()
    }
}
