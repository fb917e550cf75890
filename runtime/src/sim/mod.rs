//! The plant simulator (DESIGN §5): the true plant integrated between control
//! instants, encoder and pressure sensors with seeded noise, the controller
//! sampled with a zero-order hold at the control rate, metrics and an
//! observer hook for logs, figures and progress.
//!
//! # Integrator
//!
//! The plant ([`plant_derivative`](hydrac_core::plant::plant_derivative), one call = the whole §5 model) is stiff:
//! near the laminar region of an open metering edge the chamber pressure has
//! an eigenvalue `β/V·∂Q/∂p` of 1e4–4e4 1/s, while the hydraulic modes
//! (5–75 Hz) are lightly damped and must keep their damping. The default
//! method, [`Method::Ros2`], is the two-stage linearly implicit
//! Rosenbrock–W method ROS2 (Verwer, Spee, Blom, Hundsdorfer 1999):
//!
//! ```text
//! W·k1 = f(y_n),  W·k2 = f(y_n + h·k1) − 2·k1,  y_{n+1} = y_n + h·(3/2·k1 + 1/2·k2),
//! W = I − γ·h·J
//! ```
//!
//! It is second order for *any* matrix `J` (a W-method), so `J` only has to
//! be good enough for stability; with the exact Jacobian it is A- and
//! L-stable. `γ = 1 − 1/√2` (the smaller root of the order condition) is
//! used: its numerical damping of an undamped oscillation is only
//! `1 − |R(iωh)|² ≈ 0.0074·(ωh)⁴` per step, against `8.5·(ωh)⁴` for the
//! usual `γ = 1 + 1/√2`, so hydraulic modes keep their physical damping.
//!
//! `J` is structured: per joint the chamber-pressure block (∂Ṗ/∂P from the
//! orifice slopes, evaluated with `Dual` on the core valve equations at every
//! step, plus leakage), the pressure–velocity coupling `∓β/V·A·J_h`, the
//! force of the pressures on the joint, the LuGre terms `∂T_f/∂(z, q̇)` and
//! `∂ż/∂(z, q̇)`, and the mass matrix `M(q)`. Position derivatives and the
//! load-sensing coupling are left out. The mass matrix, `J_h`, the volumes
//! and the friction slopes are frozen over a control period (allowed: any
//! `J` keeps the order). The linear system is solved by eliminating the
//! per-joint pressures and bristle states, leaving `(M + γh·D)·k_v = rhs`
//! with a diagonal `D ≥ 0` from the hydraulic stiffness and friction —
//! one small LDLᵀ solve per stage.
//!
//! The spools are linear with an input held constant over the control
//! period, so they are propagated *exactly*: `[x_v − u, ẋ_v]` is multiplied
//! by `exp(A·h)` (computed once per step size). Two `plant_derivative` calls
//! per step in all. [`Method::Rk4`] (classical RK4 over the whole state) is
//! kept as an independent reference for tests.
//!
//! The step is the control period divided into [`SimOptions::substeps`]
//! (default [`DEFAULT_SUBSTEPS`]); steps always end on control instants, so
//! the input is smooth within every step. `runtime/tests/sim_convergence.rs`
//! shows that halving the step changes e_max and ITAE by far less than 1 %.
//!
//! # State limits
//!
//! After every step: spools are clamped to `|x_v| ≤ 1` (and stopped there),
//! pressures to `P ≥ 0`; `V ≥ V_min` is applied inside the derivative.
//! **End stops are a velocity reset** (an inelastic stop): when a piston
//! leaves `[0, stroke]` its joint is moved back onto the stop (Newton on
//! `y(q)`) and a joint velocity that drives it further in is set to zero;
//! the chamber pressures keep acting, so the stop carries the force. A
//! passive joint stops the same way at its joint limits. Contacts are counted
//! ([`RunReport::end_stop_contacts`]).
//!
//! # Sensors and hold
//!
//! At every control instant `t_k = k/rate` the controller gets the true
//! positions plus Gaussian noise (`sensors.encoder_noise`), rounded to
//! `sensors.encoder_resolution` when given, and the true pressures plus
//! noise (`sensors.pressure_noise`). Normals come from one ChaCha8 stream
//! seeded by the experiment's `seed` (or [`SimOptions::seed`]), drawn in a
//! fixed order (per joint: q, p_head, p_rod) whether or not a noise is zero,
//! so a seed gives the same run everywhere.
//!
//! # Latency
//!
//! A command computed from the samples at `t_k` reaches the valves at
//! `t_k + L`, with `L` the spec's `control.latency` (default one control
//! period, as on a CAN rig and in the rig emulator; [`SimOptions::latency`]
//! overrides it, `0` is the ideal timing). With `L = m·T + f·T`
//! (`0 ≤ f < 1`) the valves see `u_{k−m−1}` over `[t_k, t_k + f·T)` and
//! `u_{k−m}` over `[t_k + f·T, t_{k+1})`; a fractional latency splits the
//! period's integration at the switch, so no step straddles it. Before
//! the first command arrives the valves are closed. Each command is then
//! held until the next one arrives (zero-order hold).
//!
//! # Metrics
//!
//! Tracking and offside-pressure metrics are recorded at the control instants
//! from the *true* (noise-free) plant; energies (supply, load sensing,
//! throttling, mechanical work) at every integration step, so fast flows are
//! integrated with the state, not sampled at the control rate.

mod compiled;
mod integrator;
pub mod observers;
mod run;
mod setup;

pub use compiled::*;
pub use integrator::*;
pub use run::*;
pub use setup::*;
