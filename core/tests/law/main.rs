//! The adaptive robust law (DESIGN §6): stages, estimators, adaptation, modes, closed loop.
//!
//! One test binary for these modules (each was its own binary, linked on
//! its own against every dependency).

#[path = "../arc_common/mod.rs"]
mod arc_common;

mod arc_adaptation;
mod arc_closed_loop;
mod arc_estimator;
mod arc_law;
mod arc_mode;
