//! Spec → [`ArcParams`]: the adaptive robust controller's gains, set-points,
//! estimator settings and parameter boxes from a checked spec. A thin
//! adapter like [`crate::model`]: defaults are filled in here, the law lives
//! in hydrac-core ([`hydrac_core::arc`]).
//!
//! What comes from where:
//!
//! - gains: designed from the physics ([`designed_gains`], DESIGN §6.8),
//!   each replaced where `controller.gains` gives it, then per joint where
//!   `controller.joint_gains` does;
//! - `p_c`, ΔF, dwell (default [`DEFAULT_MODE_DWELL`]), Δp_min (default
//!   [`DEFAULT_MIN_PRESSURE_DROP`]), velocity estimator (damping default
//!   [`DEFAULT_ESTIMATOR_DAMPING`]): `controller.*`;
//! - adaptation: `controller.adaptation` (absent → no adaptation); only the
//!   listed parameters adapt, on the joints that have a box for them;
//! - parameter boxes: `uncertainty.joints.<joint>`; nominal values from the
//!   box's `nominal`, else the model (friction, bulk modulus), else 0. Bulk
//!   moduli adapt as `1/β`, so the box `[β_min, β_max]` becomes
//!   `[1/β_max, 1/β_min]`;
//! - projection bounds of the fast compensations and the RLS residual
//!   scales from `delta_force` / `delta_flow` and the boxes (see
//!   [`arc_params`]); without them, hydrac-core's defaults scaled by each
//!   cylinder's capacity.

use hydrac_core::Model;
use hydrac_core::arc::adaptation::{AdaptationSettings, ParamBox};
use hydrac_core::arc::{ArcParams, ArcSettings, ArcVariant, FrictionKind, JointGains};
use hydrac_core::friction::Friction;

use crate::Checked;
use crate::schema::{AdaptedParameter, Bound, GainOverrides, JointBounds, Variant};
use hydrac_core::arc::design::{DesignedJoint, LoopTiming, design, integral_gain};

/// Minimum time between mode switches when the spec gives none, s.
pub const DEFAULT_MODE_DWELL: f64 = 0.05;
/// Δp_min of the flow-to-spool inversion when the spec gives none, Pa.
pub const DEFAULT_MIN_PRESSURE_DROP: f64 = 0.5e6;
/// Velocity estimator damping when the spec gives none.
pub const DEFAULT_ESTIMATOR_DAMPING: f64 = 0.9;
/// Regressor filter bandwidth when the spec has no adaptation section (the
/// filters then run but nothing adapts), Hz.
pub const DEFAULT_REGRESSOR_FILTER: f64 = 10.0;

/// The largest `control.latency`, in control periods, the controller's
/// command queue holds.
pub const MAX_LATENCY_PERIODS: f64 = hydrac_core::arc::MAX_LATENCY_PERIODS as f64;

/// The spec's sensor-to-valve latency, s: `control.latency`, default one
/// control period.
pub fn latency(c: &Checked) -> f64 {
    c.spec
        .control
        .latency
        .map_or(1.0 / c.spec.control.rate.si, |l| l.si)
}

/// The core variant of a spec variant (`None` for the PID baseline, which
/// is not this law).
pub fn arc_variant(v: Variant) -> Option<ArcVariant> {
    match v {
        Variant::C1Lugre => Some(ArcVariant::C1Lugre),
        Variant::C2CoulombViscous => Some(ArcVariant::C2CoulombViscous),
        Variant::CoupledValve => Some(ArcVariant::CoupledValve),
        Variant::Pid => None,
    }
}

/// Gains of a joint with nothing to design (passive joints; never used).
const NO_GAINS: JointGains = JointGains {
    k1: 0.0,
    k_integral: 0.0,
    k2: 0.0,
    k2s: 0.0,
    k_force: 0.0,
    k_pressure: 0.0,
    gamma1: 0.0,
    gamma2: 0.0,
    gamma_force: 0.0,
    gamma_pressure: 0.0,
    gamma_mismatch: 0.0,
    coupling_weight: 0.0,
};

/// A position-error integrator (the law's `K_I·∫e1`, the PID baseline's
/// `k_i·∫e`) may contribute this fraction of the joint's velocity limit
/// (anti-windup).
pub const INTEGRAL_AUTHORITY: f64 = 0.25;
/// Velocity scale when a joint has no `velocity_limit`, rad/s or m/s.
pub const DEFAULT_VELOCITY: f64 = 0.5;

/// The largest velocity a position-error integrator of joint `j` may
/// contribute: [`INTEGRAL_AUTHORITY`] of its `velocity_limit` (or of
/// [`DEFAULT_VELOCITY`]), rad/s or m/s.
pub fn integral_authority(j: &crate::schema::Joint) -> f64 {
    INTEGRAL_AUTHORITY * j.velocity_limit.map_or(DEFAULT_VELOCITY, |v| v.si)
}

/// Velocity estimator bandwidth when the spec gives none, as a fraction of
/// the control rate.
pub const DEFAULT_ESTIMATOR_FRACTION: f64 = 0.1;
/// Mode hysteresis when the spec gives none, as a fraction of the smallest
/// `F0 = (A_i − A_o)·p_c`.
pub const DEFAULT_HYSTERESIS_FRACTION: f64 = 0.3;

/// Velocity estimator bandwidth (Hz) and damping of a checked spec.
pub fn velocity_estimator(c: &Checked) -> (f64, f64) {
    let rate = c.spec.control.rate.si;
    match &c.spec.controller.velocity_estimator {
        Some(v) => (
            v.bandwidth.si,
            v.damping.map_or(DEFAULT_ESTIMATOR_DAMPING, |d| d.si),
        ),
        None => (DEFAULT_ESTIMATOR_FRACTION * rate, DEFAULT_ESTIMATOR_DAMPING),
    }
}

/// The loop timing the gain rule designs for.
pub fn loop_timing(c: &Checked) -> LoopTiming {
    let (bw, damping) = velocity_estimator(c);
    LoopTiming {
        period: 1.0 / c.spec.control.rate.si,
        latency: latency(c),
        estimator_omega: 2.0 * core::f64::consts::PI * bw,
        estimator_damping: damping,
    }
}

/// The rule's gains for every joint of `model` (DESIGN §6.8,
/// [`hydrac_core::arc::design`]), before the spec's own gains replace any.
pub fn designed_gains<const N: usize>(c: &Checked, model: &Model<N>) -> [Option<DesignedJoint>; N] {
    design(model, &loop_timing(c), softest_oil(c, model))
}

/// The lowest bulk modulus the spec admits: the smallest `min` of its
/// joints' `bulk_modulus_head`/`bulk_modulus_rod` boxes, else the model's.
/// The rule designs the motion loops for it (a loop sized at the nominal
/// oil outruns a softer one: K1 above ω_h/4 there).
pub fn softest_oil<const N: usize>(c: &Checked, model: &Model<N>) -> f64 {
    c.spec
        .uncertainty
        .joints
        .iter()
        .flat_map(|(_, b)| [&b.bulk_modulus_head, &b.bulk_modulus_rod])
        .filter_map(|b| b.as_ref().map(|b| b.min.si))
        .filter(|&v| v > 0.0)
        .fold(model.hydraulics.bulk_modulus, f64::min)
}

/// The mode hysteresis ΔF, N: the spec's, else
/// [`DEFAULT_HYSTERESIS_FRACTION`] of the smallest `F0` over the cylinders.
pub fn mode_hysteresis<const N: usize>(c: &Checked, model: &Model<N>) -> f64 {
    if let Some(h) = c.spec.controller.mode_hysteresis {
        return h.si;
    }
    let pc = c.spec.controller.offside_pressure.si;
    let f0 = model
        .joints()
        .iter()
        .filter_map(|j| j.actuator.as_ref())
        .map(|a| hydrac_core::arc::offside_force(a, pc).abs())
        .fold(f64::INFINITY, f64::min);
    if f0.is_finite() {
        DEFAULT_HYSTERESIS_FRACTION * f0
    } else {
        0.0
    }
}

/// `base` with the fields `o` sets replaced.
pub fn override_gains(base: JointGains, o: &GainOverrides) -> JointGains {
    let pick = |v: Option<f64>, d: f64| v.unwrap_or(d);
    JointGains {
        k1: pick(o.k1.map(|q| q.si), base.k1),
        k_integral: pick(o.k_integral.map(|q| q.si), base.k_integral),
        k2: pick(o.k2.map(|q| q.si), base.k2),
        k2s: pick(o.k2s.map(|q| q.si), base.k2s),
        k_force: pick(o.k_force.map(|q| q.si), base.k_force),
        k_pressure: pick(o.k_pressure.map(|q| q.si), base.k_pressure),
        gamma1: pick(o.gamma1.map(|q| q.si), base.gamma1),
        gamma2: pick(o.gamma2.map(|q| q.si), base.gamma2),
        gamma_force: pick(o.gamma_force.map(|q| q.si), base.gamma_force),
        gamma_pressure: pick(o.gamma_pressure.map(|q| q.si), base.gamma_pressure),
        gamma_mismatch: pick(o.gamma_mismatch.map(|q| q.si), base.gamma_mismatch),
        coupling_weight: pick(o.coupling_weight.map(|q| q.si), base.coupling_weight),
    }
}

/// The controller-wide settings of a checked spec for `model` (the gains
/// are the spec's `controller.gains` over zeros; [`arc_params`] designs
/// each joint's).
pub fn arc_settings<const N: usize>(c: &Checked, model: &Model<N>) -> ArcSettings {
    let ctl = &c.spec.controller;
    let adaptation = ctl.adaptation.as_ref();
    let (bandwidth, damping) = velocity_estimator(c);
    ArcSettings {
        rate: c.spec.control.rate.si,
        gains: override_gains(NO_GAINS, &ctl.gains),
        offside_pressure: ctl.offside_pressure.si,
        mode_hysteresis: mode_hysteresis(c, model),
        mode_dwell: ctl.mode_dwell.map_or(DEFAULT_MODE_DWELL, |d| d.si),
        min_pressure_drop: ctl
            .min_pressure_drop
            .map_or(DEFAULT_MIN_PRESSURE_DROP, |p| p.si),
        velocity_bandwidth: bandwidth,
        velocity_damping: damping,
        regressor_bandwidth: adaptation.map_or(DEFAULT_REGRESSOR_FILTER, |a| a.regressor_filter.si),
        adaptation: adaptation.map_or(AdaptationSettings::OFF, |a| AdaptationSettings {
            enabled: true,
            initial_covariance: a.initial_covariance.si,
            forgetting: a.forgetting.si,
            covariance_bound: a.covariance_bound.si,
        }),
        latency: latency(c),
    }
}

/// A box from the spec; `nominal` when the bound gives none.
fn bounded<K>(b: &Bound<K>, nominal: f64, adapt: bool) -> ParamBox {
    ParamBox {
        min: b.min.si,
        nominal: b.nominal.as_ref().map_or(nominal, |n| n.si),
        max: b.max.si,
        adapt,
    }
}

/// A bulk-modulus box `[β_min, β_max]` as a `1/β` box.
fn compliance<K>(b: &Bound<K>, nominal_beta: f64, adapt: bool) -> ParamBox {
    let beta = b.nominal.as_ref().map_or(nominal_beta, |n| n.si);
    ParamBox {
        min: 1.0 / b.max.si,
        nominal: 1.0 / beta,
        max: 1.0 / b.min.si,
        adapt,
    }
}

/// Largest magnitude a box allows, 0 without one.
fn extent<K>(b: Option<&Bound<K>>) -> f64 {
    b.map_or(0.0, |b| b.min.si.abs().max(b.max.si.abs()))
}

/// The parameters of the law for `variant` on `model` (the model resolved
/// from the same spec, e.g. by [`crate::model::model_from_checked`]).
///
/// Per joint, with δ_F = `delta_force`, δ_Q = `delta_flow`:
/// - RLS residual scales: δ_F (torque) and δ_Q (flow);
/// - `|d̂1| ≤ δ_F + max|D_Fn box|` (d̂1 absorbs what θ̂4 does not);
/// - `|d̂_p| ≤ β_max/V·(δ_Q + max|D_Q box|)` with V the smaller chamber at
///   mid-range, and `|d̂_m| ≤ (A_i + A_o)·|d̂_p|max`.
pub fn arc_params<const N: usize>(
    c: &Checked,
    model: &Model<N>,
    variant: ArcVariant,
) -> ArcParams<N> {
    let settings = arc_settings(c, model);
    let mut p = ArcParams::from_model(model, variant, &settings);
    let designed = designed_gains(c, model);
    let ctl = &c.spec.controller;
    let listed: Vec<AdaptedParameter> = ctl
        .adaptation
        .as_ref()
        .map(|a| a.parameters.iter().map(|p| p.value).collect())
        .unwrap_or_default();
    let adapts = |a: AdaptedParameter| listed.contains(&a);
    let beta = model.hydraulics.bulk_modulus;
    let empty = JointBounds::default();
    for (i, (j, jm)) in c.joints.iter().zip(model.joints()).enumerate() {
        let name = j.name.value.as_str();
        let jp = &mut p.joints[i];
        let base = designed[i].map_or(NO_GAINS, |d| d.gains);
        jp.gains = override_gains(base, &ctl.gains);
        if let Some(o) = ctl.joint_gains.get(name) {
            jp.gains = override_gains(jp.gains, o);
        }
        let own_integral = ctl.joint_gains.get(name).and_then(|o| o.k_integral);
        if own_integral.or(ctl.gains.k_integral).is_none() {
            // The integral follows the joint's K1 (given or designed).
            jp.gains.k_integral = integral_gain(jp.gains.k1);
        }
        if jp.gains.k_integral > 0.0 {
            jp.integral_bound = integral_authority(j) / jp.gains.k_integral;
        }
        let b = c.spec.uncertainty.joints.get(name).unwrap_or(&empty);
        let nominal = jp.mech.map(|m| m.nominal);
        match variant.friction_kind() {
            FrictionKind::Lugre => {
                if matches!(jm.friction, Friction::Lugre(_)) {
                    if let Some(bound) = &b.sigma0 {
                        jp.mech[0] = bounded(bound, nominal[0], adapts(AdaptedParameter::Sigma0));
                    }
                    if let Some(bound) = &b.sigma1 {
                        jp.mech[1] = bounded(bound, nominal[1], adapts(AdaptedParameter::Sigma1));
                    }
                    if let Some(bound) = &b.sigma2 {
                        jp.mech[2] = bounded(bound, nominal[2], adapts(AdaptedParameter::Sigma2));
                    }
                }
            }
            FrictionKind::CoulombViscous => {
                if let Some(bound) = &b.coulomb {
                    jp.mech[0] = bounded(bound, nominal[0], adapts(AdaptedParameter::Coulomb));
                }
                if let Some(bound) = &b.viscous {
                    jp.mech[1] = bounded(bound, nominal[1], adapts(AdaptedParameter::Viscous));
                }
            }
        }
        if let Some(bound) = &b.disturbance {
            jp.mech[3] = bounded(bound, 0.0, adapts(AdaptedParameter::Disturbance));
        }
        let Some(a) = &jm.actuator else {
            continue;
        };
        if let Some(bound) = &b.bulk_modulus_head {
            jp.head[0] = compliance(bound, beta, adapts(AdaptedParameter::BulkModulusHead));
        }
        if let Some(bound) = &b.bulk_modulus_rod {
            jp.rod[0] = compliance(bound, beta, adapts(AdaptedParameter::BulkModulusRod));
        }
        if let Some(bound) = &b.flow_disturbance_head {
            jp.head[1] = bounded(bound, 0.0, adapts(AdaptedParameter::FlowDisturbanceHead));
        }
        if let Some(bound) = &b.flow_disturbance_rod {
            jp.rod[1] = bounded(bound, 0.0, adapts(AdaptedParameter::FlowDisturbanceRod));
        }
        if let Some(d) = &b.delta_force {
            jp.torque_residual = d.si;
            jp.disturbance_bound = d.si + extent(b.disturbance.as_ref());
        }
        if let Some(d) = &b.delta_flow {
            jp.flow_residual = d.si;
            let beta_max = [&b.bulk_modulus_head, &b.bulk_modulus_rod]
                .iter()
                .filter_map(|b| b.as_ref().map(|b| b.max.si))
                .fold(beta, f64::max);
            let flow = d.si
                + extent(b.flow_disturbance_head.as_ref())
                    .max(extent(b.flow_disturbance_rod.as_ref()));
            let (vi, vo) = a.chamber_volumes(jm.mid_range());
            jp.pressure_rate_bound = beta_max / vi.min(vo) * flow;
            let g = &a.geometry;
            jp.force_rate_bound = (g.head_area() + g.rod_side_area()) * jp.pressure_rate_bound;
        }
    }
    p
}

/// The law's parameters for the spec's own `controller.variant` (`None` for
/// the PID baseline).
pub fn arc_params_for_spec<const N: usize>(c: &Checked, model: &Model<N>) -> Option<ArcParams<N>> {
    arc_variant(c.spec.controller.variant.value).map(|v| arc_params(c, model, v))
}

/// The variants a generated crate carries, in emission order: C1, C2 and
/// the coupled-valve baseline ([`ArcVariant::ALL`]).
pub const GENERATED_VARIANTS: [ArcVariant; 3] = ArcVariant::ALL;

/// The law's parameters for every variant of [`GENERATED_VARIANTS`]: what
/// the code generator traces for a spec.
pub fn generated_params<const N: usize>(c: &Checked, model: &Model<N>) -> Vec<ArcParams<N>> {
    GENERATED_VARIANTS
        .iter()
        .map(|&v| arc_params(c, model, v))
        .collect()
}

/// What the code generator reads from a checked spec: its names, the
/// nominal model and the parameters of every generated variant. The one
/// step from a checked spec to the generator's input, for the CLI, the
/// `controller!` macro, `tools/regen`, the tests and the benches.
#[derive(Clone, Debug)]
pub struct GeneratorInput {
    /// The spec's `name` (the crate is `hydrac-<name>`).
    pub name: String,
    /// The spec's free-text description, if any.
    pub description: Option<String>,
    /// Joint names in model order.
    pub joints: Vec<String>,
    /// The nominal model.
    pub model: Model,
    /// [`generated_params`]: one parameter set per generated variant.
    pub controllers: Vec<ArcParams<{ hydrac_core::MAX_DOF }>>,
    /// The simulated plant's structure ([`plant_structure`]); `None` for a
    /// dynamics-only spec (no plant is generated).
    pub plant: Option<hydrac_core::plant::PlantStructure>,
}

/// The structure of the spec's simulated plant beyond its nominal model:
/// the `uncertainty.plant.payload`'s joint and centre of mass (its mass,
/// like every other deviation, is a parameter of the generated plant).
pub fn plant_structure(c: &Checked) -> hydrac_core::plant::PlantStructure {
    let payload = c.spec.uncertainty.plant.payload.as_ref().and_then(|p| {
        let joint = c
            .joints
            .iter()
            .position(|j| j.name.value == p.joint.value)?;
        Some(hydrac_core::plant::PayloadSite {
            joint,
            com: p.com.map(|v| v.si),
        })
    });
    hydrac_core::plant::PlantStructure { payload }
}

/// The generator's input for a checked spec (see [`GeneratorInput`]).
pub fn generator_input(c: &Checked) -> Result<GeneratorInput, crate::model::FromSpecError> {
    let model = crate::model::model_from_checked(c)?;
    let controllers = generated_params(c, &model);
    Ok(GeneratorInput {
        name: c.spec.name.value.clone(),
        description: c.spec.description.clone(),
        joints: c.joints.iter().map(|j| j.name.value.clone()).collect(),
        model,
        controllers,
        plant: Some(plant_structure(c)),
    })
}

/// The gains of the law in a fixed order, by their spec key (the order of
/// [`gain_values`] and [`given_gains`]).
pub const GAIN_KEYS: [&str; GAIN_COUNT] = [
    "k1",
    "k2",
    "k2s",
    "k_force",
    "k_pressure",
    "gamma1",
    "gamma2",
    "gamma_force",
    "gamma_pressure",
    "gamma_mismatch",
    "coupling_weight",
    "k_integral",
];

/// Number of gains of a joint ([`GAIN_KEYS`]).
pub const GAIN_COUNT: usize = 12;

/// Index of `k_force` in [`GAIN_KEYS`].
pub const K_FORCE: usize = 3;
/// Index of `k_pressure` in [`GAIN_KEYS`].
pub const K_PRESSURE: usize = 4;
/// Index of `k2` in [`GAIN_KEYS`].
pub const K2: usize = 1;
/// Index of `k2s` in [`GAIN_KEYS`].
pub const K2S: usize = 2;
/// Index of `k_integral` in [`GAIN_KEYS`].
pub const K_INTEGRAL: usize = 11;

/// The gains as an array in the order of [`GAIN_KEYS`].
pub fn gain_values(g: &JointGains) -> [f64; GAIN_COUNT] {
    [
        g.k1,
        g.k2,
        g.k2s,
        g.k_force,
        g.k_pressure,
        g.gamma1,
        g.gamma2,
        g.gamma_force,
        g.gamma_pressure,
        g.gamma_mismatch,
        g.coupling_weight,
        g.k_integral,
    ]
}

/// Where one gain of a joint was given in the spec.
#[derive(Debug, Clone, PartialEq)]
pub struct GivenGain {
    /// The value, SI.
    pub value: f64,
    /// YAML path, e.g. `controller.joint_gains.boom.k_force`.
    pub path: String,
    /// Position of the value.
    pub loc: crate::Loc,
}

fn overrides_array(o: &GainOverrides) -> [Option<(f64, crate::Loc)>; GAIN_COUNT] {
    fn v<K>(q: &Option<crate::Q<K>>) -> Option<(f64, crate::Loc)> {
        q.as_ref().map(|q| (q.si, q.loc))
    }
    [
        v(&o.k1),
        v(&o.k2),
        v(&o.k2s),
        v(&o.k_force),
        v(&o.k_pressure),
        v(&o.gamma1),
        v(&o.gamma2),
        v(&o.gamma_force),
        v(&o.gamma_pressure),
        v(&o.gamma_mismatch),
        v(&o.coupling_weight),
        v(&o.k_integral),
    ]
}

/// For each gain of joint `joint` (order of [`GAIN_KEYS`]), where the spec
/// gives it — `controller.joint_gains.<joint>` before `controller.gains` —
/// or `None` where the rule's value is used (what [`arc_params`] does).
pub fn given_gains(c: &Checked, joint: &str) -> [Option<GivenGain>; GAIN_COUNT] {
    let ctl = &c.spec.controller;
    let shared = overrides_array(&ctl.gains);
    let own = ctl.joint_gains.get(joint).map(overrides_array);
    core::array::from_fn(|k| {
        let key = GAIN_KEYS[k];
        own.as_ref()
            .and_then(|o| o[k])
            .map(|(value, loc)| GivenGain {
                value,
                path: format!("controller.joint_gains.{joint}.{key}"),
                loc,
            })
            .or_else(|| {
                shared[k].map(|(value, loc)| GivenGain {
                    value,
                    path: format!("controller.gains.{key}"),
                    loc,
                })
            })
    })
}
