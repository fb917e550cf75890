//! hydrac-runtime: everything around a controller that runs on a computer
//! with `std` — trajectories and experiments, run metrics, CSV logs and SVG
//! figures, and the plant simulator that runs a controller against them.
//! The rig (hydrac-rig) builds on the same pieces.
//!
//! - [`trajectory`]: spec trajectories with analytic derivatives up to jerk,
//!   and [`Experiment`]s producing the controller's
//!   [`Reference`](hydrac_core::Reference).
//! - [`metrics`]: e_max, ITAE, RMS, offside pressure statistics and energies,
//!   accumulated by a [`MetricsRecorder`].
//! - [`log`]: the per-run CSV format, its writer ([`RunLog`]) and reader.
//! - [`figures`]: tracking-error and pressure figures as SVG.
//! - [`true_plant`]: the simulated plant's true parameters (nominal +
//!   `uncertainty.plant`).
//! - [`sim`]: the plant simulator and the closed loop (integrator, sensors,
//!   zero-order hold, end stops), and its observers (the run's CSV log, the
//!   series kept for figures).
//! - [`controllers`]: the controllers available by name (`pid`).
//! - [`noise`]: the seeded, portable Gaussian stream.
//! - [`report`]: a run's summary table, JSON and figures.
//! - [`compare`]: every controller on every experiment (the paper's Table 1,
//!   offside statistics, energies), behind a controller factory.
//! - [`sweep`]: Monte-Carlo over plants drawn inside the uncertainty bounds.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod compare;
pub mod controllers;
pub mod figures;
pub mod log;
pub mod metrics;
pub mod noise;
pub mod report;
pub mod sim;
pub mod sweep;
pub mod trajectory;
pub mod true_plant;
pub mod tune;

pub use log::{FloatFormat, LogTable, RunLog};
pub use metrics::{JointMetrics, Metrics, MetricsConfig, MetricsRecorder, OffsideStats, Sample};
pub use sim::{Integrator, Method, Observer, SimError, SimOptions, SimSetup, simulate};
pub use trajectory::{Experiment, JointPlan, JointTrajectory, TrajectoryError};
