//! The robot node's logic, free of DDS: the scenario's plant (true parameters,
//! disturbance, unmodelled effects, actuator saturation, RK4), its sensor, and the
//! messages it publishes.
//!
//! [`SimCore`] advances the plant exactly as [`asgism_sim::simulation::simulate`]
//! does: integration steps `t_i = i·dt`, the torque held over a control period of
//! `steps_per_control` steps, the measurement taken at the period's start. Fed the
//! same torques, it gives the same trajectory bit for bit, which is what makes a
//! lock-step DDS run reproduce `asgism run`.

use crate::msg::{
    Clock, Header, JointState, Odometry, Point, Pose, PoseWithCovariance, Quaternion, Time,
};
use asgism_core::State;
use asgism_core::{Disturbance, Plant};
use asgism_sim::integrate::{Dynamics, PlantWithEffects};
use asgism_sim::metrics::Metrics;
use asgism_sim::record::Recorder;
use asgism_sim::simulation::Observer;
use asgism_sim::simulation::{PerfectSensor, RunStatus, Sensor, Step};
use asgism_sim::{Scenario, Summary};
use nalgebra::Vector2;
use std::ops::ControlFlow;

enum Integrated {
    Plain(Plant<Disturbance>, asgism_core::StateVector),
    Effects(
        PlantWithEffects<Disturbance>,
        <PlantWithEffects<Disturbance> as Dynamics>::X,
    ),
}

/// The simulated robot (see the module documentation).
pub struct SimCore {
    sc: Scenario,
    plant: Integrated,
    sensor: Box<dyn Sensor + Send>,
    /// Integration step index (`t = i·dt`).
    i: usize,
    state: State,
    recorder: Recorder,
    metrics_steps: Vec<Step>,
    status: Option<RunStatus>,
}

impl SimCore {
    /// The robot of a scenario, at rest at its start pose at `t = 0`.
    pub fn new(sc: Scenario) -> Self {
        let x0 = sc.initial_state();
        let plant = match sc.plant_with_effects() {
            None => Integrated::Plain(sc.plant(), sc.plant().initial(&x0)),
            Some(p) => {
                let x = p.initial(&x0);
                Integrated::Effects(p, x)
            }
        };
        let sensor: Box<dyn Sensor + Send> = match sc.sensor() {
            Some(e) => Box::new(e),
            None => Box::new(PerfectSensor),
        };
        let n = sc.sim.n_steps();
        let recorder = Recorder::new(
            sc.controller.sliding_dim(),
            sc.controller.output_lookahead(),
            sc.record_every,
            n / sc.record_every + 2,
        );
        SimCore {
            sc,
            plant,
            sensor,
            i: 0,
            state: x0,
            recorder,
            metrics_steps: Vec::new(),
            status: None,
        }
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.sc
    }

    /// Simulated time (s), `i·dt`.
    pub fn t(&self) -> f64 {
        self.i as f64 * self.sc.sim.dt
    }

    /// Simulated time (ns), the stamp of the messages.
    pub fn stamp(&self) -> Time {
        Time::from_seconds(self.t())
    }

    /// The true state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Whether the run is over (horizon reached, or the state diverged).
    pub fn done(&self) -> bool {
        self.status.is_some() || self.i >= self.sc.sim.n_steps()
    }

    /// What the controller measures now (the scenario's sensor).
    pub fn measure(&mut self) -> State {
        let t = self.t();
        self.sensor.measure(t, &self.state)
    }

    /// Holds the torque `tau` (N m, right then left; after the scenario's saturation)
    /// over one control period (or up to the horizon), recording each step.
    pub fn advance(&mut self, tau: [f64; 2]) {
        let cfg = self.sc.sim;
        let mut tau = Vector2::new(tau[0], tau[1]);
        if let Some(l) = cfg.torque_limit {
            tau = tau.map(|v| v.clamp(-l, l));
        }
        let every = cfg.steps_per_control.max(1);
        for k in 0..every {
            if self.done() {
                return;
            }
            let t = self.t();
            let step = Step {
                index: self.i,
                t,
                dt: cfg.dt,
                state: self.state,
                tau,
                control_update: k == 0,
                diag: Default::default(),
                update_ns: 0,
            };
            let _ = self.recorder.on_step(&step);
            self.metrics_steps.push(step);
            self.state = match &mut self.plant {
                Integrated::Plain(p, x) => {
                    *x = p.step(t, x, &tau, cfg.dt);
                    p.reduced(x)
                }
                Integrated::Effects(p, x) => {
                    *x = p.step(t, x, &tau, cfg.dt);
                    p.reduced(x)
                }
            };
            self.i += 1;
            let t = self.t();
            if !self.state.is_finite() {
                self.status = Some(RunStatus::NonFinite { t });
            } else if self
                .state
                .q
                .iter()
                .chain(self.state.dphi.iter())
                .any(|v| v.abs() > cfg.divergence_bound)
            {
                self.status = Some(RunStatus::Diverged { t });
            }
        }
    }

    /// The recording and summary of the run so far (the final state included), as
    /// `asgism run` computes them.
    pub fn finish(mut self) -> (asgism_sim::Recording, Summary) {
        let step = Step {
            index: self.i,
            t: self.t(),
            dt: 0.0,
            state: self.state,
            tau: self
                .metrics_steps
                .last()
                .map_or(Vector2::zeros(), |s| s.tau),
            control_update: false,
            diag: Default::default(),
            update_ns: 0,
        };
        let _ = self.recorder.on_step(&step);
        self.metrics_steps.push(step);
        let mut m = Metrics::new(&self.sc.scene);
        for s in &self.metrics_steps {
            if let ControlFlow::Break(()) = m.on_step(s) {
                break;
            }
        }
        let status = self.status.unwrap_or(RunStatus::Completed);
        let summary = m.summary(&status);
        (self.recorder.recording, summary)
    }
}

/// `/joint_states` of a measurement: the two wheels, right then left.
pub fn joint_state(m: &State, stamp: Time, names: [&str; 2]) -> JointState {
    JointState {
        header: Header {
            stamp,
            frame_id: String::new(),
        },
        name: names.iter().map(|s| s.to_string()).collect(),
        position: vec![m.q[3], m.q[4]],
        velocity: vec![m.dphi[0], m.dphi[1]],
        effort: Vec::new(),
    }
}

/// `/odom` of a measurement: the axle midpoint's pose in `odom`, the body's twist
/// (`v = R(φ̇_R + φ̇_L)/2`, `ω = R(φ̇_R − φ̇_L)/(2L)` with the nominal `R`, `L`).
pub fn odometry(m: &State, stamp: Time, r: f64, l: f64) -> Odometry {
    let mut o = Odometry {
        header: Header {
            stamp,
            frame_id: "odom".into(),
        },
        child_frame_id: "base_link".into(),
        pose: PoseWithCovariance {
            pose: Pose {
                position: Point {
                    x: m.q[0],
                    y: m.q[1],
                    z: 0.0,
                },
                orientation: Quaternion::yaw(m.q[2]),
            },
            ..Default::default()
        },
        ..Default::default()
    };
    o.twist.twist.linear.x = 0.5 * r * (m.dphi[0] + m.dphi[1]);
    o.twist.twist.angular.z = 0.5 * r / l * (m.dphi[0] - m.dphi[1]);
    o
}

/// `/clock` at `stamp`.
pub fn clock(stamp: Time) -> Clock {
    Clock { clock: stamp }
}
