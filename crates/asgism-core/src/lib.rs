//! # asgism-core
//!
//! The mathematics of the seed paper (Vargas, Meda, Poznyak, "ASG Version of Integral
//! Sliding Mode Robust Controller for AV Nonholonomic 2D Models Avoiding Obstacles"),
//! without I/O and without heap allocation:
//!
//! * [`vehicle`] — the differential-drive model of section 4: `Λ(q)` (12), `S(q)` (24),
//!   `M`, `V` (22), `D`, `V̄` (29) and the reduced dynamics (28);
//! * [`obstacle`] — the obstacle shapes of section 8.1 with exact clearances;
//! * [`cost`] — the penalty cost (33)/(49) and its subgradient (50)–(51);
//! * [`output`] — sliding outputs (full state, look-ahead point);
//! * [`control`] — the ASG-ISM law (36), (43)–(45), and the baselines APF, SMC, DWA;
//! * [`estimator`] — wheel-rate estimators for quantised encoders (backward difference,
//!   a model-based observer, Levant's differentiator in an implicit discretisation);
//! * [`disturbance`], [`plant`], [`effects`] — what the plant knows and the controller
//!   does not (effects: Bouc–Wen hysteresis, dry friction, actuator lag).
//!
//! Units are SI and radians throughout.
#![no_std]
// `!(x > 0.0)` is deliberate throughout: it rejects NaN, which `x <= 0.0` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod control;
pub mod cost;
pub mod disturbance;
pub mod effects;
pub mod estimator;
pub mod obstacle;
pub mod obstacle_map;
pub mod output;
pub mod params;
pub mod plant;
pub mod vehicle;

pub use control::apf::{Apf, ApfParams};
pub use control::asg_ism::{AsgIsm, AsgIsmParams, Switching};
pub use control::asg_ism_safe::{AsgIsmSafe, AsgIsmSafeParams, NavField};
pub use control::dwa::{Dwa, DwaObjective, DwaParams};
pub use control::plan_track::{PlanTrack, PlanTrackParams};
pub use control::smc::{Smc, SmcParams};
pub use control::{ControlError, Controller, Diagnostics};
pub use cost::{Cost, Penalty, PenaltyCost, Subgradient};
pub use disturbance::{Disturbance, DisturbanceModel};
pub use effects::{Actuator, BoucWen, DryFriction, Effects, ExtStateVector};
pub use estimator::{EstimatorKind, WheelRateEstimator, RECOMMENDED_BANDWIDTH};
pub use obstacle::{Obstacle, Polygon};
pub use obstacle_map::{MapField, MapObstacle};
pub use output::{FullState, LookAhead, SlidingOutput};
pub use params::{ParamError, Rule};
pub use plant::Plant;
pub use vehicle::{DiffDriveParams, State, StateVector};
