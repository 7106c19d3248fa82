//! Unknown forces `F̄(q, q̇)` acting on the plant in the reduced dynamics (28).
//!
//! The controller never sees these: they belong to the plant.

use crate::vehicle::State;
use libm::{floor, sin};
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
    /// A bounded, piecewise-constant random torque: on each interval
    /// `[k·period, (k+1)·period)` each wheel gets an independent value drawn uniformly
    /// from `[−amplitude, amplitude)` (N m). The value is a pure function of
    /// `(seed, ⌊t/period⌋, wheel)` (a SplitMix64 hash), so it is deterministic,
    /// allocation-free and independent of the integrator's evaluation order.
    PiecewiseConstant {
        /// Seed of the hash (any value).
        seed: u64,
        /// Length of each constant interval (s), positive.
        period: f64,
        /// Bound `|F̄_i| ≤ amplitude` per wheel (N m), non-negative.
        amplitude: f64,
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
            Disturbance::PiecewiseConstant {
                seed,
                period,
                amplitude,
            } => {
                let k = floor(t / period) as i64 as u64;
                let h = splitmix64(seed ^ splitmix64(k));
                Vector2::new(
                    amplitude * unit_symmetric(splitmix64(h)),
                    amplitude * unit_symmetric(splitmix64(h ^ 0x5851_F42D_4C95_7F2D)),
                )
            }
        }
    }
}

/// The SplitMix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix.
#[inline]
fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Maps 64 random bits to `[−1, 1)` (53 bits of resolution).
#[inline]
fn unit_symmetric(bits: u64) -> f64 {
    (bits >> 11) as f64 * (2.0 / (1u64 << 53) as f64) - 1.0
}

impl<D: DisturbanceModel + ?Sized> DisturbanceModel for &D {
    fn force(&self, t: f64, state: &State, qdot: &Vector5<f64>) -> Vector2<f64> {
        (**self).force(t, state, qdot)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn force(d: &Disturbance, t: f64) -> Vector2<f64> {
        d.force(t, &State::at_rest(0.0, 0.0, 0.0), &Vector5::zeros())
    }

    /// Constant within a period, bounded by the amplitude, different across periods
    /// and seeds, and the same for the same `(seed, ⌊t/period⌋)`.
    #[test]
    fn piecewise_constant_is_bounded_deterministic_and_held() {
        let d = Disturbance::PiecewiseConstant {
            seed: 7,
            period: 0.5,
            amplitude: 2.0,
        };
        let mut distinct = 0;
        let mut prev = force(&d, 0.0);
        for k in 0..400 {
            let t0 = k as f64 * 0.5;
            let a = force(&d, t0 + 0.01);
            assert_eq!(a, force(&d, t0 + 0.49), "held over the period");
            assert!(a.x.abs() <= 2.0 && a.y.abs() <= 2.0, "{a:?}");
            if a != prev {
                distinct += 1;
            }
            prev = a;
        }
        assert!(distinct > 390, "{distinct}");
        let other = Disturbance::PiecewiseConstant {
            seed: 8,
            period: 0.5,
            amplitude: 2.0,
        };
        assert_ne!(force(&d, 0.2), force(&other, 0.2));
        assert_ne!(force(&d, 0.2).x, force(&d, 0.2).y);
    }

    /// The values fill the range: the mean is near 0 and the extremes near ±amplitude.
    #[test]
    fn piecewise_constant_is_roughly_uniform() {
        let d = Disturbance::PiecewiseConstant {
            seed: 1,
            period: 1.0,
            amplitude: 1.0,
        };
        let n = 20_000;
        let (mut sum, mut lo, mut hi) = (0.0, 1.0f64, -1.0f64);
        for k in 0..n {
            let v = force(&d, k as f64 + 0.5).x;
            sum += v;
            lo = lo.min(v);
            hi = hi.max(v);
        }
        assert!((sum / n as f64).abs() < 0.02);
        assert!(lo < -0.99 && hi > 0.99);
    }
}
