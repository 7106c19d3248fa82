//! Wheel-rate estimators for quantised encoders (issue 24): what turns encoder counts
//! into the wheel rates `φ̂̇` a controller reads. no_std, allocation-free, one update per
//! control period.
//!
//! Three estimators, chosen by [`EstimatorKind`]:
//!
//! * **Backward difference** `φ̂̇_k = (φ̂_k − φ̂_{k−1})/h` (`h = t_k − t_{k−1}`): what a
//!   product does without thinking. Its resolution is `Δ/h` (`Δ = 2π/N`): at 4096
//!   counts and 1 ms, 1.53 rad/s, and the reading jumps by that much from one period
//!   to the next.
//! * **Model-based observer** ([`EstimatorKind::Observer`]): an extended-state observer
//!   (Han 2009; the bandwidth parameterisation of Gao 2003) on the controller's
//!   *nominal* wheel dynamics (28), `φ̈ = D⁻¹(τ − V̄(φ̇)φ̇) + a`, with the commanded torque
//!   `τ` held over the period and the unknown acceleration `a` (the force `F̄`, the model
//!   mismatch) as a third, constant-in-the-model state. Per wheel, with the nominal
//!   acceleration `b_k = D⁻¹(τ_k − V̄(ω̂_k)ω̂_k)`:
//!
//!   ```text
//!   predict   φ⁻ = φ̂ + h ω̂ + h²(b + â)/2,   ω⁻ = ω̂ + h (b + â),   a⁻ = â
//!   correct   ε = φ̃ − φ⁻ (φ̃ the measured angle),
//!             φ̂ = φ⁻ + l₁ε,   ω̂ = ω⁻ + (l₂/h)ε,   â = a⁻ + (l₃/h²)ε
//!   gains     l₁ = 1 − p³,  l₂ = (3/2)(1 − p)²(1 + p),  l₃ = (1 − p)³,  p = e^{−ω₀h}
//!   ```
//!
//!   The gains place the three poles of the sampled error dynamics `e⁺ = (I − LC)Ae` at
//!   `z = p`, the image of a continuous triple pole at `−ω₀` (checked in the tests):
//!   the error decays for every `ω₀ > 0`, and a constant unknown acceleration leaves no
//!   bias on `ω̂`. Only the nominal model and the measurements enter: never the plant.
//! * **Levant's robust exact differentiator** ([`EstimatorKind::Levant`]), first order,
//!   `ż₀ = −λ₁L^{1/2}|σ|^{1/2} sign σ + z₁`, `ż₁ = −λ₀L sign σ`, `σ = z₀ − φ̃`
//!   (Levant 1998, Automatica 34(3); gains λ₀ = 1.1, λ₁ = 1.5 of Levant 2003, IJC
//!   76), discretised *implicitly* (backward Euler with the set-valued sign, as in
//!   Acary & Brogliato 2010 and Mojallizadeh, Brogliato, Acary 2021): with
//!   `w = z₀ + h z₁ − φ̃⁺`, the new `σ` solves `σ + hλ₁√L|σ|^{1/2} sign σ + h²λ₀L Sign σ ∋ w`,
//!   in closed form `σ = 0` if `|w| ≤ h²λ₀L`, else `σ = sign(w) r²` with
//!   `r² + hλ₁√L r = |w| − h²λ₀L`. Then `z₁⁺ = z₁ − hλ₀L ς` (`ς` the selected sign)
//!   and `z₀⁺ = φ̃⁺ + σ`. The explicit discretisation chatters at `hλ₀L` per step; the
//!   implicit one comes to rest exactly on `σ = 0` and has no step-size limit. `L`
//!   bounds `|φ̈|` (rad/s²), the wheels' whole acceleration: the differentiator knows
//!   no model.
//!
//! *Quantised angles.* The encoders report `φ̃ = ⌊φ/Δ⌋Δ`: the true angle lies in
//! `[φ̃, φ̃ + Δ)`. Told `Δ` ([`WheelRateEstimator::with_quantum`]), the observer's
//! innovation is the signed distance of its prediction to that interval,
//! `ε = φ̃ − φ⁻` below it, `φ̃ + Δ − φ⁻` above it, and 0 inside it: a prediction that
//! agrees with the counts is not corrected. A linear innovation `φ̃ − φ⁻` instead
//! pulls the estimate towards the interval's lower end at every update and jumps it by
//! `l₁Δ` (rates by `l₂Δ/h`) each time a count flips; a wheel resting on a count
//! boundary then flips the count back and forth and the estimate (and every torque
//! fed from it) with it. The dead zone is the set-membership reading of a quantised
//! measurement (Delchamps 1990, IEEE TAC 35(8); for encoders Merry, van de Molengraft
//! & Steinbuch 2010, Mechatronics 20(1)); outside the interval the observer is the
//! linear one above, so its error converges to a band of width `Δ` around the
//! interval instead of to 0 (measured: `docs/effects.md`).
//!
//! The estimators read the angles only; the chain dead-reckons the pose from the
//! estimated angles [`WheelRateEstimator::angles`] (`asgism_sim::sensing`).

use crate::vehicle::{solve2, DiffDriveParams};
use libm::{exp, sqrt};
use nalgebra::Vector2;

/// Levant's gain `λ₀` (of `sign σ` in `ż₁`), Levant 2003.
pub const LEVANT_LAMBDA0: f64 = 1.1;
/// Levant's gain `λ₁` (of `|σ|^{1/2}` in `ż₀`), Levant 2003.
pub const LEVANT_LAMBDA1: f64 = 1.5;

/// The recommended observer bandwidth `ω₀` (rad/s): the lowest of 10, 15, 20, 30 rad/s
/// at which every controller that reaches the paper scene's goal with exact
/// measurements reaches it through 500–4,096-count encoders within 1 % of its exact
/// time (at 10 rad/s plan-track takes 33.3 s instead of 27.9 s; `docs/effects.md`).
pub const RECOMMENDED_BANDWIDTH: f64 = 15.0;

/// Which estimator, with its one setting.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EstimatorKind {
    /// `(φ̃_k − φ̃_{k−1})/h`.
    BackwardDifference,
    /// The model-based extended-state observer.
    Observer {
        /// Observer bandwidth `ω₀` (rad/s), `0 < ω₀ T_c ≤ 1`.
        bandwidth: f64,
    },
    /// Levant's differentiator, implicit discretisation.
    Levant {
        /// Lipschitz constant `L` of the rate: a bound on `|φ̈|` (rad/s²), `> 0`.
        lipschitz: f64,
    },
}

impl EstimatorKind {
    /// The recommended estimator (used when encoders are on and none is named): the
    /// model-based observer at [`RECOMMENDED_BANDWIDTH`]. Fed the commanded torque, it
    /// follows the modelled part of the wheel acceleration without lag, so its
    /// bandwidth only has to follow the unknown part; lower bandwidths pass less
    /// quantisation (`docs/effects.md` gives the measurements and the choice).
    pub const RECOMMENDED: EstimatorKind = EstimatorKind::Observer {
        bandwidth: RECOMMENDED_BANDWIDTH,
    };

    /// Checks the setting for control period `period` (s); on failure the field's
    /// name (`bandwidth` or `lipschitz`), its value and the valid range.
    pub fn validate(&self, period: f64) -> Result<(), (&'static str, f64, &'static str)> {
        match *self {
            EstimatorKind::BackwardDifference => Ok(()),
            EstimatorKind::Observer { bandwidth } => {
                if !(bandwidth > 0.0 && bandwidth.is_finite()) {
                    Err(("bandwidth", bandwidth, "must be positive and finite"))
                } else if !(bandwidth * period <= 1.0) {
                    Err((
                        "bandwidth",
                        bandwidth,
                        "must satisfy bandwidth * control_period <= 1 (a faster observer \
                         passes the quantisation through)",
                    ))
                } else {
                    Ok(())
                }
            }
            EstimatorKind::Levant { lipschitz } => {
                if !(lipschitz > 0.0 && lipschitz.is_finite()) {
                    Err(("lipschitz", lipschitz, "must be positive and finite"))
                } else {
                    Ok(())
                }
            }
        }
    }
}

/// Gains `(l₁, l₂, l₃)` of the observer for `p = e^{−ω₀h}` (see the module
/// documentation).
#[inline]
pub fn observer_gains(bandwidth: f64, h: f64) -> (f64, f64, f64) {
    let p = exp(-bandwidth * h);
    let q = 1.0 - p;
    (1.0 - p * p * p, 1.5 * q * q * (1.0 + p), q * q * q)
}

/// A wheel-rate estimator (see the module documentation).
#[derive(Clone, Copy, Debug)]
pub struct WheelRateEstimator {
    kind: EstimatorKind,
    model: DiffDriveParams,
    /// Estimated angles `φ̂` (observer) or `z₀` (Levant), or the last measured angle.
    phi: Vector2<f64>,
    /// Estimated rates `ω̂` / `z₁`.
    rate: Vector2<f64>,
    /// The observer's unknown acceleration `â` (rad/s²).
    accel: Vector2<f64>,
    /// Time of the last update.
    last_t: Option<f64>,
    /// Encoder quantum `Δ` (rad) the observer's innovation knows (0: the angles are
    /// taken as exact).
    quantum: f64,
}

impl WheelRateEstimator {
    /// An estimator of `kind` on the nominal model `model` (used by the observer only).
    pub fn new(kind: EstimatorKind, model: DiffDriveParams) -> Self {
        WheelRateEstimator {
            kind,
            model,
            phi: Vector2::zeros(),
            rate: Vector2::zeros(),
            accel: Vector2::zeros(),
            last_t: None,
            quantum: 0.0,
        }
    }

    /// The estimator for angles quantised by `⌊φ/Δ⌋Δ` (`quantum` = `Δ`, rad): the
    /// observer's innovation is then the distance of its prediction to the interval
    /// `[φ̃, φ̃ + Δ)` the true angle lies in (see the module documentation).
    pub fn with_quantum(mut self, quantum: f64) -> Self {
        self.quantum = quantum.max(0.0);
        self
    }

    /// The estimated wheel angles `φ̂` (rad): the observer's (smooth, within a count of
    /// the true angle), Levant's `z₀`, or the last measured angle.
    pub fn angles(&self) -> Vector2<f64> {
        self.phi
    }

    /// The estimator's kind.
    pub fn kind(&self) -> EstimatorKind {
        self.kind
    }

    /// Starts at time `t` from the measured angles `phi` and rates `rate` (at rest: 0).
    pub fn reset(&mut self, t: f64, phi: &Vector2<f64>, rate: &Vector2<f64>) {
        self.phi = *phi;
        self.rate = *rate;
        self.accel = Vector2::zeros();
        self.last_t = Some(t);
    }

    /// The observer's estimate `â` of the unknown wheel acceleration (rad/s²; zero for
    /// the other estimators).
    pub fn unknown_accel(&self) -> Vector2<f64> {
        self.accel
    }

    /// The estimate at time `t` from the measured angles `phi`, the torque `tau`
    /// commanded over the period that ends at `t` (N m). A call at the time of the last
    /// update returns the last estimate unchanged; the first call resets at rest.
    pub fn update(&mut self, t: f64, phi: &Vector2<f64>, tau: &Vector2<f64>) -> Vector2<f64> {
        let Some(t0) = self.last_t else {
            self.reset(t, phi, &Vector2::zeros());
            return self.rate;
        };
        let h = t - t0;
        if !(h > 0.0) {
            return self.rate;
        }
        self.last_t = Some(t);
        match self.kind {
            EstimatorKind::BackwardDifference => {
                self.rate = (phi - self.phi) / h;
                self.phi = *phi;
            }
            EstimatorKind::Observer { bandwidth } => {
                let m = &self.model;
                let b = solve2(&m.d_matrix(), &(tau - m.v_bar(&self.rate) * self.rate));
                let acc = b + self.accel;
                let phi_p = self.phi + self.rate * h + acc * (0.5 * h * h);
                let rate_p = self.rate + acc * h;
                // The innovation: the distance of the prediction to the interval
                // [φ̃, φ̃ + Δ) the true angle lies in (Δ = 0: to φ̃ itself).
                let d = self.quantum;
                let eps = (phi - phi_p).map(|lo| {
                    if lo > 0.0 {
                        lo
                    } else if lo + d < 0.0 {
                        lo + d
                    } else {
                        0.0
                    }
                });
                let (l1, l2, l3) = observer_gains(bandwidth, h);
                self.phi = phi_p + eps * l1;
                self.rate = rate_p + eps * (l2 / h);
                self.accel += eps * (l3 / (h * h));
            }
            EstimatorKind::Levant { lipschitz } => {
                let big = h * h * LEVANT_LAMBDA0 * lipschitz;
                let b = h * LEVANT_LAMBDA1 * sqrt(lipschitz);
                for i in 0..2 {
                    let w = self.phi[i] + h * self.rate[i] - phi[i];
                    let (sigma, sign) = if w.abs() <= big {
                        (0.0, w / big)
                    } else {
                        let c = w.abs() - big;
                        let r = 0.5 * (sqrt(b * b + 4.0 * c) - b);
                        (w.signum() * r * r, w.signum())
                    };
                    self.rate[i] -= h * LEVANT_LAMBDA0 * lipschitz * sign;
                    self.phi[i] = phi[i] + sigma;
                }
            }
        }
        self.rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The observer's error dynamics `e⁺ = (I − LC)Ae` (scaled by `h`) has the
    /// characteristic polynomial `(z − p)³`.
    #[test]
    fn observer_gains_place_a_triple_pole() {
        for (w, h) in [(100.0, 1e-3), (50.0, 5e-3), (1000.0, 1e-3)] {
            let (l1, l2, l3) = observer_gains(w, h);
            let p = exp(-w * h);
            // z³ + c2 z² + c1 z + c0 of the scaled error matrix (derived symbolically).
            let c2 = l1 + l2 + l3 / 2.0 - 3.0;
            let c1 = -2.0 * l1 - l2 + l3 / 2.0 + 3.0;
            let c0 = l1 - 1.0;
            assert!((c2 + 3.0 * p).abs() < 1e-12, "{c2}");
            assert!((c1 - 3.0 * p * p).abs() < 1e-12, "{c1}");
            assert!((c0 + p * p * p).abs() < 1e-12, "{c0}");
        }
    }

    /// A wheel turning at a constant acceleration the model does not know: the
    /// observer's rate converges without bias, the backward difference is off by the
    /// quantisation, Levant's differentiator converges within its accuracy.
    #[test]
    fn interval_innovation_does_not_follow_a_count_flipping_at_rest() {
        // A wheel at rest on a count boundary (the true angle dithers by 10⁻⁶ rad
        // around 11Δ): the count flips between 10 and 11 every period. The linear
        // innovation jumps the rate estimate at every flip; the interval innovation
        // settles on the boundary, where both readings agree, and stays there.
        let model = DiffDriveParams::default();
        let delta = core::f64::consts::TAU / 500.0;
        let h = 1e-3;
        let quant = |x: f64| libm::floor(x / delta) * delta;
        let worst = |quantum: f64| {
            let kind = EstimatorKind::Observer { bandwidth: 15.0 };
            let mut est = WheelRateEstimator::new(kind, model).with_quantum(quantum);
            let phi0 = Vector2::repeat(quant(11.0 * delta - 1e-6));
            est.reset(0.0, &phi0, &Vector2::zeros());
            let mut worst: f64 = 0.0;
            for k in 1..=4000 {
                let t = k as f64 * h;
                let phi = 11.0 * delta + if k % 2 == 0 { 1e-6 } else { -1e-6 };
                let r = est.update(t, &Vector2::repeat(quant(phi)), &Vector2::zeros());
                if t > 2.0 {
                    worst = worst.max(r.amax());
                }
                // The estimate stays within a count of the true angle.
                assert!((est.angles().x - phi).abs() <= delta, "{quantum}: {t}");
            }
            worst
        };
        let interval = worst(delta);
        let linear = worst(0.0);
        assert!(
            interval < 1e-2 * linear && linear > 1e-3,
            "interval {interval}, linear {linear} rad/s"
        );
    }

    #[test]
    fn estimators_track_an_accelerating_wheel() {
        let model = DiffDriveParams::default();
        let delta = core::f64::consts::TAU / 4096.0;
        let h = 1e-3;
        let quant = |x: f64| libm::floor(x / delta) * delta;
        let kinds = [
            (EstimatorKind::BackwardDifference, 1.6),
            (EstimatorKind::Observer { bandwidth: 100.0 }, 0.2),
            (EstimatorKind::Levant { lipschitz: 50.0 }, 0.5),
        ];
        for (kind, tol) in kinds {
            let mut est = WheelRateEstimator::new(kind, model);
            est.reset(0.0, &Vector2::zeros(), &Vector2::zeros());
            let mut worst: f64 = 0.0;
            for k in 1..=3000 {
                let t = k as f64 * h;
                // 2 rad/s² on the right wheel, a sinusoid on the left.
                let phi = Vector2::new(t * t, 5.0 * t - libm::cos(3.0 * t) + 1.0);
                let rate = Vector2::new(2.0 * t, 5.0 + 3.0 * libm::sin(3.0 * t));
                let r = est.update(t, &phi.map(quant), &Vector2::zeros());
                if t > 1.0 {
                    worst = worst.max((r - rate).amax());
                }
            }
            assert!(worst < tol, "{kind:?}: {worst}");
        }
    }

    #[test]
    fn settings_are_checked() {
        assert!(EstimatorKind::RECOMMENDED.validate(1e-3).is_ok());
        let bad = EstimatorKind::Observer { bandwidth: 2000.0 };
        assert_eq!(bad.validate(1e-3).unwrap_err().0, "bandwidth");
        let bad = EstimatorKind::Observer { bandwidth: -1.0 };
        assert_eq!(bad.validate(1e-3).unwrap_err().0, "bandwidth");
        let bad = EstimatorKind::Levant { lipschitz: 0.0 };
        assert_eq!(bad.validate(1e-3).unwrap_err().0, "lipschitz");
    }
}
