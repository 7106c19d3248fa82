//! The scenario file format (TOML). Every field has a default: the seed paper's example.
//!
//! See `scenarios/paper.toml` for the documented file; units are SI and radians.

use asgism_core::{BoucWen, DiffDriveParams, DryFriction};
use serde::{Deserialize, Serialize};

/// `[controller]` and its per-kind sub-tables: the registry's (`crate::controllers`).
pub use crate::controllers::ControllerFile;

/// A whole scenario file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name (used for the default output directory `out/<name>`).
    #[serde(default = "default_name")]
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// `[vehicle]`: nominal vehicle parameters, what the controller believes (and,
    /// unless `[plant]` overrides them, the plant too): the keys and defaults of
    /// [`DiffDriveParams`] (Pioneer 3-DX-like).
    #[serde(default)]
    pub vehicle: DiffDriveParams,
    /// True plant parameters where they differ from `[vehicle]` (absent keys = nominal).
    #[serde(default)]
    pub plant: PlantFile,
    /// The unknown force `F̄` acting on the plant.
    #[serde(default)]
    pub disturbance: DisturbanceFile,
    /// Start pose (at rest).
    #[serde(default)]
    pub start: StartFile,
    /// Goal.
    #[serde(default)]
    pub goal: GoalFile,
    /// Cost (33) weights and obstacle defaults.
    #[serde(default)]
    pub cost: CostFile,
    /// Obstacles (each a penalty term of (33)).
    #[serde(default = "default_obstacles")]
    pub obstacles: Vec<ObstacleFile>,
    /// Controller.
    #[serde(default)]
    pub controller: ControllerFile,
    /// Simulation timing.
    #[serde(default)]
    pub simulation: SimulationFile,
    /// What the controller measures: absent = the exact state (assumption 1).
    #[serde(default, skip_serializing_if = "SensorsFile::is_exact")]
    pub sensors: SensorsFile,
    /// `[map]`: an occupancy-grid map (ROS `map_server` YAML) whose occupied cells are
    /// obstacles too. Absent = none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<MapFile>,
}

fn default_name() -> String {
    "paper".into()
}

impl Default for ScenarioFile {
    fn default() -> Self {
        ScenarioFile {
            name: default_name(),
            description: String::new(),
            vehicle: DiffDriveParams::default(),
            plant: PlantFile::default(),
            disturbance: DisturbanceFile::default(),
            start: StartFile::default(),
            goal: GoalFile::default(),
            cost: CostFile::default(),
            obstacles: default_obstacles(),
            controller: ControllerFile::default(),
            simulation: SimulationFile::default(),
            sensors: SensorsFile::default(),
            map: None,
        }
    }
}

/// `[plant]`: true parameters that differ from the nominal ones.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlantFile {
    /// True platform mass (kg). Default: nominal.
    pub m_c: Option<f64>,
    /// True wheel mass (kg). Default: nominal.
    pub m_w: Option<f64>,
    /// True platform inertia (kg m²). Default: nominal.
    pub i_c: Option<f64>,
    /// True wheel axle inertia (kg m²). Default: nominal.
    pub i_w: Option<f64>,
    /// True wheel diameter inertia (kg m²). Default: nominal.
    pub i_m: Option<f64>,
    /// True axle-to-C distance (m). Default: nominal.
    pub d: Option<f64>,
    /// True half track (m). Default: nominal.
    pub l: Option<f64>,
    /// True wheel radius (m). Default: nominal.
    pub r: Option<f64>,
    /// `[plant.hysteresis]`: Bouc–Wen hysteretic torque at each wheel,
    /// `τ_h = −(α k φ + (1 − α) k z)`, `ż = A φ̇ − β|φ̇||z|^{n−1}z − γ φ̇|z|^n` (Bouc
    /// 1967, Wen 1976): the keys and defaults of [`BoucWen`] (`k` = 4 N m/rad,
    /// `alpha` = 0, `a` = 1, `beta` = 15, `gamma` = 5, `n` = 1). Valid: `k > 0`,
    /// `0 ≤ α < 1`, `A > 0`, `β + γ > 0`, `β ≥ γ`, `n ≥ 1` (bounded hysteresis, Ikhouane
    /// & Rodellar 2007). Absent = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hysteresis: Option<BoucWen>,
    /// `[plant.friction]`: Coulomb + Stribeck + viscous friction at each wheel,
    /// `τ_f = −[τ_C + (τ_S − τ_C) exp(−(φ̇/ω_S)²)] tanh(φ̇/ω_ε) − b φ̇`
    /// (Armstrong-Hélouvry et al. 1994): the keys and defaults of [`DryFriction`]
    /// (`coulomb` = 0.2 N m, `breakaway` = 0.3 N m, `stribeck_speed` = 0.5 rad/s,
    /// `viscous` = 0.01 N m s/rad, `width` = 0.01 rad/s, large enough for a stable step:
    /// `dt (τ_S/ω_ε + b) ≤ 2.5 λ_min(D)`). Absent = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction: Option<DryFriction>,
    /// `[plant.actuator]`: first-order actuator lag and rate limit. Absent = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorFile>,
}

/// `[plant.actuator]`: `τ̇_a = sat_ρ((τ_c − τ_a)/T_a)` per wheel, `τ_a(0) = 0`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ActuatorFile {
    /// Time constant `T_a` (s): 0 = none, else ≥ `simulation.dt / 2.5`. Default 0.005.
    pub time_constant: f64,
    /// Rate limit `ρ` of the applied torque (N m/s, ≥ 0; needs `time_constant > 0`);
    /// 0 = none. Default 0.
    pub rate_limit: f64,
}

impl Default for ActuatorFile {
    fn default() -> Self {
        ActuatorFile {
            time_constant: 0.005,
            rate_limit: 0.0,
        }
    }
}

/// `[sensors]`: what the controller measures.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorsFile {
    /// `[sensors.encoder]`: quantised wheel encoders. Absent = the exact state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub encoder: Option<EncoderFile>,
    /// `[sensors.estimator]`: how the wheel rates are estimated from the encoder
    /// counts. Absent with encoders on = the recommended observer.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimator: Option<EstimatorFile>,
    /// `[sensors.noise]`: Gaussian noise on what the controller reads. Absent = none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseFile>,
}

impl SensorsFile {
    /// Whether the controller measures the exact state (no sensor table).
    pub fn is_exact(&self) -> bool {
        self.encoder.is_none() && self.estimator.is_none() && self.noise.is_none()
    }
}

/// `[sensors.estimator]`: the wheel-rate estimator between the encoders and every
/// controller (see [`asgism_core::estimator`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorFile {
    /// `observer` (model-based, with the commanded torque), `levant` (implicit robust
    /// exact differentiator) or `backward-difference`. Default `observer`.
    pub kind: String,
    /// The observer's bandwidth `ω₀` (rad/s), `0 < ω₀ T_c ≤ 1`. Default 15
    /// (`asgism_core::RECOMMENDED_BANDWIDTH`).
    pub bandwidth: f64,
    /// Levant's Lipschitz constant `L`, a bound on `|φ̈|` (rad/s²), `> 0`. Default 100.
    pub lipschitz: f64,
    /// The observer's innovation: `interval` (a count read as the interval of angles
    /// it stands for; no correction inside it) or `linear` (the count itself). Default
    /// `interval`.
    pub innovation: String,
    /// What the pose is dead-reckoned on: `estimate` (the estimator's angles) or
    /// `counts` (the raw counts). Default `estimate`.
    pub odometry: String,
}

impl Default for EstimatorFile {
    fn default() -> Self {
        EstimatorFile {
            kind: "observer".into(),
            bandwidth: asgism_core::RECOMMENDED_BANDWIDTH,
            lipschitz: 100.0,
            innovation: "interval".into(),
            odometry: "estimate".into(),
        }
    }
}

/// `[sensors.noise]`: zero-mean Gaussian noise added to what the controller reads,
/// standard deviations per channel (the keys of a campaign's noise table).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NoiseFile {
    /// σ of `x` and `y` (m), `≥ 0`. Default 0.
    pub position: f64,
    /// σ of `θ` (rad), `≥ 0`. Default 0.
    pub heading: f64,
    /// σ of each wheel angle (rad), `≥ 0`. Default 0.
    pub wheel_angle: f64,
    /// σ of each wheel rate (rad/s), `≥ 0`. Default 0.
    pub wheel_rate: f64,
    /// Seed of the noise stream. Default 0.
    pub seed: u64,
}

/// `[sensors.encoder]`: `φ̂ = ⌊φ/Δ⌋Δ`, `Δ = 2π/counts`; `φ̂̇` the backward difference
/// over the control period; the pose by dead reckoning or exact (see
/// [`crate::encoder`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EncoderFile {
    /// Counts per wheel revolution (1 to 10⁹). Default 4096.
    pub counts: i64,
    /// `dead-reckoning` (odometry from the encoders with the nominal `R`, `L`) or
    /// `exact` (the true pose). Default `dead-reckoning`.
    pub pose: String,
}

impl Default for EncoderFile {
    fn default() -> Self {
        EncoderFile {
            counts: 4096,
            pose: "dead-reckoning".into(),
        }
    }
}

/// `[disturbance]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DisturbanceFile {
    /// `none`, `viscous` (the paper's `−gain·Θ q̇`) or `sinusoidal`. Default `viscous`.
    pub kind: String,
    /// Viscous gain (N m s). Default 0.1 (section 8.1).
    pub gain: f64,
    /// The 2×5 matrix `Θ`. Default the paper's `[[1,1,0,1,1],[3,2,0,2,2]]`.
    pub theta: [[f64; 5]; 2],
    /// Sinusoidal amplitude per wheel (N m). Default `[0.5, 0.5]`.
    pub amplitude: [f64; 2],
    /// Sinusoidal frequency (Hz). Default 0.5.
    pub frequency: f64,
    /// Sinusoidal phase per wheel (rad). Default `[0, 0]`.
    pub phase: [f64; 2],
}

impl Default for DisturbanceFile {
    fn default() -> Self {
        DisturbanceFile {
            kind: "viscous".into(),
            gain: 0.1,
            theta: [[1.0, 1.0, 0.0, 1.0, 1.0], [3.0, 2.0, 0.0, 2.0, 2.0]],
            amplitude: [0.5, 0.5],
            frequency: 0.5,
            phase: [0.0, 0.0],
        }
    }
}

/// `[start]`: initial pose, at rest (eq. (52)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StartFile {
    /// x (m). Default −8.
    pub x: f64,
    /// y (m). Default −5.
    pub y: f64,
    /// Heading θ (rad). Default 0.
    pub heading: f64,
}

impl Default for StartFile {
    fn default() -> Self {
        StartFile {
            x: -8.0,
            y: -5.0,
            heading: 0.0,
        }
    }
}

/// `[goal]` (eq. (53)).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GoalFile {
    /// x* (m). Default 8.
    pub x: f64,
    /// y* (m). Default 13.
    pub y: f64,
    /// Target heading θ* used by the full-state output (rad). Default 0.
    pub heading: f64,
    /// Distance counted as reached (m). Default 0.5 (above the look-ahead ℓ = 0.3 m).
    pub tolerance: f64,
}

impl Default for GoalFile {
    fn default() -> Self {
        GoalFile {
            x: 8.0,
            y: 13.0,
            heading: 0.0,
            tolerance: 0.5,
        }
    }
}

/// `[cost]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CostFile {
    /// Weights `f_i` of `|δ_i|`, i = 1..5 (the look-ahead output uses the first two).
    /// Default `[1, 1, 0, 0, 0]` (eq. (49)).
    pub weights: [f64; 5],
    /// Default margin `χ` for obstacles (dimensionless). Default 0.01.
    pub chi: f64,
    /// Default penalty offset `ε` for obstacles. Default 0.5 (`ε_0`).
    pub eps: f64,
    /// Default penalty weight `μ` for obstacles. Default 1.
    pub mu: f64,
}

impl Default for CostFile {
    fn default() -> Self {
        CostFile {
            weights: [1.0, 1.0, 0.0, 0.0, 0.0],
            chi: 0.01,
            eps: 0.5,
            mu: 1.0,
        }
    }
}

/// `[[obstacles]]`: one obstacle and its penalty term.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFile {
    /// `ellipse`, `circle` or `polygon`.
    pub kind: String,
    /// Centre (m), for ellipses and circles.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<[f64; 2]>,
    /// Ellipse matrix `A` (m⁻²), symmetric positive definite.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a: Option<[[f64; 2]; 2]>,
    /// Circle radius (m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Polygon half-planes `[n_x, n_y, b]`: the obstacle is `{n_x x + n_y y ≤ b}`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_planes: Option<Vec<[f64; 3]>>,
    /// Penalty weight `μ`. Default `cost.mu`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// Penalty offset `ε`. Default `cost.eps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eps: Option<f64>,
    /// Margin `χ`. Default `cost.chi`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chi: Option<f64>,
}

/// The paper's three obstacles (section 8.1).
pub fn default_obstacles() -> Vec<ObstacleFile> {
    let e = |c: [f64; 2], a: [[f64; 2]; 2]| ObstacleFile {
        kind: "ellipse".into(),
        center: Some(c),
        a: Some(a),
        radius: None,
        half_planes: None,
        mu: Some(1.0),
        eps: None,
        chi: None,
    };
    vec![
        e([0.0, 0.0], [[0.3, 0.4], [0.4, 0.9]]),
        e([14.0, 7.0], [[0.9, 0.0], [0.0, 0.3]]),
        ObstacleFile {
            kind: "polygon".into(),
            center: None,
            a: None,
            radius: None,
            half_planes: Some(vec![[-1.0, -1.0, -5.0], [1.0, 0.0, 4.0], [0.0, 1.0, 9.0]]),
            mu: Some(1.0),
            eps: None,
            chi: None,
        },
    ]
}

/// `[simulation]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimulationFile {
    /// Horizon (s). Default 60.
    pub duration: f64,
    /// Integration step (s). Default 0.001.
    pub dt: f64,
    /// Control period (s), a whole multiple of `dt`. Default 0.001.
    pub control_period: f64,
    /// Recording period of `trajectory.csv` (s), a whole multiple of `dt`. Default 0.01.
    pub record_period: f64,
    /// A state component beyond this magnitude ends the run as `diverged`. Default 1e6.
    pub divergence_bound: f64,
    /// Actuator saturation `|τ_i|` (N m); 0 = none. Default 0.
    pub torque_limit: f64,
    /// Radius of the vehicle footprint disc for clearances (m). Default 0 (a point).
    pub footprint_radius: f64,
    /// End the run once the goal tolerance is entered. Default false.
    pub stop_at_goal: bool,
    /// End the run once the vehicle has stayed inside the goal tolerance for this long
    /// without a break (s); 0 = never. Default 0. A truncation of the horizon for
    /// campaigns (issue #27): the summary then covers `[0, stop]` (see
    /// [`crate::metrics::Metrics::settle_time`]). Written only when set.
    #[serde(skip_serializing_if = "is_zero")]
    pub settle_time: f64,
    /// End the run at the first step with a negative clearance (a collision: `collided`,
    /// hence no success, is then already decided). Default false. Written only when set.
    #[serde(skip_serializing_if = "is_false")]
    pub stop_at_collision: bool,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_false(v: &bool) -> bool {
    !*v
}

impl Default for SimulationFile {
    fn default() -> Self {
        SimulationFile {
            duration: 60.0,
            dt: 0.001,
            control_period: 0.001,
            record_period: 0.01,
            divergence_bound: 1e6,
            torque_limit: 0.0,
            footprint_radius: 0.0,
            stop_at_goal: false,
            settle_time: 0.0,
            stop_at_collision: false,
        }
    }
}

/// `[map]`: an occupancy grid in the ROS `map_server` format (see `docs/maps.md` and
/// [`asgism_map`]). Its blocked cells become one obstacle after `[[obstacles]]`,
/// answered by the exact signed distance to the cell squares, one penalty term.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapFile {
    /// The `map_server` YAML, relative to the scenario file (or absolute). A loaded
    /// scenario keeps it absolute, so the effective file written with the results
    /// runs from anywhere.
    pub yaml: String,
    /// What an unknown cell is: `occupied` (default) or `free`.
    #[serde(default = "default_unknown")]
    pub unknown: String,
    /// Penalty weight `μ` of the map in the cost (33) (an extension: the
    /// paper has analytic obstacles only). Default `cost.mu`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mu: Option<f64>,
    /// Penalty offset `ε` of the map. Default `cost.eps`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eps: Option<f64>,
}

fn default_unknown() -> String {
    "occupied".into()
}
