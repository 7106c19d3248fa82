//! The scenario file format (TOML). Every field has a default: the seed paper's example.
//!
//! See `scenarios/paper.toml` for the documented file; units are SI and radians.

use serde::{Deserialize, Serialize};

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
    /// Nominal vehicle parameters: what the controller believes (and, unless `[plant]`
    /// overrides them, the plant too).
    #[serde(default)]
    pub vehicle: VehicleFile,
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
}

fn default_name() -> String {
    "paper".into()
}

impl Default for ScenarioFile {
    fn default() -> Self {
        ScenarioFile {
            name: default_name(),
            description: String::new(),
            vehicle: VehicleFile::default(),
            plant: PlantFile::default(),
            disturbance: DisturbanceFile::default(),
            start: StartFile::default(),
            goal: GoalFile::default(),
            cost: CostFile::default(),
            obstacles: default_obstacles(),
            controller: ControllerFile::default(),
            simulation: SimulationFile::default(),
        }
    }
}

/// `[vehicle]`: nominal physical parameters (Pioneer 3-DX-like defaults).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VehicleFile {
    /// Platform mass (kg). Default 16.
    pub m_c: f64,
    /// Mass of each wheel with motor (kg). Default 1.5.
    pub m_w: f64,
    /// Platform yaw inertia about C (kg m²). Default 0.1307.
    pub i_c: f64,
    /// Wheel inertia about its axle (kg m²). Default 0.04.
    pub i_w: f64,
    /// Wheel inertia about a diameter (kg m²). Default 0.02.
    pub i_m: f64,
    /// Axle midpoint to centre of mass (m). Default 0.04451.
    pub d: f64,
    /// Half track width (m). Default 0.1655.
    pub l: f64,
    /// Wheel radius (m). Default 0.0975.
    pub r: f64,
}

impl Default for VehicleFile {
    fn default() -> Self {
        let p = asgism_core::DiffDriveParams::default();
        VehicleFile {
            m_c: p.m_c,
            m_w: p.m_w,
            i_c: p.i_c,
            i_w: p.i_w,
            i_m: p.i_m,
            d: p.d,
            l: p.l,
            r: p.r,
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

/// `[controller]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerFile {
    /// Control law: `asg-ism` (the seed paper), or a baseline `apf`, `cbf`, `smc`, `dwa`
    /// (parameters in `[controller.apf]`, …). Default `asg-ism`.
    pub kind: String,
    /// Sliding output of `asg-ism`: `full-state` (the paper) or `look-ahead`. Default
    /// `full-state`.
    pub output: String,
    /// Look-ahead distance `ℓ` (m) of the `asg-ism` look-ahead output (the baselines
    /// have their own, `controller.apf.lookahead`, …). Default 0.3.
    pub lookahead: f64,
    /// `θ` of eq. (36) (s). Default 0.1.
    pub theta: f64,
    /// Pseudo-inverse regularisation `ρ ≥ 0`. Default: 0.01 for `full-state`, 0 for
    /// `look-ahead` (see `scenarios/paper.toml`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rho: Option<f64>,
    /// Reaching margin `ρ₀`. Default 1.
    pub rho0: f64,
    /// Disturbance bound `F⁺`. Default 10 (see `scenarios/paper.toml`).
    pub f_plus: f64,
    /// `sign` (as printed) or `saturation`. Default `sign`.
    pub switching: String,
    /// Boundary-layer width for `saturation` (units of `s`). Default 0.05.
    pub boundary_layer: f64,
    /// `[controller.apf]`: artificial potential field parameters.
    pub apf: ApfFile,
    /// `[controller.cbf]`: control-barrier-function filter parameters.
    pub cbf: CbfFile,
    /// `[controller.smc]`: conventional sliding-mode parameters.
    pub smc: SmcFile,
    /// `[controller.dwa]`: dynamic-window-approach parameters.
    pub dwa: DwaFile,
}

impl Default for ControllerFile {
    fn default() -> Self {
        ControllerFile {
            kind: "asg-ism".into(),
            output: "full-state".into(),
            lookahead: 0.3,
            theta: 0.1,
            rho: None,
            rho0: 1.0,
            f_plus: 10.0,
            switching: "sign".into(),
            boundary_layer: 0.05,
            apf: ApfFile::default(),
            cbf: CbfFile::default(),
            smc: SmcFile::default(),
            dwa: DwaFile::default(),
        }
    }
}

/// Default look-ahead distance of the `apf`, `cbf` and `smc` baselines (m).
pub const BASELINE_LOOKAHEAD: f64 = 0.15;

/// `[controller.apf]`: artificial potential field (Khatib 1986) on the look-ahead point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ApfFile {
    /// Look-ahead distance `ℓ` of the controlled point (m), ≠ 0. Default 0.15: below the
    /// default goal tolerance 0.25 m, so that parking the point on the goal brings the
    /// axle midpoint (`ℓ` behind it) within the tolerance.
    pub lookahead: f64,
    /// Attractive stiffness `k_p` (s⁻²), > 0. Default 1.
    pub kp: f64,
    /// Attractive damping `k_v` (s⁻¹), > 0. Default 2.
    pub kv: f64,
    /// Speed limit of the attraction `v_max` (m/s), > 0. Default 1.
    pub v_max: f64,
    /// Repulsive gain `η` (m⁴/s²), ≥ 0. Default 0.5.
    pub eta: f64,
    /// Influence distance `ρ₀` (m), > 0. Default 1.5.
    pub influence: f64,
    /// Margin by which every obstacle is inflated (m), ≥ 0. Default 0.5.
    pub margin: f64,
}

impl Default for ApfFile {
    fn default() -> Self {
        let p = asgism_core::ApfParams::default();
        ApfFile {
            lookahead: BASELINE_LOOKAHEAD,
            kp: p.kp,
            kv: p.kv,
            v_max: p.v_max,
            eta: p.eta,
            influence: p.influence,
            margin: p.margin,
        }
    }
}

/// `[controller.cbf]`: control-barrier-function safety filter (Ames et al. 2017) over a
/// PD law, on the look-ahead point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CbfFile {
    /// Look-ahead distance `ℓ` of the controlled point (m), ≠ 0. Default 0.15: below the
    /// default goal tolerance 0.25 m, so that parking the point on the goal brings the
    /// axle midpoint (`ℓ` behind it) within the tolerance.
    pub lookahead: f64,
    /// Nominal stiffness `k_p` (s⁻²), > 0. Default 1.
    pub kp: f64,
    /// Nominal damping `k_v` (s⁻¹), > 0. Default 2.
    pub kv: f64,
    /// Speed limit of the nominal law `v_max` (m/s), > 0. Default 1.
    pub v_max: f64,
    /// `k₀` of `ḧ + k₁ḣ + k₀h ≥ 0` (s⁻²), > 0. Default 1.
    pub k0: f64,
    /// `k₁` of `ḧ + k₁ḣ + k₀h ≥ 0` (s⁻¹), > 0, with `k₁² ≥ 4k₀` (real poles). Default 2.
    pub k1: f64,
    /// Margin by which every obstacle is inflated (m), ≥ 0. Default 0.5.
    pub margin: f64,
    /// Bound on each component of the look-ahead acceleration (m/s²), ≥ 0; 0 = none.
    /// Default 0.
    pub accel_limit: f64,
}

impl Default for CbfFile {
    fn default() -> Self {
        let p = asgism_baselines::CbfParams::default();
        CbfFile {
            lookahead: BASELINE_LOOKAHEAD,
            kp: p.kp,
            kv: p.kv,
            v_max: p.v_max,
            k0: p.k0,
            k1: p.k1,
            margin: p.margin,
            accel_limit: p.accel_limit,
        }
    }
}

/// `[controller.smc]`: conventional sliding mode with a reaching phase on the look-ahead
/// point (no integral term, no obstacles).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SmcFile {
    /// Look-ahead distance `ℓ` of the controlled point (m), ≠ 0. Default 0.15: below the
    /// default goal tolerance 0.25 m, so that parking the point on the goal brings the
    /// axle midpoint (`ℓ` behind it) within the tolerance.
    pub lookahead: f64,
    /// Surface slope `λ` of `s = ė + λe` (s⁻¹), > 0. Default 0.5.
    pub lambda: f64,
    /// Speed limit of the surface (m/s), ≥ 0; 0 = none. Default 1.
    pub v_max: f64,
    /// Disturbance bound `F⁺` in the gain `k = ‖J D⁻¹ Jᵀ‖F⁺ + ρ₀` (N m), ≥ 0. Default 10.
    pub f_plus: f64,
    /// Reaching margin `ρ₀` of the gain (m/s²), ≥ 0. Default 1.
    pub rho0: f64,
    /// `sign` or `saturation`. Default `sign`.
    pub switching: String,
    /// Boundary-layer width for `saturation` (m/s, the units of `s`), > 0. Default 0.05.
    pub boundary_layer: f64,
}

impl Default for SmcFile {
    fn default() -> Self {
        let p = asgism_core::SmcParams::default();
        SmcFile {
            lookahead: BASELINE_LOOKAHEAD,
            lambda: p.lambda,
            v_max: p.v_max,
            f_plus: p.f_plus,
            rho0: p.rho0,
            switching: "sign".into(),
            boundary_layer: 0.05,
        }
    }
}

/// `[controller.dwa]`: dynamic window approach (Fox, Burgard, Thrun 1997) with a
/// wheel-rate PI torque loop.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DwaFile {
    /// Largest forward speed (m/s), > 0. Default 1.
    pub v_max: f64,
    /// Largest yaw rate (rad/s), > 0. Default 1.5.
    pub omega_max: f64,
    /// Forward acceleration of the window and of braking (m/s²), > 0. Default 1.
    pub accel: f64,
    /// Yaw acceleration of the window (rad/s²), > 0. Default 2.
    pub yaw_accel: f64,
    /// Re-planning period (s), > 0. Default 0.1.
    pub period: f64,
    /// Rollout horizon (s), > 0. Default 2.
    pub horizon: f64,
    /// Rollout check step (s), > 0. Default 0.1.
    pub rollout_step: f64,
    /// Number of speed samples in the window, 1 to 1000. Default 11.
    pub samples_v: usize,
    /// Number of yaw-rate samples in the window, 1 to 1000. Default 21.
    pub samples_omega: usize,
    /// Weight of the heading term, ≥ 0. Default 2.
    pub heading_weight: f64,
    /// Weight of the free-path-length term, ≥ 0. Default 0.2.
    pub clearance_weight: f64,
    /// Weight of the velocity term, ≥ 0. Default 0.2.
    pub velocity_weight: f64,
    /// Cap of the free path length (m), > 0. Default 2.
    pub clearance_cap: f64,
    /// Margin by which every obstacle is inflated (m), ≥ 0. Default 0.5.
    pub margin: f64,
    /// Proportional gain of the wheel-rate loop (s⁻¹), ≥ 0. Default 10.
    pub kp: f64,
    /// Integral gain of the wheel-rate loop (s⁻²), ≥ 0. Default 25.
    pub ki: f64,
}

impl Default for DwaFile {
    fn default() -> Self {
        let p = asgism_core::DwaParams::default();
        DwaFile {
            v_max: p.v_max,
            omega_max: p.omega_max,
            accel: p.accel,
            yaw_accel: p.yaw_accel,
            period: p.period,
            horizon: p.horizon,
            rollout_step: p.rollout_step,
            samples_v: p.samples_v,
            samples_omega: p.samples_omega,
            heading_weight: p.heading_weight,
            clearance_weight: p.clearance_weight,
            velocity_weight: p.velocity_weight,
            clearance_cap: p.clearance_cap,
            margin: p.margin,
            kp: p.kp,
            ki: p.ki,
        }
    }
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
        }
    }
}
