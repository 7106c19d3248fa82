//! The flat `map_server` YAML: one `key: value` a line, `#` comments, `origin` a
//! flow sequence. Only the keys Nav2's `map_saver` writes are accepted.

use crate::{MapError, MapYaml};
use std::path::{Path, PathBuf};

const KEYS: [&str; 7] = [
    "image",
    "resolution",
    "origin",
    "negate",
    "occupied_thresh",
    "free_thresh",
    "mode",
];

fn unquote(v: &str) -> &str {
    let v = v.trim();
    for q in ['"', '\''] {
        if v.len() >= 2 && v.starts_with(q) && v.ends_with(q) {
            return &v[1..v.len() - 1];
        }
    }
    v
}

/// Strips a `#` comment that is not inside quotes.
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    for (k, ch) in line.char_indices() {
        match (ch, quote) {
            ('"' | '\'', None) => quote = Some(ch),
            (c, Some(q)) if c == q => quote = None,
            ('#', None) if k == 0 || line[..k].ends_with(char::is_whitespace) => return &line[..k],
            _ => {}
        }
    }
    line
}

pub(crate) fn parse(text: &str, file: &Path) -> Result<MapYaml, MapError> {
    let mut found: [Option<String>; 7] = Default::default();
    for raw in text.lines() {
        let line = strip_comment(raw).trim_end();
        if line.trim().is_empty() || line.trim() == "---" {
            continue;
        }
        let Some((key, value)) = line.split_once(':') else {
            return Err(MapError::new(
                file,
                "yaml",
                line.trim(),
                "is not a `key: value` line",
            ));
        };
        let key = key.trim();
        let Some(k) = KEYS.iter().position(|x| *x == key) else {
            return Err(MapError::new(
                file,
                key,
                value.trim(),
                format!("is not a map_server key (one of {})", KEYS.join(", ")),
            ));
        };
        if found[k].is_some() {
            return Err(MapError::new(file, key, value.trim(), "is given twice"));
        }
        found[k] = Some(value.trim().to_string());
    }
    let get = |k: usize| found[k].as_deref();
    let need =
        |k: usize| get(k).ok_or_else(|| MapError::new(file, KEYS[k], "(missing)", "is required"));
    let number = |k: usize, v: &str| -> Result<f64, MapError> {
        unquote(v)
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| MapError::new(file, KEYS[k], v, "must be a finite number"))
    };
    let image = unquote(need(0)?).to_string();
    if image.is_empty() {
        return Err(MapError::new(
            file,
            "image",
            "\"\"",
            "must name the image file",
        ));
    }
    let resolution = number(1, need(1)?)?;
    if !(resolution > 0.0) {
        return Err(MapError::new(
            file,
            "resolution",
            resolution,
            "must be positive (m per cell)",
        ));
    }
    let o = need(2)?;
    let inner = o
        .trim()
        .strip_prefix('[')
        .and_then(|s| s.strip_suffix(']'))
        .ok_or_else(|| MapError::new(file, "origin", o, "must be [x, y, yaw]"))?;
    let parts: Vec<&str> = inner.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(MapError::new(file, "origin", o, "must be [x, y, yaw]"));
    }
    let mut origin = [0.0; 3];
    for (k, p) in parts.iter().enumerate() {
        origin[k] = number(2, p).map_err(|_| {
            MapError::new(file, "origin", o, "must be [x, y, yaw] of finite numbers")
        })?;
        if k < 2 && origin[k].abs() > 1e6 {
            return Err(MapError::new(
                file,
                "origin",
                o,
                "must lie within ±1e6 m of the world origin",
            ));
        }
    }
    let negate = match get(3).map(unquote) {
        None | Some("0") | Some("false") | Some("False") => false,
        Some("1") | Some("true") | Some("True") => true,
        Some(v) => {
            return Err(MapError::new(
                file,
                "negate",
                v,
                "must be 0 or 1 (or false/true)",
            ))
        }
    };
    let occupied_thresh = number(4, need(4)?)?;
    let free_thresh = number(5, need(5)?)?;
    if !(0.0..=1.0).contains(&occupied_thresh) {
        return Err(MapError::new(
            file,
            "occupied_thresh",
            occupied_thresh,
            "must be within [0, 1]",
        ));
    }
    if !(0.0..=1.0).contains(&free_thresh) {
        return Err(MapError::new(
            file,
            "free_thresh",
            free_thresh,
            "must be within [0, 1]",
        ));
    }
    if !(free_thresh < occupied_thresh) {
        return Err(MapError::new(
            file,
            "free_thresh",
            free_thresh,
            format!("must be below occupied_thresh = {occupied_thresh}"),
        ));
    }
    if let Some(m) = get(6).map(unquote) {
        if m != "trinary" {
            return Err(MapError::new(
                file,
                "mode",
                m,
                "only `trinary` is supported (scale and raw are not)",
            ));
        }
    }
    Ok(MapYaml {
        image: PathBuf::from(image),
        resolution,
        origin,
        negate,
        occupied_thresh,
        free_thresh,
    })
}
