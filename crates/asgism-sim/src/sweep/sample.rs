//! Drawing one sample of a campaign and running it with one controller.

use super::campaign::{Campaign, Dist, Field};
use super::rng::{sample_seed, stream_seed, Rng};
use crate::encoder::{EncoderSpec, PoseSource};
use crate::integrate::PlantWithEffects;
use crate::metrics::Summary;
use crate::record::{Recorder, Recording};
use crate::scenario::effects::{MAX_COUNTS, RK4_STABLE};
use crate::scenario::file::{ActuatorFile, EncoderFile, ObstacleFile};
use crate::scenario::Scenario;
use crate::sensing::{MeasurementChain, NoisySensor};
use crate::simulation::{simulate, Observer, PerfectSensor, RunStatus, Sensor, Step, Timing};
use asgism_core::disturbance::DisturbanceModel;
use asgism_core::{
    Actuator, BoucWen, DiffDriveParams, Disturbance, DryFriction, Effects, EstimatorKind, Obstacle,
    Penalty, Plant, State,
};
use asgism_nav::reach::{path_exists, Reach};
use nalgebra::{Vector2, Vector5};
use std::cell::Cell;
use std::ops::ControlFlow;

/// Grid spacing of the path-existence check of a sample (m).
pub const PATH_CHECK_RESOLUTION: f64 = 0.05;
/// Free border of the path-existence check's grid around the scene (m).
pub const PATH_CHECK_PADDING: f64 = 1.0;

/// Tries of the rejection sampling of a point of `[free_space]`.
pub const FREE_SPACE_TRIES: usize = 10_000;

/// One draw of a campaign's distributions: everything that differs between samples.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Sample index.
    pub index: u64,
    /// Its seed, `hash(campaign seed, index)`.
    pub seed: u64,
    /// The sampled values, in the campaign's column order (`samples.csv` columns).
    pub values: Vec<(String, f64)>,
    /// Uncertainty level: the largest relative deviation `|p/p₀ − 1|` of a plant
    /// parameter `p` from the controller's nominal `p₀` (parameters with `p₀ = 0`
    /// excluded).
    pub uncertainty: f64,
    /// True plant parameters.
    pub plant: DiffDriveParams,
    /// The components of the plant's disturbance, summed: the scaled base disturbance,
    /// the piecewise-constant torque, the sinusoid (each possibly `None`).
    pub disturbance: [Disturbance; 3],
    /// Standard deviations of the measurement noise on `(x, y)`, `θ`, `(φ_R, φ_L)`,
    /// `(φ̇_R, φ̇_L)`; `None` for exact measurements.
    pub noise: Option<[f64; 4]>,
    /// Seed of the measurement noise.
    pub noise_seed: u64,
    /// Bouc–Wen hysteresis of the plant, if the campaign samples `[plant.hysteresis]`.
    pub hysteresis: Option<BoucWen>,
    /// Dry friction of the plant, if the campaign samples `[plant.friction]`.
    pub friction: Option<DryFriction>,
    /// Actuator lag `T_a` (s) used, if sampled (0 = no lag: the draw was below
    /// `simulation.dt / 2.5`, see [`super::file::ActuatorDist`]).
    pub actuator_lag: Option<f64>,
    /// Encoder counts per wheel revolution, if sampled.
    pub encoder_counts: Option<u32>,
    /// Integration steps per control period.
    pub steps_per_control: Option<usize>,
    /// Actuator saturation (N m), if sampled (`Some(None)` = sampled as none).
    pub torque_limit: Option<Option<f64>>,
    /// Start position (m) and heading (rad).
    pub start: (Vector2<f64>, f64),
    /// Goal position (m): the base scene's, or drawn in its free space
    /// (`[free_space]`).
    pub goal: Vector2<f64>,
    /// Random circles added to the obstacles.
    pub circles: Vec<Penalty>,
    /// Whether a collision-free path of the base scene's footprint disc joins the start
    /// and the goal among all the sample's obstacles, checked by
    /// [`asgism_nav::reach::path_exists`] (a flood fill independent of every
    /// controller).
    pub path: Reach,
}

/// The sum of a sample's disturbance components.
///
/// The time-only components (sinusoidal, piecewise constant) are a pure function of
/// `t`, and RK4 evaluates the force at `t`, `t + h/2` twice and `t + h` (often the next
/// step's `t`): their values are kept for the last two distinct times (keyed on the
/// bits of `t`) and reused. The components are still added in their order, each value
/// the one `Disturbance::force` gives, so the force is the uncached sum bit for bit
/// (issue #27; `cached_force_is_the_sum_bit_for_bit` below).
#[derive(Clone, Debug, PartialEq)]
pub struct SampleDisturbance {
    components: [Disturbance; 3],
    /// Which components depend on `t` only.
    timed: [bool; 3],
    /// The two last times (their bits) whose time-only values are kept.
    keys: [Cell<u64>; 2],
    /// The time-only components' values at those times.
    values: [Cell<[Vector2<f64>; 3]>; 2],
    /// The slot to replace next.
    next: Cell<usize>,
}

impl SampleDisturbance {
    /// The sum of `components` (each `Disturbance::None` is skipped).
    pub fn new(components: [Disturbance; 3]) -> Self {
        let timed = components.map(|d| {
            matches!(
                d,
                Disturbance::Sinusoidal { .. } | Disturbance::PiecewiseConstant { .. }
            )
        });
        // NaN bits never match a time the simulator passes (`t` is finite).
        SampleDisturbance {
            components,
            timed,
            keys: [Cell::new(f64::NAN.to_bits()), Cell::new(f64::NAN.to_bits())],
            values: [
                Cell::new([Vector2::zeros(); 3]),
                Cell::new([Vector2::zeros(); 3]),
            ],
            next: Cell::new(0),
        }
    }

    /// The components.
    pub fn components(&self) -> &[Disturbance; 3] {
        &self.components
    }

    /// The time-only components' values at `t`, from the cache or computed.
    #[inline]
    fn timed_at(&self, t: f64, state: &State, qdot: &Vector5<f64>) -> [Vector2<f64>; 3] {
        let key = t.to_bits();
        for s in 0..2 {
            if self.keys[s].get() == key {
                return self.values[s].get();
            }
        }
        let mut v = [Vector2::zeros(); 3];
        for (i, d) in self.components.iter().enumerate() {
            if self.timed[i] {
                v[i] = d.force(t, state, qdot);
            }
        }
        let s = self.next.get();
        self.keys[s].set(key);
        self.values[s].set(v);
        self.next.set(1 - s);
        v
    }
}

impl DisturbanceModel for SampleDisturbance {
    #[inline]
    fn force(&self, t: f64, state: &State, qdot: &Vector5<f64>) -> Vector2<f64> {
        let timed = if self.timed.iter().any(|&b| b) {
            self.timed_at(t, state, qdot)
        } else {
            [Vector2::zeros(); 3]
        };
        let mut f = Vector2::zeros();
        for (i, d) in self.components.iter().enumerate() {
            if *d != Disturbance::None {
                f += if self.timed[i] {
                    timed[i]
                } else {
                    d.force(t, state, qdot)
                };
            }
        }
        f
    }
}

fn draw(f: &Field, seed: u64) -> f64 {
    f.dist.sample(f.base, &mut Rng::stream(seed, &f.name))
}

fn scaled(d: Disturbance, s: f64) -> Disturbance {
    match d {
        Disturbance::None => Disturbance::None,
        Disturbance::Viscous { gain, theta } => Disturbance::Viscous {
            gain: gain * s,
            theta,
        },
        Disturbance::Sinusoidal {
            amplitude,
            frequency,
            phase,
        } => Disturbance::Sinusoidal {
            amplitude: amplitude * s,
            frequency,
            phase,
        },
        Disturbance::PiecewiseConstant {
            seed,
            period,
            amplitude,
        } => Disturbance::PiecewiseConstant {
            seed,
            period,
            amplitude: amplitude * s,
        },
    }
}

/// The result of running one sample with one controller.
#[derive(Clone, Debug)]
pub struct SampleRun {
    /// How the run ended.
    pub status: RunStatus,
    /// Metrics (as in `summary.json` of `asgism run`; `mean_update_ns` is 0: update
    /// times are not measured in campaigns, so every number is deterministic).
    pub summary: Summary,
    /// The recording, if asked for.
    pub recording: Option<Recording>,
}

impl Campaign {
    /// The column names of the sampled values (a prefix-free, fixed order).
    pub fn value_columns(&self) -> Vec<String> {
        self.draw_sample(0, false)
            .values
            .into_iter()
            .map(|(n, _)| n)
            .collect()
    }

    /// Draws sample `index`. Depends on the campaign and `index` only.
    pub fn sample(&self, index: u64) -> Sample {
        self.draw_sample(index, true)
    }

    /// Draws sample `index`; with `check_path`, also decides whether a path exists
    /// (otherwise [`Sample::path`] is [`Reach::Exists`] unchecked).
    pub(crate) fn draw_sample(&self, index: u64, check_path: bool) -> Sample {
        let seed = sample_seed(self.seed, index);
        let mut values = Vec::new();
        let mut put = |name: &str, v: f64| values.push((name.to_string(), v));

        let mut plant = self.base.plant;
        for f in &self.plant {
            let v = draw(f, seed);
            match f.name.as_str() {
                "plant.m_c" => plant.m_c = v,
                "plant.m_w" => plant.m_w = v,
                "plant.i_c" => plant.i_c = v,
                "plant.i_w" => plant.i_w = v,
                "plant.i_m" => plant.i_m = v,
                "plant.d" => plant.d = v,
                "plant.l" => plant.l = v,
                _ => plant.r = v,
            }
            put(&f.name, v);
        }
        let nom = self.base.nominal;
        let uncertainty = [
            (plant.m_c, nom.m_c),
            (plant.m_w, nom.m_w),
            (plant.i_c, nom.i_c),
            (plant.i_w, nom.i_w),
            (plant.i_m, nom.i_m),
            (plant.d, nom.d),
            (plant.l, nom.l),
            (plant.r, nom.r),
        ]
        .iter()
        .filter(|(_, n)| *n != 0.0)
        .map(|(p, n)| (p / n - 1.0).abs())
        .fold(0.0, f64::max);

        let mut disturbance = [self.base.disturbance, Disturbance::None, Disturbance::None];
        if let Some(f) = &self.disturbance_scale {
            let s = draw(f, seed);
            disturbance[0] = scaled(self.base.disturbance, s);
            put(&f.name, s);
        }
        if let Some([amp, period]) = &self.piecewise {
            let (a, p) = (draw(amp, seed), draw(period, seed));
            disturbance[1] = Disturbance::PiecewiseConstant {
                seed: stream_seed(seed, "disturbance.piecewise.seed"),
                period: p,
                amplitude: a,
            };
            put(&amp.name, a);
            put(&period.name, p);
        }
        if let Some([amp, freq, phase]) = &self.sinusoidal {
            let (a, fr) = (draw(amp, seed), draw(freq, seed));
            let mut rng = Rng::stream(seed, &phase.name);
            let (pr, pl) = (
                phase.dist.sample(phase.base, &mut rng),
                phase.dist.sample(phase.base, &mut rng),
            );
            disturbance[2] = Disturbance::Sinusoidal {
                amplitude: Vector2::new(a, a),
                frequency: fr,
                phase: Vector2::new(pr, pl),
            };
            put(&amp.name, a);
            put(&freq.name, fr);
            put("disturbance.sinusoidal.phase_r", pr);
            put("disturbance.sinusoidal.phase_l", pl);
        }

        let noise = if self.noise.iter().any(Option::is_some) {
            let mut sigma = [0.0; 4];
            for (k, f) in self.noise.iter().enumerate() {
                if let Some(f) = f {
                    sigma[k] = draw(f, seed);
                    put(&f.name, sigma[k]);
                }
            }
            Some(sigma)
        } else {
            None
        };

        let dt = self.base.sim.dt;
        // Each from its own stream (named after its column), so campaigns without
        // these fields draw every other value exactly as before.
        let hysteresis = self.hysteresis.as_ref().map(|h| {
            let mut m = h.base;
            for f in &h.fields {
                let v = draw(f, seed);
                match f.name.as_str() {
                    "plant.hysteresis.k" => m.k = v,
                    "plant.hysteresis.alpha" => m.alpha = v,
                    "plant.hysteresis.a" => m.a = v,
                    "plant.hysteresis.beta" => m.beta = v,
                    "plant.hysteresis.gamma" => m.gamma = v,
                    _ => m.n = v,
                }
                put(&f.name, v);
            }
            m
        });
        let friction = self.friction.as_ref().map(|h| {
            let mut m = h.base;
            for f in &h.fields {
                let v = draw(f, seed);
                match f.name.as_str() {
                    "plant.friction.coulomb" => m.coulomb = v,
                    "plant.friction.breakaway" => m.breakaway = v,
                    "plant.friction.stribeck_speed" => m.stribeck_speed = v,
                    "plant.friction.viscous" => m.viscous = v,
                    _ => m.width = v,
                }
                put(&f.name, v);
            }
            m
        });
        let actuator_lag = self.actuator_lag.as_ref().map(|f| {
            let v = draw(f, seed);
            let v = if v < dt / RK4_STABLE { 0.0 } else { v };
            put(&f.name, v);
            v
        });
        let encoder_counts = self.encoder_counts.as_ref().map(|f| {
            let v = draw(f, seed).round().clamp(1.0, MAX_COUNTS as f64);
            put(&f.name, v);
            v as u32
        });
        let steps_per_control = self.control_period.as_ref().map(|f| {
            let v = draw(f, seed);
            let steps = ((v / dt).round() as usize).max(1);
            put(&f.name, steps as f64 * dt);
            steps
        });
        let torque_limit = self.torque_limit.as_ref().map(|f| {
            let v = draw(f, seed);
            put(&f.name, v);
            (v > 0.0).then_some(v)
        });

        let mut start = (self.base.scene.start, self.base.scene.start_heading);
        for f in &self.start {
            let v = draw(f, seed);
            match f.name.as_str() {
                "start.x" => start.0.x = v,
                "start.y" => start.0.y = v,
                _ => start.1 = v,
            }
            put(&f.name, v);
        }

        let mut goal = self.base.scene.goal;
        if let Some(fs) = &self.free_space {
            let mut rng = Rng::stream(seed, "free_space");
            let [[x0, y0], [x1, y1]] = fs.region;
            let base: Vec<Obstacle> = self.base.scene.obstacles().copied().collect();
            let mut draw_point = |away: Option<Vector2<f64>>| {
                (0..FREE_SPACE_TRIES).find_map(|_| {
                    let p = Vector2::new(rng.uniform(x0, x1), rng.uniform(y0, y1));
                    let far = away.is_none_or(|a| (p - a).norm() >= fs.min_distance);
                    (far && base.iter().all(|o| o.signed_distance(&p) >= fs.clearance)).then_some(p)
                })
            };
            if let Some(a) = draw_point(None) {
                start.0 = a;
                if let Some(b) = draw_point(Some(a)) {
                    goal = b;
                }
            }
            put("start.x", start.0.x);
            put("start.y", start.0.y);
            put("goal.x", goal.x);
            put("goal.y", goal.y);
        }

        let mut circles = Vec::new();
        if let Some(o) = &self.obstacles {
            let mut rng = Rng::stream(seed, "obstacles");
            let count = o.count.sample(0.0, &mut rng).round().max(0.0) as usize;
            let shrink = libm::sqrt(1.0 - o.chi);
            let [[x0, y0], [x1, y1]] = o.region;
            for _ in 0..count {
                for _attempt in 0..100 {
                    let c = Vector2::new(rng.uniform(x0, x1), rng.uniform(y0, y1));
                    let r = o.radius.sample(0.0, &mut rng);
                    let forbidden = r * shrink;
                    if (c - start.0).norm() - forbidden >= o.keep_clear
                        && (c - goal).norm() - forbidden >= o.keep_clear
                    {
                        circles.push(Penalty {
                            obstacle: Obstacle::Circle {
                                center: c,
                                radius: r,
                                chi: o.chi,
                            },
                            mu: o.mu,
                            eps: o.eps,
                        });
                        break;
                    }
                }
            }
            put("obstacles.count", circles.len() as f64);
        }

        let path = if check_path {
            let obstacles: Vec<Obstacle> = self
                .base
                .scene
                .penalties
                .iter()
                .chain(circles.iter())
                .map(|p| p.obstacle)
                .collect();
            path_exists(
                &obstacles,
                &start.0,
                &goal,
                self.base.scene.footprint_radius,
                PATH_CHECK_RESOLUTION,
                PATH_CHECK_PADDING,
            )
        } else {
            Reach::Exists
        };

        Sample {
            index,
            seed,
            values,
            uncertainty,
            plant,
            disturbance,
            noise,
            noise_seed: stream_seed(seed, "noise"),
            hysteresis,
            friction,
            actuator_lag,
            encoder_counts,
            steps_per_control,
            torque_limit,
            start,
            goal,
            circles,
            path,
        }
    }

    /// The scenario of `sample` with controller `controller` (an index into
    /// [`Campaign::controllers`]): the base with the sampled plant, start, timing,
    /// actuator limit and extra obstacles, and its effective file updated where the
    /// scenario format can say it (not the extra disturbance components or the noise).
    /// `disturbance` holds the scaled base disturbance only; the run adds the rest.
    pub fn scenario_for(&self, sample: &Sample, controller: usize) -> Scenario {
        let mut sc = self.controllers[controller].scenario.clone();
        sc.plant = sample.plant;
        sc.disturbance = sample.disturbance[0];
        sc.scene.start = sample.start.0;
        sc.scene.start_heading = sample.start.1;
        sc.scene.goal = sample.goal;
        if let Some(n) = sample.steps_per_control {
            sc.sim.steps_per_control = n;
        }
        if let Some(l) = sample.torque_limit {
            sc.sim.torque_limit = l;
        }
        sc.scene.penalties.extend(sample.circles.iter().copied());
        if let Some(h) = sample.hysteresis {
            sc.effects.hysteresis = Some(h);
            sc.file.plant.hysteresis = Some(h);
        }
        if let Some(fr) = sample.friction {
            sc.effects.friction = Some(fr);
            sc.file.plant.friction = Some(fr);
        }
        if let Some(t) = sample.actuator_lag {
            let rate_limit = sc.effects.actuator.and_then(|a| a.rate_limit);
            sc.effects.actuator = (t > 0.0).then_some(Actuator {
                time_constant: t,
                rate_limit,
            });
            sc.file.plant.actuator = sc.effects.actuator.map(|a| ActuatorFile {
                time_constant: a.time_constant,
                rate_limit: a.rate_limit.unwrap_or(0.0),
            });
        }
        if let Some(n) = sample.encoder_counts {
            let pose = sc.encoder.map_or(PoseSource::DeadReckoning, |e| e.pose);
            sc.encoder = Some(EncoderSpec { counts: n, pose });
            // A base scenario without encoders has no estimator: the sampled encoders
            // get the one a scenario with `[sensors.encoder]` and no
            // `[sensors.estimator]` gets (the recommended observer), so that the
            // effective scenario file written for the sample, re-read, runs the same
            // chain. (Before, the sample ran the bare backward difference.)
            sc.estimator.get_or_insert(EstimatorKind::RECOMMENDED);
            let e = sc
                .file
                .sensors
                .encoder
                .get_or_insert_with(EncoderFile::default);
            e.counts = n as i64;
        }

        let f = &mut sc.file;
        let p = sample.plant;
        f.plant.m_c = Some(p.m_c);
        f.plant.m_w = Some(p.m_w);
        f.plant.i_c = Some(p.i_c);
        f.plant.i_w = Some(p.i_w);
        f.plant.i_m = Some(p.i_m);
        f.plant.d = Some(p.d);
        f.plant.l = Some(p.l);
        f.plant.r = Some(p.r);
        match sample.disturbance[0] {
            Disturbance::None => f.disturbance.kind = "none".into(),
            Disturbance::Viscous { gain, .. } => f.disturbance.gain = gain,
            Disturbance::Sinusoidal { amplitude, .. } => {
                f.disturbance.amplitude = [amplitude.x, amplitude.y]
            }
            Disturbance::PiecewiseConstant { .. } => {}
        }
        f.start.x = sample.start.0.x;
        f.start.y = sample.start.0.y;
        f.start.heading = sample.start.1;
        f.goal.x = sample.goal.x;
        f.goal.y = sample.goal.y;
        f.simulation.control_period = sc.sim.control_period();
        f.simulation.torque_limit = sc.sim.torque_limit.unwrap_or(0.0);
        for pen in &sample.circles {
            if let Obstacle::Circle {
                center,
                radius,
                chi,
            } = pen.obstacle
            {
                f.obstacles.push(ObstacleFile {
                    kind: "circle".into(),
                    center: Some([center.x, center.y]),
                    a: None,
                    radius: Some(radius),
                    half_planes: None,
                    mu: Some(pen.mu),
                    eps: Some(pen.eps),
                    chi: Some(chi),
                });
            }
        }
        sc
    }

    /// Runs `sample` with controller `controller`; with `record`, also keeps the
    /// recording (which does not change the metrics).
    pub fn run_sample(&self, sample: &Sample, controller: usize, record: bool) -> SampleRun {
        let sc = self.scenario_for(sample, controller);
        let plant = Plant {
            params: sc.plant,
            disturbance: SampleDisturbance::new(sample.disturbance),
        };
        let mut ctrl = sc.controller();
        // The scenario's chain (encoders, estimator, its own noise); the campaign's
        // drawn noise replaces the scenario's. Without either the sensor is exact.
        let mut chain = sc.sensor();
        if let Some(sigma) = sample.noise {
            chain.get_or_insert_with(MeasurementChain::default).noise =
                Some(NoisySensor::new(sample.noise_seed, sigma));
        }
        let mut perfect = PerfectSensor;
        let sensor: &mut dyn Sensor = match chain.as_mut() {
            Some(c) => c,
            None => &mut perfect,
        };
        let x0 = sc.initial_state();
        let mut metrics = sc.metrics();
        let (status, recording) = if record {
            let n = sc.sim.n_steps();
            let rec = Recorder::new(
                sc.controller.sliding_dim(),
                sc.controller.output_lookahead(),
                sc.record_every,
                n / sc.record_every + 2,
            );
            let mut obs = (Keep(rec), &mut metrics);
            let status = simulate_effects(
                &plant,
                &sc.effects,
                ctrl.as_mut(),
                sensor,
                &x0,
                &sc.sim,
                &mut obs,
            );
            (status, Some(obs.0 .0.recording))
        } else {
            let status = simulate_effects(
                &plant,
                &sc.effects,
                ctrl.as_mut(),
                sensor,
                &x0,
                &sc.sim,
                &mut metrics,
            );
            (status, None)
        };
        SampleRun {
            status,
            summary: metrics.summary(&status),
            recording,
        }
    }
}

/// `simulate` over the plain plant when every effect is off (the path of every campaign
/// without effect tables, unchanged), else over the plant with its effects.
fn simulate_effects<D, O>(
    plant: &Plant<D>,
    effects: &Effects,
    ctrl: &mut (dyn asgism_core::Controller + Send),
    sensor: &mut dyn Sensor,
    x0: &State,
    cfg: &crate::simulation::SimConfig,
    obs: &mut O,
) -> RunStatus
where
    D: DisturbanceModel + Clone,
    O: Observer + ?Sized,
{
    if effects.is_none() {
        simulate(plant, ctrl, sensor, x0, cfg, Timing::Off, obs)
    } else {
        let p = PlantWithEffects {
            plant: plant.clone(),
            effects: *effects,
        };
        simulate(&p, ctrl, sensor, x0, cfg, Timing::Off, obs)
    }
}

/// A recorder kept by value in an observer pair.
struct Keep(Recorder);

impl Observer for Keep {
    fn on_step(&mut self, step: &Step) -> ControlFlow<()> {
        self.0.on_step(step)
    }
}

/// Whether a distribution always gives the same value (used in reports).
pub fn is_fixed(d: &Dist) -> bool {
    match d {
        Dist::Value(_) => true,
        Dist::Rel(r) => *r == 0.0,
        Dist::Abs(a) => *a == 0.0,
        Dist::Uniform(lo, hi) => lo == hi,
        Dist::Choice(v) => v.iter().all(|x| *x == v[0]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The uncached sum, in the components' order.
    fn plain(d: &[Disturbance; 3], t: f64, st: &State, qd: &Vector5<f64>) -> Vector2<f64> {
        let mut f = Vector2::zeros();
        for c in d {
            if *c != Disturbance::None {
                f += c.force(t, st, qd);
            }
        }
        f
    }

    /// Over the times RK4 asks for (and a few repeated or out of order), with states
    /// that change at every call, the cached force is the uncached sum bit for bit.
    #[test]
    fn cached_force_is_the_sum_bit_for_bit() {
        let components = [
            Disturbance::Viscous {
                gain: 0.13,
                theta: asgism_core::disturbance::PAPER_THETA,
            },
            Disturbance::PiecewiseConstant {
                seed: 7,
                period: 0.25,
                amplitude: 1.7,
            },
            Disturbance::Sinusoidal {
                amplitude: Vector2::new(0.8, 0.8),
                frequency: 1.3,
                phase: Vector2::new(0.4, 2.9),
            },
        ];
        let d = SampleDisturbance::new(components);
        let (h, mut calls, mut reused) = (0.001, 0, 0);
        for i in 0..3000usize {
            let t = i as f64 * h;
            for (k, tk) in [t, t + 0.5 * h, t + 0.5 * h, t + h, t]
                .into_iter()
                .enumerate()
            {
                let st = State::at_rest(0.1 * k as f64, -0.2 * i as f64, 0.01 * i as f64);
                let qd = Vector5::new(0.3, -0.1 * k as f64, 0.2, i as f64 * 1e-3, -0.5);
                let got = d.force(tk, &st, &qd);
                let want = plain(&components, tk, &st, &qd);
                assert_eq!(got.x.to_bits(), want.x.to_bits(), "t = {tk}");
                assert_eq!(got.y.to_bits(), want.y.to_bits(), "t = {tk}");
                calls += 1;
            }
            reused += d.keys.iter().filter(|k| k.get() == t.to_bits()).count();
        }
        assert_eq!(calls, 15000);
        // The viscous part depends on the state, so it was not taken from the cache:
        // the states above differ at every call and the sums still match.
        assert!(reused > 0, "the cache was never used");
    }
}
