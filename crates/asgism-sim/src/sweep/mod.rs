//! Seeded Monte Carlo robustness campaigns ("sweeps").
//!
//! A campaign file ([`file::CampaignFile`], TOML) names a base scenario, the controllers
//! to run and distributions over what the paper's Assumptions 2–3 leave uncertain: the
//! true plant parameters (the controller keeps its nominal model), the disturbance
//! (the base scenario's, scaled; a bounded piecewise-constant random torque; a
//! sinusoid), the plant's unmodelled effects (Bouc–Wen hysteresis, dry friction,
//! actuator lag) and the encoder resolution (`docs/effects.md`), measurement noise on
//! `q` and `φ̇` (hence `q̇ = S(q)φ̇`), the control period, the actuator saturation, the
//! initial pose and a random field of circular obstacles.
//!
//! Sample `i` is drawn from streams seeded by `hash(campaign seed, i)` only
//! ([`rng`]), and run with every controller on the same draw. Its results depend on
//! nothing else — not on the number of threads, the order samples run in, or the shard
//! that runs it — and the arithmetic (integer hashing, IEEE operations, the pure-Rust
//! `libm`) is the same on every machine, so shards run on different nodes merge into
//! the single-process result bit for bit.
//!
//! The pieces, in data-flow order:
//!
//! * [`campaign::Campaign::load`] — parse and validate (one-line errors naming file,
//!   field and value);
//! * [`campaign::Campaign::sample`] — draw sample `i` ([`sample::Sample`]);
//! * [`campaign::Campaign::run_sample`] — run it with one controller;
//! * [`table`] — the rows of `samples.csv`, and reading them back;
//! * [`mod@report`] — `summary.json` and `summary.md`, from the rows alone.
//!
//! Running many samples in parallel, resuming and sharding are the binary's
//! (`asgism sweep`).

pub mod campaign;
pub mod dist;
pub mod file;
pub mod report;
pub mod rng;
pub mod sample;
pub mod table;

pub use crate::sensing::NoisySensor;
pub use campaign::{controller_overrides, BaseSource, Campaign, CampaignError, BUILTIN_PAPER};
pub use report::{markdown, report, CampaignReport};
pub use sample::{Sample, SampleDisturbance, SampleRun};
pub use table::{Table, TableError};
