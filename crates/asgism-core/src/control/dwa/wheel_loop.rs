//! The wheel-rate PI loop that tracks a velocity command on the torque level.

use crate::control::ControlError;
use crate::vehicle::DiffDriveParams;
use nalgebra::{Matrix2, Vector2};

/// The computed-torque PI loop on the wheel rates of the nominal model:
/// `τ = D (φ̈_ref + k_p e + k_i ∫ e dt) + V̄ φ̇`, `e = φ̇_ref − φ̇`, the integral kept with
/// the left rectangle rule at the controller's rate.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WheelRateLoop {
    /// Proportional gain `k_p` (s⁻¹).
    pub kp: f64,
    /// Integral gain `k_i` (s⁻²).
    pub ki: f64,
    integral: Vector2<f64>,
    last: Option<(f64, Vector2<f64>)>,
}

impl WheelRateLoop {
    /// A loop with gains `k_p`, `k_i` and an empty integral.
    pub fn new(kp: f64, ki: f64) -> Self {
        WheelRateLoop {
            kp,
            ki,
            integral: Vector2::zeros(),
            last: None,
        }
    }

    /// Empties the integral.
    pub fn reset(&mut self) {
        self.integral = Vector2::zeros();
        self.last = None;
    }

    /// The torque at time `t` for the reference `φ̇_ref`, its rate `φ̈_ref` and the
    /// measured `φ̇` (N m).
    pub fn torque(
        &mut self,
        model: &DiffDriveParams,
        t: f64,
        reference: &Vector2<f64>,
        feedforward: &Vector2<f64>,
        dphi: &Vector2<f64>,
    ) -> Result<Vector2<f64>, ControlError> {
        let err = reference - dphi;
        if let Some((tp, ep)) = self.last {
            self.integral += ep * (t - tp);
        }
        self.last = Some((t, err));
        let acc = feedforward + err * self.kp + self.integral * self.ki;
        let d: Matrix2<f64> = model.d_matrix();
        let tau = d * acc + model.v_bar(dphi) * dphi;
        if tau.iter().all(|x| x.is_finite()) {
            Ok(tau)
        } else {
            Err(ControlError::NonFinite)
        }
    }
}

/// The wheel-rate reference of a tracker that re-plans every `period` (DWA, MPPI): from
/// its value `from` at the re-plan at `t0` it ramps linearly to the new target `to` over
/// one period, then holds `to`; the ramp's slope is the feedforward `φ̈_ref`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateRamp {
    t0: f64,
    from: Vector2<f64>,
    to: Vector2<f64>,
}

impl RateRamp {
    /// At rest from `t0`: reference and feedforward zero.
    pub fn rest(t0: f64) -> Self {
        RateRamp {
            t0,
            from: Vector2::zeros(),
            to: Vector2::zeros(),
        }
    }

    /// The reference `φ̇_ref(t)` and its rate `φ̈_ref(t)` (rad/s, rad/s²) for the
    /// re-plan period `period` (s).
    pub fn at(&self, t: f64, period: f64) -> (Vector2<f64>, Vector2<f64>) {
        let x = (t - self.t0) / period;
        if x < 1.0 {
            (
                self.from + (self.to - self.from) * x.max(0.0),
                (self.to - self.from) / period,
            )
        } else {
            (self.to, Vector2::zeros())
        }
    }

    /// A re-plan at `t` with the new target `to`: the ramp starts from the reference at `t`.
    pub fn retarget(&mut self, t: f64, to: Vector2<f64>, period: f64) {
        *self = RateRamp {
            t0: t,
            from: self.at(t, period).0,
            to,
        };
    }
}

/// Wheel rates `(φ̇_R, φ̇_L)` of the body rates `(v, ω)` (rad/s).
pub fn wheel_rates(model: &DiffDriveParams, v: f64, w: f64) -> Vector2<f64> {
    Vector2::new(
        v / model.r + w * model.l / model.r,
        v / model.r - w * model.l / model.r,
    )
}
