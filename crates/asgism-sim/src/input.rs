//! Input files (scenarios and campaigns): one error type ([`InputError`]), one locator
//! of `line:column` ([`locate`]), one description of TOML errors, one set of range
//! checks ([`Check`]) and one `KEY=VALUE` splitter ([`split_key_value`]).

use serde::de::DeserializeOwned;
use std::fmt::Display;
use std::path::Path;

/// A scenario or campaign file that could not be loaded. Every message is one line
/// naming the file (with `line:column` where known), the field and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file could not be read.
    #[error("{file}: cannot read the file: {reason}")]
    Read {
        /// File name.
        file: String,
        /// OS reason.
        reason: String,
    },
    /// TOML syntax, an unknown field or a wrong type.
    #[error("{file}:{line}:{column}: {field}: {message}")]
    Parse {
        /// File name.
        file: String,
        /// 1-based line (0 if unknown).
        line: usize,
        /// 1-based column (0 if unknown).
        column: usize,
        /// Dotted path of the field (`.` for the whole document).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A field has a value outside its valid range.
    #[error("{file}: {field} = {value}: {message}")]
    Invalid {
        /// File name (or `--set` when the value came from an override).
        file: String,
        /// Dotted path of the field.
        field: String,
        /// The offending value.
        value: String,
        /// The valid range or the reason.
        message: String,
    },
    /// A `--set KEY=VALUE` that does not apply.
    #[error("--set {key}={value}: {message}")]
    Override {
        /// The dotted path given.
        key: String,
        /// The value given.
        value: String,
        /// What is wrong.
        message: String,
    },
}

/// Folds white space so a message is one line.
pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn line_col(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before
        .rsplit('\n')
        .next()
        .map(|l| l.chars().count())
        .unwrap_or(0)
        + 1;
    (line, col)
}

impl InputError {
    /// An [`InputError::Invalid`] pointing at the field's value in `src`: its file
    /// becomes `file:line:column` when `src` has that field (else it is kept); any other
    /// error unchanged.
    pub fn located(self, src: &str, file: &str) -> InputError {
        match self {
            InputError::Invalid {
                file: f,
                field,
                value,
                message,
            } => {
                let file = match locate(src, &field) {
                    Some((line, col)) => format!("{file}:{line}:{col}"),
                    _ => f,
                };
                InputError::Invalid {
                    file,
                    field,
                    value,
                    message,
                }
            }
            other => other,
        }
    }
}

/// Reads a file; a failure is [`InputError::Read`] naming it.
pub fn read(path: &Path) -> Result<String, InputError> {
    std::fs::read_to_string(path).map_err(|e| InputError::Read {
        file: path.display().to_string(),
        reason: e.to_string(),
    })
}

/// Parses TOML text into `T`; a syntax error, an unknown field or a wrong type is an
/// [`InputError::Parse`] with the field's dotted path and `line:column`.
pub fn parse_toml<T: DeserializeOwned>(src: &str, file: &str) -> Result<T, InputError> {
    let de = toml::de::Deserializer::parse(src).map_err(|e| toml_error(src, file, ".", &e))?;
    serde_path_to_error::deserialize::<_, T>(de).map_err(|e| {
        let field = e.path().to_string();
        toml_error(src, file, &field, e.inner())
    })
}

/// An [`InputError::Parse`] for a TOML error at `field` of `src`.
pub fn toml_error(src: &str, file: &str, field: &str, e: &toml::de::Error) -> InputError {
    let (line, column, field, message) = describe_toml_error(src, field, e);
    InputError::Parse {
        file: file.into(),
        line,
        column,
        field,
        message,
    }
}

/// Splits `KEY=VALUE` (both trimmed; the key non-empty), as `--set` and a campaign's
/// `set = [...]` write it. `None` when there is no `=` or the key is empty.
pub fn split_key_value(s: &str) -> Option<(String, String)> {
    match s.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Some((k.trim().to_string(), v.trim().to_string())),
        _ => None,
    }
}

/// Line and column (1-based) of the value at a dotted path such as `vehicle.m_c`,
/// `obstacles[1].a` or `disturbance.theta[0][2]` in TOML source.
pub fn locate(src: &str, field: &str) -> Option<(usize, usize)> {
    use toml::de::{DeTable, DeValue};
    let root = DeTable::parse(src).ok()?;
    let segs: Vec<String> = field
        .replace('[', ".")
        .replace(']', "")
        .split('.')
        .filter(|x| !x.is_empty())
        .map(str::to_string)
        .collect();
    let mut table: Option<&DeTable> = Some(root.get_ref());
    let mut value: Option<&toml::Spanned<DeValue>> = None;
    for seg in &segs {
        let next = match (table, value.map(|v| v.get_ref())) {
            (Some(t), _) => t
                .iter()
                .find(|(k, _)| k.get_ref().as_ref() == seg.as_str())
                .map(|(_, v)| v),
            (None, Some(DeValue::Array(a))) => seg.parse::<usize>().ok().and_then(|i| a.get(i)),
            _ => None,
        }?;
        value = Some(next);
        table = match next.get_ref() {
            DeValue::Table(t) => Some(t),
            _ => None,
        };
    }
    value.map(|v| line_col(src, v.span().start))
}

/// Where a TOML error points and what it says, as `(line, column, field, message)`:
/// 1-based position (0 if unknown), the dotted field (`.` for the document) and a
/// one-line message quoting the offending source line. Shared by scenario and campaign
/// files.
pub fn describe_toml_error(
    src: &str,
    field: &str,
    e: &toml::de::Error,
) -> (usize, usize, String, String) {
    let (line, column) = e.span().map(|s| line_col(src, s.start)).unwrap_or((0, 0));
    // Quote the offending source line so the message names the value too.
    let mut message = one_line(e.message());
    if line > 0 {
        if let Some(text) = src.lines().nth(line - 1) {
            let text = text.trim();
            if !text.is_empty() {
                let shown: String = text.chars().take(80).collect();
                message = format!("{message} (in `{shown}`)");
            }
        }
    }
    let field = if field.is_empty() {
        ".".into()
    } else {
        field.into()
    };
    (line, column, field, message)
}

/// The range checks of scenario and campaign fields: each returns the value or a
/// one-line [`InputError::Invalid`] naming the file, the field and the value.
pub struct Check<'a> {
    /// The file named in messages.
    pub file: &'a str,
}

impl Check<'_> {
    /// An `Invalid` error for `field = value`.
    pub fn fail(&self, field: &str, value: impl Display, message: &str) -> InputError {
        InputError::Invalid {
            file: self.file.into(),
            field: field.into(),
            value: value.to_string(),
            message: message.into(),
        }
    }
    /// A finite number > 0.
    pub fn positive(&self, field: &str, v: f64) -> Result<f64, InputError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.fail(field, v, "must be a finite number > 0"))
        }
    }
    /// A finite number ≥ 0.
    pub fn non_negative(&self, field: &str, v: f64) -> Result<f64, InputError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.fail(field, v, "must be a finite number ≥ 0"))
        }
    }
    /// A finite number.
    pub fn finite(&self, field: &str, v: f64) -> Result<f64, InputError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.fail(field, v, "must be finite"))
        }
    }
    /// A number in [0, 1).
    pub fn margin(&self, field: &str, v: f64) -> Result<f64, InputError> {
        if v.is_finite() && (0.0..1.0).contains(&v) {
            Ok(v)
        } else {
            Err(self.fail(field, v, "must be in [0, 1)"))
        }
    }
    /// One of `options`.
    pub fn one_of<'s>(
        &self,
        field: &str,
        v: &'s str,
        options: &[&str],
    ) -> Result<&'s str, InputError> {
        if options.contains(&v) {
            Ok(v)
        } else {
            Err(self.fail(
                field,
                format!("\"{v}\""),
                &format!("must be one of {}", options.join(", ")),
            ))
        }
    }
    /// A whole number from 1 to `max`.
    pub fn count(&self, field: &str, v: usize, max: usize) -> Result<usize, InputError> {
        if (1..=max).contains(&v) {
            Ok(v)
        } else {
            Err(self.fail(field, v, &format!("must be a whole number from 1 to {max}")))
        }
    }
    /// A whole multiple of `dt` (≥ `dt`), as the number of steps.
    pub fn multiple_of(&self, field: &str, v: f64, dt: f64) -> Result<usize, InputError> {
        let r = v / dt;
        if v.is_finite() && v >= dt * (1.0 - 1e-9) && (r - r.round()).abs() <= 1e-6 * r.max(1.0) {
            Ok(r.round() as usize)
        } else {
            Err(self.fail(
                field,
                v,
                &format!("must be a whole multiple of simulation.dt = {dt}"),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_value_splits_once_and_trims() {
        assert_eq!(
            split_key_value(" controller.rho0 = 2 "),
            Some(("controller.rho0".into(), "2".into()))
        );
        assert_eq!(
            split_key_value("name=a=b"),
            Some(("name".into(), "a=b".into()))
        );
        assert_eq!(split_key_value("k="), Some(("k".into(), "".into())));
        assert_eq!(split_key_value("novalue"), None);
        assert_eq!(split_key_value(" =1"), None);
    }

    #[test]
    fn invalid_errors_are_located_in_the_source_others_are_kept() {
        let src = "[goal]\n\ntolerance = -1\n";
        let c = Check { file: "g.toml" };
        let e = c.positive("goal.tolerance", -1.0).unwrap_err();
        assert_eq!(
            e.clone().located(src, "g.toml").to_string(),
            "g.toml:3:13: goal.tolerance = -1: must be a finite number > 0"
        );
        // A field the source does not have keeps its file.
        let e2 = c.positive("goal.x", -1.0).unwrap_err();
        assert_eq!(e2.clone().located(src, "g.toml"), e2);
        let r = InputError::Read {
            file: "g.toml".into(),
            reason: "gone".into(),
        };
        assert_eq!(r.clone().located(src, "g.toml"), r);
    }

    #[test]
    fn parse_errors_name_line_column_field_and_quote_the_line() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct T {
            a: f64,
        }
        let e = parse_toml::<T>("a = \"x\"\n", "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.toml:1:5: a: "), "{e}");
        assert!(e.ends_with("(in `a = \"x\"`)"), "{e}");
        let e = parse_toml::<T>("a = 1\nb = 2\n", "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("t.toml:2:1: ") && e.contains("`b`"), "{e}");
    }

    #[test]
    fn range_checks_accept_the_range_and_refuse_its_edges() {
        let c = Check { file: "f" };
        assert!(c.positive("x", 0.0).is_err() && c.positive("x", 1e-300).is_ok());
        assert!(c.non_negative("x", -0.0).is_ok() && c.non_negative("x", -1e-300).is_err());
        assert!(c.finite("x", f64::NAN).is_err() && c.finite("x", f64::INFINITY).is_err());
        assert!(c.margin("x", 0.0).is_ok() && c.margin("x", 1.0).is_err());
        assert_eq!(c.multiple_of("x", 0.005, 0.001).unwrap(), 5);
        assert!(c.multiple_of("x", 0.0015, 0.001).is_err());
        assert!(c.count("x", 0, 3).is_err() && c.count("x", 3, 3).is_ok());
        assert_eq!(c.one_of("x", "b", &["a", "b"]).unwrap(), "b");
        assert_eq!(
            c.one_of("x", "c", &["a", "b"]).unwrap_err().to_string(),
            "f: x = \"c\": must be one of a, b"
        );
    }
}
