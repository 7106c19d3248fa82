//! Building the plant and controller of a [`Scenario`] and running it.

use crate::encoder::EncoderSensor;
use crate::integrate::PlantWithEffects;
use crate::metrics::Summary;
use crate::record::{Recorder, Recording};
use crate::scenario::{ControllerSpec, Scenario};
use crate::sensing::{MeasurementChain, NoisySensor};
use crate::simulation::{simulate, Observer, PerfectSensor, RunStatus, Sensor, Step, Timing};
use asgism_core::{Controller, Disturbance, EstimatorKind, Plant, State, WheelRateEstimator};
use std::ops::ControlFlow;

/// A boxed controller, as built from a scenario.
pub type BoxedController = Box<dyn Controller + Send>;

impl Scenario {
    /// The plant: true parameters and disturbance.
    pub fn plant(&self) -> Plant<Disturbance> {
        Plant {
            params: self.plant,
            disturbance: self.disturbance,
        }
    }

    /// The plant with its unmodelled effects (`None` when every effect is off: then the
    /// plain [`Scenario::plant`] is integrated, as before the effects existed).
    pub fn plant_with_effects(&self) -> Option<PlantWithEffects<Disturbance>> {
        (!self.effects.is_none()).then(|| PlantWithEffects {
            plant: self.plant(),
            effects: self.effects,
        })
    }

    /// The scenario's own measurement chain: the encoders of `[sensors.encoder]`, the
    /// estimator of `[sensors.estimator]` on the nominal model, the noise of
    /// `[sensors.noise]` (`None` = exact measurements). See [`crate::sensing`].
    pub fn sensor(&self) -> Option<MeasurementChain> {
        if self.encoder.is_none() && self.noise.is_none() {
            return None;
        }
        let chain = MeasurementChain::new(
            self.encoder
                .map(|e| EncoderSensor::new(e, &self.nominal, &self.initial_state())),
            // The encoders report the backward difference themselves (and its rate
            // channel carries the noise): no estimator stage for it.
            self.estimator
                .filter(|k| *k != EstimatorKind::BackwardDifference)
                .map(|k| {
                    let e = WheelRateEstimator::new(k, self.nominal);
                    match self.encoder {
                        Some(enc) if self.chain.interval_innovation => {
                            e.with_quantum(enc.resolution())
                        }
                        _ => e,
                    }
                }),
            self.noise
                .map(|(sigma, seed)| NoisySensor::new(seed, sigma)),
        );
        Some(if self.chain.odometry_on_estimate {
            chain
        } else {
            chain.with_counted_odometry()
        })
    }

    /// The initial state (at rest at the start pose).
    pub fn initial_state(&self) -> State {
        State::at_rest(
            self.scene.start.x,
            self.scene.start.y,
            self.scene.start_heading,
        )
    }

    /// The controller, with the nominal model.
    pub fn controller(&self) -> BoxedController {
        build_controller(&self.controller, self)
    }
}

/// Builds a controller for a scenario (the scenario's own or another spec).
pub fn build_controller(spec: &ControllerSpec, sc: &Scenario) -> BoxedController {
    spec.build(sc)
}

/// The result of one run.
#[derive(Clone, Debug)]
pub struct RunResult {
    /// How it ended.
    pub status: RunStatus,
    /// Recorded samples.
    pub recording: Recording,
    /// Metrics.
    pub summary: Summary,
}

/// Options of [`run`].
pub struct RunOptions<'a> {
    /// Whether to record samples (metrics are always computed).
    pub record: bool,
    /// Measure controller update times.
    pub timing: Timing,
    /// Called with the simulated time every ~1 % of the run.
    pub progress: Option<&'a mut dyn FnMut(f64)>,
    /// Sensor (default: the scenario's own, [`Scenario::sensor`], else perfect).
    pub sensor: Option<&'a mut dyn Sensor>,
    /// Controller to use instead of the scenario's.
    pub controller: Option<BoxedController>,
    /// One more observer of every step, after the recorder and the metrics; a
    /// `Break` ends the run there (the summary is then that of the steps done), e.g.
    /// the web server's cancel and deadline check.
    pub observer: Option<&'a mut dyn Observer>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions {
            record: true,
            timing: Timing::Off,
            progress: None,
            sensor: None,
            controller: None,
            observer: None,
        }
    }
}

struct Progress<'a> {
    every: usize,
    f: Option<&'a mut dyn FnMut(f64)>,
}

impl Observer for Progress<'_> {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        if let Some(f) = self.f.as_mut() {
            if step.index.is_multiple_of(self.every) {
                f(step.t);
            }
        }
        ControlFlow::Continue(())
    }
}

struct MaybeRecorder(Option<Recorder>);

/// [`RunOptions::observer`], if any.
struct Extra<'a>(Option<&'a mut dyn Observer>);

impl Observer for Extra<'_> {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        match self.0.as_mut() {
            Some(o) => o.on_step(step),
            None => ControlFlow::Continue(()),
        }
    }
}

impl Observer for MaybeRecorder {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        match self.0.as_mut() {
            Some(r) => r.on_step(step),
            None => ControlFlow::Continue(()),
        }
    }
}

/// Runs a scenario to its horizon.
pub fn run(sc: &Scenario, opts: RunOptions<'_>) -> RunResult {
    let plant = sc.plant();
    let mut controller = opts.controller.unwrap_or_else(|| sc.controller());
    let n = sc.sim.n_steps();
    let rec = opts.record.then(|| {
        Recorder::new(
            sc.controller.sliding_dim(),
            sc.controller.output_lookahead(),
            sc.record_every,
            n / sc.record_every + 2,
        )
    });
    let mut metrics = sc.metrics();
    let mut obs = (
        (
            (
                MaybeRecorder(rec),
                Progress {
                    every: (n / 100).max(1),
                    f: opts.progress,
                },
            ),
            &mut metrics,
        ),
        Extra(opts.observer),
    );
    let mut perfect = PerfectSensor;
    let mut own = sc.sensor();
    let sensor: &mut dyn Sensor = match (opts.sensor, own.as_mut()) {
        (Some(s), _) => s,
        (None, Some(e)) => e,
        (None, None) => &mut perfect,
    };
    let x0 = sc.initial_state();
    let with = sc.plant_with_effects();
    let status = match &with {
        None => simulate(
            &plant,
            controller.as_mut(),
            sensor,
            &x0,
            &sc.sim,
            opts.timing,
            &mut obs,
        ),
        Some(p) => simulate(
            p,
            controller.as_mut(),
            sensor,
            &x0,
            &sc.sim,
            opts.timing,
            &mut obs,
        ),
    };
    let (((MaybeRecorder(rec), _), _), _) = obs;
    let summary = metrics.summary(&status);
    RunResult {
        status,
        recording: rec.map(|r| r.recording).unwrap_or_default(),
        summary,
    }
}
