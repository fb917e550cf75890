//! The adaptive robust controller of the paper (DESIGN §6): desired load
//! force by backstepping with LuGre (C1) or Coulomb + viscous (C2) friction
//! compensation, per-cylinder working-mode selection, offside pressure
//! regulation and working-side force tracking on two independent metering
//! valves, and indirect adaptation — plus the conventional coupled-valve
//! baseline with the same force design.
//!
//! The whole law is [`arc_step`], a pure function of
//! `(model, params, state, measurement, reference)` generic over
//! [`Scalar`]: with `f64` it is the direct engine ([`ArcController`]), with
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
pub mod design;
pub mod filter;
pub mod law;
pub mod mode;

use crate::controller::{Command, Controller, Measurement, Reference, Telemetry};
use crate::dynamics::{gravity, ldlt_solve, mass_matrix, rnea};
use crate::friction::{Friction, Lugre};
use crate::hydraulics::{cylinder_force, inlet_demand, leakage_flow, max_extend_force};
use crate::model::Model;
use crate::scalar::{Dual, Scalar};

use adaptation::{AdaptationSettings, ParamBox, initial_covariance, nominal, rls_update};
use filter::{FilterState, SecondOrderFilter};
use law::{
    ForceInputs, MECH_PARAMS, THETA_DISTURBANCE, THETA_INERTIA, desired_force_rate, errors,
    friction_estimate,
};

/// Which controller of the family.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ArcVariant {
    /// The paper's C1: LuGre compensation with the dual observer, two valves
    /// per cylinder.
    C1Lugre,
    /// The paper's C2: Coulomb + viscous compensation, otherwise C1.
    C2CoulombViscous,
    /// Baseline: one 4-way valve per cylinder (meter-in and meter-out edges
    /// coupled, `u_rod = u_head`), the same F_Ld design (LuGre as C1), force
    /// tracking only — no offside regulation.
    CoupledValve,
}

impl ArcVariant {
    /// The friction compensation the variant uses.
    pub fn friction_kind(self) -> FrictionKind {
        match self {
            ArcVariant::C1Lugre | ArcVariant::CoupledValve => FrictionKind::Lugre,
            ArcVariant::C2CoulombViscous => FrictionKind::CoulombViscous,
        }
    }

    /// Whether the variant meters each chamber independently.
    pub fn independent_metering(self) -> bool {
        !matches!(self, ArcVariant::CoupledValve)
    }

    /// Short stable identifier: `"c1"`, `"c2"`, `"coupled"`.
    pub fn name(self) -> &'static str {
        match self {
            ArcVariant::C1Lugre => "c1",
            ArcVariant::C2CoulombViscous => "c2",
            ArcVariant::CoupledValve => "coupled",
        }
    }
}

/// Which joint acceleration stands in for the unmeasured `q̈` when `Ḟ_Ldc`
/// is computed (the `Dual` seed of `q̇`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceRateAcceleration {
    /// The motion loop's reference acceleration
    /// `q̈_r = q̈_d − K1·(q̇ − q̇_d)` (the default). The rest of `dF_Ld/dt`,
    /// `∂F_Ld/∂q̇·(q̈ − q̈_r)`, is left to the robust and fast-compensation
    /// terms. On rig4 this is what keeps the force loops stable: see
    /// ARCHITECTURE.md, "Deviations".
    Reference,
    /// DESIGN §6.4 literally: the model prediction
    /// `M⁻¹(J_h·F_L − C·q̇ − G − T̂_f + θ̂4)` from the measured pressures.
    /// It feeds the measured forces of *all* joints back into every force
    /// loop through `∂F_Ld/∂q̇·M⁻¹·J_h` (gains ≈ K2/M_eff and the friction
    /// slope over M_eff), which the sampled, valve- and estimator-delayed
    /// loops of rig4's arm and bucket do not tolerate.
    ModelPrediction,
}

/// Friction compensation structure.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrictionKind {
    /// LuGre with the dual observer (C1).
    Lugre,
    /// Smooth Coulomb + viscous (C2).
    CoulombViscous,
}

/// Gains of one joint (DESIGN §6, SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointGains {
    /// K1: position error → velocity reference, 1/s.
    pub k1: f64,
    /// K_I: integral of the position error → velocity reference, 1/s²
    /// (`q̇_r = q̇_d − K1·e1 − K_I·∫e1`; 0 gives the paper's surface).
    pub k_integral: f64,
    /// K2: velocity-error feedback, N·m·s/rad (N·s/m).
    pub k2: f64,
    /// K2s: robust feedback, N·m·s/rad (N·s/m).
    pub k2s: f64,
    /// k_F: force-tracking rate, 1/s.
    pub k_force: f64,
    /// k_p: offside-pressure rate, 1/s.
    pub k_pressure: f64,
    /// γ1: LuGre observer 1 gain (ẑ in rad, e2 in rad/s).
    pub gamma1: f64,
    /// γ2: LuGre observer 2 gain.
    pub gamma2: f64,
    /// γ_F: fast joint-disturbance compensation, `ḋ1 = γ_F·e2`.
    pub gamma_force: f64,
    /// γ_p: offside-pressure disturbance, `ḋ_p = γ_p·e_p`.
    pub gamma_pressure: f64,
    /// γ_m: working-side force disturbance, `ḋ_m = γ_m·e_F`.
    pub gamma_mismatch: f64,
    /// w1/w2: weight of the e2–e_F coupling term, N/m.
    pub coupling_weight: f64,
}

/// The friction model the law compensates for one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointFriction {
    /// LuGre shape (α_s, α_c, Stribeck and micro-damping velocities) used by
    /// `g`, `h` and the observers; its σ's are the nominal values (the
    /// estimates live in the state).
    pub lugre: Lugre,
    /// Smoothing velocity ε of C2's `tanh(q̇/ε)`.
    pub smoothing: f64,
}

impl JointFriction {
    /// No friction: σ = 0, unit Stribeck curve (so `g` never vanishes).
    pub const NONE: Self = JointFriction {
        lugre: Lugre {
            sigma0: 0.0,
            sigma1: 0.0,
            sigma2: 0.0,
            alpha_s: 1.0,
            alpha_c: 1.0,
            stribeck: 1.0,
            micro_damping: None,
        },
        smoothing: 0.01,
    };

    /// Projection bound of the observer states, `z_max = α_s`.
    pub fn z_max(&self) -> f64 {
        self.lugre.alpha_s
    }
}

/// Everything the law knows about one joint beyond the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointArcParams {
    /// Gains.
    pub gains: JointGains,
    /// Friction structure and nominal values.
    pub friction: JointFriction,
    /// Mechanical parameter boxes: C1 `[σ0, σ1, σ2, D_Fn, ΔM]`, C2
    /// `[θc, θv, (unused), D_Fn, ΔM]` (ΔM: the inertia-error nuisance
    /// parameter, see [`law::THETA_INERTIA`]).
    pub mech: [ParamBox; MECH_PARAMS],
    /// Head-chamber boxes `[1/β_i (1/Pa), D_Qin (m³/s)]`.
    pub head: [ParamBox; 2],
    /// Rod-chamber boxes `[1/β_o (1/Pa), D_Qon (m³/s)]`.
    pub rod: [ParamBox; 2],
    /// Bound of the position-error integral ∫e1, rad·s (m·s): the
    /// integral's share of the velocity reference stays within
    /// `K_I·bound` (anti-windup; 0 switches the integral off).
    pub integral_bound: f64,
    /// Projection bound of d̂1, N·m (N).
    pub disturbance_bound: f64,
    /// Projection bound of d̂_p, Pa/s.
    pub pressure_rate_bound: f64,
    /// Projection bound of d̂_m, N/s.
    pub force_rate_bound: f64,
    /// Expected torque residual δ_F of the mechanical regression (RLS
    /// normalization), N·m (N).
    pub torque_residual: f64,
    /// Expected flow residual δ_Q of the chamber regressions, m³/s.
    pub flow_residual: f64,
    /// Spool model of the head valve (its ω, ζ at the control period).
    pub head_spool: SecondOrderFilter,
    /// Spool model of the rod valve.
    pub rod_spool: SecondOrderFilter,
    /// With a fractional latency `f·T`: the head spool model over `f·T`
    /// (previous command) and over `(1 − f)·T` (the command that arrived).
    pub head_spool_split: Option<[SecondOrderFilter; 2]>,
    /// The same for the rod spool.
    pub rod_spool_split: Option<[SecondOrderFilter; 2]>,
}

/// Controller-wide settings from which [`ArcParams::from_model`] builds the
/// parameters (the spec adapter in hydrac-spec fills them from YAML).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcSettings {
    /// Control rate, Hz.
    pub rate: f64,
    /// Gains applied to every joint (change `ArcParams::joints[k].gains`
    /// afterwards for per-joint values).
    pub gains: JointGains,
    /// Offside pressure set-point p_c, Pa.
    pub offside_pressure: f64,
    /// Mode hysteresis ΔF, N.
    pub mode_hysteresis: f64,
    /// Minimum time between mode switches, s.
    pub mode_dwell: f64,
    /// Δp_min of the flow-to-spool inversion, Pa.
    pub min_pressure_drop: f64,
    /// Velocity estimator bandwidth, Hz (ω = 2π·bandwidth).
    pub velocity_bandwidth: f64,
    /// Velocity estimator damping ratio.
    pub velocity_damping: f64,
    /// Regressor filter bandwidth ω_f/2π, Hz.
    pub regressor_bandwidth: f64,
    /// RLS settings.
    pub adaptation: AdaptationSettings,
    /// Sensor-to-valve latency, s (0 … [`MAX_LATENCY_PERIODS`] periods).
    pub latency: f64,
}

/// The largest sensor-to-valve latency the law models, in control periods.
pub const MAX_LATENCY_PERIODS: usize = 4;
/// Length of the command queue in [`ArcState`]: the commands of the last
/// `MAX_LATENCY_PERIODS + 1` periods.
pub const COMMAND_QUEUE: usize = MAX_LATENCY_PERIODS + 1;

/// A latency as whole control periods `m` and a fraction `f ∈ [0, 1)`
/// (`L = (m + f)·T`), whole periods snapped within 1e-9 of a period and
/// clamped to [`MAX_LATENCY_PERIODS`].
pub fn latency_periods(latency: f64, period: f64) -> (usize, f64) {
    split_periods(latency.min(MAX_LATENCY_PERIODS as f64 * period), period)
}

/// A delay as whole periods `m` and a fraction `f ∈ [0, 1)` (`L = (m + f)·T`,
/// `L < 0` read as 0), whole periods snapped within 1e-9 of a period; no
/// upper bound (the simulator's plant may be slower than the law models).
pub fn split_periods(latency: f64, period: f64) -> (usize, f64) {
    let ratio = (latency / period).max(0.0);
    let whole = libm::round(ratio);
    if libm::fabs(ratio - whole) < 1e-9 {
        (whole as usize, 0.0)
    } else {
        let m = libm::floor(ratio);
        (m as usize, ratio - m)
    }
}

/// The complete, resolved parameters of the law for a model of capacity `N`.
#[derive(Clone, Debug, PartialEq)]
pub struct ArcParams<const N: usize> {
    /// Which controller.
    pub variant: ArcVariant,
    /// Control period T, s.
    pub period: f64,
    /// Per joint (entries of passive and unused joints are ignored).
    pub joints: [JointArcParams; N],
    /// Offside pressure set-point p_c, Pa.
    pub offside_pressure: f64,
    /// Mode hysteresis ΔF, N.
    pub mode_hysteresis: f64,
    /// Minimum time between mode switches, s.
    pub mode_dwell: f64,
    /// Δp_min of the flow-to-spool inversion, Pa.
    pub min_pressure_drop: f64,
    /// Velocity estimator coefficients.
    pub velocity_estimator: SecondOrderFilter,
    /// Regressor filter `H_f` coefficients (ζ = 1).
    pub regressor_filter: SecondOrderFilter,
    /// RLS settings.
    pub adaptation: AdaptationSettings,
    /// The acceleration used in `Ḟ_Ldc`.
    pub force_rate: ForceRateAcceleration,
    /// Whole control periods of the sensor-to-valve latency (`m` of
    /// [`latency_periods`]); the fraction is in the joints' `*_spool_split`.
    pub latency_periods: usize,
}

/// Default fraction of a joint's largest torque used as the d̂1 bound when
/// the spec gives no disturbance bounds.
pub const DEFAULT_DISTURBANCE_FRACTION: f64 = 0.1;

/// Default fraction of a valve's flow at full opening and half the supply
/// pressure used as the flow residual δ_Q.
pub const DEFAULT_FLOW_FRACTION: f64 = 0.01;

/// Default smoothing velocity ε of C2's tanh when the model has none, rad/s.
pub const DEFAULT_SMOOTHING: f64 = 0.01;

impl<const N: usize> ArcParams<N> {
    /// Parameters for `model`: the settings' gains on every joint, nominal
    /// (fixed) parameters from the model, and default bounds scaled by each
    /// cylinder's capacity. Adjust `joints[k]` afterwards for per-joint
    /// gains, adapted boxes and spec bounds; the discretized filters depend
    /// only on `settings` and the valves.
    pub fn from_model(model: &Model<N>, variant: ArcVariant, settings: &ArcSettings) -> Self {
        let period = 1.0 / settings.rate;
        let two_pi = 2.0 * core::f64::consts::PI;
        let supply = model.hydraulics.supply.max_pressure();
        let tank = model.hydraulics.tank;
        let beta = model.hydraulics.bulk_modulus;
        let unused_spool = SecondOrderFilter::new(1.0, 1.0, period);
        let (latency_whole, fraction) = latency_periods(settings.latency, period);
        let mm = mass_matrix(model, &model.mid_range());
        let mid_inertia: [f64; N] = core::array::from_fn(|i| mm[i][i]);
        let joints = core::array::from_fn(|i| {
            let mut p = JointArcParams {
                gains: settings.gains,
                friction: JointFriction::NONE,
                mech: [ParamBox::fixed(0.0); MECH_PARAMS],
                head: [ParamBox::fixed(1.0 / beta), ParamBox::fixed(0.0)],
                rod: [ParamBox::fixed(1.0 / beta), ParamBox::fixed(0.0)],
                integral_bound: 0.0,
                disturbance_bound: 0.0,
                pressure_rate_bound: 0.0,
                force_rate_bound: 0.0,
                torque_residual: 1.0,
                flow_residual: 1e-6,
                head_spool: unused_spool,
                rod_spool: unused_spool,
                head_spool_split: None,
                rod_spool_split: None,
            };
            let Some(j) = model.joints().get(i) else {
                return p;
            };
            match (j.friction, variant.friction_kind()) {
                (Friction::Lugre(l), FrictionKind::Lugre) => {
                    p.friction.lugre = l;
                    p.mech[0] = ParamBox::fixed(l.sigma0);
                    p.mech[1] = ParamBox::fixed(l.sigma1);
                    p.mech[2] = ParamBox::fixed(l.sigma2);
                }
                (Friction::Lugre(l), FrictionKind::CoulombViscous) => {
                    p.friction.lugre = l;
                    p.mech[0] = ParamBox::fixed(l.sigma0 * l.alpha_c);
                    p.mech[1] = ParamBox::fixed(l.sigma2);
                }
                (Friction::CoulombViscous(c), FrictionKind::CoulombViscous) => {
                    p.friction.smoothing = c.smoothing;
                    p.mech[0] = ParamBox::fixed(c.coulomb);
                    p.mech[1] = ParamBox::fixed(c.viscous);
                }
                // C1 on a joint without a LuGre model treats it as frictionless.
                (Friction::CoulombViscous(_), FrictionKind::Lugre) | (Friction::None, _) => {}
            }
            if p.friction.smoothing <= 0.0 {
                p.friction.smoothing = DEFAULT_SMOOTHING;
            }
            let inertia = mid_inertia[i];
            p.mech[THETA_INERTIA] = ParamBox {
                min: -inertia,
                nominal: 0.0,
                max: inertia,
                adapt: settings.adaptation.enabled,
            };
            if let Some(a) = &j.actuator {
                let jh = libm::fabs(a.jacobian(j.mid_range()));
                let g = &a.geometry;
                let torque = jh * max_extend_force(g, supply, tank);
                p.disturbance_bound = DEFAULT_DISTURBANCE_FRACTION * torque;
                p.torque_residual = 0.1 * p.disturbance_bound;
                let flow = a.head_valve.coefficient * libm::sqrt(0.5 * (supply - tank));
                p.flow_residual = DEFAULT_FLOW_FRACTION * flow;
                let (vi, vo) = a.chamber_volumes(j.mid_range());
                let v = vi.min(vo);
                p.pressure_rate_bound = 10.0 * beta / v * p.flow_residual;
                p.force_rate_bound = 2.0 * g.head_area() * p.pressure_rate_bound;
                let spool = |v: &crate::hydraulics::Valve| {
                    SecondOrderFilter::new(v.natural_frequency, v.damping, period)
                };
                p.head_spool = spool(&a.head_valve);
                p.rod_spool = spool(&a.rod_valve);
                if fraction > 0.0 {
                    let split = |v: &crate::hydraulics::Valve| {
                        [
                            SecondOrderFilter::new(
                                v.natural_frequency,
                                v.damping,
                                fraction * period,
                            ),
                            SecondOrderFilter::new(
                                v.natural_frequency,
                                v.damping,
                                (1.0 - fraction) * period,
                            ),
                        ]
                    };
                    p.head_spool_split = Some(split(&a.head_valve));
                    p.rod_spool_split = Some(split(&a.rod_valve));
                }
            }
            p
        });
        ArcParams {
            variant,
            period,
            joints,
            offside_pressure: settings.offside_pressure,
            mode_hysteresis: settings.mode_hysteresis,
            mode_dwell: settings.mode_dwell,
            min_pressure_drop: settings.min_pressure_drop,
            velocity_estimator: SecondOrderFilter::new(
                two_pi * settings.velocity_bandwidth,
                settings.velocity_damping,
                period,
            ),
            regressor_filter: SecondOrderFilter::new(
                two_pi * settings.regressor_bandwidth,
                1.0,
                period,
            ),
            adaptation: settings.adaptation,
            force_rate: ForceRateAcceleration::Reference,
            latency_periods: latency_whole,
        }
    }
}

/// Opening (share of the spool's saturation) a metering-out working valve
/// is sized for when the offside set-point rises for an overrunning load.
pub const METER_OUT_OPENING: f64 = 0.7;
/// The offside set-point rises to at most this share of the supply.
pub const OFFSIDE_CEILING: f64 = 0.6;

/// Number of filtered channels of the mechanical regression: the torque
/// part `J_h F_L − G + Cᵀq̇`, the momentum `M q̇` (its filtered derivative),
/// the three velocity-dependent regressors (the fourth, −1 for D_Fn, is
/// constant) and `q̇` (its filtered derivative is the regressor of ΔM).
pub const MECH_CHANNELS: usize = 6;
/// Number of filtered channels of each chamber regression: the flow balance,
/// `V·P` (its filtered derivative) and `A·ẏ·P` (the constant regressor of
/// D_Q needs no filter).
pub const CHAMBER_CHANNELS: usize = 3;

/// The controller's state, one entry per joint (entries of passive and
/// unused joints stay zero).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcState<S, const N: usize> {
    /// Velocity estimator: `value` = position estimate, `rate` = q̇̂,
    /// `input` = the previous encoder sample.
    pub velocity: [FilterState<S>; N],
    /// The measured signals of the regressions ([`LAG_CHANNELS`]) through
    /// the velocity estimator's low-pass (`value`), so that each regression
    /// compares signals of equal delay.
    pub measured_lag: [[FilterState<S>; LAG_CHANNELS]; N],
    /// LuGre observer 1 state ẑ1 (rad), |ẑ1| ≤ α_s.
    pub z1: [S; N],
    /// LuGre observer 2 state ẑ2 (rad), |ẑ2| ≤ α_s.
    pub z2: [S; N],
    /// Open-loop LuGre bristle model driven by q̇̂, for the regressor (rad).
    pub z_model: [S; N],
    /// Fast joint-disturbance compensation d̂1, N·m (N).
    pub d1: [S; N],
    /// Integral of the position error ∫e1 (rad·s), |∫e1| ≤ the joint's
    /// integral bound.
    pub e1_integral: [S; N],
    /// Offside-pressure compensation of the head chamber d̂_p, Pa/s.
    pub dp_head: [S; N],
    /// Offside-pressure compensation of the rod chamber d̂_p, Pa/s.
    pub dp_rod: [S; N],
    /// Working-side force compensation d̂_m, N/s.
    pub dm: [S; N],
    /// Working mode: +1 head working, −1 rod working, 0 none.
    pub mode: [S; N],
    /// Time since the last mode switch (saturates at the dwell), s.
    pub mode_timer: [S; N],
    /// Head spool model: `value` = spool position, `rate` its velocity,
    /// `input` = the command being held.
    pub spool_head: [FilterState<S>; N],
    /// Rod spool model.
    pub spool_rod: [FilterState<S>; N],
    /// Head spool commands in flight, newest first: entry `j` is the
    /// command sent `j + 1` periods ago (the valve acts on it after the
    /// latency).
    pub queue_head: [[S; COMMAND_QUEUE]; N],
    /// Rod spool commands in flight.
    pub queue_rod: [[S; COMMAND_QUEUE]; N],
    /// Mechanical estimates (C1 `[σ0, σ1, σ2, D_Fn, ΔM]`, C2
    /// `[θc, θv, 0, D_Fn, ΔM]`).
    pub theta_mech: [[S; MECH_PARAMS]; N],
    /// Head-chamber estimates `[1/β_i, D_Qin]`.
    pub theta_head: [[S; 2]; N],
    /// Rod-chamber estimates `[1/β_o, D_Qon]`.
    pub theta_rod: [[S; 2]; N],
    /// Mechanical RLS covariance (normalized units).
    pub cov_mech: [[[S; MECH_PARAMS]; MECH_PARAMS]; N],
    /// Head RLS covariance (normalized units).
    pub cov_head: [[[S; 2]; 2]; N],
    /// Rod RLS covariance (normalized units).
    pub cov_rod: [[[S; 2]; 2]; N],
    /// Regressor filter states of the mechanical regression.
    pub filter_mech: [[FilterState<S>; MECH_CHANNELS]; N],
    /// Regressor filter states of the head-chamber regression.
    pub filter_head: [[FilterState<S>; CHAMBER_CHANNELS]; N],
    /// Regressor filter states of the rod-chamber regression.
    pub filter_rod: [[FilterState<S>; CHAMBER_CHANNELS]; N],
}

impl<S: Scalar, const N: usize> ArcState<S, N> {
    /// Every number zero: filters at rest at 0, estimates, covariances,
    /// modes and timers 0.
    pub fn zero() -> Self {
        Self::splat(S::zero())
    }

    /// Every number `v` (a NaN fill shows what a step leaves unwritten).
    pub fn splat(v: S) -> Self {
        let z = [v; N];
        let rest = FilterState {
            value: v,
            rate: v,
            input: v,
        };
        ArcState {
            velocity: [rest; N],
            measured_lag: [[rest; LAG_CHANNELS]; N],
            z1: z,
            z2: z,
            z_model: z,
            d1: z,
            e1_integral: z,
            dp_head: z,
            dp_rod: z,
            dm: z,
            mode: z,
            mode_timer: z,
            spool_head: [rest; N],
            spool_rod: [rest; N],
            queue_head: [[v; COMMAND_QUEUE]; N],
            queue_rod: [[v; COMMAND_QUEUE]; N],
            theta_mech: [[v; MECH_PARAMS]; N],
            theta_head: [[v; 2]; N],
            theta_rod: [[v; 2]; N],
            cov_mech: [[[v; MECH_PARAMS]; MECH_PARAMS]; N],
            cov_head: [[[v; 2]; 2]; N],
            cov_rod: [[[v; 2]; 2]; N],
            filter_mech: [[rest; MECH_CHANNELS]; N],
            filter_head: [[rest; CHAMBER_CHANNELS]; N],
            filter_rod: [[rest; CHAMBER_CHANNELS]; N],
        }
    }
}

/// What the law reads every period (generic version of [`Measurement`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcMeasurement<S, const N: usize> {
    /// Encoder positions.
    pub q: [S; N],
    /// Head-chamber pressures, Pa.
    pub p_head: [S; N],
    /// Rod-chamber pressures, Pa.
    pub p_rod: [S; N],
}

impl<S: Scalar, const N: usize> ArcMeasurement<S, N> {
    /// Lifts an `f64` measurement.
    pub fn from_measurement(m: &Measurement<N>) -> Self {
        ArcMeasurement {
            q: m.q.map(S::from_f64),
            p_head: m.p_head.map(S::from_f64),
            p_rod: m.p_rod.map(S::from_f64),
        }
    }
}

/// The reference (generic version of [`Reference`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcReference<S, const N: usize> {
    /// q_d.
    pub q: [S; N],
    /// q̇_d.
    pub qd: [S; N],
    /// q̈_d.
    pub qdd: [S; N],
    /// q⃛_d.
    pub qddd: [S; N],
}

impl<S: Scalar, const N: usize> ArcReference<S, N> {
    /// Lifts an `f64` reference.
    pub fn from_reference(r: &Reference<N>) -> Self {
        ArcReference {
            q: r.q.map(S::from_f64),
            qd: r.qd.map(S::from_f64),
            qdd: r.qdd.map(S::from_f64),
            qddd: r.qddd.map(S::from_f64),
        }
    }
}

/// Spool commands, in [−1, 1] (conventions of [`Command`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcCommand<S, const N: usize> {
    /// Head valve.
    pub u_head: [S; N],
    /// Rod valve.
    pub u_rod: [S; N],
}

impl<S: Scalar, const N: usize> ArcCommand<S, N> {
    /// Both spools closed.
    pub fn zero() -> Self {
        Self::splat(S::zero())
    }

    /// Every number `v`.
    pub fn splat(v: S) -> Self {
        ArcCommand {
            u_head: [v; N],
            u_rod: [v; N],
        }
    }
}

/// Internals of one period, for logs and tests.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcTelemetry<S, const N: usize> {
    /// e1 = q − q_d.
    pub e1: [S; N],
    /// e2 = q̇̂ − q̇_r.
    pub e2: [S; N],
    /// Velocity estimate q̇̂.
    pub qd_est: [S; N],
    /// Model-predicted acceleration used for Ḟ_Ldc.
    pub qdd_pred: [S; N],
    /// Friction estimate T̂_f.
    pub friction_est: [S; N],
    /// Desired joint torque τ_d.
    pub tau_d: [S; N],
    /// Desired load force F_Ld, N.
    pub force_desired: [S; N],
    /// Its calculable rate Ḟ_Ldc, N/s.
    pub force_desired_rate: [S; N],
    /// Measured load force F_L = A_i P_i − A_o P_o, N.
    pub force: [S; N],
    /// Mode after this period's selection.
    pub mode: [S; N],
    /// Commanded flow into the head chamber, m³/s.
    pub flow_head: [S; N],
    /// Commanded flow out of the rod chamber, m³/s.
    pub flow_rod: [S; N],
    /// Offside pressure error (offside chamber pressure − p_c), Pa.
    pub offside_error: [S; N],
    /// Supply pressure the law assumed, Pa.
    pub supply_pressure: S,
}

impl<S: Scalar, const N: usize> ArcTelemetry<S, N> {
    /// Every number zero.
    pub fn zero() -> Self {
        Self::splat(S::zero())
    }

    /// Every number `v`.
    pub fn splat(v: S) -> Self {
        let z = [v; N];
        ArcTelemetry {
            e1: z,
            e2: z,
            qd_est: z,
            qdd_pred: z,
            friction_est: z,
            tau_d: z,
            force_desired: z,
            force_desired_rate: z,
            force: z,
            mode: z,
            flow_head: z,
            flow_rod: z,
            offside_error: z,
            supply_pressure: v,
        }
    }
}

fn zeros<S: Scalar, const N: usize>() -> [S; N] {
    [S::zero(); N]
}

/// Raw (unfiltered) regression channels of every joint.
struct Channels<S, const N: usize> {
    mech: [[S; MECH_CHANNELS]; N],
    head: [[S; CHAMBER_CHANNELS]; N],
    rod: [[S; CHAMBER_CHANNELS]; N],
}

/// Per-cylinder signals that several stages use.
#[derive(Clone, Copy)]
struct Cylinder<S> {
    jh: S,
    vi: S,
    vo: S,
    y_rate: S,
    force: S,
    leak: S,
}

fn cylinders<S: Scalar, const N: usize>(
    model: &Model<N>,
    q: &[S; N],
    qd: &[S; N],
    m: &ArcMeasurement<S, N>,
) -> [Option<Cylinder<S>>; N] {
    let mut out = [None; N];
    for (i, j) in model.joints().iter().enumerate() {
        if let Some(a) = &j.actuator {
            let jh = a.jacobian(q[i]);
            let (vi, vo) = a.chamber_volumes(q[i]);
            out[i] = Some(Cylinder {
                jh,
                vi,
                vo,
                y_rate: jh * qd[i],
                force: cylinder_force(&a.geometry, m.p_head[i], m.p_rod[i]),
                leak: leakage_flow(a.leakage, m.p_head[i], m.p_rod[i]),
            });
        }
    }
    out
}

/// The velocity-dependent mechanical regressors `[φ0, φ1, φ2]` (the fourth is
/// −1): C1 `[z, h(q̇)·ż, q̇]` from the open-loop bristle model, C2
/// `[tanh(q̇/ε), q̇, 0]`.
fn mech_regressor<S: Scalar>(kind: FrictionKind, f: &JointFriction, qd: S, z: S) -> [S; 3] {
    match kind {
        FrictionKind::Lugre => {
            let l = &f.lugre;
            [z, l.h(qd) * l.z_rate(qd, z), qd]
        }
        FrictionKind::CoulombViscous => [(qd / S::from_f64(f.smoothing)).tanh(), qd, S::zero()],
    }
}

/// Number of measured signals delayed like the velocity estimate before
/// they enter the regressions: `J_h F_L − G`, `Q_i − Q_l`, `Q_o − Q_l`,
/// `V_i P_i`, `V_o P_o`, `P_i`, `P_o`.
pub const LAG_CHANNELS: usize = 7;

/// The signals of [`LAG_CHANNELS`] at one sample, not yet delayed.
fn measured_signals<S: Scalar, const N: usize>(
    model: &Model<N>,
    cyl: &[Option<Cylinder<S>>; N],
    m: &ArcMeasurement<S, N>,
    grav: &[S; N],
    flow_head: &[S; N],
    flow_rod: &[S; N],
) -> [[S; LAG_CHANNELS]; N] {
    let mut out = [[S::zero(); LAG_CHANNELS]; N];
    for (i, o) in out.iter_mut().enumerate().take(model.dof()) {
        o[0] = -grav[i];
        if let Some(y) = &cyl[i] {
            o[0] += y.jh * y.force;
            o[1] = flow_head[i] - y.leak;
            o[2] = flow_rod[i] - y.leak;
            o[3] = y.vi * m.p_head[i];
            o[4] = y.vo * m.p_rod[i];
            o[5] = m.p_head[i];
            o[6] = m.p_rod[i];
        }
    }
    out
}

/// The raw regression channels from the delayed measured signals `lag` and
/// the (equally delayed) velocity-derived ones.
#[allow(clippy::too_many_arguments)]
fn channels<S: Scalar, const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
    cyl: &[Option<Cylinder<S>>; N],
    lag: &[[S; LAG_CHANNELS]; N],
    qd: &[S; N],
    z_model: &[S; N],
    ct_qd: &[S; N],
    momentum: &[S; N],
) -> Channels<S, N> {
    let mut c = Channels {
        mech: [[S::zero(); MECH_CHANNELS]; N],
        head: [[S::zero(); CHAMBER_CHANNELS]; N],
        rod: [[S::zero(); CHAMBER_CHANNELS]; N],
    };
    let kind = params.variant.friction_kind();
    for (i, j) in model.joints().iter().enumerate() {
        let phi = mech_regressor(kind, &params.joints[i].friction, qd[i], z_model[i]);
        let l = &lag[i];
        if let (Some(a), Some(y)) = (&j.actuator, &cyl[i]) {
            let g = &a.geometry;
            let ai = S::from_f64(g.head_area());
            let ao = S::from_f64(g.rod_side_area());
            c.head[i] = [l[1] - ai * y.y_rate, l[3], ai * y.y_rate * l[5]];
            c.rod[i] = [ao * y.y_rate - l[2], l[4], ao * y.y_rate * l[6]];
        }
        c.mech[i] = [l[0] + ct_qd[i], momentum[i], phi[0], phi[1], phi[2], qd[i]];
    }
    c
}

/// The state at rest: from a measurement taken with the manipulator at rest
/// and the valves closed. Filters start in steady state on the current
/// signals (so the regressions hold from the first sample), estimates at
/// their nominal values, each cylinder's mode from its current force
/// (head working if `F_L ≥ (A_i − A_o)·p_c`), ready to switch.
pub fn arc_init<S: Scalar, const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
    m: &ArcMeasurement<S, N>,
) -> ArcState<S, N> {
    let z = zeros::<S, N>();
    let qd = z;
    let cyl = cylinders(model, &m.q, &qd, m);
    let lag = measured_signals(model, &cyl, m, &gravity(model, &m.q), &z, &z);
    let ch = channels(model, params, &cyl, &lag, &qd, &z, &z, &z);
    let mut s = ArcState::zero();
    for (i, j) in model.joints().iter().enumerate() {
        let p = &params.joints[i];
        s.velocity[i] = FilterState::at_rest(m.q[i]);
        s.measured_lag[i] = lag[i].map(FilterState::at_rest);
        s.theta_mech[i] = nominal(&p.mech);
        s.theta_head[i] = nominal(&p.head);
        s.theta_rod[i] = nominal(&p.rod);
        s.cov_mech[i] = initial_covariance(&p.mech, &params.adaptation);
        s.cov_head[i] = initial_covariance(&p.head, &params.adaptation);
        s.cov_rod[i] = initial_covariance(&p.rod, &params.adaptation);
        s.filter_mech[i] = ch.mech[i].map(FilterState::at_rest);
        s.filter_head[i] = ch.head[i].map(FilterState::at_rest);
        s.filter_rod[i] = ch.rod[i].map(FilterState::at_rest);
        if let (Some(a), Some(y)) = (&j.actuator, &cyl[i]) {
            s.mode_timer[i] = S::from_f64(params.mode_dwell);
            if params.variant.independent_metering() {
                let f0 = offside_force(a, params.offside_pressure);
                s.mode[i] = S::select_ge(y.force, S::from_f64(f0), S::one(), -S::one());
            }
        }
    }
    s
}

/// A spool model over the period that just ended, with the commands that
/// acted on the valve in it: with latency `(m + f)·T` the command sent
/// `m + 1` periods ago (`queue[m]`), preceded over the first `f·T` by the
/// one before it (`queue[m + 1]`). `input` ends as the acting command.
fn spool_over_period<S: Scalar>(
    whole: &SecondOrderFilter,
    split: Option<&[SecondOrderFilter; 2]>,
    spool: &FilterState<S>,
    queue: &[S; COMMAND_QUEUE],
    periods: usize,
) -> FilterState<S> {
    let m = periods.min(COMMAND_QUEUE - 1);
    let held = |s: &FilterState<S>, u: S| FilterState { input: u, ..*s };
    match split {
        Some([early, late]) => {
            let before = queue[(m + 1).min(COMMAND_QUEUE - 1)];
            let mid = early.step_held(&held(spool, before));
            late.step_held(&held(&mid, queue[m]))
        }
        None => whole.step_held(&held(spool, queue[m])),
    }
}

/// `F0 = (A_i − A_o)·p_c`: the force with both chambers at the offside
/// pressure, the centre of the mode hysteresis band.
pub fn offside_force(a: &crate::model::Actuator, offside_pressure: f64) -> f64 {
    (a.geometry.head_area() - a.geometry.rod_side_area()) * offside_pressure
}

/// One control period of the law (see the module documentation): returns
/// the next state, the spool commands and the telemetry. Pure: the same
/// inputs give the same outputs; nothing is allocated.
pub fn arc_step<S: Scalar, const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
    state: &ArcState<S, N>,
    m: &ArcMeasurement<S, N>,
    r: &ArcReference<S, N>,
) -> (ArcState<S, N>, ArcCommand<S, N>, ArcTelemetry<S, N>) {
    let dof = model.dof();
    let period = params.period;
    let t = S::from_f64(period);
    let hyd = &model.hydraulics;
    let tank = S::from_f64(hyd.tank);
    let kind = params.variant.friction_kind();
    let mut next = *state;

    // 1. Velocity estimator.
    let mut qd = zeros::<S, N>();
    for (i, v) in qd.iter_mut().enumerate().take(dof) {
        next.velocity[i] = params.velocity_estimator.step(&state.velocity[i], m.q[i]);
        *v = next.velocity[i].rate;
    }
    let q = m.q;
    let cyl = cylinders(model, &q, &qd, m);

    // 2. Spool models → supply pressure and the flows of the last period.
    let mut demand = S::zero();
    for (i, j) in model.joints().iter().enumerate() {
        if j.actuator.is_some() {
            let p = &params.joints[i];
            next.spool_head[i] = spool_over_period(
                &p.head_spool,
                p.head_spool_split.as_ref(),
                &state.spool_head[i],
                &state.queue_head[i],
                params.latency_periods,
            );
            next.spool_rod[i] = spool_over_period(
                &p.rod_spool,
                p.rod_spool_split.as_ref(),
                &state.spool_rod[i],
                &state.queue_rod[i],
                params.latency_periods,
            );
            let d = inlet_demand(
                next.spool_head[i].value,
                m.p_head[i],
                next.spool_rod[i].value,
                m.p_rod[i],
            );
            demand = demand.max(d);
        }
    }
    let ps = hyd.supply.pressure(demand);
    let mut flow_head_act = zeros::<S, N>();
    let mut flow_rod_act = zeros::<S, N>();
    for (i, j) in model.joints().iter().enumerate() {
        if let Some(a) = &j.actuator {
            let one = S::one();
            let xh = next.spool_head[i].value.clamp(-one, one);
            let xr = next.spool_rod[i].value.clamp(-one, one);
            flow_head_act[i] = a.head_valve.head_flow(xh, ps, m.p_head[i], tank);
            flow_rod_act[i] = a.rod_valve.rod_flow(xr, ps, m.p_rod[i], tank);
        }
    }

    // 3. Rigid-body terms: M and Ṁ (one CRBA on duals seeded with q̇), G,
    //    C q̇ + G; momentum M q̇ and Cᵀq̇ = Ṁ q̇ − C q̇.
    let mut q_dual = [Dual::constant(S::zero()); N];
    for ((d, q), v) in q_dual.iter_mut().zip(&q).zip(&qd) {
        *d = Dual { re: *q, eps: *v };
    }
    let mm_dual = mass_matrix(model, &q_dual);
    let mut mass = [[S::zero(); N]; N];
    let grav = gravity(model, &q);
    let bias = rnea(model, &q, &qd, &zeros::<S, N>());
    let mut momentum = zeros::<S, N>();
    let mut ct_qd = zeros::<S, N>();
    for i in 0..dof {
        let mut p = S::zero();
        let mut mdq = S::zero();
        for k in 0..dof {
            mass[i][k] = mm_dual[i][k].re;
            p += mm_dual[i][k].re * qd[k];
            mdq += mm_dual[i][k].eps * qd[k];
        }
        momentum[i] = p;
        ct_qd[i] = mdq - (bias[i] - grav[i]);
    }

    // 4. Indirect adaptation on filtered regressors.
    // Measured signals pass through the velocity estimator's dynamics, so
    // they are as late as the velocity-derived signals they are compared with.
    let raw = measured_signals(model, &cyl, m, &grav, &flow_head_act, &flow_rod_act);
    let mut lag = [[S::zero(); LAG_CHANNELS]; N];
    for i in 0..dof {
        for c in 0..LAG_CHANNELS {
            next.measured_lag[i][c] = params
                .velocity_estimator
                .step(&state.measured_lag[i][c], raw[i][c]);
            lag[i][c] = next.measured_lag[i][c].value;
        }
    }
    let ch = channels(
        model,
        params,
        &cyl,
        &lag,
        &qd,
        &state.z_model,
        &ct_qd,
        &momentum,
    );
    let rf = &params.regressor_filter;
    for (i, j) in model.joints().iter().enumerate() {
        let p = &params.joints[i];
        for c in 0..MECH_CHANNELS {
            next.filter_mech[i][c] = rf.step(&state.filter_mech[i][c], ch.mech[i][c]);
        }
        let f = &next.filter_mech[i];
        let y = f[0].value - f[1].rate;
        let phi = [f[2].value, f[3].value, f[4].value, -S::one(), f[5].rate];
        (next.theta_mech[i], next.cov_mech[i]) = rls_update(
            &state.theta_mech[i],
            &state.cov_mech[i],
            &phi,
            y,
            &p.mech,
            p.torque_residual,
            &params.adaptation,
        );
        if j.actuator.is_some() {
            for c in 0..CHAMBER_CHANNELS {
                next.filter_head[i][c] = rf.step(&state.filter_head[i][c], ch.head[i][c]);
                next.filter_rod[i][c] = rf.step(&state.filter_rod[i][c], ch.rod[i][c]);
            }
            let fh = &next.filter_head[i];
            let phi_h = [fh[1].rate - fh[2].value, -S::one()];
            (next.theta_head[i], next.cov_head[i]) = rls_update(
                &state.theta_head[i],
                &state.cov_head[i],
                &phi_h,
                fh[0].value,
                &p.head,
                p.flow_residual,
                &params.adaptation,
            );
            let fr = &next.filter_rod[i];
            let phi_r = [fr[1].rate + fr[2].value, S::one()];
            (next.theta_rod[i], next.cov_rod[i]) = rls_update(
                &state.theta_rod[i],
                &state.cov_rod[i],
                &phi_r,
                fr[0].value,
                &p.rod,
                p.flow_residual,
                &params.adaptation,
            );
        }
    }
    let theta = next.theta_mech;

    // 5. Observer and compensation rates; predicted acceleration.
    let mut rates = ForceInputs::<S, N>::zero();
    let mut tau_pred = zeros::<S, N>();
    let mut e2 = zeros::<S, N>();
    for (i, p) in params.joints.iter().enumerate().take(dof) {
        let g = &p.gains;
        let (e1, _, e) = errors(
            g.k1,
            g.k_integral,
            q[i],
            qd[i],
            r.q[i],
            r.qd[i],
            state.e1_integral[i],
        );
        e2[i] = e;
        rates.e_int[i] = e1;
        if kind == FrictionKind::Lugre {
            // The observers run along the reference velocity (desired
            // compensation, DESIGN deviation): driven by the lagged, noisy
            // estimate, σ0·ẑ is a stiff spring fed back through the delay.
            (rates.z1[i], rates.z2[i]) = law::observer_rates(
                &p.friction,
                g.gamma1,
                g.gamma2,
                r.qd[i],
                state.z1[i],
                state.z2[i],
                e,
            );
        }
        let bound = S::from_f64(p.disturbance_bound);
        rates.d1[i] = law::project_rate(state.d1[i], S::from_f64(g.gamma_force) * e, -bound, bound);
        let friction = friction_estimate(
            kind,
            &p.friction,
            &theta[i],
            qd[i],
            state.z1[i],
            state.z2[i],
        );
        tau_pred[i] = theta[i][THETA_DISTURBANCE] - friction - bias[i];
        if let Some(y) = &cyl[i] {
            tau_pred[i] += y.jh * y.force;
        }
    }
    let qdd_pred = ldlt_solve(&mass, &tau_pred, dof);

    // 6. Desired force and its exact rate along the model.
    let x = ForceInputs {
        q,
        qd,
        q_ref: r.q,
        qd_ref: r.qd,
        qdd_ref: r.qdd,
        z1: state.z1,
        z2: state.z2,
        d1: state.d1,
        e_int: state.e1_integral,
        theta_mech: theta,
    };
    rates.q = qd;
    rates.qd = match params.force_rate {
        ForceRateAcceleration::ModelPrediction => qdd_pred,
        ForceRateAcceleration::Reference => {
            let mut a = zeros::<S, N>();
            for (i, p) in params.joints.iter().enumerate().take(dof) {
                a[i] = r.qdd[i]
                    - S::from_f64(p.gains.k1) * (qd[i] - r.qd[i])
                    - S::from_f64(p.gains.k_integral) * rates.e_int[i];
            }
            a
        }
    };
    rates.q_ref = r.qd;
    rates.qd_ref = r.qdd;
    rates.qdd_ref = r.qddd;
    let (fo, force_rate) = desired_force_rate(model, params, &x, &rates);

    // 7. Per cylinder: mode, hydraulic law, spool commands.
    let mut cmd = ArcCommand::zero();
    let mut tel = ArcTelemetry {
        e1: fo.e1,
        e2: fo.e2,
        qd_est: qd,
        qdd_pred,
        friction_est: fo.friction,
        tau_d: fo.tau_d,
        force_desired: fo.force,
        force_desired_rate: force_rate,
        force: zeros::<S, N>(),
        mode: zeros::<S, N>(),
        flow_head: zeros::<S, N>(),
        flow_rod: zeros::<S, N>(),
        offside_error: zeros::<S, N>(),
        supply_pressure: ps,
    };
    let pc = S::from_f64(params.offside_pressure);
    let dp_min = params.min_pressure_drop;
    for (i, j) in model.joints().iter().enumerate() {
        let (Some(a), Some(y)) = (&j.actuator, &cyl[i]) else {
            continue;
        };
        let p = &params.joints[i];
        let g = &p.gains;
        let geo = &a.geometry;
        let ai = S::from_f64(geo.head_area());
        let ao = S::from_f64(geo.rod_side_area());
        let (pi, po) = (m.p_head[i], m.p_rod[i]);
        let beta_i = S::one() / next.theta_head[i][0];
        let beta_o = S::one() / next.theta_rod[i][0];
        let dqi = next.theta_head[i][1];
        let dqo = next.theta_rod[i][1];
        // The coupling weight is a stiffness at the nominal β: it follows
        // β̂ so that its flow −(w/c_i)·J_h·e2 keeps cancelling A_i·ẏ̂ when β̂
        // adapts (at β̂ = β/2 a fixed weight doubled it: velocity feedback
        // of the wrong sign).
        let inv_beta_nominal = S::from_f64(1.0 / hyd.bulk_modulus);
        let ci = ai * beta_i / y.vi;
        let co = ao * beta_o / y.vo;
        // Working-side force tracking: desired force rate Ḟ*.
        let e_f = y.force - fo.force[i];
        let f_star = force_rate[i]
            - S::from_f64(g.k_force) * e_f
            - state.dm[i]
            - S::from_f64(g.coupling_weight) * beta_i * inv_beta_nominal * y.jh * e2[i];
        let bound_m = S::from_f64(p.force_rate_bound);
        let dm_rate = law::project_rate(
            state.dm[i],
            S::from_f64(g.gamma_mismatch) * e_f,
            -bound_m,
            bound_m,
        );
        next.dm[i] = (state.dm[i] + t * dm_rate).clamp(-bound_m, bound_m);
        tel.force[i] = y.force;
        // Chamber flow balances without the commanded flow:
        // head: Q_i − (A_i ẏ + Q_l − D̂_Qi), rod: (A_o ẏ + Q_l − D̂_Qo) − Q_o.
        let head_base = ai * y.y_rate + y.leak - dqi;
        let rod_base = ao * y.y_rate + y.leak - dqo;
        let (qi, qo) = if params.variant.independent_metering() {
            let (mode, timer) = mode::select_mode(
                state.mode[i],
                state.mode_timer[i],
                fo.force[i],
                offside_force(a, params.offside_pressure),
                params.mode_hysteresis,
                params.mode_dwell,
                period,
            );
            next.mode[i] = mode;
            next.mode_timer[i] = timer;
            tel.mode[i] = mode;
            // Offside pressure regulation of either chamber. The set-point
            // rises above p_c where a metering-out valve needs more drop for
            // the reference flow at METER_OUT_OPENING: the offside's own
            // (a fast move out of a large chamber; at p_c its valve nears
            // saturation and the regulation loses authority) or the working
            // one's (an overrunning load: at F_Ld the working pressure
            // follows the offside one; else the working valve saturates and
            // the joint falls behind).
            let yd = y.jh * r.qd[i];
            let zero = S::zero();
            let need = |flow: S, v: &crate::hydraulics::Valve| {
                let q =
                    flow.max(zero) / S::from_f64(v.coefficient * v.saturation * METER_OUT_OPENING);
                q * q
            };
            let p_head_min = tank + need(-(ai * yd), &a.head_valve);
            let p_rod_min = tank + need(ao * yd, &a.rod_valve);
            let ceiling = ps * S::from_f64(OFFSIDE_CEILING);
            let pc_rod = ((ai * p_head_min - fo.force[i]) / ao)
                .max(p_rod_min)
                .max(pc)
                .min(ceiling);
            let pc_head = ((fo.force[i] + ao * p_rod_min) / ai)
                .max(p_head_min)
                .max(pc)
                .min(ceiling);
            let kp = S::from_f64(g.k_pressure);
            let e_ph = pi - pc_head;
            let e_pr = po - pc_rod;
            let qi_reg = head_base - y.vi / beta_i * (kp * e_ph + state.dp_head[i]);
            let qo_reg = rod_base + y.vo / beta_o * (kp * e_pr + state.dp_rod[i]);
            // Working side: solve Ḟ_L = Ḟ* using the offside's flow.
            let qi_work = (f_star + co * (rod_base - qo_reg)) / ci + head_base;
            let qo_work = rod_base - (ci * (qi_reg - head_base) - f_star) / co;
            let qi = S::select_ge(mode, zero, qi_work, qi_reg);
            let qo = S::select_ge(mode, zero, qo_reg, qo_work);
            tel.offside_error[i] = S::select_ge(mode, zero, e_pr, e_ph);
            // d̂_p of the offside chamber adapts; the working side's is frozen.
            let gp = S::from_f64(g.gamma_pressure);
            let bound_p = S::from_f64(p.pressure_rate_bound);
            let rate_h = S::select_ge(mode, zero, zero, gp * e_ph);
            let rate_r = S::select_ge(mode, zero, gp * e_pr, zero);
            let rate_h = law::project_rate(state.dp_head[i], rate_h, -bound_p, bound_p);
            let rate_r = law::project_rate(state.dp_rod[i], rate_r, -bound_p, bound_p);
            next.dp_head[i] = (state.dp_head[i] + t * rate_h).clamp(-bound_p, bound_p);
            next.dp_rod[i] = (state.dp_rod[i] + t * rate_r).clamp(-bound_p, bound_p);
            let one = S::one();
            cmd.u_head[i] = a
                .head_valve
                .head_command(qi, ps, pi, tank, dp_min)
                .clamp(-one, one);
            cmd.u_rod[i] = a
                .rod_valve
                .rod_command(qo, ps, po, tank, dp_min)
                .clamp(-one, one);
            (qi, qo)
        } else {
            // One 4-way spool u: Q_i = k_i·u·√Δp_i, Q_o = k_o·u·√Δp_o with
            // the drops of u's sign; Ḟ_L = c_i Q_i + c_o Q_o + rest = Ḟ*.
            let dmin = S::from_f64(dp_min);
            let root = |dp: S| dp.max(dmin).sqrt();
            let ki = S::from_f64(a.head_valve.coefficient);
            let ko = S::from_f64(a.rod_valve.coefficient);
            let (ri_pos, ro_pos) = (root(ps - pi), root(po - tank));
            let (ri_neg, ro_neg) = (root(pi - tank), root(ps - po));
            let gain_pos = ci * ki * ri_pos + co * ko * ro_pos;
            let gain_neg = ci * ki * ri_neg + co * ko * ro_neg;
            let rest = -(ci * head_base) - co * rod_base;
            let num = f_star - rest;
            let zero = S::zero();
            let u = num / S::select_ge(num, zero, gain_pos, gain_neg);
            let one = S::one();
            let u = a.head_valve.saturate(u).clamp(-one, one);
            cmd.u_head[i] = u;
            cmd.u_rod[i] = u;
            let pos = S::select_ge(u, zero, one, zero);
            let neg = one - pos;
            let qi = ki * u * (pos * ri_pos + neg * ri_neg);
            let qo = ko * u * (pos * ro_pos + neg * ro_neg);
            (qi, qo)
        };
        tel.flow_head[i] = qi;
        tel.flow_rod[i] = qo;
        for k in (1..COMMAND_QUEUE).rev() {
            next.queue_head[i][k] = state.queue_head[i][k - 1];
            next.queue_rod[i][k] = state.queue_rod[i][k - 1];
        }
        next.queue_head[i][0] = cmd.u_head[i];
        next.queue_rod[i][0] = cmd.u_rod[i];
    }

    // 8. Integrate observers and compensations to the next period.
    for i in 0..dof {
        let p = &params.joints[i];
        let g = &p.gains;
        let bound = S::from_f64(p.disturbance_bound);
        next.d1[i] = (state.d1[i] + t * rates.d1[i]).clamp(-bound, bound);
        let ib = S::from_f64(p.integral_bound);
        next.e1_integral[i] = (state.e1_integral[i] + t * rates.e_int[i]).clamp(-ib, ib);
        if kind == FrictionKind::Lugre {
            let l = &p.friction.lugre;
            let zmax = S::from_f64(p.friction.z_max());
            let vf = r.qd[i];
            let af = vf.abs() / l.g(vf);
            let b1 = vf - S::from_f64(g.gamma1) * e2[i];
            let b2 = vf + S::from_f64(g.gamma2) * l.h(vf) * af * e2[i];
            next.z1[i] = law::lugre_advance(state.z1[i], af, b1, period).clamp(-zmax, zmax);
            next.z2[i] = law::lugre_advance(state.z2[i], af, b2, period).clamp(-zmax, zmax);
            let a = qd[i].abs() / l.g(qd[i]);
            next.z_model[i] =
                law::lugre_advance(state.z_model[i], a, qd[i], period).clamp(-zmax, zmax);
        }
    }
    (next, cmd, tel)
}

/// Where one period of the law is computed: the direct engine
/// ([`DirectEngine`], [`arc_step`] over `f64` on a model and parameters held
/// at run time) or a generated one (the same function traced for one spec
/// and emitted as straight-line code; each generated crate implements this
/// trait for its C1, C2 and coupled-valve engines).
pub trait ArcEngine<const N: usize> {
    /// Which controller of the family.
    fn variant(&self) -> ArcVariant;
    /// Number of joints of the model (entries beyond it stay zero).
    fn dof(&self) -> usize;
    /// The joints' mid-range positions: the pose the state is initialized at
    /// before the first [`Controller::reset`].
    fn rest_position(&self) -> [f64; N];
    /// [`arc_init`]: the state at rest from a measurement at rest.
    fn init(&self, m: &ArcMeasurement<f64, N>) -> ArcState<f64, N>;
    /// [`arc_step`]: one period.
    fn step(
        &self,
        state: &ArcState<f64, N>,
        m: &ArcMeasurement<f64, N>,
        r: &ArcReference<f64, N>,
    ) -> ArcOutput<f64, N>;
    /// [`step`](Self::step) writing into `out` (every number of it).
    /// Generated engines write each number as soon as it is computed, with
    /// no zeroing and no copy of the result; this default copies.
    fn step_into(
        &self,
        state: &ArcState<f64, N>,
        m: &ArcMeasurement<f64, N>,
        r: &ArcReference<f64, N>,
        out: &mut ArcOutput<f64, N>,
    ) {
        *out = self.step(state, m, r);
    }
}

/// What one period of the law produces: the next state, the spool commands
/// and the telemetry.
pub type ArcOutput<S, const N: usize> = (ArcState<S, N>, ArcCommand<S, N>, ArcTelemetry<S, N>);

/// The direct engine: [`arc_step`] over `f64` for any model and parameters.
#[derive(Clone, Debug)]
pub struct DirectEngine<const N: usize> {
    /// The model the law uses.
    pub model: Model<N>,
    /// The law's parameters.
    pub params: ArcParams<N>,
}

impl<const N: usize> ArcEngine<N> for DirectEngine<N> {
    fn variant(&self) -> ArcVariant {
        self.params.variant
    }

    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn rest_position(&self) -> [f64; N] {
        self.model.mid_range()
    }

    fn init(&self, m: &ArcMeasurement<f64, N>) -> ArcState<f64, N> {
        arc_init(&self.model, &self.params, m)
    }

    fn step(
        &self,
        state: &ArcState<f64, N>,
        m: &ArcMeasurement<f64, N>,
        r: &ArcReference<f64, N>,
    ) -> ArcOutput<f64, N> {
        arc_step(&self.model, &self.params, state, m, r)
    }
}

/// The law as a [`Controller`]: an engine (by default the direct one) and
/// the state; C1, C2 or the coupled-valve baseline by the engine's variant.
/// The conversion to [`Command`] and [`Telemetry`] is here, once, for every
/// engine.
#[derive(Clone, Debug)]
pub struct ArcController<const N: usize, E = DirectEngine<N>> {
    engine: E,
    /// Two period outputs: `buffers[current].0` is the state. A step reads
    /// it and writes the other buffer in place, so no state is copied.
    buffers: [ArcOutput<f64, N>; 2],
    current: usize,
}

impl<const N: usize> ArcController<N, DirectEngine<N>> {
    /// A direct-engine controller for `model`; its state is initialized at
    /// rest at the joints' mid-range with empty chambers until
    /// [`Controller::reset`].
    pub fn new(model: Model<N>, params: ArcParams<N>) -> Self {
        Self::with_engine(DirectEngine { model, params })
    }

    /// The parameters.
    pub fn params(&self) -> &ArcParams<N> {
        &self.engine.params
    }

    /// The model the law uses.
    pub fn model(&self) -> &Model<N> {
        &self.engine.model
    }
}

impl<const N: usize, E: ArcEngine<N>> ArcController<N, E> {
    /// A controller computing with `engine`; its state is initialized at
    /// rest at the joints' mid-range with empty chambers until
    /// [`Controller::reset`].
    pub fn with_engine(engine: E) -> Self {
        let m = ArcMeasurement {
            q: engine.rest_position(),
            p_head: [0.0; N],
            p_rod: [0.0; N],
        };
        let state = engine.init(&m);
        let empty = (state, ArcCommand::zero(), ArcTelemetry::zero());
        ArcController {
            engine,
            buffers: [empty, empty],
            current: 0,
        }
    }

    /// The current state.
    pub fn state(&self) -> &ArcState<f64, N> {
        &self.buffers[self.current].0
    }

    /// The engine.
    pub fn engine(&self) -> &E {
        &self.engine
    }

    /// One period returning the full [`ArcTelemetry`] (what
    /// [`Controller::step`] does, with more detail).
    pub fn step_detailed(
        &mut self,
        m: &Measurement<N>,
        r: &Reference<N>,
    ) -> (Command<N>, ArcTelemetry<f64, N>) {
        let [a, b] = &mut self.buffers;
        let (from, to) = if self.current == 0 { (a, b) } else { (b, a) };
        self.engine.step_into(
            &from.0,
            &ArcMeasurement::from_measurement(m),
            &ArcReference::from_reference(r),
            to,
        );
        self.current = 1 - self.current;
        let (_, cmd, tel) = &self.buffers[self.current];
        let c = Command {
            u_head: cmd.u_head,
            u_rod: cmd.u_rod,
        };
        (c.saturated(), *tel)
    }
}

impl<const N: usize, E: ArcEngine<N>> Controller<N> for ArcController<N, E> {
    fn reset(&mut self, m: &Measurement<N>) {
        self.buffers[self.current].0 = self.engine.init(&ArcMeasurement::from_measurement(m));
    }

    fn step(&mut self, m: &Measurement<N>, r: &Reference<N>) -> (Command<N>, Telemetry<N>) {
        let (c, tel) = self.step_detailed(m, r);
        let mut t = Telemetry::ZERO;
        for i in 0..self.engine.dof().min(N) {
            let (mode, offside) = if tel.mode[i] > 0.5 {
                (crate::controller::MODE_HEAD_WORKING, m.p_rod[i])
            } else if tel.mode[i] < -0.5 {
                (crate::controller::MODE_ROD_WORKING, m.p_head[i])
            } else {
                (crate::controller::MODE_NONE, 0.0)
            };
            t.mode[i] = mode;
            // The law's offside error is measured − set-point.
            if mode != crate::controller::MODE_NONE {
                t.offside_setpoint[i] = offside - tel.offside_error[i];
            }
        }
        t.qd_est = tel.qd_est;
        t.force_desired = tel.force_desired;
        t.friction_est = tel.friction_est;
        let state = self.state();
        t.disturbance_est = state.d1;
        for (t, s) in t.theta.iter_mut().zip(&state.theta_mech) {
            t.copy_from_slice(&s[..4]);
        }
        (c, t)
    }

    fn name(&self) -> &'static str {
        self.engine.variant().name()
    }
}
