//! asgism's controller and plant as ROS 2 nodes over DDS, with no ROS installation:
//! `ros2-client` on RustDDS (Atostek), messages as hand-written serde structs
//! ([`msg`]).
//!
//! - [`control`]: the controller node's logic (measurements → efforts and a status),
//!   behind a `ros2_control` `forward_command_controller` with `interface_name:
//!   effort`;
//! - [`sim`]: the robot node's logic (the scenario's plant, its sensor);
//! - [`dds`]: the topics, QoS and loops of both nodes (`asgism ros2 control`, `asgism
//!   ros2 sim`).
//!
//! See `docs/ros2.md` for the topics, parameters, QoS and what was tested.

pub mod control;
pub mod dds;
pub mod msg;
pub mod sim;

pub use control::{ControlCore, ControlParams, Fault};
pub use dds::{run_control, run_sim, ControlOptions, SimOptions};
pub use sim::SimCore;
