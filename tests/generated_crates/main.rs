//! The committed generated crates: fresh, equal to the direct engine step by step and in closed loop.
//!
//! One test binary for these modules (each was its own binary, linked on
//! its own against every dependency).

mod generated;
mod generated_closed_loop;
mod generated_controllers;
mod generated_fresh;
mod generated_plant;
