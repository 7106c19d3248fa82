//! The measurement chain between the plant and every controller (issue 24): the
//! encoders of `[sensors.encoder]`, the Gaussian noise of `[sensors.noise]` and the
//! wheel-rate estimator of `[sensors.estimator]`, in this order.
//!
//! One chain is built per run and shared by whatever controller runs, so a comparison
//! of controllers sees the same measurements. The chain sees the plant's state only
//! through the encoders (or exactly, without them) and the torque the controller last
//! commanded ([`Sensor::command`], after the simulator's saturation): the torque a
//! real drive sends is known to its own software; the plant's true parameters,
//! disturbance and actuator state are not. The estimator runs on the controller's
//! nominal model (`Scenario::nominal`).
//!
//! The noise is added to the sensor's readings (the pose, the encoder angles and the
//! rate channel the encoders report, their backward difference), *before* the
//! estimator, which is software on the robot: the estimator rebuilds the rates from the
//! (noisy) angles, so noise on the rate channel reaches a controller only through the
//! backward difference (`kind = "backward-difference"` reads the reported rate channel)
//! or without encoders. Added after the estimator instead, 0.05 rad/s of white rate
//! noise at 1 kHz costs asg-ism-safe about 1,600 N m/s of chattering (measured, see
//! `docs/effects.md`): no wheel-rate feedback survives white noise at the sampling rate.

use crate::encoder::EncoderSensor;
use crate::simulation::Sensor;
use crate::sweep::rng::Rng;
use asgism_core::{State, WheelRateEstimator};
use nalgebra::Vector2;

/// Encoders, noise and estimator in series (each optional).
#[derive(Clone, Debug, Default)]
pub struct MeasurementChain {
    /// The encoders; `None` = the exact state.
    pub encoder: Option<EncoderSensor>,
    /// The wheel-rate estimator reading the (encoder) angles; `None` = the rates as
    /// measured (the exact ones, or the encoders' backward difference).
    pub estimator: Option<WheelRateEstimator>,
    /// Noise on the sensor's readings; `None` = none.
    pub noise: Option<NoisySensor>,
    /// The torque commanded over the current control period (N m).
    tau: Vector2<f64>,
    /// The odometry on the estimated wheel angles: the pose and the angles `φ̂` it was
    /// last advanced to (`None` until the first measurement).
    odometry: Option<((f64, f64, f64), Vector2<f64>)>,
    /// Dead-reckon on the raw counts instead (`odometry = "counts"`).
    counted_odometry: bool,
}

impl MeasurementChain {
    /// A chain of the given stages.
    pub fn new(
        encoder: Option<EncoderSensor>,
        estimator: Option<WheelRateEstimator>,
        noise: Option<NoisySensor>,
    ) -> Self {
        MeasurementChain {
            encoder,
            estimator,
            noise,
            tau: Vector2::zeros(),
            odometry: None,
            counted_odometry: false,
        }
    }

    /// The chain with the pose dead-reckoned on the raw counts (the encoders' own
    /// odometry) rather than on the estimator's angles.
    pub fn with_counted_odometry(mut self) -> Self {
        self.counted_odometry = true;
        self
    }
}

impl Sensor for MeasurementChain {
    fn measure(&mut self, t: f64, state: &State) -> State {
        let mut m = match self.encoder.as_mut() {
            Some(e) => e.measure(t, state),
            None => *state,
        };
        let counted = (m.q[0], m.q[1], m.q[2]);
        if let Some(n) = self.noise.as_mut() {
            m = n.measure(t, &m);
        }
        if let Some(est) = self.estimator.as_mut() {
            m.dphi = est.update(t, &Vector2::new(m.q[3], m.q[4]), &self.tau);
            // Dead reckoning on the estimated angles rather than the raw counts: the
            // counted pose jumps by a count's arc at every flip (a wheel resting on a
            // count boundary flips it back and forth), the estimate does not. The pose
            // noise the reading carried is kept.
            let on_estimate = !self.counted_odometry;
            if let Some(enc) = self
                .encoder
                .as_ref()
                .filter(|e| on_estimate && e.dead_reckons())
            {
                let phi = est.angles();
                let pose = match self.odometry {
                    None => counted,
                    Some((pose, prev)) => enc.odometry(pose, phi.x - prev.x, phi.y - prev.y),
                };
                self.odometry = Some((pose, phi));
                m.q[0] = pose.0 + (m.q[0] - counted.0);
                m.q[1] = pose.1 + (m.q[1] - counted.1);
                m.q[2] = pose.2 + (m.q[2] - counted.2);
            }
        }
        m
    }

    fn command(&mut self, tau: &Vector2<f64>) {
        self.tau = *tau;
    }
}

/// Two sensors in series: the second measures the first's reading; both are told the
/// commanded torque.
pub struct Then<'a>(pub &'a mut dyn Sensor, pub &'a mut dyn Sensor);

impl Sensor for Then<'_> {
    fn measure(&mut self, t: f64, state: &State) -> State {
        let m = self.0.measure(t, state);
        self.1.measure(t, &m)
    }

    fn command(&mut self, tau: &Vector2<f64>) {
        self.0.command(tau);
        self.1.command(tau);
    }
}

/// Zero-mean Gaussian measurement noise, seeded (Marsaglia's polar method; the second
/// deviate of each pair is kept for the next draw).
#[derive(Clone, Debug)]
pub struct NoisySensor {
    rng: Rng,
    sigma: [f64; 4],
    spare: Option<f64>,
}

impl NoisySensor {
    /// Noise with standard deviations `sigma` on `(x, y)`, `θ`, `(φ_R, φ_L)`,
    /// `(φ̇_R, φ̇_L)` (m, rad, rad, rad/s), from `seed`.
    pub fn new(seed: u64, sigma: [f64; 4]) -> Self {
        NoisySensor {
            rng: Rng::new(seed),
            sigma,
            spare: None,
        }
    }

    #[inline]
    fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        loop {
            let u = 2.0 * self.rng.unit() - 1.0;
            let v = 2.0 * self.rng.unit() - 1.0;
            let s = u * u + v * v;
            if s > 0.0 && s < 1.0 {
                let k = libm::sqrt(-2.0 * libm::log(s) / s);
                self.spare = Some(v * k);
                return u * k;
            }
        }
    }
}

impl Sensor for NoisySensor {
    fn measure(&mut self, _t: f64, state: &State) -> State {
        let mut m = *state;
        let [sp, sh, sa, sr] = self.sigma;
        if sp > 0.0 {
            m.q[0] += sp * self.normal();
            m.q[1] += sp * self.normal();
        }
        if sh > 0.0 {
            m.q[2] += sh * self.normal();
        }
        if sa > 0.0 {
            m.q[3] += sa * self.normal();
            m.q[4] += sa * self.normal();
        }
        if sr > 0.0 {
            m.dphi[0] += sr * self.normal();
            m.dphi[1] += sr * self.normal();
        }
        m
    }
}
