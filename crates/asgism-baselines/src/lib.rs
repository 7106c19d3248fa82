//! # asgism-baselines
//!
//! Baseline controllers of asgism that need `std`: the control-barrier-function safety
//! filter [`cbf::Cbf`] (Ames et al. 2017), whose quadratic program is solved at every
//! update by the exact small solver [`qp::project`], and model predictive path integral
//! control [`mppi::Mppi`] as Nav2 implements it. The `no_std` baselines (artificial potential field,
//! conventional sliding mode, dynamic window approach) are in
//! [`asgism_core::control`].
//!
//! Every controller implements [`asgism_core::Controller`] and holds only the nominal
//! vehicle model and its measurements.

pub mod cbf;
pub mod mppi;
pub mod qp;

pub use cbf::{Cbf, CbfParams};
pub use mppi::{InitialRates, Mppi, MppiParams};
