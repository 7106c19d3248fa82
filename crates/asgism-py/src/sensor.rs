//! `asgism.Sensor`: the scenario's measurement chain (encoders, noise, wheel-rate
//! estimator) on its own, for a plant stepped outside Rust (e.g. MuJoCo's vehicle in
//! `asgism.mujoco.cosimulate`): the same chain `asgism run` and `asgism.Plant` read
//! the state through, fed a true state from anywhere.

use super::*;

/// The scenario's measurement chain as a standalone object: `measure(t, q, dphi)`
/// gives what the controller reads of a true state, `command(tau)` tells the
/// estimator the torque held over the control period (as a Rust run does after each
/// update). Without `[sensors.encoder]` and `[sensors.noise]` it passes the state
/// through unchanged.
#[pyclass(frozen, name = "Sensor", module = "asgism._native")]
pub(crate) struct PySensor {
    template: ChainTemplate,
    chain: Mutex<Option<MeasurementChain>>,
}

/// A scenario's measurement chain as built for its start, restarted at any state:
/// what `asgism.Plant` and `asgism.Sensor` both reset from.
pub(crate) struct ChainTemplate {
    encoder: Option<EncoderSpec>,
    nominal: DiffDriveParams,
    /// The chain as built for the scenario's start (`None`: exact measurements).
    chain: Option<MeasurementChain>,
}

impl ChainTemplate {
    /// The chain of `sc` (`Scenario::sensor`).
    pub(crate) fn new(sc: &Scenario) -> Self {
        ChainTemplate {
            encoder: sc.encoder,
            nominal: sc.nominal,
            chain: sc.sensor(),
        }
    }
    /// A fresh copy of the chain with the encoders started at `x0` (their zero is its
    /// wheel angles), the estimator and the noise from their start.
    pub(crate) fn fresh(&self, x0: &State) -> Option<MeasurementChain> {
        self.chain.clone().map(|mut c| {
            c.encoder = self
                .encoder
                .map(|e| EncoderSensor::new(e, &self.nominal, x0));
            c
        })
    }
}

#[pymethods]
impl PySensor {
    /// The measurement chain of `scenario` (`[sensors.encoder]`, `[sensors.estimator]`
    /// on the nominal model, `[sensors.noise]` with its seed), started at the
    /// scenario's initial state.
    #[new]
    fn new(scenario: &PyScenario) -> Self {
        let template = ChainTemplate::new(&scenario.inner);
        PySensor {
            chain: Mutex::new(template.chain.clone()),
            template,
        }
    }
    /// Whether the chain changes anything (encoders or noise); False: `measure`
    /// returns the state it is given.
    #[getter]
    fn active(&self) -> bool {
        self.template.chain.is_some()
    }
    /// Restarts the chain: the encoders count from the true state `(q, dphi)` (their
    /// zero is its wheel angles), the estimator and the noise start over.
    fn reset(&self, q: Vec<f64>, dphi: Vec<f64>) -> PyResult<()> {
        let x0 = state(&q, &dphi)?;
        *lock(&self.chain)? = self.template.fresh(&x0);
        Ok(())
    }
    /// What the controller reads at time `t` (s) of the true state `(q, dphi)`:
    /// `(q, dphi)` measured (quantised wheel angles, the dead-reckoned or exact pose,
    /// the estimator's wheel rates, the noise). Call it once per control update, in
    /// time order, as a Rust run does.
    fn measure(&self, t: f64, q: Vec<f64>, dphi: Vec<f64>) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let t = finite("t", t)?;
        let s = state(&q, &dphi)?;
        let m = match lock(&self.chain)?.as_mut() {
            Some(c) => c.measure(t, &s),
            None => s,
        };
        Ok((
            m.q.iter().copied().collect(),
            m.dphi.iter().copied().collect(),
        ))
    }
    /// Tells the estimator the torque `tau` (N m, after the saturation) commanded for
    /// the coming control period.
    fn command(&self, tau: Vec<f64>) -> PyResult<()> {
        let tau = Vector2::from(vector::<2>("tau", &tau)?);
        if let Some(c) = lock(&self.chain)?.as_mut() {
            c.command(&tau);
        }
        Ok(())
    }
}
