//! Parameter rules of the laws: each `*Params::validate()` returns the first field that
//! breaks its rule as a [`ParamError`] naming the field, its value and the rule. The
//! simulator's scenario checks call them and prefix the field with its table.

use core::fmt;

/// The rule a parameter breaks.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Rule {
    /// Must be a finite number > 0.
    Positive,
    /// Must be a finite number ≥ 0.
    NonNegative,
    /// Must be finite and ≠ 0.
    NonZero,
    /// Must be a whole number from 1 to `max`.
    Count {
        /// The largest allowed value.
        max: usize,
    },
    /// Must be at least `bound` (a rule between two fields; the message says which).
    AtLeast {
        /// The bound.
        bound: f64,
        /// Why (e.g. "k1² ≥ 4·k0"), printed as `must satisfy {why} = {bound}`.
        why: &'static str,
        /// The reason, printed in parentheses.
        because: &'static str,
    },
    /// Gives more than `max` points over the field `over` of value `over_value`.
    TooFine {
        /// Largest number of points.
        max: usize,
        /// The other field.
        over: &'static str,
        /// Its value.
        over_value: f64,
    },
}

/// A parameter outside its valid range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParamError {
    /// The field, as named in the params struct (`theta`, `k1`, `switching.width`, …).
    pub field: &'static str,
    /// Its value.
    pub value: f64,
    /// The rule it breaks.
    pub rule: Rule,
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rule::Positive => f.write_str("must be a finite number > 0"),
            Rule::NonNegative => f.write_str("must be a finite number ≥ 0"),
            Rule::NonZero => f.write_str("must be a finite number ≠ 0"),
            Rule::Count { max } => write!(f, "must be a whole number from 1 to {max}"),
            Rule::AtLeast {
                bound,
                why,
                because,
            } => write!(f, "must satisfy {why} = {bound} ({because})"),
            Rule::TooFine {
                max,
                over,
                over_value,
            } => write!(
                f,
                "gives more than {max} check points over {over} = {over_value}"
            ),
        }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.field, self.value, self.rule)
    }
}

impl core::error::Error for ParamError {}

/// Checks one field against a rule.
pub fn check(field: &'static str, value: f64, rule: Rule) -> Result<(), ParamError> {
    let ok = match rule {
        Rule::Positive => value.is_finite() && value > 0.0,
        Rule::NonNegative => value.is_finite() && value >= 0.0,
        Rule::NonZero => value.is_finite() && value != 0.0,
        Rule::Count { max } => value >= 1.0 && value <= max as f64 && libm::trunc(value) == value,
        Rule::AtLeast { bound, .. } => value >= bound,
        Rule::TooFine { .. } => false,
    };
    if ok {
        Ok(())
    } else {
        Err(ParamError { field, value, rule })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_hold_at_their_edges_and_name_the_field() {
        assert!(check("x", 1e-300, Rule::Positive).is_ok());
        assert!(check("x", 0.0, Rule::Positive).is_err());
        assert!(check("x", f64::INFINITY, Rule::NonNegative).is_err());
        assert!(check("x", 0.0, Rule::NonNegative).is_ok());
        assert!(check("x", 0.0, Rule::NonZero).is_err());
        assert!(check("x", 3.0, Rule::Count { max: 3 }).is_ok());
        assert!(check("x", 4.0, Rule::Count { max: 3 }).is_err());
        assert!(check("x", 0.0, Rule::Count { max: 3 }).is_err());
        let e = check("theta", -1.0, Rule::Positive).unwrap_err();
        assert_eq!(e.field, "theta");
        assert_eq!(e.value, -1.0);
    }
}
