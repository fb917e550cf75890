//! planar2's controllers and model functions, compiled in place from the
//! shipped YAML by `hydrac_macros::controller!` — the same code that
//! `hydrac generate spec/manipulators/planar2.yaml` commits under
//! `generated/planar2/` (the test `same_as_generated` checks it number for
//! number). Editing the YAML rebuilds this crate; an invalid spec is a
//! compile error carrying the diagnostics.
#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

hydrac_macros::controller!("../../spec/manipulators/planar2.yaml");
