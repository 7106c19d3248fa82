//! `asgism.Monitor`: the recording and the metrics of a closed loop run outside Rust
//! (e.g. on MuJoCo), replayed through the Rust run's observers.

use super::*;

/// Collects the steps of a closed loop run outside Rust (e.g. on MuJoCo) and gives
/// them the Rust run's recording and metrics.
#[pyclass(frozen, name = "Monitor", module = "asgism._native")]
pub(crate) struct PyMonitor {
    scenario: Scenario,
    record_every: usize,
    steps: Mutex<Vec<Step>>,
}

#[pymethods]
impl PyMonitor {
    /// A monitor for `scenario`'s controller, recording one step in `record_every`.
    #[new]
    fn new(scenario: &PyScenario, record_every: usize) -> PyResult<Self> {
        if record_every == 0 {
            return Err(PyValueError::new_err("record_every must be ≥ 1"));
        }
        Ok(PyMonitor {
            scenario: scenario.inner.clone(),
            record_every,
            steps: Mutex::new(Vec::new()),
        })
    }
    /// Records the step from `t` over `dt` (0 for the final state) with the true `q`,
    /// `dphi`, the applied `tau`, whether the controller was updated at this step, and
    /// the controller's diagnostics. Returns whether the run should stop (the scenario
    /// stops at the goal and the axle midpoint is within the goal tolerance).
    #[pyo3(signature = (t, dt, q, dphi, tau, control_update, controller = None))]
    fn observe(
        &self,
        t: f64,
        dt: f64,
        q: Vec<f64>,
        dphi: Vec<f64>,
        tau: Vec<f64>,
        control_update: bool,
        controller: Option<PyRef<'_, PyController>>,
    ) -> PyResult<bool> {
        // Non-finite states are recorded as they are: they end a run with a status.
        if q.len() != 5 || dphi.len() != 2 || tau.len() != 2 {
            return Err(PyValueError::new_err(
                "q, dphi and tau must have 5, 2 and 2 entries",
            ));
        }
        let diag = match controller {
            Some(c) => c.diag()?,
            None => Diagnostics::default(),
        };
        let mut steps = lock(&self.steps)?;
        // `t_i = i·dt`: the index counts the steps of positive length before this one.
        let index = steps.last().map_or(0, |l| l.index + (l.dt > 0.0) as usize);
        let st = State {
            q: Vector5::from_column_slice(&q),
            dphi: Vector2::from_column_slice(&dphi),
        };
        steps.push(Step {
            index,
            t,
            dt,
            state: st,
            tau: Vector2::from_column_slice(&tau),
            control_update,
            diag,
            update_ns: 0,
        });
        let sc = &self.scenario.scene;
        let dist = (Vector2::new(q[0], q[1]) - sc.goal).norm();
        Ok(self.scenario.stop_at_goal && dist <= sc.goal_tolerance)
    }
    /// Number of steps observed.
    fn __len__(&self) -> PyResult<usize> {
        Ok(lock(&self.steps)?.len())
    }
    /// The recording and summary of the observed steps, for a run that ended with
    /// `status` (a `summary.json` status name) at `t` (None when completed).
    #[pyo3(signature = (status, t = None))]
    fn finish(&self, py: Python<'_>, status: &str, t: Option<f64>) -> PyResult<RawRun> {
        let tt = t.unwrap_or(f64::NAN);
        let st = match status {
            "completed" => RunStatus::Completed,
            "stopped" => RunStatus::Stopped { t: tt },
            "non_finite" => RunStatus::NonFinite { t: tt },
            "diverged" => RunStatus::Diverged { t: tt },
            "singular" => RunStatus::ControlFailed {
                t: tt,
                error: CoreControlError::Singular,
            },
            "infeasible" => RunStatus::ControlFailed {
                t: tt,
                error: CoreControlError::Infeasible,
            },
            "no_path" => RunStatus::ControlFailed {
                t: tt,
                error: CoreControlError::NoPath,
            },
            "control_failed" => RunStatus::ControlFailed {
                t: tt,
                error: CoreControlError::NonFinite,
            },
            other => {
                return Err(PyValueError::new_err(format!(
                    "status {other:?}: must be one of completed, stopped, non_finite, \
                     diverged, singular, infeasible, no_path, control_failed"
                )))
            }
        };
        let sc = &self.scenario;
        let steps = lock(&self.steps)?;
        let mut metrics = Metrics::new(&sc.scene);
        metrics.stop_at_goal = sc.stop_at_goal;
        let mut rec = Recorder::new(
            sc.controller.sliding_dim(),
            sc.controller.output_lookahead(),
            self.record_every,
            steps.len() / self.record_every + 2,
        );
        for s in steps.iter() {
            let _ = metrics.on_step(s);
            let _ = rec.on_step(s);
        }
        let summary = metrics.summary(&st);
        raw_run(py, sc.controller.label(), &summary, &rec.recording)
    }
}
