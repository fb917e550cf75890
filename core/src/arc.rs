//! The adaptive robust controller of the paper (DESIGN §6): desired load
//! force by backstepping with LuGre (C1) or Coulomb + viscous (C2) friction
//! compensation, per-cylinder working-mode selection, offside pressure
//! regulation and working-side force tracking on two independent metering
//! valves, and indirect adaptation — plus the conventional coupled-valve
//! baseline with the same force design.
//!
//! The whole law is [`arc_step`], a pure function of
//! `(model, params, state, measurement, reference)` generic over
//! [`Scalar`](crate::scalar::Scalar): with `f64` it is the direct engine ([`ArcController`]), with
//! a symbolic scalar it can be traced. It never branches on a value; loops
//! run over joints and parameters, and `match`es only look at the variant.
//!
//! One period, in order (joint `k`, cylinder `k`; passive joints get zero
//! commands):
//!
//! 1. Velocity estimator: second-order tracking differentiator on the
//!    encoder ([`filter`], exact for a signal linear between samples).
//! 2. Spool model (the valves' own ω, ζ, driven by the held previous
//!    command) → the flows actually delivered in the last period, for the
//!    hydraulic regressors.
//! 3. Indirect adaptation ([`adaptation`]): regressors filtered by
//!    `H_f(s) = ω_f²/(s+ω_f)²`, RLS with forgetting, covariance bound and
//!    projection, for θ_mech = `[σ0, σ1, σ2, D_Fn]` (C2: `[θc, θv, −, D_Fn]`),
//!    θ_head = `[1/β_i, D_Qin]`, θ_rod = `[1/β_o, D_Qon]`. No measured
//!    acceleration or pressure derivative: `M q̈ + C q̇ = d(M q̇)/dt − Cᵀq̇`
//!    and `V Ṗ = d(V P)/dt − V̇ P` put the derivative on the filter. The
//!    measured signals (forces, flows, pressures) first pass through the
//!    velocity estimator's own low-pass, so every regression compares
//!    signals of equal delay: without it the estimator's ~2ζ/ω lag alone
//!    biases 1/β̂ by tens of percent (the chamber flow balance `Q − A ẏ` is
//!    a small difference of large terms).
//! 4. Desired force ([`law`]): `e1, q̇_r, e2`, `τ_d` by one Slotine–Li RNEA
//!    pass, `F_Ld = τ_d/J_h`; `Ḟ_Ldc` is the same function on `Dual` numbers,
//!    seeded with `q̇`, an acceleration for `q̈` ([`ForceRateAcceleration`]:
//!    the reference `q̈_r` by default, or the model prediction
//!    `M⁻¹(J_h F_L − C q̇ − G − T̂_f + θ̂4)`), the reference's next
//!    derivatives and the observer and compensation rates.
//! 5. Working mode per cylinder ([`mode`]), offside pressure regulation at
//!    `p_c`, working-side force tracking with the backstepping coupling term,
//!    flow-to-spool inversion (DESIGN §6.5,
//!    [`Valve::head_command`](crate::hydraulics::Valve::head_command)).
//! 6. Integration of the observer and compensation states to the next
//!    period (LuGre observers exactly for a held velocity, projections as
//!    clamps).
pub mod adaptation;
mod cylinder_law;
pub mod design;
mod engine;
pub mod filter;
pub mod law;
pub mod mode;
mod params;
mod period;
mod state;
mod step;

pub use engine::*;
pub use params::*;
pub use period::{METER_OUT_OPENING, OFFSIDE_CEILING, offside_force};
pub use state::*;
pub use step::*;
