//! The CLI end to end: every command through the `hydrac` binary.
//!
//! One test binary for these modules (each was its own binary, linked on
//! its own against every dependency).

#[allow(dead_code)]
#[path = "../common/mod.rs"]
mod common;

mod compare_cli;
mod cylinder_friction;
mod engine_cli;
mod inspect;
mod model_only;
mod new_cli;
mod scaffold_engines;
mod sim_cli;
mod sweep_shard;
mod table_mount;
