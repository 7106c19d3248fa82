//! The parameters of `mppi`, with Nav2's name of each (`nav2_mppi_controller`), and their
//! validation.

use asgism_core::params::{check, ParamError, Rule};

/// Tuning of `mppi` (SI units, radians). In brackets: the `nav2_mppi_controller`
/// parameter and its default in Nav2's source where it differs (`docs/mppi.md` has the
/// table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MppiParams {
    /// Number of sampled control sequences `K` [`batch_size`, 1000]. Default 2000 (the
    /// issue's load; Nav2's documentation quotes 2000 at 30 Hz).
    pub batch_size: usize,
    /// Number of steps `N` of each sequence (Nav2: `time_steps`). Default 56.
    pub time_steps: usize,
    /// Step `Δ` of the prediction model (s) (Nav2: `model_dt`). Default 0.05.
    pub model_dt: f64,
    /// Re-planning period `T` (s) [`1 / controller_frequency`, 1/20 in
    /// `controller_server`]. Default 1/30 (30 Hz).
    pub period: f64,
    /// Temperature `λ` of the weights (cost units) (Nav2: `temperature`). Default 0.3.
    pub temperature: f64,
    /// Weight `γ` of the control-cost term `γ uᵀΣ⁻¹ε` (Nav2: `gamma`). Default 0.015.
    pub gamma: f64,
    /// Standard deviation `σ_v` of the speed noise (m/s) (Nav2: `vx_std`). Default 0.2.
    pub vx_std: f64,
    /// Standard deviation `σ_ω` of the yaw-rate noise (rad/s) (Nav2: `wz_std`). Default 0.4.
    pub wz_std: f64,
    /// Largest forward speed (m/s) [`vx_max`, 0.5]. Default 1 (the project's limit).
    pub vx_max: f64,
    /// Smallest (most negative) speed (m/s), ≤ 0 (Nav2: `vx_min`). Default −0.35.
    pub vx_min: f64,
    /// Largest yaw rate (rad/s) [`wz_max`, 1.9]. Default 1.5 (the project's limit).
    pub wz_max: f64,
    /// Largest change of speed per second (m/s²) [`ax_max`, 3 and `ax_min`, −3].
    /// Default 1 (the project's limit).
    pub ax_max: f64,
    /// Largest change of yaw rate per second (rad/s²) [`az_max`, 3.5]. Default 2 (the
    /// project's limit).
    pub az_max: f64,
    /// Savitzky–Golay smoothing of the optimal sequence (9 points, quadratic)
    /// [`sgf_order` 2, always on]. Default on.
    pub smoothing: bool,
    /// Seed of the noise. Default 0.
    pub seed: u64,
    /// Collision radius of the axle midpoint, the inscribed radius of the cost critic
    /// (m): the 0.2 m body plus 0.1 m for the torque loop's lag [the costmap's
    /// inscribed radius]. Default 0.3.
    pub inscribed_radius: f64,
    /// Distance from an obstacle beyond which the inflation cost is 0 (m)
    /// [`inflation_radius` of the inflation layer, 0.55 in `nav2_bringup`]. Default 0.7.
    pub inflation_radius: f64,
    /// Decay rate `k` of the inflation cost `252 e^{−k (d − r_in)}` (1/m)
    /// [`cost_scaling_factor`, 3 in `nav2_bringup`]. Default 3.
    pub cost_scaling_factor: f64,
    /// Spacing of the distance grid of the cost critic (m). Default 0.05 (Nav2's
    /// costmap resolution in `nav2_bringup`).
    pub grid_step: f64,
    /// Weight of the cost critic (Nav2: `CostCritic.cost_weight`). Default 3.81.
    pub cost_weight: f64,
    /// Cost of a sequence that collides (Nav2: `CostCritic.collision_cost`). Default 1e6.
    pub collision_cost: f64,
    /// Within this path length of the goal the inflation cost is off
    /// (Nav2: `CostCritic.near_goal_distance`) (m). Default 0.5.
    pub near_goal_distance: f64,
    /// Stride of the points the cost critic checks (Nav2: `CostCritic.trajectory_point_step`).
    /// Default 2.
    pub cost_point_step: usize,
    /// Weight of the goal critic (Nav2: `GoalCritic.cost_weight`). Default 5.
    pub goal_weight: f64,
    /// Path length to the goal below which the goal critic acts (m)
    /// (Nav2: `GoalCritic.threshold_to_consider`). Default 1.4.
    pub goal_threshold: f64,
    /// Weight of the goal-angle critic (Nav2: `GoalAngleCritic.cost_weight`). Default 3.
    pub goal_angle_weight: f64,
    /// Path length to the goal below which the goal-angle critic acts (m)
    /// (Nav2: `GoalAngleCritic.threshold_to_consider`). Default 0.5.
    pub goal_angle_threshold: f64,
    /// Heading wanted at the goal (rad); `None` switches the goal-angle critic off (the
    /// scenes' goals are points). Default `None`.
    pub goal_heading: Option<f64>,
    /// Weight of the path-follow critic (Nav2: `PathFollowCritic.cost_weight`). Default 5.
    pub path_follow_weight: f64,
    /// Path points beyond the furthest reached one that the path-follow critic aims at
    /// (Nav2: `PathFollowCritic.offset_from_furthest`). Default 6.
    pub path_follow_offset: usize,
    /// Path length to the goal above which the path-follow critic acts (m)
    /// (Nav2: `PathFollowCritic.threshold_to_consider`). Default 1.4.
    pub path_follow_threshold: f64,
    /// Weight of the path-align critic (Nav2: `PathAlignCritic.cost_weight`). Default 10.
    pub path_align_weight: f64,
    /// Reached path points needed before the path-align critic acts
    /// (Nav2: `PathAlignCritic.offset_from_furthest`). Default 20.
    pub path_align_offset: usize,
    /// Stride of the points the path-align critic checks
    /// (Nav2: `PathAlignCritic.trajectory_point_step`). Default 4.
    pub path_align_point_step: usize,
    /// Path length to the goal above which the path-align critic acts (m)
    /// (Nav2: `PathAlignCritic.threshold_to_consider`). Default 0.5.
    pub path_align_threshold: f64,
    /// Weight of the prefer-forward critic (Nav2: `PreferForwardCritic.cost_weight`).
    /// Default 5.
    pub prefer_forward_weight: f64,
    /// Path length to the goal above which the prefer-forward critic acts (m)
    /// (Nav2: `PreferForwardCritic.threshold_to_consider`). Default 0.5.
    pub prefer_forward_threshold: f64,
    /// Weight of the constraint critic (Nav2: `ConstraintCritic.cost_weight`). Default 4.
    pub constraint_weight: f64,
    /// Proportional gain `k_p` of the wheel-rate loop (s⁻¹), as `dwa`. Default 10.
    pub kp: f64,
    /// Integral gain `k_i` of the wheel-rate loop (s⁻²), as `dwa`. Default 25.
    pub ki: f64,
    /// The rates `(v, ω)` a re-plan starts its rollouts and its feasibility from.
    /// Default [`InitialRates::Reference`].
    pub initial_rates: InitialRates,
}

/// Where a re-plan of [`crate::Mppi`] takes the rates `(v, ω)` its sequences start
/// from (the first step's acceleration bounds are taken from them).
///
/// Nav2 takes the odometry's speed (`Optimizer::updateInitialStateVelocities`): on a
/// real base, whose motor drivers track the commanded speed stiffly, the two are close.
/// Here the torque-level wheel-rate PI loop is part of the controller, and a torque
/// disturbance moves the measured rates away from the command; a sequence started
/// from them follows the disturbance (each re-plan may only move `a Δ`, `α Δ` from the
/// knocked rates), and the next command with it: measured on `campaigns/paper-robustness.toml`'s
/// draws (`docs/mppi.md`, "Under the campaign's disturbances"), `Measured` reached 1 of
/// 20, `Reference` 19 of 20. `Reference` keeps the optimisation on the command level,
/// where its model is, and leaves the disturbance to the wheel loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialRates {
    /// The reference the wheel-rate loop tracks at the re-plan's time (the command's
    /// ramp): the default.
    Reference,
    /// The measured wheel rates (Nav2's odometry speed).
    Measured,
}

impl Default for MppiParams {
    fn default() -> Self {
        MppiParams {
            batch_size: 2000,
            time_steps: 56,
            model_dt: 0.05,
            period: 1.0 / 30.0,
            temperature: 0.3,
            gamma: 0.015,
            vx_std: 0.2,
            wz_std: 0.4,
            vx_max: 1.0,
            vx_min: -0.35,
            wz_max: 1.5,
            ax_max: 1.0,
            az_max: 2.0,
            smoothing: true,
            seed: 0,
            inscribed_radius: 0.3,
            inflation_radius: 0.7,
            cost_scaling_factor: 3.0,
            grid_step: 0.05,
            cost_weight: 3.81,
            collision_cost: 1e6,
            near_goal_distance: 0.5,
            cost_point_step: 2,
            goal_weight: 5.0,
            goal_threshold: 1.4,
            goal_angle_weight: 3.0,
            goal_angle_threshold: 0.5,
            goal_heading: None,
            path_follow_weight: 5.0,
            path_follow_offset: 6,
            path_follow_threshold: 1.4,
            path_align_weight: 10.0,
            path_align_offset: 20,
            path_align_point_step: 4,
            path_align_threshold: 0.5,
            prefer_forward_weight: 5.0,
            prefer_forward_threshold: 0.5,
            constraint_weight: 4.0,
            kp: 10.0,
            ki: 25.0,
            initial_rates: InitialRates::Reference,
        }
    }
}

impl MppiParams {
    /// Checks every field: sample and step counts from 1 (at most 100,000 samples and
    /// 1,000 steps, strides at most 1,000), temperature, noise, steps, period, limits,
    /// radii and the grid `> 0`, `vx_min ≤ 0`, the inflation radius above the
    /// inscribed one, the horizon `N Δ` at least the period `T`, weights, thresholds
    /// and gains `≥ 0`; the first field that breaks its rule is named with its value.
    pub fn validate(&self) -> Result<(), ParamError> {
        check(
            "batch_size",
            self.batch_size as f64,
            Rule::Count { max: 100_000 },
        )?;
        check(
            "time_steps",
            self.time_steps as f64,
            Rule::Count { max: 1000 },
        )?;
        check("model_dt", self.model_dt, Rule::Positive)?;
        check("period", self.period, Rule::Positive)?;
        check("temperature", self.temperature, Rule::Positive)?;
        check("gamma", self.gamma, Rule::NonNegative)?;
        check("vx_std", self.vx_std, Rule::Positive)?;
        check("wz_std", self.wz_std, Rule::Positive)?;
        check("vx_max", self.vx_max, Rule::Positive)?;
        if !(self.vx_min.is_finite() && self.vx_min <= 0.0) {
            return Err(ParamError {
                field: "vx_min",
                value: self.vx_min,
                rule: Rule::AtLeast {
                    bound: 0.0,
                    why: "−vx_min ≥",
                    because: "the smallest speed is a reverse speed or 0",
                },
            });
        }
        check("wz_max", self.wz_max, Rule::Positive)?;
        check("ax_max", self.ax_max, Rule::Positive)?;
        check("az_max", self.az_max, Rule::Positive)?;
        check("inscribed_radius", self.inscribed_radius, Rule::Positive)?;
        check(
            "inflation_radius",
            self.inflation_radius,
            Rule::AtLeast {
                bound: self.inscribed_radius,
                why: "inflation_radius ≥ inscribed_radius",
                because: "the inflation band starts at the inscribed radius",
            },
        )?;
        check("inflation_radius", self.inflation_radius, Rule::Positive)?;
        check(
            "cost_scaling_factor",
            self.cost_scaling_factor,
            Rule::NonNegative,
        )?;
        check("grid_step", self.grid_step, Rule::Positive)?;
        for (field, v) in [
            ("cost_weight", self.cost_weight),
            ("collision_cost", self.collision_cost),
            ("near_goal_distance", self.near_goal_distance),
            ("goal_weight", self.goal_weight),
            ("goal_threshold", self.goal_threshold),
            ("goal_angle_weight", self.goal_angle_weight),
            ("goal_angle_threshold", self.goal_angle_threshold),
            ("path_follow_weight", self.path_follow_weight),
            ("path_follow_threshold", self.path_follow_threshold),
            ("path_align_weight", self.path_align_weight),
            ("path_align_threshold", self.path_align_threshold),
            ("prefer_forward_weight", self.prefer_forward_weight),
            ("prefer_forward_threshold", self.prefer_forward_threshold),
            ("constraint_weight", self.constraint_weight),
            ("kp", self.kp),
            ("ki", self.ki),
        ] {
            check(field, v, Rule::NonNegative)?;
        }
        if let Some(h) = self.goal_heading {
            // Finite: |h| ≥ 0 fails only for NaN and ±∞.
            check("goal_heading", h.abs(), Rule::NonNegative)
                .map_err(|e| ParamError { value: h, ..e })?;
        }
        check(
            "cost_point_step",
            self.cost_point_step as f64,
            Rule::Count { max: 1000 },
        )?;
        check(
            "path_align_point_step",
            self.path_align_point_step as f64,
            Rule::Count { max: 1000 },
        )?;
        let need = (self.period / self.model_dt - 1e-9).ceil();
        check(
            "time_steps",
            self.time_steps as f64,
            Rule::AtLeast {
                bound: need,
                why: "time_steps ≥ period / model_dt",
                because: "the horizon must cover the re-planning period",
            },
        )?;
        Ok(())
    }
}
