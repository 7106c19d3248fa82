//! Quantised wheel encoders (issue 16): a [`Sensor`] that measures what a real robot
//! measures instead of the exact state of assumption 1.
//!
//! * **Wheel angles**: an incremental encoder of `N` counts per revolution reads
//!   `φ̂_i = ⌊φ_i/Δ⌋ Δ`, `Δ = 2π/N` (rad), counted from the start (`φ_i(0) = 0`): a
//!   resolution of `Δ`, an error in `[0, Δ)`.
//! * **Wheel rates**: the backward difference of the counts over the time since the
//!   previous measurement (the control period), `φ̂̇_i = (φ̂_i(t) − φ̂_i(t − T_c))/T_c`,
//!   0 at the first measurement (the run starts at rest). Its resolution is `Δ/T_c`:
//!   at 4096 counts and 1 ms, 1.53 rad/s — a wheel creeping slower than that reads 0
//!   or one count per period.
//! * **Pose** (`pose = "dead-reckoning"`, the default): odometry from the quantised
//!   wheel increments with the controller's nominal `R` and `L` (it knows no better),
//!   from the true start pose: `Δs = R(Δφ̂_R + Δφ̂_L)/2`, `Δθ = R(Δφ̂_R − Δφ̂_L)/(2L)`,
//!   `x += Δs cos(θ + Δθ/2)`, `y += Δs sin(θ + Δθ/2)` (second-order odometry). The
//!   heading is exact up to quantisation (it telescopes); the position drifts with the
//!   quantisation and with any mismatch of the true `R`, `L`. `pose = "exact"` passes
//!   the true `(x_a, y_a, θ)` through, to isolate the effect of the wheel encoders.
//!
//! Repeated calls at the same time return the same measurement (the loop measures once
//! for the controller's reset and once for its first update, both at `t = 0`).

use crate::simulation::Sensor;
use asgism_core::{DiffDriveParams, State};
use nalgebra::{Vector2, Vector5};

/// Where the measured pose comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PoseSource {
    /// Odometry from the quantised encoders with the nominal geometry.
    DeadReckoning,
    /// The true pose (only the wheel measurements are quantised).
    Exact,
}

/// The validated `[sensors.encoder]` table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderSpec {
    /// Counts per wheel revolution `N` (≥ 1).
    pub counts: u32,
    /// Pose source.
    pub pose: PoseSource,
}

impl EncoderSpec {
    /// The angular resolution `Δ = 2π/N` (rad).
    pub fn resolution(&self) -> f64 {
        core::f64::consts::TAU / self.counts as f64
    }
}

/// The encoder sensor (see the module documentation).
#[derive(Clone, Debug)]
pub struct EncoderSensor {
    spec: EncoderSpec,
    /// Nominal wheel radius `R` (m) and half track `L` (m) of the odometry.
    r: f64,
    l: f64,
    /// The true start pose `(x, y, θ)`.
    start: (f64, f64, f64),
    /// The last measurement: time, counts, the measured state.
    last: Option<(f64, [i64; 2], State)>,
}

impl EncoderSensor {
    /// A sensor with `spec`, odometry geometry from `nominal`, starting at `start`.
    pub fn new(spec: EncoderSpec, nominal: &DiffDriveParams, start: &State) -> Self {
        EncoderSensor {
            spec,
            r: nominal.r,
            l: nominal.l,
            start: (start.q[0], start.q[1], start.q[2]),
            last: None,
        }
    }

    /// The pose `(x, y, θ)` advanced by the wheel-angle increments `(Δφ_R, Δφ_L)`
    /// (rad): the midpoint odometry of the dead reckoning, on the nominal `r`, `l`.
    pub fn odometry(&self, pose: (f64, f64, f64), dr: f64, dl: f64) -> (f64, f64, f64) {
        let ds = 0.5 * self.r * (dr + dl);
        let dth = 0.5 * self.r / self.l * (dr - dl);
        let (s, c) = libm::sincos(pose.2 + 0.5 * dth);
        (pose.0 + ds * c, pose.1 + ds * s, pose.2 + dth)
    }

    /// Whether the pose is dead-reckoned (`pose = "dead-reckoning"`).
    pub fn dead_reckons(&self) -> bool {
        self.spec.pose == PoseSource::DeadReckoning
    }

    /// The count of an angle `phi` (rad): `⌊φ/Δ⌋`.
    pub fn count(&self, phi: f64) -> i64 {
        libm::floor(phi / self.spec.resolution()) as i64
    }
}

impl Sensor for EncoderSensor {
    fn measure(&mut self, t: f64, state: &State) -> State {
        let d = self.spec.resolution();
        let counts = [self.count(state.q[3]), self.count(state.q[4])];
        let phi = Vector2::new(counts[0] as f64 * d, counts[1] as f64 * d);
        let (pose, dphi) = match self.last {
            None => (self.start, Vector2::zeros()),
            Some((t0, _, prev)) if t == t0 => return prev,
            Some((t0, c0, prev)) => {
                let dr = (counts[0] - c0[0]) as f64 * d;
                let dl = (counts[1] - c0[1]) as f64 * d;
                let h = t - t0;
                (
                    self.odometry((prev.q[0], prev.q[1], prev.q[2]), dr, dl),
                    Vector2::new(dr / h, dl / h),
                )
            }
        };
        let pose = match self.spec.pose {
            PoseSource::DeadReckoning => pose,
            PoseSource::Exact => (state.q[0], state.q[1], state.q[2]),
        };
        let m = State {
            q: Vector5::new(pose.0, pose.1, pose.2, phi.x, phi.y),
            dphi,
        };
        self.last = Some((t, counts, m));
        m
    }
}
