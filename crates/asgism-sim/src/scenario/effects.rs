//! Validation of the unmodelled-effect tables `[plant.hysteresis]`, `[plant.friction]`,
//! `[plant.actuator]` and of the sensor table `[sensors.encoder]` (issue 16).
//!
//! Each check names the field, its value and the valid range in one line. Besides the
//! physical ranges, two checks keep the fixed-step RK4 stable (its real-axis stability
//! limit is `h λ ≈ 2.785`; 2.5 is used): the friction's slope at rest,
//! `dt (τ_S/ω_ε + b)/λ_min(D) ≤ 2.5`, and the actuator's `dt/T_a ≤ 2.5`.

use super::file::{EstimatorFile, ScenarioFile, SensorsFile};
use crate::encoder::{EncoderSpec, PoseSource};
use crate::input::{Check, InputError};
use asgism_core::EstimatorKind;
use asgism_core::{Actuator, BoucWen, DiffDriveParams, DryFriction, Effects};

/// The RK4 stability margin `h λ ≤ 2.5` used by the checks.
pub const RK4_STABLE: f64 = 2.5;

/// The most counts per revolution accepted.
pub const MAX_COUNTS: i64 = 1_000_000_000;

/// The plant's effects of a parsed file, for integration step `dt` of the true
/// plant `plant`.
pub fn effects(
    c: &Check,
    f: &ScenarioFile,
    plant: &DiffDriveParams,
    dt: f64,
) -> Result<Effects, InputError> {
    let mut e = Effects::NONE;
    if let Some(h) = &f.plant.hysteresis {
        let p = "plant.hysteresis";
        let k = c.positive(&format!("{p}.k"), h.k)?;
        let alpha = c.margin(&format!("{p}.alpha"), h.alpha)?;
        let a = c.positive(&format!("{p}.a"), h.a)?;
        let beta = c.finite(&format!("{p}.beta"), h.beta)?;
        let gamma = c.finite(&format!("{p}.gamma"), h.gamma)?;
        if beta + gamma <= 0.0 {
            return Err(c.fail(
                &format!("{p}.beta"),
                beta,
                &format!(
                    "must satisfy β + γ > 0 with γ = {gamma} (bounded hysteresis, \
                     Ikhouane & Rodellar 2007)"
                ),
            ));
        }
        if gamma > beta {
            return Err(c.fail(
                &format!("{p}.gamma"),
                gamma,
                &format!(
                    "must satisfy γ ≤ β = {beta} (bounded hysteresis, Ikhouane & Rodellar \
                     2007)"
                ),
            ));
        }
        let n = h.n;
        if !(n.is_finite() && n >= 1.0) {
            return Err(c.fail(&format!("{p}.n"), n, "must be a finite number ≥ 1"));
        }
        e.hysteresis = Some(BoucWen {
            k,
            alpha,
            a,
            beta,
            gamma,
            n,
        });
    }
    if let Some(fr) = &f.plant.friction {
        let p = "plant.friction";
        let coulomb = c.non_negative(&format!("{p}.coulomb"), fr.coulomb)?;
        // Finite first, so the comparisons below see numbers.
        let breakaway = c.finite(&format!("{p}.breakaway"), fr.breakaway)?;
        if breakaway < coulomb {
            return Err(c.fail(
                &format!("{p}.breakaway"),
                breakaway,
                &format!("must be a finite number ≥ {p}.coulomb = {coulomb}"),
            ));
        }
        let stribeck_speed = c.positive(&format!("{p}.stribeck_speed"), fr.stribeck_speed)?;
        let viscous = c.non_negative(&format!("{p}.viscous"), fr.viscous)?;
        let width = c.positive(&format!("{p}.width"), fr.width)?;
        let model = DryFriction {
            coulomb,
            breakaway,
            stribeck_speed,
            viscous,
            width,
        };
        let lmin = min_eigenvalue(plant);
        if dt * model.stiffness() / lmin > RK4_STABLE {
            // The smallest width with dt (τ_S/ω_ε + b) ≤ 2.5 λ_min(D).
            let room = RK4_STABLE * lmin / dt - viscous;
            let need = if room > 0.0 {
                format!("must be ≥ {:.3e}", breakaway / room)
            } else {
                "cannot be made stable (lower plant.friction.viscous)".to_string()
            };
            return Err(c.fail(
                &format!("{p}.width"),
                width,
                &format!(
                    "{need} rad/s for a stable RK4 step at simulation.dt = {dt} \
                     (dt·(τ_S/ω_ε + b)/λ_min(D) ≤ {RK4_STABLE}, λ_min(D) = {lmin:.4} kg m²)"
                ),
            ));
        }
        e.friction = Some(model);
    }
    if let Some(a) = &f.plant.actuator {
        let p = "plant.actuator";
        let tc = c.non_negative(&format!("{p}.time_constant"), a.time_constant)?;
        let rate = c.non_negative(&format!("{p}.rate_limit"), a.rate_limit)?;
        if tc > 0.0 && dt / tc > RK4_STABLE {
            return Err(c.fail(
                &format!("{p}.time_constant"),
                tc,
                &format!(
                    "must be 0 (none) or ≥ {} s for a stable RK4 step at simulation.dt = {dt} \
                     (dt/T_a ≤ {RK4_STABLE})",
                    dt / RK4_STABLE
                ),
            ));
        }
        if tc == 0.0 && rate > 0.0 {
            return Err(c.fail(
                &format!("{p}.rate_limit"),
                rate,
                &format!("needs {p}.time_constant > 0 (a rate limit acts on the lag); use 0"),
            ));
        }
        if tc > 0.0 {
            e.actuator = Some(Actuator {
                time_constant: tc,
                rate_limit: (rate > 0.0).then_some(rate),
            });
        }
    }
    Ok(e)
}

/// The encoder of a parsed `[sensors]` table, if any.
pub fn encoder(c: &Check, s: &SensorsFile) -> Result<Option<EncoderSpec>, InputError> {
    let Some(e) = &s.encoder else {
        return Ok(None);
    };
    if !(1..=MAX_COUNTS).contains(&e.counts) {
        return Err(c.fail(
            "sensors.encoder.counts",
            e.counts,
            &format!("must be a whole number from 1 to {MAX_COUNTS}"),
        ));
    }
    let pose = match c.one_of(
        "sensors.encoder.pose",
        &e.pose,
        &["dead-reckoning", "exact"],
    )? {
        "exact" => PoseSource::Exact,
        _ => PoseSource::DeadReckoning,
    };
    Ok(Some(EncoderSpec {
        counts: e.counts as u32,
        pose,
    }))
}

/// The wheel-rate estimator of a parsed `[sensors]` table for control period `period`
/// (s): the named one, the recommended one ([`EstimatorKind::RECOMMENDED`]) when
/// encoders are on and none is named, `None` without encoders. An estimator without
/// `[sensors.encoder]` is refused: the estimators read encoder counts.
pub fn estimator(
    c: &Check,
    s: &SensorsFile,
    period: f64,
) -> Result<(Option<EstimatorKind>, ChainOptions), InputError> {
    // The chain's options come from the table, or from its defaults when it is absent
    // (`EstimatorFile::default`, the one place they are defined).
    let absent = EstimatorFile::default();
    let e = s.estimator.as_ref().unwrap_or(&absent);
    let innovation = c.one_of(
        "sensors.estimator.innovation",
        &e.innovation,
        &["interval", "linear"],
    )?;
    let odometry = c.one_of(
        "sensors.estimator.odometry",
        &e.odometry,
        &["estimate", "counts"],
    )?;
    let options = ChainOptions {
        interval_innovation: innovation == "interval",
        odometry_on_estimate: odometry == "estimate",
    };
    if s.estimator.is_none() {
        let kind = s.encoder.as_ref().map(|_| EstimatorKind::RECOMMENDED);
        return Ok((kind, options));
    }
    let kind = c.one_of(
        "sensors.estimator.kind",
        &e.kind,
        &["observer", "levant", "backward-difference"],
    )?;
    if s.encoder.is_none() {
        return Err(c.fail(
            "sensors.estimator.kind",
            format!("\"{kind}\""),
            "needs [sensors.encoder] (the estimators read encoder counts; without encoders \
             the controller measures the exact state)",
        ));
    }
    let k = match kind {
        "observer" => EstimatorKind::Observer {
            bandwidth: e.bandwidth,
        },
        "levant" => EstimatorKind::Levant {
            lipschitz: e.lipschitz,
        },
        _ => EstimatorKind::BackwardDifference,
    };
    k.validate(period)
        .map_err(|(field, v, msg)| c.fail(&format!("sensors.estimator.{field}"), v, msg))?;
    Ok((Some(k), options))
}

/// The two choices of the measurement chain around the estimator
/// (`[sensors.estimator]`'s `innovation` and `odometry`; `docs/effects.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChainOptions {
    /// The observer reads a count as the interval `[φ̃, φ̃ + Δ)` (`innovation =
    /// "interval"`, the default), or as the angle `φ̃` (`"linear"`).
    pub interval_innovation: bool,
    /// The pose is dead-reckoned on the estimator's angles (`odometry = "estimate"`,
    /// the default), or on the raw counts (`"counts"`).
    pub odometry_on_estimate: bool,
}

/// The noise of a parsed `[sensors]` table: `σ` of position, heading, wheel angle and
/// wheel rate (m, rad, rad, rad/s) and the seed; `None` when absent or all zero.
pub fn noise(c: &Check, s: &SensorsFile) -> Result<Option<([f64; 4], u64)>, InputError> {
    let Some(n) = &s.noise else {
        return Ok(None);
    };
    let sigma = [
        c.non_negative("sensors.noise.position", n.position)?,
        c.non_negative("sensors.noise.heading", n.heading)?,
        c.non_negative("sensors.noise.wheel_angle", n.wheel_angle)?,
        c.non_negative("sensors.noise.wheel_rate", n.wheel_rate)?,
    ];
    Ok(sigma.iter().any(|v| *v > 0.0).then_some((sigma, n.seed)))
}

/// The smallest eigenvalue of the reduced inertia `D` (kg m²): `D` is
/// `[[p, m], [m, p]]`, so `λ_min = p − |m|`.
pub fn min_eigenvalue(params: &DiffDriveParams) -> f64 {
    let d = params.d_matrix();
    d[(0, 0)] - d[(0, 1)].abs()
}
