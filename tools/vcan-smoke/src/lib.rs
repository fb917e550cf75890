//! Helpers of the QEMU CAN harness (`.ci/qemu/can-test`).
//!
//! - [`log`]: the `candump -L` log format (what can-utils' `candump -L`
//!   prints, and what a driver writes for its own traffic), parsed and
//!   written.
//! - [`check`]: a driver's own log checked against an independent
//!   observer's (candump) frame by frame: ids, data, order.
//!
//! The binaries are `vcan-smoke` (runs in the guest over vcan0: a driver and
//! an answering peer) and `candump-check` (runs on the host over the logs the
//! guest wrote).

pub mod check;
pub mod log;
