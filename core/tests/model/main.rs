//! The model: cylinders, mounts, dual numbers, known answers and properties of the dynamics.
//!
//! One test binary for these modules (each was its own binary, linked on
//! its own against every dependency).

#[path = "../common/mod.rs"]
mod common;

mod cylinder;
mod dual;
mod known_answers;
mod mounting;
mod properties;
