//! hydrac-runtime: everything around a controller that runs on a computer
//! with `std` — trajectories and experiments, run metrics, CSV logs and SVG
//! figures. The plant simulator and the rig driver build on these.
//!
//! - [`trajectory`]: spec trajectories with analytic derivatives up to jerk,
//!   and [`Experiment`]s producing the controller's
//!   [`Reference`](hydrac_core::Reference).
//! - [`metrics`]: e_max, ITAE, RMS, offside pressure statistics and energies,
//!   accumulated by a [`MetricsRecorder`].
//! - [`log`]: the per-run CSV log ([`RunLog`]).
//! - [`figures`]: tracking-error and pressure figures as SVG.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod figures;
pub mod log;
pub mod metrics;
pub mod trajectory;

pub use log::{FloatFormat, LogTable, RunLog};
pub use metrics::{JointMetrics, Metrics, MetricsConfig, MetricsRecorder, OffsideStats, Sample};
pub use trajectory::{Experiment, JointPlan, JointTrajectory, TrajectoryError};
