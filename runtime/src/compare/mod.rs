//! `hydrac compare`: every controller on every experiment of a spec against
//! the same true plant, and the paper's comparison (DESIGN §7, the paper's
//! Table 1, Fig. 4 and Fig. 5).
//!
//! A comparison runs the [`CONTENDERS`](crate::controllers::CONTENDERS) — `pid`, `c1`, `c2`, `coupled`, and
//! `c1` with adaptation off (`c1_noadapt`, to show what adaptation buys) —
//! on each experiment, in parallel (rayon; every run is independent and
//! deterministic, results are collected in a fixed order). From the runs it
//! derives:
//!
//! - the paper's Table 1 for the *focus joint* (the spec's first joint that the
//!   experiment tracks: the swing on rig4): e_max and ITAE of C1 and C2 and the
//!   improvement of C1 over C2, `100·(C2 − C1)/C2` %;
//! - the same improvement for every joint, and the adaptation gain
//!   (`c1` over `c1_noadapt`);
//! - offside-pressure statistics per cylinder (fraction of the control
//!   instants after [`OFFSIDE_START`](crate::sim::OFFSIDE_START) with the
//!   offside chamber within the band around its set-point: the law's, which
//!   rises above `p_c` for a metering-out valve, or `p_c` for the PID);
//! - energies: pump (supply), ideal load-sensing pump, throttling loss,
//!   mechanical work, and the saving of independent metering (`c1`) over the
//!   coupled 4-way valve (`coupled`), `100·(coupled − c1)/coupled` %.
//!
//! Controllers come from a
//! [`ControllerFactory`](crate::controllers::ControllerFactory) (contender
//! → boxed [`Controller`](hydrac_core::Controller));
//! [`DirectControllers`](crate::controllers::DirectControllers) runs the law
//! of hydrac-core directly. Another engine (generated code) only has to
//! implement the factory.
//!
//! [`render_text`] and [`to_json`] render a [`Comparison`];
//! [`write_outputs`] writes per-run CSV logs, the figures (SVG) and the JSON.

mod files;
mod json;
mod study;
mod text;

pub use files::*;
pub use json::*;
pub use study::*;
pub use text::*;
