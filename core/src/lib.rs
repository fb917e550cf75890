//! hydrac-core: the equations of a hydraulic manipulator, written once.
//!
//! Everything here is `no_std`, allocation-free and generic over [`Scalar`], so the
//! same code runs as the direct engine (`f64`), computes derivatives (`Dual<S>`),
//! and can be traced into an expression graph by the code generator.
//!
//! - [`scalar`]: the [`Scalar`] trait, `f64` and [`Dual`].
//! - [`spatial`]: 3-vectors, 3×3 matrices, spatial motion/force, inertias.
//! - [`model`]: the resolved manipulator [`Model`] (joints, links, cylinders,
//!   valves, friction, supply).
//! - [`dynamics`]: RNEA, Slotine–Li RNEA, CRBA, Coriolis matrix, forward
//!   dynamics, energies.
//! - [`cylinder`], [`mounting`]: cylinder geometry and x(q), J_h; [`mount_design`]: triangle pivots for a stroke and a joint range.
//! - [`hydraulics`]: chamber pressures, orifice flows, valves, supplies.
//! - [`friction`]: LuGre and Coulomb + viscous.
//! - [`plant`]: the whole plant derivative (DESIGN §5).
//! - [`arc`]: the adaptive robust control law (DESIGN §6) and its controller.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod arc;
pub mod controller;
pub mod cylinder;
pub mod dynamics;
pub mod friction;
pub mod hydraulics;
pub mod model;
pub mod mount_design;
pub mod mounting;
pub mod pid;
pub mod plant;
pub mod scalar;
pub mod spatial;

pub use controller::{Command, Controller, Measurement, Reference, Telemetry};
pub use cylinder::CylinderGeometry;
pub use friction::{CoulombViscous, Friction, FrictionLever, FrictionSite, Lugre};
pub use hydraulics::{Supply, Valve};
pub use model::{
    Actuator, HydraulicSupply, JointKind, JointModel, LinkInertia, MAX_DOF, Model, ModelError,
};
pub use mounting::{Mounting, RangeSummary, sweep};
pub use scalar::{Dual, Scalar, derivative};
