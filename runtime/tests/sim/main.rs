//! The simulator and what it reports: trajectories, experiments, metrics, logs, figures, the rig4 study.
//!
//! One test binary for these modules (each was its own binary, linked on
//! its own against every dependency).

mod arc_rig4;
mod cylinder_friction;
mod experiment;
mod figures;
mod log;
mod metrics;
mod pipeline;
mod sim_convergence;
mod sim_determinism;
mod sim_physics;
mod sim_pid;
mod trajectory;
