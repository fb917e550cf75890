//! hydrac-rig (DESIGN §8): the controller on a real manipulator over CAN,
//! and an emulator of the rig so the whole loop runs with no hardware. It
//! builds on hydrac-runtime's simulator, metrics and trajectories; the
//! dependencies only the rig needs (SocketCAN, DBC, real-time scheduling,
//! signals) live here.
//!
//! - [`bus`]: the CAN bus trait, SocketCAN and in-memory (fault-injecting)
//!   implementations.
//! - [`codec`]: the frame/signal map from the spec (`rig.frames` or a DBC
//!   file with bindings): bit layouts, scaling, encode/decode, rejects.
//! - [`candump`]: the bus log in `candump -L` format (writer and parser).
//! - [`safety`]: the fault triggers and the fault report; the safe state.
//! - [`rt`]: clocks (CLOCK_MONOTONIC absolute sleeps, simulated time), the
//!   periodic loop, jitter/overrun statistics, SCHED_FIFO and mlockall.
//! - [`logs`]: the per-period CSV and the event log.
//! - [`driver`]: the control loop on the bus.
//! - [`emulator`]: the simulated rig behind the same CAN map.
//! - [`cosim`]: driver and emulator together in simulated time.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod bus;
pub mod candump;
pub mod codec;
pub mod cosim;
pub mod driver;
pub mod emulator;
pub mod logs;
pub mod rt;
pub mod safety;

pub use bus::{Bus, BusError, CanFrame, MemBus, MemBusControl, MemTime, mem_bus};
pub use codec::{CanMap, Layout, Quantity};
pub use driver::{Driver, DriverConfig, DriverLogs, ReferencePlan, RigReport};
pub use emulator::{CommandTiming, Emulator, EmulatorConfig, EmulatorReport};
pub use rt::{Clock, MonotonicClock, SimClock};
pub use safety::{Fault, SafetyConfig, Trigger};
