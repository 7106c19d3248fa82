//! One module per subcommand.

pub mod common;
pub mod compare;
pub mod report;
pub mod ros2;
pub mod run;
pub mod run_dir;
pub mod run_from_sweep;
pub mod serve;
pub mod sweep;
