//! The `POST` requests' body ([`RunRequest`]): parsing, the scenario it names or
//! carries (with its overrides and the bundled-map rule) and the controllers it asks
//! for, each refused with the CLI's one-line message as an [`ApiError`] (400).

use super::*;

/// The body of the `POST` requests.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RunRequest {
    /// TOML text or the file as a JSON object; absent: the built-in paper scenario.
    #[serde(default)]
    scenario: Option<Value>,
    /// Controllers by name.
    #[serde(default)]
    controllers: Option<Vec<String>>,
    /// `{"dotted.key": value}` or `["dotted.key=value"]`, as `--set`.
    #[serde(default)]
    overrides: Option<Value>,
    /// Footprint disc radius (m) for the clearances.
    #[serde(default)]
    footprint: Option<f64>,
    /// Whether to send the decimated trajectories (default true).
    #[serde(default)]
    pub(crate) trajectories: Option<bool>,
}

pub(crate) fn parse_request(body: Result<Bytes, BytesRejection>) -> Result<RunRequest, ApiError> {
    let body = body.map_err(|e| {
        let status = e.status();
        let message = if status == StatusCode::PAYLOAD_TOO_LARGE {
            "request body: too large for this server".to_string()
        } else {
            format!("request body: {e}")
        };
        ApiError {
            status,
            message: one_line(&message),
        }
    })?;
    if body.iter().all(u8::is_ascii_whitespace) {
        return Ok(RunRequest::default());
    }
    let de = &mut serde_json::Deserializer::from_slice(&body);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let at = if path == "." || path == "?" {
            String::new()
        } else {
            format!("{path}: ")
        };
        ApiError::bad(format!("request body: {at}{}", e.inner()))
    })
}

/// `overrides` as `--set` pairs.
fn overrides(v: &Option<Value>) -> Result<Vec<(String, String)>, ApiError> {
    let text = |v: &Value| match v {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    match v {
        None | Some(Value::Null) => Ok(Vec::new()),
        Some(Value::Object(m)) => Ok(m.iter().map(|(k, v)| (k.clone(), text(v))).collect()),
        Some(Value::Array(a)) => a
            .iter()
            .map(|s| match s.as_str().and_then(|s| s.split_once('=')) {
                Some((k, v)) if !k.trim().is_empty() => {
                    Ok((k.trim().to_string(), v.trim().to_string()))
                }
                _ => Err(ApiError::bad(format!(
                    "overrides: {}: expected \"KEY=VALUE\", e.g. \"controller.rho0=2\"",
                    text(s)
                ))),
            })
            .collect(),
        Some(other) => Err(ApiError::bad(format!(
            "overrides: {other}: expected an object {{\"key\": value}} or a list of \"KEY=VALUE\""
        ))),
    }
}

/// The validated scenario of a request, with the CLI's messages.
pub(crate) fn load(req: &RunRequest) -> Result<Scenario, ApiError> {
    let sets = overrides(&req.overrides)?;
    if let Some((k, _)) = sets.iter().find(|(k, _)| k.trim() == "map.yaml") {
        return Err(ApiError::bad(format!(
            "overrides: {k}: the playground reads only the bundled maps; choose a map scene instead"
        )));
    }
    let bad = |e: scenario::ScenarioError| ApiError::bad(e.to_string());
    let maps = Some(std::path::Path::new(MAPS_DIR));
    match &req.scenario {
        None | Some(Value::Null) => {
            scenario::from_str(scenario::PAPER_TOML, "built-in paper scenario", &sets).map_err(bad)
        }
        Some(Value::String(src)) => {
            let yaml = toml::from_str::<toml::Value>(src).ok().and_then(|v| {
                v.get("map")?
                    .get("yaml")?
                    .as_str()
                    .map(|s| bundled_map(s).ok_or_else(|| s.to_string()))
            });
            if let Some(Err(y)) = yaml {
                return Err(not_bundled(&y));
            }
            scenario::from_str_at(src, "scenario", &sets, maps).map_err(bad)
        }
        Some(v @ Value::Object(_)) => {
            let mut f: ScenarioFile = serde_path_to_error::deserialize(v)
                .map_err(|e| ApiError::bad(format!("scenario: {}: {}", e.path(), e.inner())))?;
            if let Some(m) = f.map.as_mut() {
                m.yaml = bundled_map(&m.yaml).ok_or_else(|| not_bundled(&m.yaml))?;
            }
            if sets.is_empty() {
                scenario::validate(f, "scenario").map_err(bad)
            } else {
                let src = toml::to_string(&f)
                    .map_err(|e| ApiError::bad(format!("scenario: cannot convert to TOML: {e}")))?;
                scenario::from_str_at(&src, "scenario", &sets, maps).map_err(bad)
            }
        }
        Some(_) => Err(ApiError::bad(
            "scenario: expected TOML text (a string) or the scenario as a JSON object",
        )),
    }
}

/// The absolute path of the map YAML `yaml` names (relative paths are taken in
/// [`MAPS_DIR`]) when it is the map of a bundled map scene; `None` for any other file:
/// the server reads no file a request names but those.
fn bundled_map(yaml: &str) -> Option<String> {
    let dir = std::path::Path::new(MAPS_DIR);
    let want = std::path::absolute(dir.join(yaml)).ok()?;
    BUNDLED
        .iter()
        .filter(|(n, _)| n.starts_with("maps/"))
        .filter_map(|(_, src)| {
            let v: toml::Value = toml::from_str(src).ok()?;
            let y = v.get("map")?.get("yaml")?.as_str()?.to_string();
            std::path::absolute(dir.join(y)).ok()
        })
        .find(|p| *p == want)
        .map(|p| p.display().to_string())
}

/// The answer to a scenario naming a map that is not a bundled one.
fn not_bundled(yaml: &str) -> ApiError {
    let shown: String = yaml.chars().take(120).collect();
    ApiError::bad(format!(
        "scenario: map.yaml = {shown:?}: the playground reads only the maps of its bundled map \
         scenes (scenarios/maps); load one of them (Scene: maps/…)"
    ))
}

/// The controllers asked for, checked as `asgism compare --controllers`.
fn controller_names(req: &RunRequest, default: Vec<String>) -> Result<Vec<String>, ApiError> {
    let names: Vec<String> = match &req.controllers {
        None => default,
        Some(v) => v.iter().map(|s| s.trim().to_string()).collect(),
    };
    let known = controllers::names().join(", ");
    if names.is_empty() || names.iter().any(|n| n.is_empty()) {
        return Err(ApiError::bad(format!(
            "controllers: expected a list of names from {known}"
        )));
    }
    for (i, n) in names.iter().enumerate() {
        if controllers::descriptor(n).is_none() {
            return Err(ApiError::bad(format!(
                "controllers: {n}: unknown controller; known: {known}"
            )));
        }
        if names[..i].contains(n) {
            return Err(ApiError::bad(format!("controllers: {n} is listed twice")));
        }
    }
    Ok(names)
}

/// The scenario and controllers of a `/api/run` request.
pub(crate) fn run_request(req: &RunRequest) -> Result<(Scenario, Vec<String>), ApiError> {
    let mut sc = load(req)?;
    let names = controller_names(req, vec![sc.controller.label()])?;
    if let Some(f) = req.footprint {
        set_footprint(&mut sc, f)?;
    }
    Ok((sc, names))
}

/// The scenario and controllers of a `/api/compare` request.
pub(crate) fn compare_request(req: &RunRequest) -> Result<(Scenario, Vec<String>), ApiError> {
    let mut sc = load(req)?;
    let all = controllers::compare_default()
        .into_iter()
        .map(String::from)
        .collect();
    let names = controller_names(req, all)?;
    let f = match req.footprint {
        Some(f) => f,
        None if sc.scene.footprint_radius > 0.0 => sc.scene.footprint_radius,
        None => DEFAULT_FOOTPRINT,
    };
    set_footprint(&mut sc, f)?;
    Ok((sc, names))
}

pub(crate) fn set_footprint(sc: &mut Scenario, f: f64) -> Result<(), ApiError> {
    if !(f.is_finite() && f >= 0.0) {
        return Err(ApiError::bad(format!(
            "footprint {f}: must be a finite number ≥ 0 (m)"
        )));
    }
    sc.file.simulation.footprint_radius = f;
    sc.scene.footprint_radius = f;
    Ok(())
}
