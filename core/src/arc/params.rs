//! What the law is given: the variant, per-joint gains, friction and bounds, settings, latency ([`ArcParams`]).

use crate::dynamics::mass_matrix;
use crate::friction::{Friction, Lugre};
use crate::hydraulics::max_extend_force;
use crate::model::Model;

use super::adaptation::{AdaptationSettings, ParamBox};
use super::filter::SecondOrderFilter;

/// Length of the mechanical parameter vector θ_mech.
pub const MECH_PARAMS: usize = 5;

/// Index of the nominal joint disturbance `D_Fn` (θ4) in the mechanical
/// parameter vector (both variants).
pub const THETA_DISTURBANCE: usize = 3;

/// Index of the inertia-error nuisance parameter `ΔM` in θ_mech: the
/// mechanical regression fits `ΔM·q̈` too, so an unmodelled payload does not
/// bias the friction estimates; the law does not use it.
pub const THETA_INERTIA: usize = 4;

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
    /// Every variant, in the order a generated crate carries them: the one
    /// list of variants (the spec adapter, the generator, the runtime's
    /// registry and the CLI read it through [`name`](Self::name) and
    /// [`from_name`](Self::from_name)).
    pub const ALL: [ArcVariant; 3] = [
        ArcVariant::C1Lugre,
        ArcVariant::C2CoulombViscous,
        ArcVariant::CoupledValve,
    ];

    /// The variant whose [`name`](Self::name) is `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == name)
    }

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
    pub const fn name(self) -> &'static str {
        match self {
            ArcVariant::C1Lugre => "c1",
            ArcVariant::C2CoulombViscous => "c2",
            ArcVariant::CoupledValve => "coupled",
        }
    }

    /// Type name of the variant's controller in a generated crate: `C1`,
    /// `C2`, `Coupled` (its engine is that name + `Engine`).
    pub const fn type_name(self) -> &'static str {
        match self {
            ArcVariant::C1Lugre => "C1",
            ArcVariant::C2CoulombViscous => "C2",
            ArcVariant::CoupledValve => "Coupled",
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
    /// parameter, see [`THETA_INERTIA`]).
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
/// Length of the command queue in [`ArcState`](super::ArcState): the commands of the last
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

/// Default smoothing velocity ε of C2's tanh when the model has none, rad/s
/// (m/s at a prismatic joint); friction at a cylinder takes it through the
/// mid-range lever ([`JointModel::default_friction_smoothing`](crate::model::JointModel::default_friction_smoothing)).
pub const DEFAULT_SMOOTHING: f64 = 0.01;

impl<const M: usize> ArcParams<M> {
    /// The same parameters at capacity `N` (the first `N` joints' entries;
    /// `None` when `N > M`): how a spec checked at `MAX_DOF` reaches code
    /// generated for exactly its joint count.
    pub fn to_capacity<const N: usize>(&self) -> Option<ArcParams<N>> {
        if N > M {
            return None;
        }
        Some(ArcParams {
            variant: self.variant,
            period: self.period,
            joints: core::array::from_fn(|i| self.joints[i]),
            offside_pressure: self.offside_pressure,
            mode_hysteresis: self.mode_hysteresis,
            mode_dwell: self.mode_dwell,
            min_pressure_drop: self.min_pressure_drop,
            velocity_estimator: self.velocity_estimator,
            regressor_filter: self.regressor_filter,
            adaptation: self.adaptation,
            force_rate: self.force_rate,
            latency_periods: self.latency_periods,
        })
    }
}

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
                    p.friction.smoothing = j.default_friction_smoothing();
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
                p.friction.smoothing = j.default_friction_smoothing();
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
