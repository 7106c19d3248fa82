//! The controller node's logic, free of DDS: measurements in, one effort command and a
//! status out per control period.
//!
//! [`ControlCore`] keeps the newest measurement of each topic, checks it, and at each
//! control period ([`ControlCore::step`], free-running) or for each new measurement
//! stamp ([`ControlCore::step_lockstep`]) runs the scenario's controller on it. Its
//! guarantees (each tested in `tests/control.rs`):
//!
//! - the published effort is always finite: a controller output that is not is a
//!   failure;
//! - a stale measurement (the newest `/joint_states`, or `/odom` when used, received
//!   more than [`ControlParams::stale_timeout`] ago by the node's clock), a malformed
//!   message (a configured joint name missing, `position` or `velocity` not as long as
//!   `name`, a non-finite value, a zero or non-finite quaternion) or a controller
//!   failure gives **zero effort**, a status of level ERROR (or STALE) naming the fault,
//!   and a log line when the fault begins;
//! - after a fault the law is restarted ([`asgism_core::Controller::reset`]) at the
//!   first good measurement, so that the integral of its sliding variable (eq. (45) of
//!   the paper) does not carry over the gap; a controller failure stays until a new
//!   goal arrives;
//! - a goal (`/goal_pose`) closer than the footprint radius to an obstacle (or inside
//!   one) or non-finite is rejected: the previous goal is kept and the status says why.
//!
//! The state the law sees is `q = (x, y, θ, φ_R, φ_L)`, `φ̇ = (φ̇_R, φ̇_L)` (the
//! paper's eq. (5)): the wheel angles and rates from `/joint_states`, the pose from
//! `/odom` (θ unwrapped onto the previous heading, so that it is continuous as in a
//! simulated run) or, without `/odom`, by wheel odometry with the nominal `R` and `L`
//! from the scenario's start pose.

use crate::msg::{
    DiagnosticStatus, Float64MultiArray, JointState, KeyValue, MultiArrayDimension,
    MultiArrayLayout, Odometry, PoseStamped,
};
use asgism_core::State;
use asgism_sim::run::BoxedController;
use asgism_sim::Scenario;
use nalgebra::{Vector2, Vector5};
use std::f64::consts::TAU;

/// The parameters of the controller node.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlParams {
    /// Name of the right wheel's joint in `/joint_states`.
    pub right_joint: String,
    /// Name of the left wheel's joint.
    pub left_joint: String,
    /// Whether the command lists the left wheel first (the order of the
    /// `forward_command_controller`'s `joints`); default right first.
    pub left_first: bool,
    /// A measurement received longer ago than this is stale (s).
    pub stale_timeout: f64,
    /// Take the pose from `/odom` (else wheel odometry).
    pub use_odom: bool,
}

impl Default for ControlParams {
    fn default() -> Self {
        ControlParams {
            right_joint: "wheel_right_joint".into(),
            left_joint: "wheel_left_joint".into(),
            left_first: false,
            stale_timeout: 0.1,
            use_odom: true,
        }
    }
}

/// What keeps the node from commanding the law's torque.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// No measurement yet.
    NoMeasurement,
    /// The newest measurement is too old.
    Stale(String),
    /// The newest message of a topic was refused.
    Malformed(String),
    /// The control law failed.
    ControlFailed(String),
}

impl Fault {
    /// The short name on the status (`values["state"]`).
    pub fn name(&self) -> &'static str {
        match self {
            Fault::NoMeasurement => "no_measurement",
            Fault::Stale(_) => "stale",
            Fault::Malformed(_) => "malformed",
            Fault::ControlFailed(_) => "control_failed",
        }
    }
    fn text(&self) -> String {
        match self {
            Fault::NoMeasurement => "no measurement yet".into(),
            Fault::Stale(s) | Fault::Malformed(s) | Fault::ControlFailed(s) => s.clone(),
        }
    }
}

/// One control period's result.
#[derive(Clone, Debug)]
pub struct Output {
    /// The effort (N m), right then left: finite, zero on a fault.
    pub effort: [f64; 2],
    /// The stamp (ns) of the `/joint_states` the effort was computed on (0 if none).
    pub stamp_ns: i64,
    /// The controller's time of the update (s).
    pub t: f64,
    /// The fault, if any.
    pub fault: Option<Fault>,
    /// A log line, when a fault begins or ends or a goal is taken or rejected.
    pub log: Vec<String>,
    /// The state given to the law (`None` on a fault before the state was formed).
    pub state: Option<State>,
    /// The look-ahead (output) point `(x + ℓ cos θ, y + ℓ sin θ)` of the measured
    /// pose (m), if a pose is known.
    pub lookahead: Option<[f64; 2]>,
}

impl Output {
    /// The command message: `data` in the order of the controller's joints, and
    /// `layout.dim[0] = {label: "joints stamp=<ns>", size: 2, stride: 2}` with the
    /// stamp of the measurement it answers (ros2_control ignores the layout; the
    /// lock-step robot matches commands to measurements by it).
    pub fn command(&self, params: &ControlParams) -> Float64MultiArray {
        let [r, l] = self.effort;
        Float64MultiArray {
            layout: MultiArrayLayout {
                dim: vec![MultiArrayDimension {
                    label: format!("joints stamp={}", self.stamp_ns),
                    size: 2,
                    stride: 2,
                }],
                data_offset: 0,
            },
            data: if params.left_first {
                vec![l, r]
            } else {
                vec![r, l]
            },
        }
    }
}

/// The stamp a command answers, from its layout label (`None` if absent).
pub fn command_stamp(cmd: &Float64MultiArray) -> Option<i64> {
    cmd.layout
        .dim
        .first()?
        .label
        .strip_prefix("joints stamp=")?
        .parse()
        .ok()
}

#[derive(Clone, Copy, Debug)]
struct Wheels {
    stamp_ns: i64,
    received: f64,
    phi: [f64; 2],
    dphi: [f64; 2],
}

#[derive(Clone, Copy, Debug)]
struct Pose {
    stamp_ns: i64,
    received: f64,
    x: f64,
    y: f64,
    yaw: f64,
}

/// The controller node's state (see the module documentation).
pub struct ControlCore {
    sc: Scenario,
    params: ControlParams,
    controller: BoxedController,
    /// Whether the law was reset on the current run of good measurements.
    started: bool,
    wheels: Option<Wheels>,
    pose: Option<Pose>,
    /// A refused message, cleared by the next good one of the same topic.
    malformed: [Option<String>; 2],
    failed: Option<String>,
    /// Heading (unwrapped) and wheel angles of the last state given to the law.
    last: Option<State>,
    /// The last lock-step answer: (stamp, output).
    answered: Option<(i64, Output)>,
    prev_fault: Option<&'static str>,
    notes: Vec<String>,
    goal_note: Option<(u8, String)>,
    last_output: Option<Output>,
}

const JOINTS: usize = 0;
const ODOM: usize = 1;

impl ControlCore {
    /// The node for a validated scenario (its nominal model, controller, obstacles and
    /// goal).
    pub fn new(sc: Scenario, params: ControlParams) -> Self {
        let controller = sc.controller();
        Self::with_controller(sc, params, controller)
    }

    /// The node with another controller than the scenario's (until a new goal
    /// rebuilds the scenario's): e.g. a failing law in a test.
    pub fn with_controller(
        sc: Scenario,
        params: ControlParams,
        controller: BoxedController,
    ) -> Self {
        ControlCore {
            sc,
            params,
            controller,
            started: false,
            wheels: None,
            pose: None,
            malformed: [None, None],
            failed: None,
            last: None,
            answered: None,
            prev_fault: None,
            notes: Vec::new(),
            goal_note: None,
            last_output: None,
        }
    }

    /// The scenario (with the current goal).
    pub fn scenario(&self) -> &Scenario {
        &self.sc
    }

    /// The parameters.
    pub fn params(&self) -> &ControlParams {
        &self.params
    }

    /// Takes a `/joint_states` message received at `now` (node clock, s).
    pub fn on_joint_state(&mut self, m: &JointState, now: f64) {
        match self.read_joints(m) {
            Ok((phi, dphi)) => {
                self.malformed[JOINTS] = None;
                self.wheels = Some(Wheels {
                    stamp_ns: m.header.stamp.nanos(),
                    received: now,
                    phi,
                    dphi,
                });
            }
            Err(e) => self.malformed[JOINTS] = Some(format!("/joint_states: {e}")),
        }
    }

    fn read_joints(&self, m: &JointState) -> Result<([f64; 2], [f64; 2]), String> {
        let n = m.name.len();
        if m.position.len() != n || m.velocity.len() != n {
            return Err(format!(
                "{n} names but {} positions and {} velocities (both must be as many)",
                m.position.len(),
                m.velocity.len()
            ));
        }
        let mut phi = [0.0; 2];
        let mut dphi = [0.0; 2];
        for (k, want) in [&self.params.right_joint, &self.params.left_joint]
            .into_iter()
            .enumerate()
        {
            let Some(i) = m.name.iter().position(|s| s == want) else {
                return Err(format!(
                    "no joint `{want}` among {:?} (wrong joint names)",
                    m.name
                ));
            };
            phi[k] = m.position[i];
            dphi[k] = m.velocity[i];
            if !(phi[k].is_finite() && dphi[k].is_finite()) {
                return Err(format!(
                    "joint `{want}`: position {} and velocity {} must be finite",
                    phi[k], dphi[k]
                ));
            }
        }
        Ok((phi, dphi))
    }

    /// Takes an `/odom` message received at `now` (ignored without
    /// [`ControlParams::use_odom`]).
    pub fn on_odom(&mut self, m: &Odometry, now: f64) {
        if !self.params.use_odom {
            return;
        }
        let p = &m.pose.pose;
        if !(p.position.x.is_finite() && p.position.y.is_finite() && p.orientation.is_valid()) {
            self.malformed[ODOM] = Some(format!(
                "/odom: position ({}, {}) and orientation {:?} must be finite, the quaternion nonzero",
                p.position.x, p.position.y, p.orientation
            ));
            return;
        }
        self.malformed[ODOM] = None;
        self.pose = Some(Pose {
            stamp_ns: m.header.stamp.nanos(),
            received: now,
            x: p.position.x,
            y: p.position.y,
            yaw: p.orientation.to_yaw(),
        });
    }

    /// Takes a `/goal_pose`: accepted (the controller is rebuilt towards it, and
    /// restarted at the next measurement) or rejected (kept on the status).
    pub fn on_goal(&mut self, m: &PoseStamped) {
        let p = m.pose.position;
        let g = Vector2::new(p.x, p.y);
        if !(g.x.is_finite() && g.y.is_finite() && m.pose.orientation.is_valid()) {
            let why = format!("goal ({}, {}) is not finite: rejected", p.x, p.y);
            self.reject_goal(why);
            return;
        }
        let scene = &self.sc.scene;
        let nearest = scene
            .obstacles()
            .enumerate()
            .map(|(i, o)| (i, o.signed_distance(&g)))
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((i, d)) = nearest {
            if d < scene.footprint_radius {
                let why = format!(
                    "goal ({:.3}, {:.3}) is {d:.3} m from obstacle {} (inside if < 0; the footprint radius is {} m): rejected, keeping the goal ({:.3}, {:.3})",
                    g.x, g.y, i + 1, scene.footprint_radius, scene.goal.x, scene.goal.y
                );
                self.reject_goal(why);
                return;
            }
        }
        self.sc.scene.goal = g;
        self.sc.goal_heading = m.pose.orientation.to_yaw();
        if let Some(s) = self.last {
            self.sc.scene.start = Vector2::new(s.q[0], s.q[1]);
        }
        self.controller = self.sc.controller();
        self.started = false;
        self.failed = None;
        let text = format!("new goal ({:.3}, {:.3})", g.x, g.y);
        self.notes.push(text.clone());
        self.goal_note = Some((DiagnosticStatus::OK, text));
    }

    fn reject_goal(&mut self, why: String) {
        self.notes.push(why.clone());
        self.goal_note = Some((DiagnosticStatus::WARN, why));
    }

    /// The state the law sees, or why there is none at `now`.
    fn measured(&self, now: f64, lockstep: bool) -> Result<(State, i64), Fault> {
        if let Some(e) = self.malformed.iter().flatten().next() {
            return Err(Fault::Malformed(e.clone()));
        }
        let w = self.wheels.ok_or(Fault::NoMeasurement)?;
        let timeout = self.params.stale_timeout;
        if !lockstep && now - w.received > timeout {
            return Err(Fault::Stale(format!(
                "the newest /joint_states is {:.3} s old (timeout {timeout} s)",
                now - w.received
            )));
        }
        let (x, y, yaw_or_theta, from_odom) = if self.params.use_odom {
            let p = self.pose.ok_or(Fault::NoMeasurement)?;
            if !lockstep && now - p.received > timeout {
                return Err(Fault::Stale(format!(
                    "the newest /odom is {:.3} s old (timeout {timeout} s)",
                    now - p.received
                )));
            }
            (p.x, p.y, p.yaw, true)
        } else {
            let (x, y, th) = self.dead_reckon(&w);
            (x, y, th, false)
        };
        let theta = if from_odom {
            let prev = self.last.map_or(self.sc.scene.start_heading, |s| s.q[2]);
            yaw_or_theta + TAU * ((prev - yaw_or_theta) / TAU).round()
        } else {
            yaw_or_theta
        };
        Ok((
            State {
                q: Vector5::new(x, y, theta, w.phi[0], w.phi[1]),
                dphi: Vector2::new(w.dphi[0], w.dphi[1]),
            },
            w.stamp_ns,
        ))
    }

    /// Wheel odometry (midpoint rule, nominal `R`, `L`) from the last state given to
    /// the law, or from the scenario's start pose.
    fn dead_reckon(&self, w: &Wheels) -> (f64, f64, f64) {
        let Some(prev) = self.last else {
            let s = &self.sc.scene;
            return (s.start.x, s.start.y, s.start_heading);
        };
        let (r, l) = (self.sc.nominal.r, self.sc.nominal.l);
        let dr = w.phi[0] - prev.q[3];
        let dl = w.phi[1] - prev.q[4];
        let ds = 0.5 * r * (dr + dl);
        let dth = 0.5 * r / l * (dr - dl);
        let (s, c) = (prev.q[2] + 0.5 * dth).sin_cos();
        (prev.q[0] + ds * c, prev.q[1] + ds * s, prev.q[2] + dth)
    }

    /// One free-running control period at `now` (node clock, s; the law's time).
    pub fn step(&mut self, now: f64) -> Output {
        let m = self.measured(now, false);
        self.update(now, m)
    }

    /// In lock-step: the answer to the newest measurement if its stamp is new (and,
    /// with `/odom`, the pose of the same stamp has arrived), or the same answer again
    /// for a stamp already answered (`None` while there is nothing to answer). The
    /// law's time is the stamp snapped to the integration grid (`i·dt`, as in a
    /// simulated run).
    pub fn step_lockstep(&mut self) -> Option<Output> {
        let w = self.wheels?;
        if self.malformed.iter().all(|m| m.is_none()) {
            if let Some((stamp, out)) = &self.answered {
                if *stamp == w.stamp_ns {
                    return Some(out.clone());
                }
                if w.stamp_ns < *stamp {
                    return None;
                }
            }
            if self.params.use_odom && self.pose.is_none_or(|p| p.stamp_ns != w.stamp_ns) {
                return None;
            }
        }
        let dt = self.sc.sim.dt;
        let i = (w.stamp_ns as f64 * 1e-9 / dt).round();
        let t = i * dt;
        let m = self.measured(0.0, true);
        let out = self.update(t, m);
        if out.fault.is_none() {
            self.answered = Some((w.stamp_ns, out.clone()));
        }
        Some(out)
    }

    fn update(&mut self, t: f64, m: Result<(State, i64), Fault>) -> Output {
        let mut stamp_ns = 0;
        let mut lookahead = None;
        let mut state = None;
        let result = m.and_then(|(s, stamp)| {
            stamp_ns = stamp;
            state = Some(s);
            let ell = self.sc.controller.output_lookahead();
            lookahead = Some([s.q[0] + ell * s.q[2].cos(), s.q[1] + ell * s.q[2].sin()]);
            if let Some(e) = &self.failed {
                return Err(Fault::ControlFailed(e.clone()));
            }
            if !self.started {
                self.controller.reset(t, &s);
                self.started = true;
            }
            self.last = Some(s);
            let u = match self.controller.update(t, &s) {
                Ok(u) if u.iter().all(|v| v.is_finite()) => u,
                Ok(u) => Err(format!(
                    "the law gave a non-finite torque ({}, {}) at t = {t:.4} s",
                    u.x, u.y
                ))
                .map_err(|e| self.fail(e))?,
                Err(e) => return Err(self.fail(format!("the law failed at t = {t:.4} s: {e}"))),
            };
            let u = match self.sc.sim.torque_limit {
                Some(l) => u.map(|v| v.clamp(-l, l)),
                None => u,
            };
            Ok([u.x, u.y])
        });
        let (effort, fault) = match result {
            Ok(e) => (e, None),
            Err(f) => {
                // The law restarts at the next good measurement.
                self.started = false;
                ([0.0; 2], Some(f))
            }
        };
        let mut log = std::mem::take(&mut self.notes);
        let name = fault.as_ref().map(Fault::name);
        if name != self.prev_fault {
            log.push(match &fault {
                Some(f) => format!("t = {t:.3} s: {}: {}: zero effort", f.name(), f.text()),
                None => format!("t = {t:.3} s: ok: commanding the law's effort"),
            });
            self.prev_fault = name;
        }
        let out = Output {
            effort,
            stamp_ns,
            t,
            fault,
            log,
            state,
            lookahead,
        };
        self.last_output = Some(out.clone());
        out
    }

    fn fail(&mut self, e: String) -> Fault {
        self.failed = Some(e.clone());
        Fault::ControlFailed(e)
    }

    /// The status of the last output: level OK, or ERROR (STALE for a stale
    /// measurement) naming the fault; a rejected goal makes an OK status WARN. The
    /// values: `state` (`ok`, `no_measurement`, `stale`, `malformed`,
    /// `control_failed`), `t`, `effort` (right, left, N m), `goal`, `goal_note`,
    /// `controller`, and the law's `s` (the sliding variable, eq. (36)), `V = ½‖s‖²`,
    /// `gain` (`k_t`, eq. (43)) and `cost` (`F(δ_t)`).
    pub fn status(&self) -> DiagnosticStatus {
        let kv = |k: &str, v: String| KeyValue {
            key: k.into(),
            value: v,
        };
        let (level, state, mut message) =
            match self.last_output.as_ref().and_then(|o| o.fault.as_ref()) {
                None if self.last_output.is_none() => (
                    DiagnosticStatus::STALE,
                    "no_measurement",
                    "not started".to_string(),
                ),
                None => (
                    DiagnosticStatus::OK,
                    "ok",
                    "commanding the law's effort".into(),
                ),
                Some(f @ Fault::Stale(_)) | Some(f @ Fault::NoMeasurement) => (
                    DiagnosticStatus::STALE,
                    f.name(),
                    format!("{}: zero effort", f.text()),
                ),
                Some(f) => (
                    DiagnosticStatus::ERROR,
                    f.name(),
                    format!("{}: zero effort", f.text()),
                ),
            };
        let mut level = level;
        let goal_note = self.goal_note.clone().unwrap_or_default();
        if goal_note.0 == DiagnosticStatus::WARN {
            level = level.max(DiagnosticStatus::WARN);
            message = format!("{message}; {}", goal_note.1);
        }
        let d = self.controller.diagnostics();
        let (t, effort) = self
            .last_output
            .as_ref()
            .map_or((0.0, [0.0; 2]), |o| (o.t, o.effort));
        let g = self.sc.scene.goal;
        DiagnosticStatus {
            level,
            name: format!("asgism/{}", self.sc.controller.name()),
            message,
            hardware_id: String::new(),
            values: vec![
                kv("state", state.into()),
                kv("t", format!("{t}")),
                kv("effort", format!("{}, {}", effort[0], effort[1])),
                kv("goal", format!("{}, {}", g.x, g.y)),
                kv("goal_note", goal_note.1),
                kv("controller", self.sc.controller.label()),
                kv(
                    "s",
                    d.s[..d.n]
                        .iter()
                        .map(|v| v.to_string())
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
                kv("V", format!("{}", d.lyapunov())),
                kv("gain", format!("{}", d.gain)),
                kv("cost", format!("{}", d.cost)),
            ],
        }
    }

    /// The plan towards the current goal from the last measured position, as a
    /// polyline (m): for `asg-ism-safe` the descent of its navigation function
    /// (`asgism_nav::Plan`, built with the law's own parameters), for the other laws
    /// the straight segment to the goal.
    pub fn plan(&self) -> Vec<[f64; 2]> {
        let from = self
            .last
            .map_or(self.sc.scene.start, |s| Vector2::new(s.q[0], s.q[1]));
        let g = self.sc.scene.goal;
        if let Some(spec) = self
            .sc
            .controller
            .get::<asgism_sim::controllers::asg_ism_safe::Spec>()
        {
            let obs: Vec<_> = self.sc.scene.obstacles().copied().collect();
            let law = spec.params_for(&self.sc);
            let plan = asgism_nav::Plan::new(
                &obs,
                &g,
                &[from],
                &asgism_nav::PlanParams {
                    resolution: spec.resolution,
                    ..asgism_nav::PlanParams::for_law(&law, spec.plan_margin)
                },
            );
            return plan
                .extract_path(&from, 0.05, 4000)
                .iter()
                .map(|p| [p.x, p.y])
                .collect();
        }
        vec![[from.x, from.y], [g.x, g.y]]
    }
}
