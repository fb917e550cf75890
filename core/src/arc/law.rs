//! The desired load force (DESIGN §6.1–6.3) and its exact time derivative.
//!
//! [`desired_force`] is the one copy of
//! `τ_d = M(q)·q̈_r + C(q,q̇)·q̇_r + G(q) + T̂_f − θ̂4 − d̂1 − (K2 + K2s)·e2`,
//! `F_Ld = τ_d / J_h(q)`, with `M q̈_r + C q̇_r + G` one Slotine–Li RNEA
//! pass. [`desired_force_rate`] evaluates the same function on [`Dual`]
//! numbers to get `Ḟ_Ldc = dF_Ld/dt` along given rates of all its inputs —
//! no numerical differentiation.
//!
//! Friction estimates (§6.3): [`friction_estimate`] (C1: LuGre with the dual
//! observer states `ẑ1`, `ẑ2`; C2: `θ̂c·tanh(q̇/ε) + θ̂v·q̇`),
//! [`observer_rates`] (the projected observer dynamics) and
//! [`lugre_advance`] (their exact integration over one period for a held
//! velocity).

use crate::dynamics::passivity_rnea;
use crate::friction::FrictionLever;
use crate::model::Model;
use crate::scalar::{Dual, Scalar};

use super::params::{ArcParams, FrictionKind, JointFriction, MECH_PARAMS, THETA_DISTURBANCE};

/// Everything [`desired_force`] depends on (one value per joint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceInputs<T, const N: usize> {
    /// Joint positions q.
    pub q: [T; N],
    /// Joint velocities q̇ (the estimator's).
    pub qd: [T; N],
    /// Reference position q_d.
    pub q_ref: [T; N],
    /// Reference velocity q̇_d.
    pub qd_ref: [T; N],
    /// Reference acceleration q̈_d.
    pub qdd_ref: [T; N],
    /// LuGre observer 1 state ẑ1.
    pub z1: [T; N],
    /// LuGre observer 2 state ẑ2.
    pub z2: [T; N],
    /// Fast disturbance compensation d̂1 (joint space).
    pub d1: [T; N],
    /// Integral of the position error ∫e1.
    pub e_int: [T; N],
    /// Mechanical estimates (C1 `[σ0, σ1, σ2, D_Fn, ΔM]`, C2
    /// `[θc, θv, 0, D_Fn, ΔM]`).
    pub theta_mech: [[T; MECH_PARAMS]; N],
}

impl<T: Scalar, const N: usize> ForceInputs<T, N> {
    /// All zero.
    pub fn zero() -> Self {
        let z = [T::zero(); N];
        ForceInputs {
            q: z,
            qd: z,
            q_ref: z,
            qd_ref: z,
            qdd_ref: z,
            z1: z,
            z2: z,
            d1: z,
            e_int: z,
            theta_mech: [[T::zero(); MECH_PARAMS]; N],
        }
    }
}

/// What [`desired_force`] computes (one value per joint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceOutputs<T, const N: usize> {
    /// Position error e1 = q − q_d.
    pub e1: [T; N],
    /// Velocity error e2 = q̇ − q̇_r.
    pub e2: [T; N],
    /// Reference velocity q̇_r = q̇_d − K1·e1.
    pub qd_r: [T; N],
    /// Reference acceleration q̈_r = q̈_d − K1·(q̇ − q̇_d).
    pub qdd_r: [T; N],
    /// Friction estimate T̂_f.
    pub friction: [T; N],
    /// Desired joint torque τ_d.
    pub tau_d: [T; N],
    /// Desired cylinder load force F_Ld = τ_d/J_h (0 for passive joints), N.
    pub force: [T; N],
}

/// The errors `(e1, q̇_r, e2)` of one joint, with the integral surface
/// `q̇_r = q̇_d − K1·e1 − K_I·∫e1`.
#[inline]
pub fn errors<T: Scalar>(
    k1: f64,
    k_integral: f64,
    q: T,
    qd: T,
    q_ref: T,
    qd_ref: T,
    e_int: T,
) -> (T, T, T) {
    let e1 = q - q_ref;
    let qd_r = qd_ref - T::from_f64(k1) * e1 - T::from_f64(k_integral) * e_int;
    (e1, qd_r, qd - qd_r)
}

/// Friction estimate of one joint, a torque: with the element's velocity
/// `v = lever·q̇` (`q̇`, or `J_h·q̇` at a cylinder) and estimates in the
/// element's units, C1 (LuGre, dual observer):
/// `T̂_f = lever·(σ̂0·ẑ1 + σ̂1·h(v)·(v − |v|·ẑ2/g(v)) + σ̂2·v)`; C2:
/// `T̂_f = lever·(θ̂c·tanh(v/ε) + θ̂v·v)`.
#[inline]
pub fn friction_estimate<T: Scalar>(
    kind: FrictionKind,
    f: &JointFriction,
    lever: FrictionLever<T>,
    theta: &[T; MECH_PARAMS],
    qd: T,
    z1: T,
    z2: T,
) -> T {
    let v = lever.velocity(qd);
    lever.torque(match kind {
        FrictionKind::Lugre => {
            let l = &f.lugre;
            let zd2 = v - v.abs() * z2 / l.g(v);
            theta[0] * z1 + theta[1] * l.h(v) * zd2 + theta[2] * v
        }
        FrictionKind::CoulombViscous => {
            theta[0] * (v / T::from_f64(f.smoothing)).tanh() + theta[1] * v
        }
    })
}

/// Branch-free projection of a rate onto the interval `[lo, hi]`: the rate
/// is cut to 0 when `x` is at or beyond a bound and the rate points outwards.
#[inline]
pub fn project_rate<T: Scalar>(x: T, rate: T, lo: T, hi: T) -> T {
    let up = T::select_ge(x, hi, rate.min(T::zero()), rate);
    T::select_ge(lo, x, up.max(T::zero()), up)
}

/// The dual observer (DESIGN §6.3) of one joint: returns the projected
/// rates `(ẑ1', ẑ2')` with
/// `ẑ1' = v − |v|·ẑ1/g − γ1·ė`, `ẑ2' = v − |v|·ẑ2/g + γ2·h·|v|/g·ė`,
/// projected onto `|ẑ| ≤ α_s`, where `v = lever·q̇` and `ė = lever·e2` are
/// the element's velocity and velocity error (the torque error
/// `lever·σ0·z̃` meets `e2` through the lever).
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn observer_rates<T: Scalar>(
    f: &JointFriction,
    lever: FrictionLever<T>,
    gamma1: f64,
    gamma2: f64,
    qd: T,
    z1: T,
    z2: T,
    e2: T,
) -> (T, T) {
    let l = &f.lugre;
    let (v, e) = (lever.velocity(qd), lever.velocity(e2));
    let a = v.abs() / l.g(v);
    let r1 = v - a * z1 - T::from_f64(gamma1) * e;
    let r2 = v - a * z2 + T::from_f64(gamma2) * l.h(v) * a * e;
    let zmax = T::from_f64(f.z_max());
    (
        project_rate(z1, r1, -zmax, zmax),
        project_rate(z2, r2, -zmax, zmax),
    )
}

/// Exact integration over one period `T` of `ż = b − a·z` (a ≥ 0, b held):
/// `z⁺ = z·e^{−aT} + b·T·φ1(aT)`, `φ1(x) = (1 − e^{−x})/x` (series below
/// x = 1e−3). This is the LuGre bristle equation with `a = |q̇|/g(q̇)`, which
/// is too stiff for explicit Euler at speed (`aT` reaches 1 at 0.5 rad/s on
/// rig4's swing).
#[inline]
pub fn lugre_advance<T: Scalar>(z: T, a: T, b: T, period: f64) -> T {
    let x = a * T::from_f64(period);
    let e = (-x).exp();
    let small = T::from_f64(1e-3);
    let series = T::one() - x * T::from_f64(0.5) + x * x * T::from_f64(1.0 / 6.0);
    let exact = (T::one() - e) / x.max(small);
    let phi1 = T::select_ge(x, small, exact, series);
    z * e + b * T::from_f64(period) * phi1
}

/// The desired joint torque and cylinder force (DESIGN §6.2) for all joints.
pub fn desired_force<T: Scalar, const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
    x: &ForceInputs<T, N>,
) -> ForceOutputs<T, N> {
    let zero = [T::zero(); N];
    let mut out = ForceOutputs {
        e1: zero,
        e2: zero,
        qd_r: zero,
        qdd_r: zero,
        friction: zero,
        tau_d: zero,
        force: zero,
    };
    let kind = params.variant.friction_kind();
    for (i, p) in params.joints.iter().enumerate().take(model.dof()) {
        let k1 = p.gains.k1;
        let ki = p.gains.k_integral;
        let (e1, qd_r, e2) = errors(k1, ki, x.q[i], x.qd[i], x.q_ref[i], x.qd_ref[i], x.e_int[i]);
        out.e1[i] = e1;
        out.qd_r[i] = qd_r;
        out.e2[i] = e2;
        out.qdd_r[i] =
            x.qdd_ref[i] - T::from_f64(k1) * (x.qd[i] - x.qd_ref[i]) - T::from_f64(ki) * e1;
        // Friction along the reference velocity (see `arc_step`'s observers).
        out.friction[i] = friction_estimate(
            kind,
            &p.friction,
            model.joints()[i].friction_lever(x.q[i]),
            &x.theta_mech[i],
            x.qd_ref[i],
            x.z1[i],
            x.z2[i],
        );
    }
    let model_torque = passivity_rnea(model, &x.q, &x.qd, &out.qd_r, &out.qdd_r);
    for (i, j) in model.joints().iter().enumerate() {
        let g = &params.joints[i].gains;
        out.tau_d[i] = model_torque[i] + out.friction[i]
            - x.theta_mech[i][THETA_DISTURBANCE]
            - x.d1[i]
            - T::from_f64(g.k2 + g.k2s) * out.e2[i];
        if let Some(a) = &j.actuator {
            out.force[i] = out.tau_d[i] / a.jacobian(x.q[i]);
        }
    }
    out
}

/// [`desired_force`] and its time derivative along `rate` (the time
/// derivatives of every field of `x`: `q̇`, `q̈`, `q̇_d`, `q̈_d`, `q⃛_d`,
/// `ẑ1'`, `ẑ2'`, `ḋ1`, `θ̂'`), evaluated once on [`Dual`] numbers. Returns
/// the outputs and `dF_Ld/dt`.
pub fn desired_force_rate<S: Scalar, const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
    x: &ForceInputs<S, N>,
    rate: &ForceInputs<S, N>,
) -> (ForceOutputs<S, N>, [S; N]) {
    let d = |a: &[S; N], b: &[S; N]| {
        let mut o = [Dual::constant(S::zero()); N];
        for ((o, a), b) in o.iter_mut().zip(a).zip(b) {
            *o = Dual { re: *a, eps: *b };
        }
        o
    };
    let mut theta = [[Dual::constant(S::zero()); MECH_PARAMS]; N];
    for ((t, v), r) in theta.iter_mut().zip(&x.theta_mech).zip(&rate.theta_mech) {
        for ((t, v), r) in t.iter_mut().zip(v).zip(r) {
            *t = Dual { re: *v, eps: *r };
        }
    }
    let xd = ForceInputs {
        q: d(&x.q, &rate.q),
        qd: d(&x.qd, &rate.qd),
        q_ref: d(&x.q_ref, &rate.q_ref),
        qd_ref: d(&x.qd_ref, &rate.qd_ref),
        qdd_ref: d(&x.qdd_ref, &rate.qdd_ref),
        z1: d(&x.z1, &rate.z1),
        z2: d(&x.z2, &rate.z2),
        d1: d(&x.d1, &rate.d1),
        e_int: d(&x.e_int, &rate.e_int),
        theta_mech: theta,
    };
    let o = desired_force(model, params, &xd);
    let re = |a: &[Dual<S>; N]| a.map(|v| v.re);
    let force_rate = o.force.map(|v| v.eps);
    (
        ForceOutputs {
            e1: re(&o.e1),
            e2: re(&o.e2),
            qd_r: re(&o.qd_r),
            qdd_r: re(&o.qdd_r),
            friction: re(&o.friction),
            tau_d: re(&o.tau_d),
            force: re(&o.force),
        },
        force_rate,
    )
}
