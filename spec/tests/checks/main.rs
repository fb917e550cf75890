//! The spec front end: validation, messages, hostile input, mutations, shipped specs, dynamics and gains summaries.
//!
//! One test binary for these modules (each was its own binary, linked on
//! its own against every dependency).

mod arc_params;
mod dynamics;
mod gains_summary;
mod hostile;
mod messages;
mod mount;
mod mutations;
mod render_long_lines;
mod shipped;
