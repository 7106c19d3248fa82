//! # asgism-sim
//!
//! Simulation of the seed paper's closed loop: scenarios, fixed-step RK4 with a
//! zero-order hold on the torque, recordings and metrics. Data flows one way:
//! scenario file → [`scenario::Scenario`] → [`run::run`] → [`Recording`] and
//! [`metrics::Summary`].

pub mod checks;
pub mod constrained;
pub mod controllers;
pub mod desired;
pub mod encoder;
pub mod fuzzing;
pub mod input;
pub mod integrate;
pub mod metrics;
pub mod record;
pub mod run;
pub mod scenario;
pub mod scene;
pub mod sensing;
pub mod simulation;
pub mod status;
pub mod sweep;

pub use metrics::{Status, Summary};
pub use record::{Recording, Sample};
pub use run::{run, RunOptions, RunResult};
pub use scenario::{Scenario, ScenarioError};
pub use scene::Scene;
pub use simulation::{RunStatus, SimConfig};
