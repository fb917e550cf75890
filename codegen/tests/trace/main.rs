//! Tracing and folding, and the shipped generated code's structure.
//!
//! One test binary for these modules (each was its own binary, linked on
//! its own against every dependency).

mod banks;
mod controller_trace;
mod fold;
mod rnea_counts;
mod shipped;
