//! Gain design from the physics (DESIGN §6.8): one documented rule that
//! turns what a spec already gives — hydraulic stiffness, inertia range,
//! friction, valve dynamics, control rate, latency and the velocity
//! estimator — into every gain of the law, so a spec may leave any gain out.
//!
//! The rule, per actuated joint (`T` the control period, `L` the
//! sensor-to-valve latency, valve `ω_v, ζ_v`, velocity estimator `ω_e, ζ_e`):
//!
//! 1. **Dead times.** The force and pressure loops see the zero-order hold
//!    (`T/2`), the latency and the spool's lag (`2ζ_v/ω_v`):
//!    `D_F = T/2 + L + 2ζ_v/ω_v`. The motion loop also sees the velocity
//!    estimator's lag: `D_v = D_F + 2ζ_e/ω_e`.
//! 2. **Force loop** `k_F = φ_F/D_F` and **offside pressure loop**
//!    `k_p = φ_p/D_F` ([`FORCE_PHASE`], [`PRESSURE_PHASE`]: the phase, in
//!    rad, the dead time may take at the loop's crossover; an integrator loop
//!    with dead time is stable below π/2), capped at a third of the valve's
//!    ω_v. `φ_F` is small (0.15): with the coupling of 3. the motion runs
//!    through the flow, and a force loop that tracks `F_Ld` hard forces the
//!    model's errors (friction, payload) onto the joint. The offside
//!    pressure loop's disturbance integrator puts its PI zero at a quarter
//!    of the loop, `γ_p = k_p²/4`; the force loop gets none, `γ_m = 0`: a
//!    load the model does not know (friction or payload error) shows as a
//!    standing force error `e_F`, and integrating it drives `F_L` back to
//!    `F_Ld`, so the cylinder yields to that load until the motion loop's
//!    slower K2·e2 and d̂ catch up (subsea6's elbow: e_max 0.93 → 0.64 mrad
//!    on its own; flow-model errors have their own estimates `D̂_Q`).
//! 3. **Coupling weight** `w1/w2 = β·A_i²/V_i` (the head chamber's oil
//!    stiffness at mid-range, N/m). The term `−(w1/w2)·J_h·e2` of `Ḟ*` then
//!    takes the measured piston velocity back out of the working flow
//!    (`Q ≈ A·J_h·q̇_r + …` instead of `A·ẏ̂ + …`), so the oil spring damps
//!    the joint as in a flow-controlled cylinder instead of the lagged,
//!    noisy velocity estimate cancelling it — with any latency the
//!    cancellation through the estimator pumps energy into the hydraulic
//!    mode.
//! 4. **Motion loop.** `K2 + K2s = M_max·ω_m` with `ω_m = φ_m/D_v`
//!    ([`MOTION_PHASE`]), at most [`HYDRAULIC_SHARE`]`·ω_h,min` (the oil
//!    spring must stay stiff at the motion loop's frequency), the largest
//!    diagonal inertia over the sampled workspace (the loop is slowest
//!    there); `K2s` is [`ROBUST_SHARE`] of it. With the coupling weight of
//!    3. the joint moves as a flow-controlled cylinder, damped by its oil
//!    spring without the estimator's lag; K2 acts on what remains (friction,
//!    payload, model errors), so `ω_m·D_v` may exceed what a lone velocity
//!    loop through the estimator could take.
//! 5. **Position loop.** `K1 = min(`[`POSITION_PHASE`]`/D_F, ω_h,min/4)`:
//!    K1 reaches the valve through `A·J_h·q̇_r` (3.), which skips the
//!    velocity estimator, so the force dead time, not `D_v`, bounds it; and
//!    `q̇_r` asks no more than the oil spring can follow. The integral
//!    surface `q̇_r = q̇_d − K1·e1 − K_I·∫e1` takes `K_I = K1²/`
//!    [`INTEGRAL_RATIO`] (a double zero at K1/2, the PID baseline's
//!    `k_i = k_p²/4`): on a stiff joint the force loop cannot carry an
//!    integral (d̂1's rate reaches the valve only as a proportional flow),
//!    so a flow bias or a friction/payload model error would otherwise
//!    leave a standing position error.
//! 6. **Integral actions on e2.** The fast compensation `γ_F` and the LuGre
//!    observer 1 (`σ0·γ1`) both act as integral gains on e2:
//!    `γ_F = ½·(K2 + K2s)·`[`INTEGRAL_ZERO`]`·ω_m` (a PI zero near the
//!    loop's bandwidth: unmodelled payload and friction are constant or
//!    slow), `σ0·γ1 = ½·(K2 + K2s)·`[`OBSERVER_ZERO`]`·ω_m` — the observer
//!    stays slow, so its offset `γ1·g·e2/|q̇|` stays a small share of `g`.
//!    `γ2 = 0`: observer 2's correction `σ1·γ2·h·(|q̇|/g)·e2` is a gain on
//!    e2 that grows with speed over the tiny `g = F_s/σ0` (≈ 50× K2 on
//!    rig4's bucket at 0.4 rad/s), a fast loop with no phase margin left.
//!
//! What adapts is the spec's choice (adapting β is opt-in: its regressors
//! are weak); the rule only designs gains.

use crate::dynamics::mass_matrix;
use crate::friction::Friction;
use crate::hydraulics::chamber_stiffness;
use crate::model::Model;

use super::params::JointGains;

/// Phase (rad) the force loop's dead time may take at its crossover.
pub const FORCE_PHASE: f64 = 0.15;
/// Phase (rad) the offside pressure loop's dead time may take.
pub const PRESSURE_PHASE: f64 = 0.3;
/// `ω_m·D_v` of the motion loop (see the module docs: the oil spring, not
/// K2, carries its phase margin, so this is more than a lone loop could
/// take).
pub const MOTION_PHASE: f64 = 1.2;
/// ω_m as a fraction of the lowest hydraulic natural frequency at most.
pub const HYDRAULIC_SHARE: f64 = 0.4;
/// The motion loop's integral zero (d̂1) as a fraction of ω_m.
pub const INTEGRAL_ZERO: f64 = 1.0;
/// The LuGre observers' integral zero (σ0·γ1) as a fraction of ω_m.
pub const OBSERVER_ZERO: f64 = 1.0 / 40.0;
/// `K1·D_F`: the phase the force dead time may take at the position loop's
/// crossover (K1 acts through the flow `A·J_h·q̇_r`, which skips the
/// velocity estimator; at most ω_h/4).
pub const POSITION_PHASE: f64 = 0.25;
/// Share of `K2 + K2s` given to the robust gain `K2s`.
pub const ROBUST_SHARE: f64 = 0.2;
/// `K_I = K1²/INTEGRAL_RATIO`: the integral surface's double zero at
/// `K1/2` (the PID baseline's `k_i` is the same function of its `k_p`).
pub const INTEGRAL_RATIO: f64 = 4.0;

/// The integral gain that goes with a proportional gain `k` (1/s):
/// `k²/`[`INTEGRAL_RATIO`] (1/s²). The law's `K_I` from its K1 and the PID
/// baseline's `k_i` from its `k_p`.
pub fn integral_gain(k: f64) -> f64 {
    k * k / INTEGRAL_RATIO
}

/// How the loops are sampled and delayed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopTiming {
    /// Control period T, s.
    pub period: f64,
    /// Sensor-to-valve latency L, s.
    pub latency: f64,
    /// Velocity estimator natural frequency ω_e, rad/s.
    pub estimator_omega: f64,
    /// Velocity estimator damping ζ_e.
    pub estimator_damping: f64,
}

/// What the rule reads of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointPhysics {
    /// Smallest and largest diagonal inertia `M_kk` over the sampled
    /// workspace, kg·m² (kg).
    pub inertia: [f64; 2],
    /// Smallest joint-space hydraulic stiffness over the joint range,
    /// `K_h = J_h²·β·(A_i²/V_i + A_o²/V_o)` at the softest oil the design
    /// admits (`β_min`), N·m/rad (N/m).
    pub stiffness_min: f64,
    /// Head chamber oil stiffness `β·A_i²/V_i` at mid-range and the model's
    /// (nominal) β: the stiffness the law's own model cancels, N/m.
    pub head_stiffness: f64,
    /// Lowest hydraulic natural frequency `√(K_h,min/M_max)`, rad/s.
    pub omega_h: f64,
    /// LuGre σ0 of the joint's friction seen at the joint (`J_h²·σ0` at
    /// mid-range for friction at the cylinder; 0 without LuGre), N·m/rad.
    pub sigma0: f64,
    /// Smaller of the two valves' natural frequencies, rad/s.
    pub valve_omega: f64,
    /// That valve's damping.
    pub valve_damping: f64,
}

/// Designed gains of one joint and the quantities they came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DesignedJoint {
    /// The gains.
    pub gains: JointGains,
    /// Dead time of the force and pressure loops `D_F`, s.
    pub force_dead_time: f64,
    /// Dead time of the motion loop `D_v`, s.
    pub motion_dead_time: f64,
    /// Motion-loop bandwidth `ω_m`, rad/s.
    pub motion_bandwidth: f64,
    /// The physics read.
    pub physics: JointPhysics,
}

/// Samples along each joint's range (and the same number of poses for the
/// inertia range).
const SAMPLES: usize = 9;

impl JointPhysics {
    /// The physics of joint `i` of `model`, its stiffness at the bulk
    /// modulus `beta_min` (the lowest the plant may have; the model's for a
    /// nominal design); `None` for a passive joint.
    pub fn of<const N: usize>(model: &Model<N>, i: usize, beta_min: f64) -> Option<Self> {
        let j = model.joints().get(i)?;
        let a = j.actuator.as_ref()?;
        let beta = model.hydraulics.bulk_modulus;
        let g = &a.geometry;
        let ai = g.head_area();
        let n = model.dof();
        // Inertia: this joint swept over its range with the others at their
        // limits and mid-range (the corners matter for a crane's reach).
        let mut inertia = [f64::INFINITY, 0.0_f64];
        for s in 0..SAMPLES {
            let t = s as f64 / (SAMPLES - 1) as f64;
            for corner in 0..3 {
                let mut q = model.mid_range();
                for (k, jk) in model.joints().iter().enumerate().take(n) {
                    let [lo, hi] = jk.limits;
                    q[k] = match (k == i, corner) {
                        (true, _) => lo + t * (hi - lo),
                        (false, 0) => jk.mid_range(),
                        (false, 1) => lo,
                        (false, _) => hi,
                    };
                }
                let m = mass_matrix(model, &q)[i][i];
                inertia[0] = inertia[0].min(m);
                inertia[1] = inertia[1].max(m);
            }
        }
        let mut stiffness_min = f64::INFINITY;
        let [lo, hi] = j.limits;
        for s in 0..SAMPLES {
            let q = lo + (hi - lo) * s as f64 / (SAMPLES - 1) as f64;
            let jh = a.jacobian(q);
            let k = jh * jh * chamber_stiffness(g, beta_min, a.piston_position(q));
            stiffness_min = stiffness_min.min(k);
        }
        let (vi, _) = a.chamber_volumes(j.mid_range());
        let (hv, rv) = (&a.head_valve, &a.rod_valve);
        let slow = if hv.natural_frequency <= rv.natural_frequency {
            hv
        } else {
            rv
        };
        Some(JointPhysics {
            inertia,
            stiffness_min,
            head_stiffness: beta * ai * ai / vi,
            omega_h: libm::sqrt(stiffness_min / inertia[1].max(1e-12)),
            // Seen at the joint: J_h²·σ0 (mid-range) for friction at the cylinder.
            sigma0: match j.friction {
                Friction::Lugre(l) => j.friction_lever(j.mid_range()).stiffness(l.sigma0),
                _ => 0.0,
            },
            valve_omega: slow.natural_frequency,
            valve_damping: slow.damping,
        })
    }
}

/// The rule (see the [module docs](self)) for one joint.
pub fn design_joint(p: &JointPhysics, t: &LoopTiming) -> DesignedJoint {
    let spool_lag = 2.0 * p.valve_damping / p.valve_omega.max(1e-9);
    let force_dead_time = 0.5 * t.period + t.latency + spool_lag;
    let estimator_lag = 2.0 * t.estimator_damping / t.estimator_omega.max(1e-9);
    let motion_dead_time = force_dead_time + estimator_lag;
    let cap = p.valve_omega / 3.0;
    let k_force = (FORCE_PHASE / force_dead_time).min(cap);
    let k_pressure = (PRESSURE_PHASE / force_dead_time).min(cap);
    let motion_bandwidth = (MOTION_PHASE / motion_dead_time).min(HYDRAULIC_SHARE * p.omega_h);
    let damping = p.inertia[1] * motion_bandwidth;
    let observer = if p.sigma0 > 0.0 {
        0.5 * damping * OBSERVER_ZERO * motion_bandwidth / p.sigma0
    } else {
        0.0
    };
    let k1 = (POSITION_PHASE / force_dead_time).min(0.25 * p.omega_h);
    let gains = JointGains {
        k1,
        k_integral: integral_gain(k1),
        k2: (1.0 - ROBUST_SHARE) * damping,
        k2s: ROBUST_SHARE * damping,
        k_force,
        k_pressure,
        gamma1: observer,
        gamma2: 0.0,
        gamma_force: 0.5 * damping * INTEGRAL_ZERO * motion_bandwidth,
        gamma_pressure: 0.25 * k_pressure * k_pressure,
        gamma_mismatch: 0.0,
        coupling_weight: p.head_stiffness,
    };
    DesignedJoint {
        gains,
        force_dead_time,
        motion_dead_time,
        motion_bandwidth,
        physics: *p,
    }
}

/// The rule for every joint of `model` (`None` for passive joints), its
/// hydraulic frequencies at the bulk modulus `beta_min` (see
/// [`JointPhysics::of`]).
pub fn design<const N: usize>(
    model: &Model<N>,
    t: &LoopTiming,
    beta_min: f64,
) -> [Option<DesignedJoint>; N] {
    core::array::from_fn(|i| JointPhysics::of(model, i, beta_min).map(|p| design_joint(&p, t)))
}
