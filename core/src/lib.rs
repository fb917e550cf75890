//! hydrac-core: the equations of a hydraulic manipulator, written once.
//!
//! Everything here is `no_std`, allocation-free and generic over [`Scalar`], so the
//! same code runs as the direct engine (`f64`), computes derivatives (`Dual<S>`),
//! and can be traced into an expression graph by the code generator.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod cylinder;
pub mod hydraulics;
pub mod mounting;
pub mod scalar;

pub use cylinder::CylinderGeometry;
pub use mounting::{Mounting, RangeSummary, sweep};
pub use scalar::{Dual, Scalar, derivative};
