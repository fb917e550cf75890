//! The control law (DESIGN §6): `Ḟ_Ldc` by `Dual` numbers equals a central
//! finite difference of `F_Ld` along the trajectory it is seeded with;
//! `arc_step` seeds it with the model-predicted (or reference)
//! acceleration; C2 differs from C1 only in the friction term; commands are
//! finite and within [−1, 1] for random inputs; at equilibrium the valves
//! stay closed.

// Joint-indexed checks read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::arc_common::*;
use hydrac_core::arc::adaptation::{AdaptationSettings, ParamBox};
use hydrac_core::arc::law::{
    ForceInputs, desired_force, desired_force_rate, friction_estimate, observer_rates, project_rate,
};
use hydrac_core::arc::{
    ArcController, ArcMeasurement, ArcParams, ArcReference, ArcVariant, ForceRateAcceleration,
    FrictionKind, arc_init, arc_step,
};
use hydrac_core::dynamics::{forward_dynamics, gravity};
use hydrac_core::{Command, Controller, Measurement, Model, Reference};
use proptest::prelude::*;

/// `x + t·r` field by field.
fn along(x: &ForceInputs<f64, N>, r: &ForceInputs<f64, N>, t: f64) -> ForceInputs<f64, N> {
    let f = |a: &[f64; N], b: &[f64; N]| -> [f64; N] { std::array::from_fn(|i| a[i] + t * b[i]) };
    ForceInputs {
        q: f(&x.q, &r.q),
        qd: f(&x.qd, &r.qd),
        q_ref: f(&x.q_ref, &r.q_ref),
        qd_ref: f(&x.qd_ref, &r.qd_ref),
        qdd_ref: f(&x.qdd_ref, &r.qdd_ref),
        z1: f(&x.z1, &r.z1),
        z2: f(&x.z2, &r.z2),
        d1: f(&x.d1, &r.d1),
        e_int: f(&x.e_int, &r.e_int),
        theta_mech: std::array::from_fn(|i| {
            std::array::from_fn(|k| x.theta_mech[i][k] + t * r.theta_mech[i][k])
        }),
    }
}

/// Step of [`central_difference`] in time, s.
const FD_STEP: f64 = 1e-5;

fn central_difference(
    model: &Model<N>,
    params: &ArcParams<N>,
    x: &ForceInputs<f64, N>,
    r: &ForceInputs<f64, N>,
) -> [f64; N] {
    // Fourth-order central difference: the tanh of C2 is steep (ε = 0.01).
    let h = FD_STEP;
    let f = |t: f64| desired_force(model, params, &along(x, r, t)).force;
    let (p1, m1, p2, m2) = (f(h), f(-h), f(2.0 * h), f(-2.0 * h));
    std::array::from_fn(|i| (8.0 * (p1[i] - m1[i]) - (p2[i] - m2[i])) / (12.0 * h))
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-5 * (a.abs().max(b.abs()) + scale)
}

/// Random but valid inputs: positions inside the limits, velocities away
/// from zero (so |q̇| is differentiable), observer states inside ±α_s.
fn inputs() -> impl Strategy<Value = (ForceInputs<f64, N>, ForceInputs<f64, N>)> {
    (
        prop::array::uniform3(0.0f64..1.0),
        prop::array::uniform3(prop_oneof![-0.6f64..-0.005, 0.005f64..0.6]),
        prop::array::uniform3(-0.02f64..0.02),
        prop::array::uniform3(-1.0f64..1.0),
        prop::array::uniform3(-0.9f64..0.9),
        prop::array::uniform3(-5.0f64..5.0),
    )
        .prop_map(|(u, qd, e, a, z, rate)| {
            let model = arm();
            let mut x = ForceInputs::<f64, N>::zero();
            let mut r = ForceInputs::<f64, N>::zero();
            for (i, j) in model.joints().iter().enumerate() {
                let [lo, hi] = j.limits;
                x.q[i] = lo + 0.05 + (hi - lo - 0.1) * u[i];
                x.qd[i] = qd[i];
                x.q_ref[i] = x.q[i] + e[i];
                // Same sign as q̇ and away from 0: the friction runs
                // along q̇_d, where |q̇_d| must be differentiable.
                x.qd_ref[i] = qd[i] * (1.0 + 0.1 * a[i]);
                x.qdd_ref[i] = a[i];
                let zmax = match j.friction {
                    hydrac_core::Friction::Lugre(l) => l.alpha_s,
                    _ => 1.0,
                };
                x.z1[i] = z[i] * zmax;
                x.z2[i] = -0.5 * z[i] * zmax;
                x.d1[i] = 10.0 * a[i];
                x.e_int[i] = 0.002 * z[i];
                x.theta_mech[i] = [4e4 * (1.0 + 0.1 * a[i]), 250.0, 100.0, 5.0 * rate[i], 3.0];
                r.q[i] = qd[i];
                r.qd[i] = rate[i];
                r.q_ref[i] = x.qd_ref[i];
                r.qd_ref[i] = x.qdd_ref[i];
                r.qdd_ref[i] = -rate[i];
                r.z1[i] = 0.01 * rate[i];
                r.z2[i] = -0.02 * rate[i];
                r.d1[i] = 3.0 * a[i];
                r.e_int[i] = -e[i];
                r.theta_mech[i] = [100.0 * a[i], 0.0, -1.0, 0.5, 1.0];
            }
            (x, r)
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// dF_Ld/dt by one Dual evaluation equals the central difference of F_Ld
    /// along x(t) = x + t·ẋ, for both friction structures.
    #[test]
    fn force_rate_is_the_exact_derivative((x, r) in inputs()) {
        let model = arm();
        for v in [ArcVariant::C1Lugre, ArcVariant::C2CoulombViscous] {
            let params = params(&model, v);
            let (out, rate) = desired_force_rate(&model, &params, &x, &r);
            let plain = desired_force(&model, &params, &x);
            prop_assert_eq!(out.force, plain.force);
            let fd = central_difference(&model, &params, &x, &r);
            for i in 0..2 {
                prop_assert!(close(rate[i], fd[i], 1.0), "{v:?} joint {i}: dual {} fd {}", rate[i], fd[i]);
            }
            // Passive and unused joints have no cylinder force.
            prop_assert_eq!(out.force[2], 0.0);
            prop_assert_eq!(rate[3], 0.0);
        }
    }

    /// Inside `arc_step`, Ḟ_Ldc is the derivative along the model: q̇ → the
    /// predicted M⁻¹(J_h F_L − C q̇ − G − T̂_f + θ̂4) (or q̈_r), the observers
    /// and d̂1 → their projected rates, the reference → its derivatives.
    #[test]
    fn step_seeds_the_model_trajectory(
        (x, _) in inputs(),
        dp in prop::array::uniform3(-2e6f64..2e6),
        jerk in prop::array::uniform3(-3.0f64..3.0),
        model_prediction in any::<bool>(),
    ) {
        let model = arm();
        let mut params = params(&model, ArcVariant::C1Lugre);
        params.force_rate = if model_prediction {
            ForceRateAcceleration::ModelPrediction
        } else {
            ForceRateAcceleration::Reference
        };
        let m0 = ArcMeasurement::<f64, N> {
            q: x.q,
            p_head: [4e6; N],
            p_rod: [3e6; N],
        };
        let mut state = arc_init(&model, &params, &m0);
        for i in 0..3 {
            state.velocity[i].rate = x.qd[i];
        }
        state.z1 = x.z1;
        state.z2 = x.z2;
        state.d1 = x.d1;
        let mut m = m0;
        for i in 0..3 {
            m.p_head[i] += dp[i];
            m.q[i] += 1e-3 * jerk[i];
        }
        let r = ArcReference {
            q: x.q_ref,
            qd: x.qd_ref,
            qdd: x.qdd_ref,
            qddd: [jerk[0], jerk[1], jerk[2], 0.0],
        };
        let out = arc_step(&model, &params, &state, &m, &r);
        let (next, tel) = (out.state, out.telemetry);

        // Rebuild the seeds independently.
        let qd = tel.qd_est;
        let theta = next.theta_mech;
        let mut tau = [0.0; N];
        let mut rate = ForceInputs::<f64, N>::zero();
        for (i, j) in model.joints().iter().enumerate() {
            let p = &params.joints[i];
            let g = &p.gains;
            // The plant prediction takes friction at the estimated
            // velocity; the compensation (tel.friction_est) runs along q̇_d.
            tau[i] = theta[i][3]
                - friction_estimate(FrictionKind::Lugre, &p.friction, j.friction_lever(m.q[i]), &theta[i], qd[i], state.z1[i], state.z2[i]);
            if let Some(a) = &j.actuator {
                tau[i] += a.jacobian(m.q[i]) * tel.force[i];
            }
            let (z1, z2) = observer_rates(&p.friction, j.friction_lever(m.q[i]), g.gamma1, g.gamma2, r.qd[i], state.z1[i], state.z2[i], tel.e2[i]);
            rate.z1[i] = z1;
            rate.z2[i] = z2;
            let b = p.disturbance_bound;
            rate.d1[i] = project_rate(state.d1[i], g.gamma_force * tel.e2[i], -b, b);
            rate.q[i] = qd[i];
            let e1 = m.q[i] - r.q[i];
            rate.e_int[i] = e1;
            rate.qd[i] = if model_prediction {
                0.0
            } else {
                r.qdd[i] - g.k1 * (qd[i] - r.qd[i]) - g.k_integral * e1
            };
            rate.q_ref[i] = r.qd[i];
            rate.qd_ref[i] = r.qdd[i];
            rate.qdd_ref[i] = r.qddd[i];
        }
        let pred = forward_dynamics(&model, &m.q, &qd, &tau);
        for i in 0..3 {
            prop_assert!(close(tel.qdd_pred[i], pred[i], 1e-3), "q̈ {i}: {} vs {}", tel.qdd_pred[i], pred[i]);
        }
        if model_prediction {
            rate.qd = pred;
        }
        // |q̇| has a kink at 0: keep the difference's stencil away from it.
        for i in 0..2 {
            prop_assume!(tel.qd_est[i].abs() > 1e-4 + 4.0 * FD_STEP * rate.qd[i].abs());
        }
        let x_step = ForceInputs {
            q: m.q,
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
        let fd = central_difference(&model, &params, &x_step, &rate);
        for i in 0..2 {
            prop_assert!(close(tel.force_desired_rate[i], fd[i], 1.0), "joint {i}: {} vs {}", tel.force_desired_rate[i], fd[i]);
        }
    }

    /// C2 differs from C1 only in the friction term: τ_d − T̂_f agrees on the
    /// same inputs.
    #[test]
    fn c2_differs_from_c1_only_in_friction((x, _) in inputs()) {
        let model = arm();
        let c1 = desired_force(&model, &params(&model, ArcVariant::C1Lugre), &x);
        let c2 = desired_force(&model, &params(&model, ArcVariant::C2CoulombViscous), &x);
        for i in 0..3 {
            let a = c1.tau_d[i] - c1.friction[i];
            let b = c2.tau_d[i] - c2.friction[i];
            prop_assert!((a - b).abs() <= 1e-9 * (1.0 + a.abs()), "{a} vs {b}");
            prop_assert_eq!(c1.e2[i], c2.e2[i]);
        }
        prop_assert!(c1.friction[0] != c2.friction[0]);
    }

    /// Random measurements and references (pressures from cavitation to
    /// above supply, positions over the whole range, wild references): every
    /// command is finite and within [−1, 1], every estimate within its box.
    #[test]
    fn commands_are_finite_and_bounded(
        steps in prop::collection::vec(
            (prop::array::uniform3(0.0f64..1.0), prop::array::uniform3(-1e5f64..1.2e7),
             prop::array::uniform3(-1e5f64..1.2e7), prop::array::uniform4(-50.0f64..50.0)),
            1..40,
        ),
        variant in prop_oneof![
            Just(ArcVariant::C1Lugre),
            Just(ArcVariant::C2CoulombViscous),
            Just(ArcVariant::CoupledValve)
        ],
    ) {
        let model = arm();
        let params = params(&model, variant);
        let mut c = ArcController::new(model.clone(), params.clone());
        let mut first = true;
        for (u, ph, pr, r) in steps {
            let mut m = Measurement::<N>::ZERO;
            for (i, j) in model.joints().iter().enumerate() {
                let [lo, hi] = j.limits;
                m.q[i] = lo + (hi - lo) * u[i];
                m.p_head[i] = ph[i];
                m.p_rod[i] = pr[i];
            }
            if first {
                c.reset(&m);
                first = false;
            }
            let reference = Reference { q: m.q.map(|q| q + 0.01 * r[0]), qd: [r[1]; N], qdd: [r[2]; N], qddd: [r[3]; N] };
            let (cmd, tel) = c.step_detailed(&m, &reference);
            prop_assert!(cmd.is_finite());
            for k in 0..N {
                prop_assert!(cmd.u_head[k].abs() <= 1.0 && cmd.u_rod[k].abs() <= 1.0);
                prop_assert!(tel.force_desired[k].is_finite() && tel.force_desired_rate[k].is_finite());
            }
            prop_assert_eq!(cmd.u_head[2], 0.0);
            prop_assert_eq!(cmd.u_rod[2], 0.0);
            if variant == ArcVariant::CoupledValve {
                prop_assert_eq!(cmd.u_head, cmd.u_rod);
            }
            let s = c.state();
            for (i, p) in params.joints.iter().enumerate().take(2) {
                for (t, b) in s.theta_mech[i].iter().zip(&p.mech) {
                    prop_assert!(*t >= b.min && *t <= b.max);
                }
                for (t, b) in s.theta_head[i].iter().zip(&p.head).chain(s.theta_rod[i].iter().zip(&p.rod)) {
                    prop_assert!(*t >= b.min && *t <= b.max);
                }
                let zmax = p.friction.z_max();
                prop_assert!(s.z1[i].abs() <= zmax && s.z2[i].abs() <= zmax);
                prop_assert!(s.d1[i].abs() <= p.disturbance_bound);
            }
        }
    }
}

/// Chamber pressures that hold the gravity torque with the offside at p_c.
fn holding(model: &Model<N>, q: &[f64; N], pc: f64) -> Measurement<N> {
    let g = gravity(model, q);
    let mut m = Measurement::<N> {
        q: *q,
        ..Measurement::ZERO
    };
    for (i, j) in model.joints().iter().enumerate() {
        if let Some(a) = &j.actuator {
            let f = g[i] / a.jacobian(q[i]);
            let (ai, ao) = (a.geometry.head_area(), a.geometry.rod_side_area());
            if f >= (ai - ao) * pc {
                m.p_rod[i] = pc;
                m.p_head[i] = (f + ao * pc) / ai;
            } else {
                m.p_head[i] = pc;
                m.p_rod[i] = (ai * pc - f) / ao;
            }
        }
    }
    m
}

/// At rest on the reference with the load held and the offside at p_c, the
/// law commands (almost) nothing: only the leakage make-up flow.
#[test]
fn equilibrium_keeps_the_valves_nearly_closed() {
    let model = arm();
    let q = [0.4, 0.3, 0.0, 0.0];
    for v in [
        ArcVariant::C1Lugre,
        ArcVariant::C2CoulombViscous,
        ArcVariant::CoupledValve,
    ] {
        let mut c = ArcController::new(model.clone(), params(&model, v));
        let m = holding(&model, &q, 1.5e6);
        c.reset(&m);
        let r = Reference::hold(q);
        let mut cmd = Command::CLOSED;
        for _ in 0..30 {
            cmd = c.step(&m, &r).0;
        }
        for k in 0..N {
            assert!(cmd.u_head[k].abs() < 2e-3, "{v:?}: {cmd:?}");
            assert!(cmd.u_rod[k].abs() < 2e-3, "{v:?}: {cmd:?}");
        }
        assert_eq!(c.name(), v.name());
    }
}

/// With friction compensation switched off in both (zero, fixed friction
/// parameters), C1 and C2 are the same controller, command for command.
#[test]
fn without_friction_c1_and_c2_coincide() {
    let model = arm();
    let make = |v| {
        let mut p = params(&model, v);
        p.adaptation = AdaptationSettings::OFF;
        for j in p.joints.iter_mut() {
            j.mech = [ParamBox::fixed(0.0); 5];
        }
        ArcController::new(model.clone(), p)
    };
    let mut c1 = make(ArcVariant::C1Lugre);
    let mut c2 = make(ArcVariant::C2CoulombViscous);
    let mut m = holding(&model, &[0.4, 0.3, 0.0, 0.0], 1.5e6);
    c1.reset(&m);
    c2.reset(&m);
    for k in 0..200 {
        let t = k as f64 / 300.0;
        m.q[0] = 0.4 + 0.05 * (2.0 * t).sin();
        m.q[1] = 0.3 + 0.02 * (3.0 * t).sin();
        m.p_head[0] += 1e3 * (5.0 * t).cos();
        let r = Reference {
            q: [0.4 + 0.05 * (2.0 * t).sin(), 0.3, 0.0, 0.0],
            qd: [0.1 * (2.0 * t).cos(), 0.0, 0.0, 0.0],
            qdd: [-0.2 * (2.0 * t).sin(), 0.0, 0.0, 0.0],
            qddd: [-0.4 * (2.0 * t).cos(), 0.0, 0.0, 0.0],
        };
        let (a, ta) = c1.step_detailed(&m, &r);
        let (b, tb) = c2.step_detailed(&m, &r);
        assert_eq!(a, b, "step {k}");
        assert_eq!(ta.force_desired, tb.force_desired);
    }
}
