//! How a run ended: [`RunStatus`], the simulator's outcome with its time and error
//! (`crate::simulation` returns it), and [`Status`], its name in `summary.json`,
//! `samples.csv` and `comparison.csv` (`crate::metrics` writes it). Both live here, apart
//! from the simulator and the metrics, so that neither of those depends on the other
//! for them (`scripts/module-cycles.sh`).

use asgism_core::ControlError;
use serde::{Deserialize, Serialize};

/// How a run ended. Outcomes are data, not errors: a diverged sample is a result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RunStatus {
    /// Ran to the horizon.
    Completed,
    /// An observer asked to stop (e.g. the goal was reached and the scenario stops there).
    Stopped {
        /// Time of the stop (s).
        t: f64,
    },
    /// The state became non-finite.
    NonFinite {
        /// Time (s).
        t: f64,
    },
    /// A state component exceeded the divergence bound.
    Diverged {
        /// Time (s).
        t: f64,
    },
    /// The control law failed (singular matrix, non-finite torque, infeasible QP,
    /// solver failure).
    ControlFailed {
        /// Time (s).
        t: f64,
        /// What failed.
        error: ControlError,
    },
}

impl RunStatus {
    /// Short name used in `summary.json` (that of [`Status`]).
    pub fn name(&self) -> &'static str {
        Status::from(self).as_str()
    }
    /// Whether the run ended by a numerical failure.
    pub fn is_failure(&self) -> bool {
        !matches!(self, RunStatus::Completed | RunStatus::Stopped { .. })
    }
    /// Time of failure or stop, if any.
    pub fn time(&self) -> Option<f64> {
        match *self {
            RunStatus::Completed => None,
            RunStatus::Stopped { t } | RunStatus::NonFinite { t } | RunStatus::Diverged { t } => {
                Some(t)
            }
            RunStatus::ControlFailed { t, .. } => Some(t),
        }
    }
}

/// How a run ended, as `summary.json`, `samples.csv` and `comparison.csv` name it
/// (the serialised name is [`Status::as_str`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Status {
    /// Ran to the horizon with every metric finite.
    Completed,
    /// Stopped early by request (the goal was reached and the scenario stops there).
    Stopped,
    /// The plant state became non-finite.
    NonFinite,
    /// A state component exceeded `simulation.divergence_bound`.
    Diverged,
    /// The control law met a singular matrix.
    Singular,
    /// A CBF quadratic program without a solution.
    Infeasible,
    /// No collision-free path to the goal (`asg-ism-safe`, `plan-track`).
    NoPath,
    /// Any other failure of the control law (e.g. a non-finite torque).
    ControlFailed,
    /// The simulation ended (`completed` or `stopped`) but a metric of the summary is
    /// not finite (e.g. a distance that overflows for coordinates near `f64::MAX`); its
    /// [`Summary::failure_time`](crate::metrics::Summary::failure_time) is the first step at which one was.
    NonFiniteMetric,
}

impl Status {
    /// Every status, in the order above.
    pub const ALL: [Status; 9] = [
        Status::Completed,
        Status::Stopped,
        Status::NonFinite,
        Status::Diverged,
        Status::Singular,
        Status::Infeasible,
        Status::NoPath,
        Status::ControlFailed,
        Status::NonFiniteMetric,
    ];

    /// The name written in `summary.json` and `samples.csv`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Stopped => "stopped",
            Status::NonFinite => "non_finite",
            Status::Diverged => "diverged",
            Status::Singular => "singular",
            Status::Infeasible => "infeasible",
            Status::NoPath => "no_path",
            Status::ControlFailed => "control_failed",
            Status::NonFiniteMetric => "non_finite_metric",
        }
    }

    /// Whether the run counts as a failure (every status but `completed` and
    /// `stopped`); the CLI exits 3 on one.
    pub fn is_failure(self) -> bool {
        !matches!(self, Status::Completed | Status::Stopped)
    }
}

impl From<&RunStatus> for Status {
    fn from(s: &RunStatus) -> Status {
        match s {
            RunStatus::Completed => Status::Completed,
            RunStatus::Stopped { .. } => Status::Stopped,
            RunStatus::NonFinite { .. } => Status::NonFinite,
            RunStatus::Diverged { .. } => Status::Diverged,
            RunStatus::ControlFailed {
                error: ControlError::Singular,
                ..
            } => Status::Singular,
            RunStatus::ControlFailed {
                error: ControlError::Infeasible,
                ..
            } => Status::Infeasible,
            RunStatus::ControlFailed {
                error: ControlError::NoPath,
                ..
            } => Status::NoPath,
            RunStatus::ControlFailed { .. } => Status::ControlFailed,
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A name that is not a [`Status`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown status {0:?}: must be one of completed, stopped, non_finite, diverged, singular, infeasible, no_path, control_failed, non_finite_metric")]
pub struct UnknownStatus(pub String);

impl std::str::FromStr for Status {
    type Err = UnknownStatus;
    fn from_str(s: &str) -> Result<Status, UnknownStatus> {
        Status::ALL
            .into_iter()
            .find(|st| st.as_str() == s)
            .ok_or_else(|| UnknownStatus(s.to_string()))
    }
}
