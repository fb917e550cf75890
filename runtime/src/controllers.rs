//! The controllers the simulator can run, by name, built from a checked spec
//! and its nominal model.
//!
//! `pid` — [`hydrac_core::pid::Pid`], the baseline joint PID with flow
//! feed-forward. Its gains are derived from the spec's `controller` section;
//! nothing PID-specific is added to the language:
//!
//! - `k_p = min(K1, `[`PID_HYDRAULIC_FRACTION`]` · ω_h)` with the per-joint
//!   `k1` (the position-error bandwidth of the ARC law's `q̇_r = q̇_d − K1·e1`,
//!   designed or given, as the law gets it)
//!   and the joint's hydraulic natural frequency `ω_h` at mid-range
//!   ([`hydraulic_frequency`], as `hydrac check` prints it). A
//!   flow-controlled cylinder is stable only for `k_p < 2·ζ_h·ω_h`; without
//!   a force loop the hydraulic mode is damped only by friction, leakage and
//!   the meter-out edge (`ζ_h` of a few %), and the pressure-compensated
//!   meter-in edge adds no damping, so the ARC's `K1` (20 1/s on rig4, whose
//!   swing has `ω_h` ≈ 51 rad/s) would make the PID oscillate.
//! - `k_i = `[`integral_gain`]`(k_p) = k_p²/4`, the function that gives the
//!   law its `K_I`: a double zero at `k_p/2`, well below the crossover, for
//!   steady load and leakage errors.
//! - `k_d = `[`PID_DERIVATIVE_GAIN`] on the velocity error `q̇̂ − q̇_d`.
//! - integrator authority `|k_i·∫e| ≤ `[`integral_authority`]: a quarter of
//!   the joint's `velocity_limit`, as the law's `K_I·∫e1`.
//! - velocity filter: `controller.velocity_estimator.bandwidth`; meter-out
//!   sizing: `controller.offside_pressure`; `Δp_min`:
//!   `controller.min_pressure_drop` (default [`DEFAULT_MIN_PRESSURE_DROP`]).

use hydrac_core::arc::design::integral_gain;
use hydrac_core::arc::{ArcController, ArcVariant};
use hydrac_core::pid::{Pid, PidConfig, PidGains};
use hydrac_core::{Controller, Model};
use hydrac_spec::Checked;
use hydrac_spec::controller_params::{arc_params, integral_authority};
use hydrac_spec::summary::hydraulic_frequency;

/// The controllers available, by name: the PID baseline and the adaptive
/// robust law of DESIGN §6 as C1 (LuGre), C2 (Coulomb–viscous) and the
/// coupled-valve baseline (one 4-way valve per cylinder).
pub const CONTROLLERS: [&str; 4] = ["pid", "c1", "c2", "coupled"];

/// `k_p ≤ fraction·ω_h` (a hydraulic damping ratio of 2.5 % in `k_p < 2·ζ_h·ω_h`).
pub const PID_HYDRAULIC_FRACTION: f64 = 0.05;
/// `k_d` of the PID (dimensionless).
pub const PID_DERIVATIVE_GAIN: f64 = 0.0;
/// `Δp_min` when the spec gives none (DESIGN §6.5), Pa.
pub const DEFAULT_MIN_PRESSURE_DROP: f64 = 0.5e6;

/// The controller name is not one of [`CONTROLLERS`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownController(pub String);

impl std::fmt::Display for UnknownController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "no controller `{}`; available: {}",
            self.0,
            CONTROLLERS.join(", ")
        )
    }
}

impl std::error::Error for UnknownController {}

/// The PID configuration of a checked spec (see the [module docs](self))
/// for its nominal model's joint slots.
pub fn pid_config<const N: usize>(checked: &Checked, nominal: &Model<N>) -> PidConfig<N> {
    let c = &checked.spec.controller;
    // K1 as the law gets it (designed, or the spec's): both controllers
    // take their gains from the same physics and timing.
    let law = arc_params(checked, nominal, ArcVariant::C1Lugre);
    let mut gains = [PidGains::ZERO; N];
    for (k, (g, j)) in gains.iter_mut().zip(&checked.joints).enumerate() {
        let k1 = law.joints[k].gains.k1;
        let kp = hydraulic_frequency(nominal, k)
            .map_or(k1, |h| k1.min(PID_HYDRAULIC_FRACTION * h.omega));
        *g = PidGains {
            kp,
            ki: integral_gain(kp),
            kd: PID_DERIVATIVE_GAIN,
            integral_limit: integral_authority(j),
        };
    }
    PidConfig {
        gains,
        period: 1.0 / checked.spec.control.rate.si,
        velocity_bandwidth: 2.0
            * core::f64::consts::PI
            * hydrac_spec::controller_params::velocity_estimator(checked).0,
        offside_pressure: c.offside_pressure.si,
        min_pressure_drop: c
            .min_pressure_drop
            .map_or(DEFAULT_MIN_PRESSURE_DROP, |p| p.si),
    }
}

/// The adaptive robust controller `variant` with the spec's gains and bounds.
fn arc<const N: usize>(
    checked: &Checked,
    nominal: &Model<N>,
    variant: ArcVariant,
) -> Box<dyn Controller<N>> {
    Box::new(ArcController::new(
        nominal.clone(),
        arc_params(checked, nominal, variant),
    ))
}

/// The controller `name` for a checked spec and its nominal model.
pub fn build<const N: usize>(
    name: &str,
    checked: &Checked,
    nominal: &Model<N>,
) -> Result<Box<dyn Controller<N>>, UnknownController> {
    match name {
        "pid" => Ok(Box::new(Pid::new(
            nominal.clone(),
            pid_config(checked, nominal),
        ))),
        "c1" => Ok(arc(checked, nominal, ArcVariant::C1Lugre)),
        "c2" => Ok(arc(checked, nominal, ArcVariant::C2CoulombViscous)),
        "coupled" => Ok(arc(checked, nominal, ArcVariant::CoupledValve)),
        other => Err(UnknownController(other.to_string())),
    }
}
