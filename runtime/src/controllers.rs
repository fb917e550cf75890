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

use hydrac_core::arc::adaptation::AdaptationSettings;
use hydrac_core::arc::design::integral_gain;
use hydrac_core::arc::{ArcController, ArcVariant};
use hydrac_core::pid::{Pid, PidConfig, PidGains};
use hydrac_core::{Controller, Model};
use hydrac_spec::Checked;
use hydrac_spec::controller_params::{arc_params, integral_authority};
use hydrac_spec::summary::hydraulic_frequency;

/// The controllers available, by name: the PID baseline and the adaptive
/// robust law of DESIGN §6 as C1 (LuGre), C2 (Coulomb–viscous) and the
/// coupled-valve baseline (one 4-way valve per cylinder): `pid`, then the
/// names of [`ArcVariant::ALL`].
pub const CONTROLLERS: [&str; 4] = [
    "pid",
    ArcVariant::ALL[0].name(),
    ArcVariant::ALL[1].name(),
    ArcVariant::ALL[2].name(),
];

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
        other => ArcVariant::from_name(other)
            .map(|v| arc(checked, nominal, v))
            .ok_or_else(|| UnknownController(other.to_string())),
    }
}

// ------------------------------------------------------------- contenders

/// One controller of a comparison: a registry name ([`CONTROLLERS`])
/// and whether the spec's parameter adaptation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contender {
    /// Label in tables, JSON keys and file names.
    pub label: &'static str,
    /// The controller's registry name.
    pub controller: &'static str,
    /// Parameter adaptation as the spec says (`true`) or off (`false`: every
    /// estimate stays at its nominal value; always `false` for a controller
    /// without adaptation, the PID).
    pub adaptation: bool,
}

/// The PID baseline (no parameter adaptation).
pub const PID: Contender = Contender {
    label: "pid",
    controller: "pid",
    adaptation: false,
};
/// The paper's C1: adaptive robust control with LuGre compensation.
pub const C1: Contender = Contender {
    label: "c1",
    controller: "c1",
    adaptation: true,
};
/// The paper's C2: the same law with Coulomb + viscous friction.
pub const C2: Contender = Contender {
    label: "c2",
    controller: "c2",
    adaptation: true,
};
/// The same force design with one coupled 4-way valve per cylinder.
pub const COUPLED: Contender = Contender {
    label: "coupled",
    controller: "coupled",
    adaptation: true,
};
/// C1 with adaptation off.
pub const C1_NO_ADAPTATION: Contender = Contender {
    label: "c1_noadapt",
    controller: "c1",
    adaptation: false,
};

/// Every controller `hydrac compare` runs, in table order.
pub const CONTENDERS: [Contender; 5] = [PID, C1, C2, COUPLED, C1_NO_ADAPTATION];

/// The contender called `label`, if any.
pub fn contender(label: &str) -> Option<Contender> {
    CONTENDERS.iter().copied().find(|c| c.label == label)
}

/// Builds the controller of a contender. Implemented by [`DirectControllers`] and
/// by any `Fn(&Contender) -> Result<Box<dyn Controller<N>>, UnknownController>`
/// closure that may be shared between threads.
pub trait ControllerFactory<const N: usize>: Sync {
    /// A fresh controller for `c`.
    fn build(&self, c: &Contender) -> Result<Box<dyn Controller<N>>, UnknownController>;
}

impl<const N: usize, F> ControllerFactory<N> for F
where
    F: Fn(&Contender) -> Result<Box<dyn Controller<N>>, UnknownController> + Sync,
{
    fn build(&self, c: &Contender) -> Result<Box<dyn Controller<N>>, UnknownController> {
        self(c)
    }
}

/// The controllers of hydrac-core's direct engine (the law on `f64`),
/// built from the spec ([`build`]); with `adaptation: false` the ARC
/// variants get [`AdaptationSettings::OFF`].
#[derive(Debug, Clone, Copy)]
pub struct DirectControllers<'a, const N: usize> {
    /// The checked spec.
    pub checked: &'a Checked,
    /// Its nominal model.
    pub nominal: &'a Model<N>,
}

impl<'a, const N: usize> DirectControllers<'a, N> {
    /// The direct controllers of a spec and its nominal model.
    pub fn new(checked: &'a Checked, nominal: &'a Model<N>) -> Self {
        DirectControllers { checked, nominal }
    }
}

impl<const N: usize> ControllerFactory<N> for DirectControllers<'_, N> {
    fn build(&self, c: &Contender) -> Result<Box<dyn Controller<N>>, UnknownController> {
        match (c.adaptation, ArcVariant::from_name(c.controller)) {
            (false, Some(variant)) => {
                let mut p = arc_params(self.checked, self.nominal, variant);
                p.adaptation = AdaptationSettings::OFF;
                Ok(Box::new(ArcController::new(self.nominal.clone(), p)))
            }
            _ => build::<N>(c.controller, self.checked, self.nominal),
        }
    }
}
