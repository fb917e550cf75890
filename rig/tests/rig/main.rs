//! The rig over the in-memory bus: codec, signals, faults, timing, emulator ≡ simulator.
//!
//! One test binary for these modules (each was its own binary, linked on
//! its own against every dependency).

#[path = "../rig_common/mod.rs"]
mod rig_common;

mod rig_codec;
mod rig_e2e;
mod rig_faults;
mod rig_signal;
mod rig_timing;
