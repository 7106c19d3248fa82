//! # asgism-py
//!
//! The native module `asgism._native` of the Python package `asgism` (`python/`):
//! thin pyo3 bindings over `asgism-sim` and `asgism-core`, with no second
//! implementation of anything. Scenarios are loaded and validated by
//! [`asgism_sim::scenario`], runs are [`asgism_sim::run()`], controllers are built by
//! [`Scenario::with_controller`] and [`Scenario::controller`], the plant is
//! [`asgism_core::Plant`] integrated by [`asgism_sim::integrate::rk4_step`] (the same
//! step as a Rust run), and the metrics of a co-simulation are
//! [`asgism_sim::metrics::Metrics`] replayed over the recorded steps.
//!
//! The Python wrappers (`python/asgism/__init__.py`) turn the plain values returned
//! here (tuples, lists, little-endian `f64` bytes) into NumPy arrays and dicts.
//! Every bad argument is a Python exception (`ValueError`, `TypeError`,
//! `asgism.ScenarioError`, `asgism.ControlError`, `RuntimeError`), never a panic.

use asgism_core::effects::{self as core_effects, ExtStateVector};
use asgism_core::obstacle::Obstacle;
use asgism_core::{ControlError as CoreControlError, Diagnostics, Disturbance, DisturbanceModel};
use asgism_core::{DiffDriveParams, Effects, Plant, State};
use asgism_sim::controllers;
use asgism_sim::encoder::{EncoderSensor, EncoderSpec, PoseSource};
use asgism_sim::integrate::{rk4_step, rk4_step_with};
use asgism_sim::metrics::Metrics;
use asgism_sim::record::{Recorder, Recording};
use asgism_sim::run::BoxedController;
use asgism_sim::scenario::{self, Scenario, ScenarioError as SimScenarioError};
use asgism_sim::sensing::MeasurementChain;
use asgism_sim::simulation::{Observer, RunStatus, Sensor, Step};
use asgism_sim::{run, RunOptions};
use nalgebra::{Vector2, Vector5};
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::sync::{Mutex, MutexGuard};

mod monitor;
mod plant;
mod sensor;
use monitor::PyMonitor;
use plant::PyPlant;
use sensor::PySensor;

create_exception!(
    asgism,
    ScenarioError,
    PyValueError,
    "A scenario that could not be loaded: the one-line message of the CLI, with the \
     attributes `file`, `field`, `value`, `line`, `column` and `message` (None when the \
     error has no such part)."
);
create_exception!(
    asgism,
    ControlError,
    PyRuntimeError,
    "A control update that could not produce a torque (attribute `kind`: `singular`, \
     `non_finite`, `infeasible` or `solver_failed`)."
);

/// Splits a trailing `:line:column` off a file name, as `scenario::from_str` appends it.
fn split_location(file: &str) -> (String, Option<usize>, Option<usize>) {
    let mut parts = file.rsplitn(3, ':');
    let (c, l, rest) = (parts.next(), parts.next(), parts.next());
    if let (Some(c), Some(l), Some(rest)) = (c, l, rest) {
        if let (Ok(c), Ok(l)) = (c.parse::<usize>(), l.parse::<usize>()) {
            return (rest.to_string(), Some(l), Some(c));
        }
    }
    (file.to_string(), None, None)
}

/// `(file, field, value, line, column, message)` of a scenario error.
type ErrorParts = (
    Option<String>,
    Option<String>,
    Option<String>,
    Option<usize>,
    Option<usize>,
    String,
);

/// The Python `ScenarioError` of a Rust one, with its parts as attributes.
fn scenario_error(py: Python<'_>, e: &SimScenarioError) -> PyErr {
    let err = ScenarioError::new_err(e.to_string());
    let (file, field, value, line, column, message): ErrorParts = match e {
        SimScenarioError::Read { file, reason } => {
            (Some(file.clone()), None, None, None, None, reason.clone())
        }
        SimScenarioError::Parse {
            file,
            line,
            column,
            field,
            message,
        } => (
            Some(file.clone()),
            Some(field.clone()),
            None,
            (*line > 0).then_some(*line),
            (*column > 0).then_some(*column),
            message.clone(),
        ),
        SimScenarioError::Invalid {
            file,
            field,
            value,
            message,
        } => {
            let (file, line, column) = split_location(file);
            (
                Some(file),
                Some(field.clone()),
                Some(value.clone()),
                line,
                column,
                message.clone(),
            )
        }
        SimScenarioError::Override {
            key,
            value,
            message,
        } => (
            Some("--set".into()),
            Some(key.clone()),
            Some(value.clone()),
            None,
            None,
            message.clone(),
        ),
        other => (None, None, None, None, None, other.to_string()),
    };
    let v = err.value(py);
    let set = || -> PyResult<()> {
        v.setattr("file", file)?;
        v.setattr("field", field)?;
        v.setattr("value", value)?;
        v.setattr("line", line)?;
        v.setattr("column", column)?;
        v.setattr("message", message)?;
        Ok(())
    };
    match set() {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// The Python `ControlError` of a failed update.
fn control_error(py: Python<'_>, t: f64, e: CoreControlError) -> PyErr {
    let kind = match e {
        CoreControlError::Singular => "singular",
        CoreControlError::NonFinite => "non_finite",
        CoreControlError::Infeasible => "infeasible",
        CoreControlError::NoPath => "no_path",
        _ => "solver_failed",
    };
    let err = ControlError::new_err(format!("control update at t = {t} s: {e}"));
    match err.value(py).setattr("kind", kind) {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// A vector argument of exactly `N` finite entries, or a `ValueError` naming it.
fn vector<const N: usize>(name: &str, v: &[f64]) -> PyResult<[f64; N]> {
    if v.len() != N {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape ({N},), got {} entries",
            v.len()
        )));
    }
    let mut out = [0.0; N];
    for (k, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{name}[{k}] = {x}: must be finite"
            )));
        }
        out[k] = *x;
    }
    Ok(out)
}

/// A finite scalar argument, or a `ValueError` naming it.
fn finite(name: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(PyValueError::new_err(format!(
            "{name} = {v}: must be finite"
        )))
    }
}

fn state(q: &[f64], dphi: &[f64]) -> PyResult<State> {
    let q = vector::<5>("q", q)?;
    let dphi = vector::<2>("dphi", dphi)?;
    Ok(State {
        q: Vector5::from(q),
        dphi: Vector2::from(dphi),
    })
}

/// Locks a mutex, turning a poisoned lock (a panic in another thread) into an error.
fn lock<T>(m: &Mutex<T>) -> PyResult<MutexGuard<'_, T>> {
    m.lock()
        .map_err(|_| PyRuntimeError::new_err("internal state poisoned by an earlier panic"))
}

/// A recording as `(column names, number of rows, row-major little-endian f64 bytes)`,
/// the columns of `trajectory.csv` in its order.
fn recording_table(rec: &Recording) -> (Vec<String>, usize, Vec<u8>) {
    let header: Vec<String> = rec.csv_header().split(',').map(str::to_string).collect();
    let mut bytes = Vec::with_capacity(rec.samples.len() * header.len() * 8);
    for s in &rec.samples {
        let t = [s.t];
        let row = t
            .iter()
            .chain(&s.q)
            .chain(&s.dphi)
            .chain(&s.tau)
            .chain([&s.cost, &s.lyapunov])
            .chain(&s.s[..rec.n_sliding])
            .chain(&s.output_point);
        for v in row {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    (header, rec.samples.len(), bytes)
}

/// What a run gives Python: `(controller label, summary.json text, column names,
/// number of rows, row-major f64 bytes)`.
type RawRun = (String, String, Vec<String>, usize, Py<PyBytes>);

fn raw_run(
    py: Python<'_>,
    label: String,
    summary: &asgism_sim::Summary,
    rec: &Recording,
) -> PyResult<RawRun> {
    let json = serde_json::to_string(summary)
        .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the summary: {e}")))?;
    let (header, rows, bytes) = recording_table(rec);
    Ok((label, json, header, rows, PyBytes::new(py, &bytes).unbind()))
}

/// A validated scenario (see `scenarios/paper.toml` for every field).
#[pyclass(frozen, name = "Scenario", module = "asgism._native")]
struct PyScenario {
    inner: Scenario,
    /// Where it came from (a path, `<string>` or `built-in paper scenario`).
    origin: String,
}

fn params_dict<'py>(py: Python<'py>, p: &DiffDriveParams) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("m_c", p.m_c)?;
    d.set_item("m_w", p.m_w)?;
    d.set_item("i_c", p.i_c)?;
    d.set_item("i_w", p.i_w)?;
    d.set_item("i_m", p.i_m)?;
    d.set_item("d", p.d)?;
    d.set_item("l", p.l)?;
    d.set_item("r", p.r)?;
    Ok(d)
}

#[pymethods]
impl PyScenario {
    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// Where the scenario came from (a path, `<string>`, or the built-in paper scenario).
    #[getter]
    fn origin(&self) -> String {
        self.origin.clone()
    }
    /// The name of the scenario's controller, one of `controller_names()`.
    #[getter]
    fn controller(&self) -> String {
        self.inner.controller.label()
    }
    /// Dimension of the controller's sliding variable (0 for laws without one).
    #[getter]
    fn sliding_dim(&self) -> usize {
        self.inner.controller.sliding_dim()
    }
    /// Look-ahead distance of the controller's output point (m; 0 for the axle midpoint).
    #[getter]
    fn output_lookahead(&self) -> f64 {
        self.inner.controller.output_lookahead()
    }
    /// The effective scenario as TOML (what `asgism run` writes as `scenario.toml`).
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.inner.file)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the scenario: {e}")))
    }
    /// The same scenario with `--set`-style overrides `[(dotted.key, value text), ...]`.
    fn with_overrides(&self, py: Python<'_>, overrides: Vec<(String, String)>) -> PyResult<Self> {
        let text = self.to_toml()?;
        let inner = scenario::from_str(&text, &self.origin, &overrides).map_err(|e| {
            // A line:column would point into the effective scenario's text, not into
            // the original file: drop it.
            let e = match e {
                SimScenarioError::Invalid {
                    file,
                    field,
                    value,
                    message,
                } => SimScenarioError::Invalid {
                    file: split_location(&file).0,
                    field,
                    value,
                    message,
                },
                other => other,
            };
            scenario_error(py, &e)
        })?;
        Ok(PyScenario {
            inner,
            origin: self.origin.clone(),
        })
    }
    /// The same scenario with another controller (one of `controller_names()`).
    fn with_controller(&self, py: Python<'_>, name: &str) -> PyResult<Self> {
        let inner = self
            .inner
            .with_controller(name)
            .map_err(|e| scenario_error(py, &e))?;
        Ok(PyScenario {
            inner,
            origin: self.origin.clone(),
        })
    }
    /// The initial state `(q, dphi)`: at rest at the start pose.
    fn initial_state(&self) -> (Vec<f64>, Vec<f64>) {
        let s = self.inner.initial_state();
        (
            s.q.iter().copied().collect(),
            s.dphi.iter().copied().collect(),
        )
    }
    /// The controller's nominal vehicle parameters (`[vehicle]`), SI units.
    fn nominal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, &self.inner.nominal)
    }
    /// The true plant parameters (`[vehicle]` overridden by `[plant]`), SI units.
    fn plant<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, &self.inner.plant)
    }
    /// The unmodelled effects of the plant and the sensor (`docs/effects.md`): a dict
    /// with `hysteresis` (`k`, `alpha`, `a`, `beta`, `gamma`, `n`), `friction`
    /// (`coulomb`, `breakaway`, `stribeck_speed`, `viscous`, `width`), `actuator`
    /// (`time_constant`, `rate_limit`, None when unlimited) and `encoder` (`counts`,
    /// `pose`), each None when the scenario has no such table.
    fn effects<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let e = &self.inner.effects;
        let d = PyDict::new(py);
        match e.hysteresis {
            Some(h) => {
                let t = PyDict::new(py);
                t.set_item("k", h.k)?;
                t.set_item("alpha", h.alpha)?;
                t.set_item("a", h.a)?;
                t.set_item("beta", h.beta)?;
                t.set_item("gamma", h.gamma)?;
                t.set_item("n", h.n)?;
                d.set_item("hysteresis", t)?;
            }
            None => d.set_item("hysteresis", py.None())?,
        }
        match e.friction {
            Some(f) => {
                let t = PyDict::new(py);
                t.set_item("coulomb", f.coulomb)?;
                t.set_item("breakaway", f.breakaway)?;
                t.set_item("stribeck_speed", f.stribeck_speed)?;
                t.set_item("viscous", f.viscous)?;
                t.set_item("width", f.width)?;
                d.set_item("friction", t)?;
            }
            None => d.set_item("friction", py.None())?,
        }
        match e.actuator {
            Some(a) => {
                let t = PyDict::new(py);
                t.set_item("time_constant", a.time_constant)?;
                t.set_item("rate_limit", a.rate_limit)?;
                d.set_item("actuator", t)?;
            }
            None => d.set_item("actuator", py.None())?,
        }
        match self.inner.encoder {
            Some(enc) => {
                let t = PyDict::new(py);
                t.set_item("counts", enc.counts)?;
                t.set_item(
                    "pose",
                    match enc.pose {
                        PoseSource::DeadReckoning => "dead-reckoning",
                        PoseSource::Exact => "exact",
                    },
                )?;
                d.set_item("encoder", t)?;
            }
            None => d.set_item("encoder", py.None())?,
        }
        Ok(d)
    }
    /// Timing: `duration`, `dt`, `control_period`, `steps_per_control`,
    /// `record_period`, `record_every`, `divergence_bound`, `torque_limit` (None when
    /// unlimited), `stop_at_goal`.
    fn sim<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.sim;
        let d = PyDict::new(py);
        d.set_item("duration", s.duration)?;
        d.set_item("dt", s.dt)?;
        d.set_item("control_period", s.control_period())?;
        d.set_item("steps_per_control", s.steps_per_control)?;
        d.set_item("record_period", s.dt * self.inner.record_every as f64)?;
        d.set_item("record_every", self.inner.record_every)?;
        d.set_item("divergence_bound", s.divergence_bound)?;
        d.set_item("torque_limit", s.torque_limit)?;
        d.set_item("stop_at_goal", self.inner.stop_at_goal)?;
        Ok(d)
    }
    /// Start, goal and obstacles: `start` (x, y), `start_heading`, `goal`,
    /// `goal_tolerance`, `footprint_radius` and `obstacles`, a list of dicts with `kind`
    /// (`ellipse`: `center`, `a` with the forbidden area `(p−c)ᵀA(p−c) ≤ 1 − chi`;
    /// `circle`: `center`, `radius`; `polygon`: `vertices`, counter-clockwise) and `chi`;
    /// a `[map]` is listed as its rectangles of blocked cells (polygons, `chi` 0).
    fn scene<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.inner.scene;
        let d = PyDict::new(py);
        d.set_item("start", (s.start.x, s.start.y))?;
        d.set_item("start_heading", s.start_heading)?;
        d.set_item("goal", (s.goal.x, s.goal.y))?;
        d.set_item("goal_tolerance", s.goal_tolerance)?;
        d.set_item("footprint_radius", s.footprint_radius)?;
        let mut parts = Vec::new();
        for o in s.obstacles() {
            o.for_each_part(&mut |part| parts.push(*part));
        }
        let mut obstacles = Vec::new();
        for o in &parts {
            let od = PyDict::new(py);
            match o {
                Obstacle::Ellipse { center, a, chi } => {
                    od.set_item("kind", "ellipse")?;
                    od.set_item("center", (center.x, center.y))?;
                    od.set_item("a", ((a[(0, 0)], a[(0, 1)]), (a[(1, 0)], a[(1, 1)])))?;
                    od.set_item("chi", *chi)?;
                }
                Obstacle::Circle {
                    center,
                    radius,
                    chi,
                } => {
                    od.set_item("kind", "circle")?;
                    od.set_item("center", (center.x, center.y))?;
                    od.set_item("radius", *radius)?;
                    od.set_item("chi", *chi)?;
                }
                Obstacle::Polygon(p) => {
                    od.set_item("kind", "polygon")?;
                    let v: Vec<(f64, f64)> = p.vertex_slice().iter().map(|v| (v.x, v.y)).collect();
                    od.set_item("vertices", v)?;
                    od.set_item("chi", p.chi)?;
                }
                Obstacle::Map(_) => unreachable!("a map is listed by its parts"),
            }
            obstacles.push(od);
        }
        d.set_item("obstacles", obstacles)?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, controller={:?}, origin={:?})",
            self.inner.name,
            self.inner.controller.label(),
            self.origin
        )
    }
}

/// Loads a scenario from a file (`is_path`) or from TOML text, with `--set`-style
/// overrides; `None` is the built-in paper scenario.
#[pyfunction]
#[pyo3(signature = (source, is_path, overrides))]
fn load_scenario(
    py: Python<'_>,
    source: Option<&str>,
    is_path: bool,
    overrides: Vec<(String, String)>,
) -> PyResult<PyScenario> {
    let (origin, r) = match source {
        None => {
            let origin = "built-in paper scenario".to_string();
            let r = scenario::from_str(scenario::PAPER_TOML, &origin, &overrides);
            (origin, r)
        }
        Some(p) if is_path => (
            p.to_string(),
            scenario::load(std::path::Path::new(p), &overrides),
        ),
        Some(text) => {
            let origin = "<string>".to_string();
            let r = scenario::from_str(text, &origin, &overrides);
            (origin, r)
        }
    };
    let inner = r.map_err(|e| scenario_error(py, &e))?;
    Ok(PyScenario { inner, origin })
}

/// The names of every registered controller (`asgism_sim::controllers::names`).
#[pyfunction]
fn controller_names() -> Vec<&'static str> {
    controllers::names()
}

/// The controllers `asgism compare` runs by default, in its order
/// (`asgism_sim::controllers::compare_default`).
#[pyfunction]
fn compare_default() -> Vec<&'static str> {
    controllers::compare_default()
}

/// The text of the built-in paper scenario (`scenarios/paper.toml`).
#[pyfunction]
fn paper_toml() -> &'static str {
    scenario::PAPER_TOML
}

fn pick(py: Python<'_>, sc: &PyScenario, controller: Option<&str>) -> PyResult<Scenario> {
    match controller {
        None => Ok(sc.inner.clone()),
        Some(name) => sc
            .inner
            .with_controller(name)
            .map_err(|e| scenario_error(py, &e)),
    }
}

/// Runs a scenario (optionally with another controller) as `asgism run` does.
#[pyfunction(name = "run")]
#[pyo3(signature = (scenario, controller = None))]
fn run_py(py: Python<'_>, scenario: &PyScenario, controller: Option<&str>) -> PyResult<RawRun> {
    let sc = pick(py, scenario, controller)?;
    let r = py.detach(|| run(&sc, RunOptions::default()));
    raw_run(py, sc.controller.label(), &r.summary, &r.recording)
}

struct ControllerState {
    law: BoxedController,
    started: bool,
}

/// A controller of a scenario, closed around any plant by the caller.
#[pyclass(frozen, name = "Controller", module = "asgism._native")]
struct PyController {
    state: Mutex<ControllerState>,
    name: String,
    sliding_dim: usize,
    lookahead: f64,
}

impl PyController {
    fn diag(&self) -> PyResult<Diagnostics> {
        Ok(lock(&self.state)?.law.diagnostics())
    }
}

#[pymethods]
impl PyController {
    /// The scenario's controller, or the named one (see `controller_names()`).
    #[new]
    #[pyo3(signature = (scenario, kind = None))]
    fn new(py: Python<'_>, scenario: &PyScenario, kind: Option<&str>) -> PyResult<Self> {
        let sc = pick(py, scenario, kind)?;
        Ok(PyController {
            state: Mutex::new(ControllerState {
                law: sc.controller(),
                started: false,
            }),
            name: sc.controller.label(),
            sliding_dim: sc.controller.sliding_dim(),
            lookahead: sc.controller.output_lookahead(),
        })
    }
    /// The controller's name.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }
    /// Whether `reset` has been called.
    #[getter]
    fn started(&self) -> PyResult<bool> {
        Ok(lock(&self.state)?.started)
    }
    /// Dimension of the sliding variable (0 for laws without one).
    #[getter]
    fn sliding_dim(&self) -> usize {
        self.sliding_dim
    }
    /// Look-ahead distance of the output point (m).
    #[getter]
    fn output_lookahead(&self) -> f64 {
        self.lookahead
    }
    /// Starts the law at `t0` from the measured `q` (5) and `dphi` (2).
    fn reset(&self, t0: f64, q: Vec<f64>, dphi: Vec<f64>) -> PyResult<()> {
        let t0 = finite("t0", t0)?;
        let s = state(&q, &dphi)?;
        let mut st = lock(&self.state)?;
        st.law.reset(t0, &s);
        st.started = true;
        Ok(())
    }
    /// One control update at `t`: the torques `(τ_R, τ_L)` (N m).
    fn update(&self, py: Python<'_>, t: f64, q: Vec<f64>, dphi: Vec<f64>) -> PyResult<(f64, f64)> {
        let t = finite("t", t)?;
        let s = state(&q, &dphi)?;
        let mut st = lock(&self.state)?;
        if !st.started {
            return Err(PyRuntimeError::new_err(
                "Controller.update called before Controller.reset",
            ));
        }
        match st.law.update(t, &s) {
            Ok(u) => Ok((u.x, u.y)),
            Err(e) => Err(control_error(py, t, e)),
        }
    }
    /// Diagnostics of the last update: `s` (the first `n` entries), `n`, `cost`
    /// (F(δ_t) at the output point), `gain` (k_t), `lyapunov` (½‖s‖²).
    #[getter]
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = self.diag()?;
        let out = PyDict::new(py);
        out.set_item("s", d.s[..d.n].to_vec())?;
        out.set_item("n", d.n)?;
        out.set_item("cost", d.cost)?;
        out.set_item("gain", d.gain)?;
        out.set_item("lyapunov", d.lyapunov())?;
        Ok(out)
    }
}

/// The native module `asgism._native`.
#[pymodule]
#[pyo3(name = "_native")]
fn asgism_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ControlError", py.get_type::<ControlError>())?;
    m.add_class::<PyScenario>()?;
    m.add_class::<PyController>()?;
    m.add_class::<PyPlant>()?;
    m.add_class::<PyMonitor>()?;
    m.add_class::<PySensor>()?;
    m.add_function(wrap_pyfunction!(load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(controller_names, m)?)?;
    m.add_function(wrap_pyfunction!(compare_default, m)?)?;
    m.add_function(wrap_pyfunction!(paper_toml, m)?)?;
    m.add_function(wrap_pyfunction!(run_py, m)?)?;
    Ok(())
}
