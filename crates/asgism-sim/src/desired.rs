//! The ideal desired dynamics (37), integrated on their own:
//!
//! ```text
//! ζ̇ = −a(δ),  ζ_{t0} = 0,      (t + θ) δ̇ + δ + η = ζ,
//! ```
//!
//! with `η = −θ δ̇_0 − δ_0` (45) and `δ̇_0` given. This is the regime the controller is
//! meant to enforce (`s ≡ 0`); it knows nothing of the vehicle.

use asgism_core::Subgradient;
use nalgebra::SVector;

/// One sample of the desired dynamics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesiredSample<const N: usize> {
    /// Time (s).
    pub t: f64,
    /// `δ_t`.
    pub delta: SVector<f64, N>,
    /// `F(δ_t)`.
    pub cost: f64,
}

/// Integrates (37) with RK4 of step `dt` over `[0, duration]` from `δ_0`, `δ̇_0`, and
/// returns every `every`-th sample (and the last).
pub fn integrate<C: Subgradient<N>, const N: usize>(
    cost: &C,
    theta: f64,
    delta0: SVector<f64, N>,
    ddelta0: SVector<f64, N>,
    duration: f64,
    dt: f64,
    every: usize,
) -> Vec<DesiredSample<N>> {
    let eta = -theta * ddelta0 - delta0;
    let n = (duration / dt).round() as usize;
    let every = every.max(1);
    // State (δ, ζ) packed in two vectors.
    let mut delta = delta0;
    let mut zeta = SVector::<f64, N>::zeros();
    let mut out = Vec::with_capacity(n / every + 2);
    for i in 0..=n {
        let t = i as f64 * dt;
        if i % every == 0 || i == n {
            out.push(DesiredSample {
                t,
                delta,
                cost: cost.value(&delta),
            });
        }
        if i == n {
            break;
        }
        // RK4 on the coupled system; the subgradient is evaluated at each stage.
        let f = |t: f64, d: &SVector<f64, N>, z: &SVector<f64, N>| {
            ((z - d - eta) / (t + theta), -cost.subgradient(d))
        };
        let (k1d, k1z) = f(t, &delta, &zeta);
        let (k2d, k2z) = f(
            t + 0.5 * dt,
            &(delta + 0.5 * dt * k1d),
            &(zeta + 0.5 * dt * k1z),
        );
        let (k3d, k3z) = f(
            t + 0.5 * dt,
            &(delta + 0.5 * dt * k2d),
            &(zeta + 0.5 * dt * k2z),
        );
        let (k4d, k4z) = f(t + dt, &(delta + dt * k3d), &(zeta + dt * k3z));
        delta += (dt / 6.0) * (k1d + 2.0 * k2d + 2.0 * k3d + k4d);
        zeta += (dt / 6.0) * (k1z + 2.0 * k2z + 2.0 * k3z + k4z);
    }
    out
}
