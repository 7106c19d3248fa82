//! Input files (scenarios and campaigns): one error type ([`InputError`]), one locator
//! of `line:column` ([`locate`]), one description of TOML errors, one set of range
//! checks ([`Check`]), one `KEY=VALUE` splitter ([`split_key_value`]), one reader that
//! refuses what is not a regular file ([`read`]) and one way to show user text in a
//! one-line message ([`printable`]: control characters escaped, long numerals short).

use serde::de::DeserializeOwned;
use std::fmt::Display;
use std::path::Path;

/// A scenario or campaign file that could not be loaded. Every message is one line
/// naming the file (with `line:column` where known), the field and the value; every
/// part is shown through [`printable`], so a newline or an escape sequence in a file
/// name, a key or a value cannot break the line or reach the terminal.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum InputError {
    /// The file could not be read.
    Read {
        /// File name.
        file: String,
        /// OS reason.
        reason: String,
    },
    /// TOML syntax, an unknown field or a wrong type.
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
    Override {
        /// The dotted path given.
        key: String,
        /// The value given.
        value: String,
        /// What is wrong.
        message: String,
    },
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Names (file, field, key) are escaped; values and messages are also shortened.
        let (e, p) = (escape_control, printable);
        match self {
            InputError::Read { file, reason } => {
                write!(f, "{}: cannot read the file: {}", e(file), p(reason))
            }
            InputError::Parse {
                file,
                line,
                column,
                field,
                message,
            } => write!(
                f,
                "{}:{line}:{column}: {}: {}",
                e(file),
                e(field),
                p(message)
            ),
            InputError::Invalid {
                file,
                field,
                value,
                message,
            } => write!(
                f,
                "{}: {} = {}: {}",
                e(file),
                e(field),
                p(value),
                p(message)
            ),
            InputError::Override {
                key,
                value,
                message,
            } => write!(f, "--set {}={}: {}", e(key), p(value), p(message)),
        }
    }
}

impl std::error::Error for InputError {}

/// Folds white space so a message is one line.
pub fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// `s` with every control character escaped as Rust's `char::escape_debug` writes it
/// (`\n`, `\r`, `\t`, `\0`, others as `\u{1b}`), and the bidirectional-text
/// controls (U+200E, U+200F, U+202A–U+202E, U+2066–U+2069) as `\u{…}`; every other
/// character, the backslash included, is kept. The one escaping of user text in
/// messages: a file name, key or value cannot split a message into lines, reorder it
/// or send an escape sequence to the terminal.
pub fn escape_control(s: &str) -> String {
    let bidi = |c: char| matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}');
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        if ch.is_control() {
            out.extend(ch.escape_debug());
        } else if bidi(ch) {
            out.push_str(&format!("\\u{{{:x}}}", ch as u32));
        } else {
            out.push(ch);
        }
    }
    out
}

/// An `f64` as a message shows it: `Display`'s digits (`0.001`, `60`) when the
/// magnitude is in [1e-5, 1e16) (or zero, or not finite), else the shortest exponent
/// form (`1e300`, `1e-200`), never hundreds of digits.
pub fn short_num(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() || (1e-5..1e16).contains(&a) {
        v.to_string()
    } else {
        format!("{v:e}")
    }
}

/// Rewrites each plain decimal numeral of more than 24 characters in `s` in the short
/// form of [`short_num`] (`Display` of an `f64` writes 1e300 with 301 digits, and that
/// text reaches messages through field values and message templates). A numeral
/// counts only as a word of its own (not inside a name such as `run_000…1` or a path)
/// and outside `"…"` and `` `…` `` quotes, so a string value is shown as given.
pub fn short_numbers(s: &str) -> String {
    const LONG: usize = 24;
    let chars: Vec<char> = s.chars().collect();
    let word = |c: char| c.is_alphanumeric() || matches!(c, '_' | '/' | '\\' | '.');
    let mut out = String::with_capacity(s.len());
    let mut quote: Option<char> = None;
    let mut i = 0;
    while i < chars.len() {
        let ch = chars[i];
        if quote.is_none() && ch.is_ascii_digit() && (i == 0 || !word(chars[i - 1])) {
            let mut j = i;
            while j < chars.len() && (chars[j].is_ascii_digit() || chars[j] == '.') {
                j += 1;
            }
            while chars[j - 1] == '.' {
                j -= 1;
            }
            let run: String = chars[i..j].iter().collect();
            let alone = j == chars.len() || !word(chars[j]);
            match run.parse::<f64>() {
                Ok(v) if alone && run.len() > LONG => out.push_str(&short_num(v)),
                _ => out.push_str(&run),
            }
            i = j;
            continue;
        }
        match quote {
            Some(q) if ch == q => quote = None,
            None if ch == '"' || ch == '`' => quote = Some(ch),
            _ => {}
        }
        out.push(ch);
        i += 1;
    }
    out
}

/// User text as every message shows it: [`escape_control`] and [`short_numbers`].
pub fn printable(s: &str) -> String {
    short_numbers(&escape_control(s))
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

/// Largest input file [`read`] accepts (bytes): 16 MiB, far above any scenario or
/// campaign (the shipped ones are under 20 kB), far below what could exhaust memory.
pub const MAX_INPUT_BYTES: u64 = 16 << 20;

/// Why a path that is not a regular file is refused, for messages.
fn not_regular(t: std::fs::FileType) -> String {
    format!("it is {}, not a regular file", kind_of(t))
}

/// What a path is when it is not a regular file.
fn kind_of(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_socket() {
            return "a socket";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "another kind of file"
    }
}

/// Reads a scenario or campaign file. It must be a regular file (after symbolic links)
/// of at most [`MAX_INPUT_BYTES`]: a FIFO, a device or a directory is refused before it
/// is opened (a FIFO would block the read forever, `/dev/zero` would never end). A
/// failure is [`InputError::Read`] naming the file: `FILE: cannot read the file: REASON`.
pub fn read(path: &Path) -> Result<String, InputError> {
    let fail = |reason: String| InputError::Read {
        file: path.display().to_string(),
        reason,
    };
    let meta = std::fs::metadata(path).map_err(|e| fail(e.to_string()))?;
    if !meta.is_file() {
        return Err(fail(not_regular(meta.file_type())));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(fail(format!(
            "it has {} bytes, more than the {MAX_INPUT_BYTES} bytes (16 MiB) an input may have",
            meta.len()
        )));
    }
    let mut file = std::fs::File::open(path).map_err(|e| fail(e.to_string()))?;
    // The path may have been replaced between the check and the open: check the file
    // that was opened, and never read more than the cap.
    let meta = file.metadata().map_err(|e| fail(e.to_string()))?;
    if !meta.is_file() {
        return Err(fail(not_regular(meta.file_type())));
    }
    use std::io::Read as _;
    let mut bytes = Vec::new();
    (&mut file)
        .take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| fail(e.to_string()))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(fail(format!(
            "it has more than the {MAX_INPUT_BYTES} bytes (16 MiB) an input may have"
        )));
    }
    String::from_utf8(bytes).map_err(|_| fail("stream did not contain valid UTF-8".into()))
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
    /// A core parameter error as an `Invalid` error: its field is `prefix` followed by
    /// the parameter's field with each `rename` pair `(core name, file name)` applied.
    pub fn param(
        &self,
        prefix: &str,
        rename: &[(&str, &str)],
        e: asgism_core::ParamError,
    ) -> InputError {
        let name = rename
            .iter()
            .find(|(core, _)| *core == e.field)
            .map_or(e.field, |(_, file)| file);
        self.fail(&format!("{prefix}{name}"), e.value, &e.rule.to_string())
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
    /// A name that is used as one directory name (`out/<name>`): one safe path
    /// component of at most 255 bytes, not empty or white space, not `.` or `..`, without `/`, `\\`,
    /// `:` or a control character (so it cannot be absolute, climb out of `out/`, name
    /// a drive, or break a message). [`valid_name`] says why not.
    pub fn name<'s>(&self, field: &str, v: &'s str) -> Result<&'s str, InputError> {
        match valid_name(v) {
            Ok(()) => Ok(v),
            Err(why) => Err(self.fail(field, format!("\"{v}\""), &format!("must be one safe path component (it names the output directory out/<name>): {why}"))),
        }
    }
    /// At most `duration` (a period or step of the simulation: a longer one would give
    /// a run without a step, a control update or a recorded row).
    pub fn at_most_duration(&self, field: &str, v: f64, duration: f64) -> Result<f64, InputError> {
        if v <= duration * (1.0 + 1e-9) {
            Ok(v)
        } else {
            Err(self.fail(
                field,
                short_num(v),
                &format!(
                    "must be at most simulation.duration = {}",
                    short_num(duration)
                ),
            ))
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

/// Whether `name` is one safe path component (see [`Check::name`]); `Err` says why not.
pub fn valid_name(name: &str) -> Result<(), &'static str> {
    if name.trim().is_empty() {
        Err("it is empty or only white space")
    } else if name == "." || name == ".." {
        Err("`.` and `..` are not names")
    } else if name.contains('/') || name.contains('\\') {
        Err("it contains a path separator")
    } else if name.contains(':') {
        Err("it contains `:`")
    } else if name.chars().any(char::is_control) {
        Err("it contains a control character")
    } else if name.len() > 255 {
        Err("it is longer than 255 bytes")
    } else {
        Ok(())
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
