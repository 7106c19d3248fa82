//! The distributions of a campaign file, validated: [`Dist`] (one scalar), the sampled
//! [`Field`]s, the random [`ObstacleField`], and the campaign's checks of a
//! distribution against the domain its field must stay in.

use super::campaign::CampaignError;
use super::file::DistFile;
use super::rng::Rng;
use crate::input;
use std::fmt::Display;

/// A validated distribution of one scalar.
#[derive(Clone, Debug, PartialEq)]
pub enum Dist {
    /// `base · (1 + U(−r, r))`.
    Rel(f64),
    /// `base + U(−a, a)`.
    Abs(f64),
    /// `U(lo, hi)`.
    Uniform(f64, f64),
    /// One of the values, equally likely.
    Choice(Vec<f64>),
    /// A fixed value.
    Value(f64),
}

impl Dist {
    /// One draw around `base` (used by `rel` and `abs` only).
    pub fn sample(&self, base: f64, rng: &mut Rng) -> f64 {
        match self {
            Dist::Rel(r) => base * (1.0 + rng.uniform(-r, *r)),
            Dist::Abs(a) => base + rng.uniform(-a, *a),
            Dist::Uniform(lo, hi) => rng.uniform(*lo, *hi),
            Dist::Choice(v) => v[rng.below(v.len())],
            Dist::Value(v) => *v,
        }
    }

    /// The values a draw can take: `[lo, hi]`, or the listed values for a choice.
    pub fn support(&self, base: f64) -> Vec<f64> {
        match self {
            Dist::Rel(r) => vec![base * (1.0 - r), base * (1.0 + r)],
            Dist::Abs(a) => vec![base - a, base + a],
            Dist::Uniform(lo, hi) => vec![*lo, *hi],
            Dist::Choice(v) => v.clone(),
            Dist::Value(v) => vec![*v],
        }
    }
}

/// The domain a sampled field must stay in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Domain {
    Finite,
    Positive,
    NonNegative,
}

impl Domain {
    fn holds(self, v: f64) -> bool {
        match self {
            Domain::Finite => v.is_finite(),
            Domain::Positive => v.is_finite() && v > 0.0,
            Domain::NonNegative => v.is_finite() && v >= 0.0,
        }
    }
    fn describe(self) -> &'static str {
        match self {
            Domain::Finite => "finite",
            Domain::Positive => "> 0",
            Domain::NonNegative => "≥ 0",
        }
    }
}

/// One sampled scalar field: where it goes, its distribution and its base value.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    /// Dotted name, also the `samples.csv` column (e.g. `plant.m_c`).
    pub name: String,
    /// The distribution.
    pub dist: Dist,
    /// The base scenario's value (for `rel` and `abs`).
    pub base: f64,
}

/// The random obstacle field, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleField {
    /// Number of circles (rounded).
    pub count: Dist,
    /// Radius per circle (m).
    pub radius: Dist,
    /// Lower-left and upper-right corners of the centre region (m).
    pub region: [[f64; 2]; 2],
    /// Least distance of a forbidden disc to start and goal (m).
    pub keep_clear: f64,
    /// Penalty weight `μ`.
    pub mu: f64,
    /// Penalty offset `ε`.
    pub eps: f64,
    /// Margin `χ`.
    pub chi: f64,
}

/// The shared range checks ([`input::Check`]) with the campaign's own (distributions).
pub(crate) struct Check<'a> {
    pub(crate) input: input::Check<'a>,
}

impl Check<'_> {
    pub(crate) fn fail(&self, field: &str, value: impl Display, message: &str) -> CampaignError {
        self.input.fail(field, value, message).into()
    }

    fn dist(&self, field: &str, d: &DistFile) -> Result<Dist, CampaignError> {
        let set = [
            d.rel.is_some(),
            d.abs.is_some(),
            d.uniform.is_some(),
            d.choice.is_some(),
            d.value.is_some(),
        ];
        let shown = toml::to_string(d)
            .map(|s| {
                format!(
                    "{{ {} }}",
                    input::one_line(&s.replace('\n', ", ")).trim_end_matches(',')
                )
            })
            .unwrap_or_else(|_| format!("{d:?}"));
        if set.iter().filter(|b| **b).count() != 1 {
            return Err(self.fail(
                field,
                shown,
                "needs exactly one of rel, abs, uniform, choice, value",
            ));
        }
        let finite = |v: f64, what: &str| self.input.finite(&format!("{field}.{what}"), v);
        if let Some(r) = d.rel {
            return Ok(Dist::Rel(
                self.input.non_negative(&format!("{field}.rel"), r)?,
            ));
        }
        if let Some(a) = d.abs {
            return Ok(Dist::Abs(
                self.input.non_negative(&format!("{field}.abs"), a)?,
            ));
        }
        if let Some([lo, hi]) = d.uniform {
            finite(lo, "uniform[0]")?;
            finite(hi, "uniform[1]")?;
            if lo > hi {
                return Err(self.fail(
                    &format!("{field}.uniform"),
                    format!("[{lo}, {hi}]"),
                    "needs lo ≤ hi",
                ));
            }
            return Ok(Dist::Uniform(lo, hi));
        }
        if let Some(v) = &d.choice {
            if v.is_empty() {
                return Err(self.fail(
                    &format!("{field}.choice"),
                    "[]",
                    "needs at least one value",
                ));
            }
            for (k, x) in v.iter().enumerate() {
                finite(*x, &format!("choice[{k}]"))?;
            }
            return Ok(Dist::Choice(v.clone()));
        }
        Ok(Dist::Value(finite(d.value.unwrap_or(f64::NAN), "value")?))
    }

    /// A distribution whose every draw lies in `domain`.
    pub(crate) fn field(
        &self,
        name: &str,
        d: &DistFile,
        base: f64,
        domain: Domain,
    ) -> Result<Field, CampaignError> {
        let dist = self.dist(name, d)?;
        self.in_domain(name, &dist, base, domain)?;
        Ok(Field {
            name: name.into(),
            dist,
            base,
        })
    }

    fn in_domain(
        &self,
        name: &str,
        dist: &Dist,
        base: f64,
        domain: Domain,
    ) -> Result<(), CampaignError> {
        for v in dist.support(base) {
            if !domain.holds(v) {
                let what = match dist {
                    Dist::Rel(r) => format!("{{ rel = {r} }} around the base value {base}"),
                    Dist::Abs(a) => format!("{{ abs = {a} }} around the base value {base}"),
                    Dist::Uniform(lo, hi) => format!("{{ uniform = [{lo}, {hi}] }}"),
                    Dist::Choice(c) => format!("{{ choice = {c:?} }}"),
                    Dist::Value(v) => format!("{{ value = {v} }}"),
                };
                return Err(self.fail(
                    name,
                    what,
                    &format!("can give {v}; every sample must be {}", domain.describe()),
                ));
            }
        }
        Ok(())
    }

    /// A distribution that needs no base value (`rel` and `abs` are refused).
    pub(crate) fn absolute(
        &self,
        name: &str,
        d: &DistFile,
        domain: Domain,
    ) -> Result<Field, CampaignError> {
        let dist = self.dist(name, d)?;
        if matches!(dist, Dist::Rel(_) | Dist::Abs(_)) {
            return Err(self.fail(
                name,
                if d.rel.is_some() { "rel" } else { "abs" },
                "has no base value: use uniform, choice or value",
            ));
        }
        self.in_domain(name, &dist, 0.0, domain)?;
        Ok(Field {
            name: name.into(),
            dist,
            base: f64::NAN,
        })
    }
}
