//! The closed loop: plant, sampled-data controller, sensor and observers.
//!
//! Time runs on an integer step counter `t_i = i·dt`. The controller is updated every
//! `control_period / dt` steps and its torque held (zero-order hold) in between; the
//! plant is integrated with [`rk4_step`](crate::integrate::rk4_step) (or, with
//! unmodelled effects, over its extended state: [`Dynamics`]). Each step is shown to an
//! [`Observer`].

use crate::integrate::Dynamics;
pub use crate::status::RunStatus;
use asgism_core::{Controller, Diagnostics, State};
use nalgebra::Vector2;
use std::ops::ControlFlow;

/// Timing of a run (s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimConfig {
    /// Horizon (s).
    pub duration: f64,
    /// Integration step (s).
    pub dt: f64,
    /// Number of integration steps per control period (≥ 1).
    pub steps_per_control: usize,
    /// A state component beyond this magnitude ends the run as diverged.
    pub divergence_bound: f64,
    /// Actuator saturation `|τ_i| ≤ limit` applied by the plant (N m), if any.
    pub torque_limit: Option<f64>,
}

impl SimConfig {
    /// Number of integration steps to the horizon.
    pub fn n_steps(&self) -> usize {
        (self.duration / self.dt).round() as usize
    }
    /// Control period (s).
    pub fn control_period(&self) -> f64 {
        self.dt * self.steps_per_control as f64
    }
}

/// What the simulator shows an observer at each integration step (the state at `t`,
/// the torque applied over `[t, t + dt)`).
#[derive(Clone, Copy, Debug)]
pub struct Step {
    /// Step index `i` (`t = i·dt`).
    pub index: usize,
    /// Time (s).
    pub t: f64,
    /// Integration step (s).
    pub dt: f64,
    /// True plant state.
    pub state: State,
    /// Torque commanded over the step (after saturation); a plant with an actuator lag
    /// applies its filtered version.
    pub tau: Vector2<f64>,
    /// Whether the controller was updated at this step.
    pub control_update: bool,
    /// Controller diagnostics of the last update.
    pub diag: Diagnostics,
    /// Wall-clock nanoseconds of the control update at this step (0 if none).
    pub update_ns: u64,
}

/// Receives every step; may stop the run.
pub trait Observer {
    /// Called once per integration step, and once more for the final state with
    /// `dt = 0`.
    fn on_step(&mut self, step: &Step) -> ControlFlow<()>;
}

impl<A: Observer, B: Observer> Observer for (A, B) {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        let a = self.0.on_step(step);
        let b = self.1.on_step(step);
        if a.is_break() || b.is_break() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        (**self).on_step(step)
    }
}

/// What the controller measures of the true state.
pub trait Sensor {
    /// The measurement at time `t`.
    fn measure(&mut self, t: f64, state: &State) -> State;

    /// Told the torque the controller commanded at each update (after the simulator's
    /// saturation), before the plant is stepped: a model-based estimator's input. The
    /// default ignores it.
    fn command(&mut self, _tau: &Vector2<f64>) {}
}

/// Exact measurements (assumption 1 of the paper).
#[derive(Clone, Copy, Debug, Default)]
pub struct PerfectSensor;

impl Sensor for PerfectSensor {
    #[inline]
    fn measure(&mut self, _: f64, state: &State) -> State {
        *state
    }
}

/// Whether the wall-clock time of control updates is measured (costs two clock reads
/// per update).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timing {
    /// Measure update times.
    Measure,
    /// Do not.
    Off,
}

/// Runs the closed loop from `x0` at `t = 0` to the horizon.
///
/// The built-in paper scenario for 1 s, with an observer that counts the steps:
///
/// ```
/// use asgism_sim::scenario;
/// use asgism_sim::simulation::{simulate, Observer, PerfectSensor, RunStatus, Step, Timing};
/// use std::ops::ControlFlow;
///
/// struct Count(usize);
/// impl Observer for Count {
///     fn on_step(&mut self, _: &Step) -> ControlFlow<()> {
///         self.0 += 1;
///         ControlFlow::Continue(())
///     }
/// }
/// let mut sc = scenario::paper();
/// sc.sim.duration = 1.0;
/// let mut ctrl = sc.controller();
/// let mut steps = Count(0);
/// let status = simulate(&sc.plant(), ctrl.as_mut(), &mut PerfectSensor, &sc.initial_state(),
///                       &sc.sim, Timing::Off, &mut steps);
/// assert_eq!(status, RunStatus::Completed);
/// assert_eq!(steps.0, 1001); // t = 0, 1 ms, …, 1 s
/// ```
pub fn simulate<P, C, S, O>(
    plant: &P,
    controller: &mut C,
    sensor: &mut S,
    x0: &State,
    cfg: &SimConfig,
    timing: Timing,
    observer: &mut O,
) -> RunStatus
where
    P: Dynamics + ?Sized,
    C: Controller + ?Sized,
    S: Sensor + ?Sized,
    O: Observer + ?Sized,
{
    let n = cfg.n_steps();
    let dt = cfg.dt;
    let every = cfg.steps_per_control.max(1);
    let mut x = plant.initial(x0);
    controller.reset(0.0, &sensor.measure(0.0, x0));
    let mut tau = Vector2::zeros();
    let mut state = *x0;
    for i in 0..n {
        let t = i as f64 * dt;
        let mut update_ns = 0;
        let control_update = i.is_multiple_of(every);
        if control_update {
            let meas = sensor.measure(t, &state);
            let start = if timing == Timing::Measure {
                Some(std::time::Instant::now())
            } else {
                None
            };
            let r = controller.update(t, &meas);
            if let Some(s) = start {
                update_ns = s.elapsed().as_nanos() as u64;
            }
            match r {
                Ok(u) => {
                    tau = match cfg.torque_limit {
                        Some(l) => u.map(|v| v.clamp(-l, l)),
                        None => u,
                    };
                    sensor.command(&tau);
                }
                Err(error) => {
                    // Show the state the law failed on, so metrics and recording hold it.
                    let step = Step {
                        index: i,
                        t,
                        dt: 0.0,
                        state,
                        tau,
                        control_update: false,
                        diag: controller.diagnostics(),
                        update_ns,
                    };
                    let _ = observer.on_step(&step);
                    return RunStatus::ControlFailed { t, error };
                }
            }
        }
        let step = Step {
            index: i,
            t,
            dt,
            state,
            tau,
            control_update,
            diag: controller.diagnostics(),
            update_ns,
        };
        if observer.on_step(&step).is_break() {
            return RunStatus::Stopped { t };
        }
        x = plant.step(t, &x, &tau, dt);
        state = plant.reduced(&x);
        let t_next = (i + 1) as f64 * dt;
        if !state.is_finite() {
            return RunStatus::NonFinite { t: t_next };
        }
        if state
            .q
            .iter()
            .chain(state.dphi.iter())
            .any(|v| v.abs() > cfg.divergence_bound)
        {
            let step = Step {
                index: i + 1,
                t: t_next,
                dt: 0.0,
                state,
                tau,
                control_update: false,
                diag: controller.diagnostics(),
                update_ns: 0,
            };
            let _ = observer.on_step(&step);
            return RunStatus::Diverged { t: t_next };
        }
    }
    let t = n as f64 * dt;
    let step = Step {
        index: n,
        t,
        dt: 0.0,
        state,
        tau,
        control_update: false,
        diag: controller.diagnostics(),
        update_ns: 0,
    };
    let _ = observer.on_step(&step);
    RunStatus::Completed
}
