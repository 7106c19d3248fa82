//! The campaign file format (TOML). See `campaigns/paper-robustness.toml` for a
//! documented example; units are SI and radians.
//!
//! Every distribution is a table with exactly one key:
//!
//! | form | value of a sample |
//! |---|---|
//! | `{ rel = r }` | `base · (1 + U(−r, r))`, a relative ± spread around the base scenario's value |
//! | `{ abs = a }` | `base + U(−a, a)`, an absolute ± spread around the base scenario's value |
//! | `{ uniform = [lo, hi] }` | `U(lo, hi)` |
//! | `{ choice = [v1, v2, …] }` | one of the values, each equally likely |
//! | `{ value = v }` | `v` in every sample |

use serde::{Deserialize, Serialize};

/// A distribution of one scalar (see the module documentation).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DistFile {
    /// Relative ± spread around the base value (dimensionless, `0 ≤ r`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rel: Option<f64>,
    /// Absolute ± spread around the base value (unit of the field, `0 ≤ a`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub abs: Option<f64>,
    /// Uniform on `[lo, hi)` (unit of the field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uniform: Option<[f64; 2]>,
    /// Uniform choice among the values (unit of the field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choice: Option<Vec<f64>>,
    /// A fixed value (unit of the field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
}

/// A whole campaign file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignFile {
    /// Name (the default output directory is `out/<name>`). Default: the file stem.
    #[serde(default)]
    pub name: Option<String>,
    /// Free text. Default empty.
    #[serde(default)]
    pub description: String,
    /// Base scenario: a path relative to the campaign file, or `builtin:paper`.
    /// Default `builtin:paper`.
    #[serde(default = "default_scenario")]
    pub scenario: String,
    /// `KEY=VALUE` overrides of the base scenario, as `asgism run --set` takes them
    /// (e.g. `"simulation.duration=10"`). Default none.
    #[serde(default)]
    pub set: Vec<String>,
    /// Controllers to run on every sample, by name: `asg-ism/full-state`,
    /// `asg-ism/look-ahead`, `base` (the base scenario's own controller), or another
    /// `controller.kind` of the scenario format (optionally `kind/output`).
    /// Default `["base"]`.
    #[serde(default = "default_controllers")]
    pub controllers: Vec<String>,
    /// Number of samples (1 to 10⁶, [`super::campaign::MAX_SAMPLES`]). Default 100.
    #[serde(default = "default_samples")]
    pub samples: u64,
    /// Campaign seed (0 to 2⁶³ − 1). Sample `i` has the seed `hash(seed, i)`. Default 0.
    #[serde(default)]
    pub seed: u64,
    /// What counts as a success: `reached-safe` (the goal reached, no collision, no
    /// numerical failure), `reached` (the goal reached, no numerical failure) or `safe`
    /// (no collision, no numerical failure). Default `reached-safe`.
    #[serde(default = "default_success")]
    pub success: String,
    /// Number of equal-width bins of the uncertainty level in the success-rate figure
    /// and table (1 to 100). Default 10.
    #[serde(default = "default_bins")]
    pub bins: usize,
    /// True plant parameters (the controller keeps the nominal `[vehicle]` model).
    #[serde(default)]
    pub plant: PlantDist,
    /// Disturbances acting on the plant.
    #[serde(default)]
    pub disturbance: DisturbanceDist,
    /// Measurement noise: the older spelling of `[sensors.noise]` (an alias; its
    /// columns are `noise.*`).
    #[serde(default)]
    pub noise: NoiseDist,
    /// Sampled sensor properties (encoder resolution).
    #[serde(default)]
    pub sensors: SensorsDist,
    /// Sampled-data timing and actuator.
    #[serde(default)]
    pub simulation: SimulationDist,
    /// Initial pose.
    #[serde(default)]
    pub start: StartDist,
    /// A random field of circular obstacles added to the base scenario's.
    #[serde(default)]
    pub obstacles: Option<ObstacleFieldFile>,
    /// Start and goal of each sample drawn in the free space of the base scene (a map
    /// scene's, issue #26).
    #[serde(default)]
    pub free_space: Option<FreeSpaceFile>,
}

/// `[free_space]`: each sample's start and goal (x, y) drawn uniformly in `region`
/// among the points whose exact distance to every obstacle of the base scene (its
/// map's cell squares, its analytic obstacles) is at least `clearance`, the goal at
/// least `min_distance` from the start; by rejection with the sample's own generator
/// (up to 10,000 tries each; a sample without such a point keeps the base's). The
/// columns `start.x`, `start.y`, `goal.x`, `goal.y` of `samples.csv` hold them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FreeSpaceFile {
    /// Least distance of each drawn point to every obstacle (m), > 0. Default: the
    /// base scene's footprint radius + 0.1.
    #[serde(default)]
    pub clearance: Option<f64>,
    /// Least start–goal distance (m), ≥ 0. Default 2.
    #[serde(default = "default_min_distance")]
    pub min_distance: f64,
    /// `[[x_min, y_min], [x_max, y_max]]` where points are drawn (m). Default: the
    /// bounding box of the base scene's obstacles.
    #[serde(default)]
    pub region: Option<[[f64; 2]; 2]>,
}

fn default_min_distance() -> f64 {
    2.0
}

fn default_scenario() -> String {
    "builtin:paper".into()
}
fn default_controllers() -> Vec<String> {
    vec!["base".into()]
}
fn default_samples() -> u64 {
    100
}
fn default_success() -> String {
    "reached-safe".into()
}
fn default_bins() -> usize {
    10
}

/// `[plant]`: distributions of the true vehicle parameters; `rel`/`abs` are around the
/// base scenario's plant value (the nominal one unless its `[plant]` says otherwise).
/// Absent = the base value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantDist {
    /// Platform mass `m_c` (kg), > 0.
    pub m_c: Option<DistFile>,
    /// Mass of each wheel with motor `m_w` (kg), > 0.
    pub m_w: Option<DistFile>,
    /// Platform yaw inertia `I_c` (kg m²), > 0.
    pub i_c: Option<DistFile>,
    /// Wheel inertia about its axle `I_w` (kg m²), > 0.
    pub i_w: Option<DistFile>,
    /// Wheel inertia about a diameter `I_m` (kg m²), > 0.
    pub i_m: Option<DistFile>,
    /// Axle midpoint to centre of mass `d` (m), any.
    pub d: Option<DistFile>,
    /// Half track width `L` (m), > 0.
    pub l: Option<DistFile>,
    /// Wheel radius `R` (m), > 0.
    pub r: Option<DistFile>,
    /// `[plant.hysteresis]`: the sampled Bouc–Wen hysteresis (issue 16).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hysteresis: Option<HysteresisDist>,
    /// `[plant.friction]`: the sampled dry friction (issue 16).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionDist>,
    /// `[plant.actuator]`: the sampled actuator lag (issue 16).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actuator: Option<ActuatorDist>,
}

/// `[plant.hysteresis]` of a campaign: a Bouc–Wen hysteretic torque at each wheel (the
/// scenario's `[plant.hysteresis]`, see `docs/effects.md`) with sampled parameters.
/// The table's presence switches the hysteresis on in every sample; a key left out
/// keeps the base scenario's value, or the scenario table's default when the base has
/// no `[plant.hysteresis]`; `rel`/`abs` are around that value. Every draw must lie in
/// the bounded-hysteresis region of Ikhouane & Rodellar (2007), checked over the whole
/// support at load: `k > 0`, `0 ≤ α < 1`, `A > 0`, `n ≥ 1`, and for every pair of draws
/// `β + γ > 0` and `γ ≤ β` (i.e. `min β + min γ > 0` and `max γ ≤ min β`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HysteresisDist {
    /// Stiffness `k` (N m/rad), > 0.
    pub k: Option<DistFile>,
    /// Elastic ratio `α` (dimensionless), `0 ≤ α < 1`.
    pub alpha: Option<DistFile>,
    /// `A` (dimensionless), > 0.
    pub a: Option<DistFile>,
    /// `β` (rad^−n).
    pub beta: Option<DistFile>,
    /// `γ` (rad^−n).
    pub gamma: Option<DistFile>,
    /// Exponent `n` (dimensionless), ≥ 1.
    pub n: Option<DistFile>,
}

/// `[plant.friction]` of a campaign: Coulomb + Stribeck + viscous friction at each
/// wheel (the scenario's `[plant.friction]`, see `docs/effects.md`) with sampled
/// parameters. The table's presence switches the friction on in every sample; a key
/// left out keeps the base scenario's value, or the scenario table's default when the
/// base has no `[plant.friction]`; `rel`/`abs` are around that value. Checked over the
/// whole support at load: `coulomb ≥ 0`, `breakaway ≥ coulomb` for every pair of draws
/// (`min breakaway ≥ max coulomb`), `stribeck_speed > 0`, `viscous ≥ 0`, `width > 0`,
/// and the RK4 stability of the regularised friction at its stiffest draw,
/// `dt (max τ_S / min ω_ε + max b) ≤ 2.5 λ_min(D)` with the least `λ_min(D)` over the
/// sampled plant parameters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionDist {
    /// Coulomb torque `τ_C` (N m), ≥ 0.
    pub coulomb: Option<DistFile>,
    /// Breakaway torque `τ_S` (N m), ≥ `coulomb`.
    pub breakaway: Option<DistFile>,
    /// Stribeck speed `ω_S` (rad/s), > 0.
    pub stribeck_speed: Option<DistFile>,
    /// Viscous coefficient `b` (N m s/rad), ≥ 0.
    pub viscous: Option<DistFile>,
    /// Regularisation width `ω_ε` (rad/s), > 0.
    pub width: Option<DistFile>,
}

/// `[plant.actuator]` of a campaign: the time constant `T_a` of the first-order lag
/// `τ̇_a = (τ_c − τ_a)/T_a` between commanded and applied torque (the scenario's
/// `[plant.actuator]`, see `docs/effects.md`). `rel`/`abs` are around the base
/// scenario's `T_a` (0 when it has no lag). Absent = the base scenario's actuator.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorDist {
    /// Time constant `T_a` (s), ≥ 0; 0 = no lag. A draw below `simulation.dt / 2.5`
    /// (the fixed-step RK4 stability limit of the lag) is taken as 0, i.e. no lag;
    /// `samples.csv` holds the value used. The base scenario's rate limit, if any, is
    /// kept whenever the draw is a lag.
    pub time_constant: Option<DistFile>,
}

/// `[sensors]` of a campaign: sampled sensor properties. Absent = the base scenario's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsDist {
    /// `[sensors.encoder]`: the sampled encoder resolution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder: Option<EncoderDist>,
    /// `[sensors.noise]`: sampled measurement noise, the scenario's `[sensors.noise]`
    /// keys (the top-level `[noise]` is its older spelling; give one of the two). Its
    /// `samples.csv` columns are `sensors.noise.*` (`noise.*` under the old spelling).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseDist>,
}

/// `[sensors.encoder]` of a campaign: quantised wheel encoders (the scenario's
/// `[sensors.encoder]`, see `docs/effects.md`) with a sampled resolution. The pose
/// source is the base scenario's, or dead reckoning when the base has no encoder.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EncoderDist {
    /// Counts per wheel revolution, 1 to 10⁹, each draw rounded to the nearest integer.
    /// `rel`/`abs` need a base scenario with `[sensors.encoder]`.
    pub counts: Option<DistFile>,
}

/// `[disturbance]`: the sample's `F̄` is the base scenario's disturbance times `scale`,
/// plus the optional components below.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceDist {
    /// Multiplier of the base scenario's disturbance (dimensionless, ≥ 0; for the
    /// paper's `−0.1 Θ q̇` it scales the gain 0.1). Absent = 1.
    pub scale: Option<DistFile>,
    /// A bounded piecewise-constant random torque, added.
    pub piecewise: Option<PiecewiseDist>,
    /// A sinusoidal torque, added.
    pub sinusoidal: Option<SinusoidalDist>,
}

/// `[disturbance.piecewise]`: on each interval of length `period` every wheel gets an
/// independent torque uniform in `[−amplitude, amplitude)`, from the sample's seed.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PiecewiseDist {
    /// Bound per wheel (N m), ≥ 0. Required.
    pub amplitude: DistFile,
    /// Hold time (s), > 0. Default `{ value = 1.0 }`.
    #[serde(default = "default_period")]
    pub period: DistFile,
}

fn default_period() -> DistFile {
    DistFile {
        value: Some(1.0),
        ..DistFile::default()
    }
}

/// `[disturbance.sinusoidal]`: `F̄_i = amplitude · sin(2π frequency t + phase_i)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SinusoidalDist {
    /// Amplitude, the same on both wheels (N m), ≥ 0. Required.
    pub amplitude: DistFile,
    /// Frequency (Hz), ≥ 0. Default `{ value = 0.5 }`.
    #[serde(default = "default_frequency")]
    pub frequency: DistFile,
    /// Phase, drawn independently for each wheel (rad). Default `{ uniform = [0, 2π] }`.
    #[serde(default = "default_phase")]
    pub phase: DistFile,
}

fn default_frequency() -> DistFile {
    DistFile {
        value: Some(0.5),
        ..DistFile::default()
    }
}

fn default_phase() -> DistFile {
    DistFile {
        uniform: Some([0.0, core::f64::consts::TAU]),
        ..DistFile::default()
    }
}

/// `[noise]`: zero-mean Gaussian noise added to every measurement the controller takes
/// (fresh at each control update, from the sample's seed); each field is the standard
/// deviation. Absent = exact measurements.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseDist {
    /// σ of `x_a` and `y_a` (m), ≥ 0.
    pub position: Option<DistFile>,
    /// σ of `θ` (rad), ≥ 0.
    pub heading: Option<DistFile>,
    /// σ of `φ_R` and `φ_L` (rad), ≥ 0.
    pub wheel_angle: Option<DistFile>,
    /// σ of `φ̇_R` and `φ̇_L` (rad/s), ≥ 0: the noise on `q̇ = S(q) φ̇`.
    pub wheel_rate: Option<DistFile>,
}

/// `[simulation]`: sampled timing and actuator limits. Absent = the base value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationDist {
    /// Control period (s), > 0; each sample is rounded to the nearest whole multiple
    /// of `simulation.dt` (at least one step). Every `choice` value must already be one.
    pub control_period: Option<DistFile>,
    /// Actuator saturation `|τ_i|` (N m), ≥ 0; 0 = none.
    pub torque_limit: Option<DistFile>,
}

/// `[start]`: the initial pose (at rest). Absent = the base value.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartDist {
    /// `x` of the axle midpoint (m).
    pub x: Option<DistFile>,
    /// `y` of the axle midpoint (m).
    pub y: Option<DistFile>,
    /// Heading `θ` (rad).
    pub heading: Option<DistFile>,
}

/// `[obstacles]`: circles added to the base scenario's obstacles, placed uniformly in
/// `region` with a seeded generator; a circle whose forbidden disc would come closer
/// than `keep_clear` to the start or the goal is redrawn (up to 100 times, then left
/// out). The controllers know these obstacles, like the base ones.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleFieldFile {
    /// Number of circles, rounded to the nearest integer (0 to 64). Required.
    pub count: DistFile,
    /// Radius of each circle (m), > 0; drawn per circle. Required.
    pub radius: DistFile,
    /// `[[x_min, y_min], [x_max, y_max]]` of the centres (m). Default: the box spanned
    /// by the base start and goal, grown by 2 m on every side.
    #[serde(default)]
    pub region: Option<[[f64; 2]; 2]>,
    /// Least distance from a circle's forbidden disc to the start and to the goal (m),
    /// ≥ 0. Default 1.
    #[serde(default = "default_keep_clear")]
    pub keep_clear: f64,
    /// Penalty weight `μ` of each circle. Default: the base scenario's `cost.mu`.
    #[serde(default)]
    pub mu: Option<f64>,
    /// Penalty offset `ε` of each circle. Default: the base scenario's `cost.eps`.
    #[serde(default)]
    pub eps: Option<f64>,
    /// Margin `χ` of each circle (0 ≤ χ < 1). Default: the base scenario's `cost.chi`.
    #[serde(default)]
    pub chi: Option<f64>,
}

fn default_keep_clear() -> f64 {
    1.0
}
