//! The campaign's sampled effect tables, one function per section (issue 16):
//! `[plant.hysteresis]`, `[plant.friction]`, `[plant.actuator]` and `[sensors.encoder]`,
//! each draw checked against the model's own validity region.

use super::*;

/// The least and the greatest value a field can draw.
fn range(f: &Field) -> (f64, f64) {
    let s = f.dist.support(f.base);
    (
        s.iter().copied().fold(f64::INFINITY, f64::min),
        s.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    )
}

/// The keys of one sampled effect table: each sampled key as a [`Field`] (its base
/// value the model's), the range of every key (a single value when not sampled).
struct Keys<'a, 'c> {
    c: &'a Check<'c>,
    table: &'static str,
    fields: Vec<Field>,
}

impl Keys<'_, '_> {
    /// Key `key` with the model's value `base`: its range of draws, each in `domain`.
    fn key(
        &mut self,
        key: &str,
        d: &Option<DistFile>,
        base: f64,
        domain: Domain,
    ) -> Result<(f64, f64), CampaignError> {
        match d {
            Some(d) => {
                let name = format!("{}.{key}", self.table);
                let fld = self.c.field(&name, d, base, domain)?;
                let r = range(&fld);
                self.fields.push(fld);
                Ok(r)
            }
            None => Ok((base, base)),
        }
    }

    /// The sampled field of `key`, if sampled (for messages).
    fn sampled(&self, key: &str) -> Option<&Field> {
        let name = format!("{}.{key}", self.table);
        self.fields.iter().find(|f| f.name == name)
    }

    /// A condition broken: named after the first of `keys` that is sampled (or, when
    /// none is, after the first key with its fixed value `fixed`).
    fn fail(&self, keys: &[&str], fixed: f64, message: &str) -> CampaignError {
        match keys.iter().find_map(|k| self.sampled(k)) {
            Some(fld) => self.c.fail(&fld.name, shown(&fld.dist, fld.base), message),
            None => self
                .c
                .fail(&format!("{}.{}", self.table, keys[0]), fixed, message),
        }
    }
}

/// `[plant.hysteresis]` (issue 16): the sampled Bouc–Wen parameters, every draw in the
/// bounded-hysteresis region (Ikhouane & Rodellar 2007: `A > 0`, `β + γ > 0`,
/// `β − γ ≥ 0`, `n ≥ 1`; with `0 ≤ α < 1` and `k > 0` as in a scenario file).
pub(super) fn hysteresis(
    f: &CampaignFile,
    c: &Check,
    base_sc: &Scenario,
) -> Result<Option<SampledEffect<BoucWen>>, CampaignError> {
    let Some(h) = &f.plant.hysteresis else {
        return Ok(None);
    };
    let base = base_sc.effects.hysteresis.unwrap_or_default();
    let mut k = Keys {
        c,
        table: "plant.hysteresis",
        fields: Vec::new(),
    };
    k.key("k", &h.k, base.k, Domain::Positive)?;
    let (_, alpha_max) = k.key("alpha", &h.alpha, base.alpha, Domain::NonNegative)?;
    if alpha_max >= 1.0 {
        return Err(k.fail(
            &["alpha"],
            alpha_max,
            &format!("can give {alpha_max}; every sample must be in [0, 1)"),
        ));
    }
    k.key("a", &h.a, base.a, Domain::Positive)?;
    let (beta_min, _) = k.key("beta", &h.beta, base.beta, Domain::Finite)?;
    let (gamma_min, gamma_max) = k.key("gamma", &h.gamma, base.gamma, Domain::Finite)?;
    let (n_min, _) = k.key("n", &h.n, base.n, Domain::Finite)?;
    if beta_min + gamma_min <= 0.0 {
        return Err(k.fail(
            &["beta", "gamma"],
            beta_min,
            &format!(
                "can give β = {beta_min} with γ = {gamma_min}; every sample must have \
                 β + γ > 0 (bounded hysteresis, Ikhouane & Rodellar 2007)"
            ),
        ));
    }
    if gamma_max > beta_min {
        return Err(k.fail(
            &["gamma", "beta"],
            gamma_max,
            &format!(
                "can give γ = {gamma_max} with β = {beta_min}; every sample must have \
                 γ ≤ β (bounded hysteresis, Ikhouane & Rodellar 2007)"
            ),
        ));
    }
    if n_min < 1.0 {
        return Err(k.fail(
            &["n"],
            n_min,
            &format!("can give {n_min}; every sample must be ≥ 1"),
        ));
    }
    Ok(Some(SampledEffect {
        base,
        fields: k.fields,
    }))
}

/// The least smallest eigenvalue `λ_min(D)` of the reduced inertia over every plant
/// the campaign can draw (kg m²). `λ_min(D) = min(M R²/2, I R²/(2L²)) + I_w` with
/// `M = m_c + 2 m_w`, `I = I_c + m_c d² + 2 m_w L² + 2 I_m`: it is monotone in each
/// parameter on its own (increasing in the masses, the inertias, `|d|` and `R`,
/// decreasing in `L`, since `I/L² = (I_c + m_c d² + 2 I_m)/L² + 2 m_w`), so its least
/// value over the box of draws is at a corner (with `d = 0` added when its range
/// straddles 0). Every corner is tried (at most 3 · 2⁷).
fn least_min_eigenvalue(base: DiffDriveParams, plant: &[Field]) -> f64 {
    let mut sets: Vec<(&str, Vec<f64>)> = Vec::new();
    for f in plant {
        let (lo, hi) = range(f);
        let mut v = vec![lo, hi];
        if f.name == "plant.d" && lo < 0.0 && hi > 0.0 {
            v.push(0.0);
        }
        sets.push((f.name.as_str(), v));
    }
    let mut least = f64::INFINITY;
    let mut idx = vec![0usize; sets.len()];
    loop {
        let mut p = base;
        for ((name, v), &i) in sets.iter().zip(&idx) {
            let x = v[i];
            match *name {
                "plant.m_c" => p.m_c = x,
                "plant.m_w" => p.m_w = x,
                "plant.i_c" => p.i_c = x,
                "plant.i_w" => p.i_w = x,
                "plant.i_m" => p.i_m = x,
                "plant.d" => p.d = x,
                "plant.l" => p.l = x,
                _ => p.r = x,
            }
        }
        least = least.min(min_eigenvalue(&p));
        // The next corner (odometer order).
        let mut j = 0;
        loop {
            if j == idx.len() {
                return least;
            }
            idx[j] += 1;
            if idx[j] < sets[j].1.len() {
                break;
            }
            idx[j] = 0;
            j += 1;
        }
    }
}

/// `[plant.friction]` (issue 16): the sampled dry-friction parameters, every draw
/// valid as in a scenario file, and the stiffest draw stable in RK4 on the softest
/// plant the campaign can draw.
pub(super) fn friction(
    f: &CampaignFile,
    c: &Check,
    base_sc: &Scenario,
    plant: &[Field],
) -> Result<Option<SampledEffect<DryFriction>>, CampaignError> {
    let Some(fr) = &f.plant.friction else {
        // The base scenario's own friction was checked on the base plant only: check
        // it again on the softest plant the campaign can draw.
        if let Some(b) = base_sc.effects.friction {
            let (dt, lmin) = (base_sc.sim.dt, least_min_eigenvalue(base_sc.plant, plant));
            if dt * b.stiffness() / lmin > RK4_STABLE {
                return Err(c.fail(
                    "plant.friction.width",
                    b.width,
                    &format!(
                        "the base scenario's [plant.friction] (breakaway {}, viscous {}) is \
                         not stable in RK4 at simulation.dt = {dt} on the softest sampled \
                         plant (dt·(τ_S/ω_ε + b)/λ_min(D) ≤ {RK4_STABLE}, least λ_min(D) = \
                         {lmin:.4} kg m²): widen the width or narrow the [plant] spreads",
                        b.breakaway, b.viscous
                    ),
                ));
            }
        }
        return Ok(None);
    };
    let base = base_sc.effects.friction.unwrap_or_default();
    let mut k = Keys {
        c,
        table: "plant.friction",
        fields: Vec::new(),
    };
    let (_, coulomb_max) = k.key("coulomb", &fr.coulomb, base.coulomb, Domain::NonNegative)?;
    let (breakaway_min, breakaway_max) =
        k.key("breakaway", &fr.breakaway, base.breakaway, Domain::Finite)?;
    if breakaway_min < coulomb_max {
        return Err(k.fail(
            &["breakaway", "coulomb"],
            breakaway_min,
            &format!(
                "can give breakaway = {breakaway_min} with coulomb = {coulomb_max}; every \
                 sample must have breakaway ≥ coulomb"
            ),
        ));
    }
    k.key(
        "stribeck_speed",
        &fr.stribeck_speed,
        base.stribeck_speed,
        Domain::Positive,
    )?;
    let (_, viscous_max) = k.key("viscous", &fr.viscous, base.viscous, Domain::NonNegative)?;
    let (width_min, _) = k.key("width", &fr.width, base.width, Domain::Positive)?;
    let dt = base_sc.sim.dt;
    let lmin = least_min_eigenvalue(base_sc.plant, plant);
    let stiffest = DryFriction {
        coulomb: coulomb_max,
        breakaway: breakaway_max,
        stribeck_speed: base.stribeck_speed,
        viscous: viscous_max,
        width: width_min,
    };
    if dt * stiffest.stiffness() / lmin > RK4_STABLE {
        let room = RK4_STABLE * lmin / dt - viscous_max;
        let need = if room > 0.0 {
            format!(
                "every sample must have width ≥ {:.3e} rad/s",
                breakaway_max / room
            )
        } else {
            "no width is stable (lower plant.friction.viscous)".to_string()
        };
        return Err(k.fail(
            &["width", "breakaway", "viscous"],
            width_min,
            &format!(
                "can give breakaway = {breakaway_max}, width = {width_min}, viscous = \
                 {viscous_max}: {need} for a stable RK4 step at simulation.dt = {dt} \
                 (dt·(τ_S/ω_ε + b)/λ_min(D) ≤ {RK4_STABLE}, least λ_min(D) over the sampled \
                 plant = {lmin:.4} kg m²)"
            ),
        ));
    }
    Ok(Some(SampledEffect {
        base,
        fields: k.fields,
    }))
}

/// `[plant.actuator]` and `[sensors.encoder]` (issue 16): the sampled actuator lag
/// `T_a` and encoder resolution.
pub(super) fn effects(
    f: &CampaignFile,
    c: &Check,
    base_sc: &Scenario,
) -> Result<(Option<Field>, Option<Field>), CampaignError> {
    let lag = match f
        .plant
        .actuator
        .as_ref()
        .and_then(|a| a.time_constant.as_ref())
    {
        Some(d) => {
            let base = base_sc.effects.actuator.map_or(0.0, |a| a.time_constant);
            Some(c.field("plant.actuator.time_constant", d, base, Domain::NonNegative)?)
        }
        None => None,
    };
    let counts = match f.sensors.encoder.as_ref().and_then(|e| e.counts.as_ref()) {
        Some(d) => {
            let name = "sensors.encoder.counts";
            let fld = match base_sc.encoder {
                Some(e) => c.field(name, d, e.counts as f64, Domain::Finite)?,
                None => c.absolute(name, d, Domain::Finite)?,
            };
            let max = MAX_COUNTS as f64;
            for v in fld.dist.support(fld.base) {
                if !(1.0..=max).contains(&v) {
                    return Err(c.fail(
                        name,
                        shown(&fld.dist, fld.base),
                        &format!("can give {v}; every sample must be in 1..={MAX_COUNTS}"),
                    ));
                }
            }
            Some(fld)
        }
        None => None,
    };
    Ok((lag, counts))
}
