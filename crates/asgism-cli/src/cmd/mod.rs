//! One module per subcommand.

pub mod common;
pub mod compare;
pub mod report;
pub mod report_beyond;
pub mod run;
pub mod serve;
pub mod sweep;
