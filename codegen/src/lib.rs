//! hydrac-codegen: the compiler back end. It traces the generic equations of
//! hydrac-core with a symbolic scalar, optimizes the expression graph and
//! emits straight-line Rust.
//!
//! - [`Expr`] implements [`hydrac_core::Scalar`]: a `Copy` handle to a node of
//!   a hash-consed DAG owned by the thread's active [`Trace`]. Building a node
//!   folds constants (snapping near-exact ones), applies exact identities and
//!   canonicalizes commutative operands, so common subexpressions share one
//!   node; [`Trace::finish`] drops dead code and returns a [`Graph`].
//! - [`model_fns`]: the model functions (RNEA, Slotine–Li, M, G, x, J_h)
//!   traced for one `Model<N>` with its exact N, and their operation counts
//!   before and after optimization.
//! - [`controller_fns`]: the adaptive robust controller (`arc_init`,
//!   `arc_step` of C1, C2 and the coupled valve) traced for one spec's
//!   parameters, with the state, measurement and reference as inputs read
//!   from their places, and emitted as an `ArcEngine` + `Controller` type.
//! - [`plant_fns`]: the simulated plant (`plant_derivative_with` with the
//!   orifice slopes) traced for one nominal model with every parameter a
//!   sweep varies an input, emitted as the module `plant`.
//! - [`ffi`]: the C ABI of a generated crate: the sibling crate
//!   `generated/<name>-ffi/` (`extern "C"` functions, `#[repr(C)]` records)
//!   and its C header, emitted from the same numbers.
//! - [`emit`]: a [`Graph`] as a Rust function (quote + prettyplease).
//! - [`krate`]: a whole generated crate (`Cargo.toml`, `src/lib.rs`,
//!   `src/model.rs`, `src/plant.rs`, `src/c1.rs`, `src/c2.rs`, `src/coupled.rs`) as strings,
//!   or as one token stream for `hydrac_macros::controller!` — this crate
//!   does no file I/O; the CLI `hydrac generate` and the tests write and
//!   compare files.
//!
//! Nothing here restates an equation: the traced code is hydrac-core's, the
//! same the direct engine runs over `f64`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod banks;
pub mod controller_emit;
pub mod controller_fns;
pub mod emit;
pub mod expr;
pub mod ffi;
pub mod graph;
pub mod krate;
pub mod model_fns;
pub mod plant_fns;

pub use expr::{Expr, Trace, TraceOptions};
pub use graph::{Graph, Node, NodeId, Op, OpCounts, Stage};
pub use krate::{CrateInput, GenerateError, GeneratedCrate, GeneratedFile, generate_crate};
pub use model_fns::{FunctionStats, ModelFunction, OutputShape, TracedFunction};
