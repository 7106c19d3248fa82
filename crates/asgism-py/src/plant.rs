//! `asgism.Plant`: the scenario's true plant (the reduced dynamics (28) with the
//! unmodelled effects and the disturbance) stepped from Python by the same RK4 as a
//! Rust run, measured through the scenario's measurement chain.

use super::*;
use crate::sensor::ChainTemplate;

struct PlantState {
    /// The extended state `(q, φ̇, z_R, z_L, τ_a,R, τ_a,L)`; with every effect off only
    /// its first 7 entries move, by the plain reduced-model RK4 step.
    x: ExtStateVector,
    t_base: f64,
    n: u64,
    dt: f64,
    /// The scenario's measurement chain (encoders, noise, estimator; the CLI's
    /// `Scenario::sensor`), started at the last reset's state (None = exact).
    sensor: Option<MeasurementChain>,
}

impl PlantState {
    fn t(&self) -> f64 {
        if self.n == 0 {
            self.t_base
        } else {
            self.t_base + self.n as f64 * self.dt
        }
    }
}

/// The scenario's plant: true parameters, disturbance, unmodelled effects, actuator
/// saturation, RK4; and the scenario's sensor.
#[pyclass(frozen, name = "Plant", module = "asgism._native")]
pub(crate) struct PyPlant {
    plant: Plant<Disturbance>,
    effects: Effects,
    /// The scenario's measurement chain as built for its start (each reset takes a
    /// fresh copy with the encoders started at the reset's state).
    chain: ChainTemplate,
    torque_limit: Option<f64>,
    initial: State,
    state: Mutex<PlantState>,
}

impl PyPlant {
    /// The state after a reset to `x0` at `t`: the effects at rest (`z = 0`,
    /// `τ_a = 0`), the encoders started at `x0`.
    fn fresh(&self, x0: &State, t: f64) -> PlantState {
        PlantState {
            x: core_effects::extend(&x0.to_vector()),
            t_base: t,
            n: 0,
            dt: 0.0,
            sensor: self.chain.fresh(x0),
        }
    }

    /// The reduced state `(q, φ̇)`.
    fn reduced(st: &PlantState) -> State {
        core_effects::reduced(&st.x)
    }
}

#[pymethods]
impl PyPlant {
    /// The plant of a scenario, at rest at the start pose, `t = 0`.
    #[new]
    fn new(scenario: &PyScenario) -> Self {
        let sc = &scenario.inner;
        let initial = sc.initial_state();
        let mut p = PyPlant {
            plant: sc.plant(),
            effects: sc.effects,
            chain: ChainTemplate::new(sc),
            torque_limit: sc.sim.torque_limit,
            initial,
            state: Mutex::new(PlantState {
                x: core_effects::extend(&initial.to_vector()),
                t_base: 0.0,
                n: 0,
                dt: 0.0,
                sensor: None,
            }),
        };
        let fresh = p.fresh(&initial, 0.0);
        *p.state.get_mut().unwrap_or_else(|e| e.into_inner()) = fresh;
        p
    }
    /// Sets the state (default: the scenario's initial state) and the time.
    #[pyo3(signature = (q = None, dphi = None, t = 0.0))]
    fn reset(&self, q: Option<Vec<f64>>, dphi: Option<Vec<f64>>, t: f64) -> PyResult<()> {
        let t = finite("t", t)?;
        let q = match q {
            Some(q) => Vector5::from(vector::<5>("q", &q)?),
            None => self.initial.q,
        };
        let dphi = match dphi {
            Some(d) => Vector2::from(vector::<2>("dphi", &d)?),
            None => self.initial.dphi,
        };
        let fresh = self.fresh(&State { q, dphi }, t);
        *lock(&self.state)? = fresh;
        Ok(())
    }
    /// One RK4 step of `dt` from the current time with the torque `tau` (N m) held,
    /// after the scenario's actuator saturation; the time advances to `t + dt`
    /// (computed as `t_0 + k·dt` over a run of equal steps, as in a Rust run).
    fn step(&self, tau: Vec<f64>, dt: f64) -> PyResult<()> {
        let tau = vector::<2>("tau", &tau)?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "dt = {dt}: must be a finite number > 0 (s)"
            )));
        }
        let mut tau = Vector2::from(tau);
        if let Some(l) = self.torque_limit {
            tau = tau.map(|v| v.clamp(-l, l));
        }
        let mut st = lock(&self.state)?;
        // The measurement chain's observer knows the torque commanded (after the
        // saturation), as `simulate` tells it.
        if let Some(c) = st.sensor.as_mut() {
            c.command(&tau);
        }
        if st.dt != dt {
            st.t_base = st.t();
            st.n = 0;
            st.dt = dt;
        }
        let t = st.t();
        if self.effects.is_none() {
            // The 7-state path of a run without effects, bit for bit.
            let x7 = st.x.fixed_rows::<7>(0).into_owned();
            let x7 = rk4_step(&self.plant, t, &x7, &tau, dt);
            st.x.fixed_rows_mut::<7>(0).copy_from(&x7);
        } else {
            st.x = rk4_step_with(&self.plant, &self.effects, t, &st.x, &tau, dt);
        }
        st.n += 1;
        Ok(())
    }
    /// Current time (s).
    #[getter]
    fn t(&self) -> PyResult<f64> {
        Ok(lock(&self.state)?.t())
    }
    /// Current `q = (x_a, y_a, θ, φ_R, φ_L)` (the true state).
    #[getter]
    fn q(&self) -> PyResult<Vec<f64>> {
        Ok(lock(&self.state)?.x.as_slice()[..5].to_vec())
    }
    /// Current wheel rates `(φ̇_R, φ̇_L)` (the true state).
    #[getter]
    fn dphi(&self) -> PyResult<Vec<f64>> {
        Ok(lock(&self.state)?.x.as_slice()[5..7].to_vec())
    }
    /// Bouc–Wen internal variables `(z_R, z_L)` (rad; 0 without hysteresis).
    #[getter]
    fn hysteresis_state(&self) -> PyResult<(f64, f64)> {
        let st = lock(&self.state)?;
        Ok((st.x[core_effects::Z], st.x[core_effects::Z + 1]))
    }
    /// The torque the actuators apply now under the command `tau` (N m, after the
    /// saturation): the lagged torque with `[plant.actuator]`, else `tau` itself.
    fn applied_torque(&self, tau: Vec<f64>) -> PyResult<(f64, f64)> {
        let mut tau = Vector2::from(vector::<2>("tau", &tau)?);
        if let Some(l) = self.torque_limit {
            tau = tau.map(|v| v.clamp(-l, l));
        }
        let st = lock(&self.state)?;
        let a = self.effects.applied_torque(&st.x, &tau);
        Ok((a.x, a.y))
    }
    /// What the controller measures now, `(q, dphi)`: the scenario's measurement chain
    /// at the current time, as a Rust run takes it at each control update. With
    /// `[sensors.encoder]` the quantised wheel angles, the dead-reckoned (or exact)
    /// pose and the wheel rates of `[sensors.estimator]` (the recommended observer when
    /// none is named; `backward-difference`: the difference of the counts since the
    /// previous `measure`, 0 at the first), told the torque of the last `step`;
    /// `[sensors.noise]` on the readings; a second call at the same time gives the same
    /// reading. Without encoders or noise, the exact state.
    fn measure(&self) -> PyResult<(Vec<f64>, Vec<f64>)> {
        let mut guard = lock(&self.state)?;
        let st = &mut *guard;
        let t = st.t();
        let s = Self::reduced(st);
        let m = match st.sensor.as_mut() {
            Some(e) => e.measure(t, &s),
            None => s,
        };
        Ok((
            m.q.iter().copied().collect(),
            m.dphi.iter().copied().collect(),
        ))
    }
    /// Actuator saturation (N m), None when unlimited.
    #[getter]
    fn torque_limit(&self) -> Option<f64> {
        self.torque_limit
    }
    /// The disturbance `F̄(t, q, q̇)` (N m at the wheels) of the reduced dynamics (28),
    /// for the generalised velocity `qdot` (5) measured on any plant.
    fn disturbance_force(
        &self,
        t: f64,
        q: Vec<f64>,
        dphi: Vec<f64>,
        qdot: Vec<f64>,
    ) -> PyResult<(f64, f64)> {
        let t = finite("t", t)?;
        let s = state(&q, &dphi)?;
        let qd = Vector5::from(vector::<5>("qdot", &qdot)?);
        let f = self.plant.disturbance.force(t, &s, &qd);
        Ok((f.x, f.y))
    }
    /// The reduced-model derivative `(q̇, φ̈)` (7) at `(t, q, dphi)` with `tau` held
    /// (no saturation). Refused (ValueError) when the scenario has an effect table:
    /// the plant's state then has internal variables this signature cannot carry.
    fn derivative(&self, t: f64, q: Vec<f64>, dphi: Vec<f64>, tau: Vec<f64>) -> PyResult<Vec<f64>> {
        if !self.effects.is_none() {
            return Err(PyValueError::new_err(
                "Plant.derivative: the scenario has [plant.hysteresis], [plant.friction] or \
                 [plant.actuator], whose internal state (z, τ_a) this reduced-model \
                 derivative does not carry; use Plant.step",
            ));
        }
        let t = finite("t", t)?;
        let s = state(&q, &dphi)?;
        let tau = Vector2::from(vector::<2>("tau", &tau)?);
        Ok(self
            .plant
            .derivative(t, &s.to_vector(), &tau)
            .iter()
            .copied()
            .collect())
    }
}
