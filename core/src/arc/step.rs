//! One period of the law, traced or run directly: [`arc_init`] and [`arc_step`] (DESIGN §6).

use super::cylinder_law::{ForceDemand, cylinder_command};
use super::law;
use super::period::{Cylinder, Period, offside_force};
use crate::dynamics::{gravity, ldlt_solve, mass_matrix, momentum_and_rate, rnea};
use crate::friction::FrictionLever;
use crate::hydraulics::{cylinder_force, inlet_demand, leakage_flow};
use crate::model::Model;
use crate::scalar::Scalar;

use super::adaptation::{initial_covariance, nominal, rls_update};
use super::filter::{FilterState, SecondOrderFilter};
use super::law::{ForceInputs, desired_force_rate, errors, friction_estimate};
use super::params::THETA_DISTURBANCE;
use super::params::*;
use super::state::*;

fn zeros<S: Scalar, const N: usize>() -> [S; N] {
    [S::zero(); N]
}

/// Raw (unfiltered) regression channels of every joint.
struct Channels<S, const N: usize> {
    mech: [[S; MECH_CHANNELS]; N],
    head: [[S; CHAMBER_CHANNELS]; N],
    rod: [[S; CHAMBER_CHANNELS]; N],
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
/// −1), joint torques per unit of the element's parameters: with the
/// element's velocity `v = lever·q̇`, C1 `lever·[z, h(v)·ż, v]` from the
/// open-loop bristle model, C2 `lever·[tanh(v/ε), v, 0]`.
fn mech_regressor<S: Scalar>(
    kind: FrictionKind,
    f: &JointFriction,
    lever: FrictionLever<S>,
    qd: S,
    z: S,
) -> [S; 3] {
    let v = lever.velocity(qd);
    let phi = match kind {
        FrictionKind::Lugre => {
            let l = &f.lugre;
            [z, l.h(v) * l.z_rate(v, z), v]
        }
        FrictionKind::CoulombViscous => [(v / S::from_f64(f.smoothing)).tanh(), v, S::zero()],
    };
    phi.map(|p| lever.torque(p))
}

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
        let phi = mech_regressor(
            kind,
            &params.joints[i].friction,
            j.friction_lever_with(cyl[i].map(|y| y.jh)),
            qd[i],
            z_model[i],
        );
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

/// Stage 1: the velocity estimator (its state advances in `next`).
fn estimate_velocity<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    next: &mut ArcState<S, N>,
) -> [S; N] {
    let Period {
        m,
        params,
        state,
        dof,
        ..
    } = *cx;
    let mut qd = zeros::<S, N>();
    for (i, v) in qd.iter_mut().enumerate().take(dof) {
        next.velocity[i] = params.velocity_estimator.step(&state.velocity[i], m.q[i]);
        *v = next.velocity[i].rate;
    }
    qd
}

/// Stage 2: the spool models (advanced in `next`) → the supply pressure and
/// the flows of the last period, `(P_s, Q_head, Q_rod)`.
fn supply_and_flows<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    next: &mut ArcState<S, N>,
) -> (S, [S; N], [S; N]) {
    let Period {
        model,
        m,
        params,
        state,
        tank,
        ..
    } = *cx;
    let hyd = &model.hydraulics;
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
    (ps, flow_head_act, flow_rod_act)
}

/// Stage 3's rigid-body terms: M, G, C q̇ + G, the momentum M·q̇ and Cᵀq̇.
struct RigidBody<S, const N: usize> {
    mass: [[S; N]; N],
    grav: [S; N],
    bias: [S; N],
    momentum: [S; N],
    ct_qd: [S; N],
}

/// Stage 3: M (CRBA), G, C q̇ + G; the momentum M q̇ and its rate Ṁ q̇ (one
/// gravity-free Newton–Euler pass on duals), and Cᵀq̇ = Ṁ q̇ − C q̇.
fn rigid_body<S: Scalar, const N: usize>(cx: &Period<'_, S, N>, qd: &[S; N]) -> RigidBody<S, N> {
    let Period { model, m, dof, .. } = *cx;
    let q = &m.q;
    let mass = mass_matrix(model, q);
    let grav = gravity(model, q);
    let bias = rnea(model, q, qd, &zeros::<S, N>());
    let (momentum, mdq) = momentum_and_rate(model, q, qd);
    let mut ct_qd = zeros::<S, N>();
    for i in 0..dof {
        ct_qd[i] = mdq[i] - (bias[i] - grav[i]);
    }
    RigidBody {
        mass,
        grav,
        bias,
        momentum,
        ct_qd,
    }
}

/// Stage 8: the observers and compensations integrated to the next period.
fn integrate<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    next: &mut ArcState<S, N>,
    rates: &ForceInputs<S, N>,
    e2: &[S; N],
    qd: &[S; N],
) {
    let Period {
        params,
        state,
        r,
        dof,
        period,
        t,
        kind,
        ..
    } = *cx;
    for i in 0..dof {
        let p = &params.joints[i];
        let g = &p.gains;
        let bound = S::from_f64(p.disturbance_bound);
        next.d1[i] = (state.d1[i] + t * rates.d1[i]).clamp(-bound, bound);
        let ib = S::from_f64(p.integral_bound);
        next.e1_integral[i] = (state.e1_integral[i] + t * rates.e_int[i]).clamp(-ib, ib);
        if kind == FrictionKind::Lugre {
            // In the element's velocities (see `law::observer_rates`).
            let lever = cx.friction_lever(i);
            let l = &p.friction.lugre;
            let zmax = S::from_f64(p.friction.z_max());
            let vf = lever.velocity(r.qd[i]);
            let e = lever.velocity(e2[i]);
            let af = vf.abs() / l.g(vf);
            let b1 = vf - S::from_f64(g.gamma1) * e;
            let b2 = vf + S::from_f64(g.gamma2) * l.h(vf) * af * e;
            next.z1[i] = law::lugre_advance(state.z1[i], af, b1, period).clamp(-zmax, zmax);
            next.z2[i] = law::lugre_advance(state.z2[i], af, b2, period).clamp(-zmax, zmax);
            let v = lever.velocity(qd[i]);
            let a = v.abs() / l.g(v);
            next.z_model[i] = law::lugre_advance(state.z_model[i], a, v, period).clamp(-zmax, zmax);
        }
    }
}

/// Stage 4: the indirect adaptation (DESIGN §6.6) on filtered regressors;
/// the measured signals pass through the velocity estimator's dynamics, so
/// they are as late as the velocity-derived signals they are compared with.
fn adapt<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    next: &mut ArcState<S, N>,
    cyl: &[Option<Cylinder<S>>; N],
    rb: &RigidBody<S, N>,
    flow_head_act: &[S; N],
    flow_rod_act: &[S; N],
    qd: &[S; N],
) {
    let Period {
        model,
        m,
        params,
        state,
        dof,
        ..
    } = *cx;
    let (grav, momentum, ct_qd) = (&rb.grav, &rb.momentum, &rb.ct_qd);
    let raw = measured_signals(model, cyl, m, grav, flow_head_act, flow_rod_act);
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
        cyl,
        &lag,
        qd,
        &state.z_model,
        ct_qd,
        momentum,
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
}

/// Stage 5: the observer and compensation rates, the sliding variable e2
/// and the model's predicted acceleration, `(rates, e2, q̈_pred)`.
fn observer_rates<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    cyl: &[Option<Cylinder<S>>; N],
    rb: &RigidBody<S, N>,
    theta: &[[S; MECH_PARAMS]; N],
    qd: &[S; N],
) -> (ForceInputs<S, N>, [S; N], [S; N]) {
    let Period {
        model,
        m,
        params,
        state,
        r,
        dof,
        kind,
        ..
    } = *cx;
    let q = m.q;
    let (mass, bias) = (&rb.mass, &rb.bias);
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
        let lever = model.joints()[i].friction_lever_with(cyl[i].map(|y| y.jh));
        if kind == FrictionKind::Lugre {
            // The observers run along the reference velocity (desired
            // compensation, DESIGN deviation): driven by the lagged, noisy
            // estimate, σ0·ẑ is a stiff spring fed back through the delay.
            (rates.z1[i], rates.z2[i]) = law::observer_rates(
                &p.friction,
                lever,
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
            lever,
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
    let qdd_pred = ldlt_solve(mass, &tau_pred, dof);
    (rates, e2, qdd_pred)
}

/// Stage 6: the desired force F_Ld and its exact rate Ḟ_Ldc along the
/// model, with the joint accelerations `params.force_rate` names.
fn desired_force_stage<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    rates: &mut ForceInputs<S, N>,
    theta: &[[S; MECH_PARAMS]; N],
    qd: &[S; N],
    qdd_pred: &[S; N],
) -> (law::ForceOutputs<S, N>, [S; N]) {
    let Period {
        model,
        m,
        params,
        state,
        r,
        dof,
        ..
    } = *cx;
    let x = ForceInputs {
        q: m.q,
        qd: *qd,
        q_ref: r.q,
        qd_ref: r.qd,
        qdd_ref: r.qdd,
        z1: state.z1,
        z2: state.z2,
        d1: state.d1,
        e_int: state.e1_integral,
        theta_mech: *theta,
    };
    rates.q = *qd;
    rates.qd = match params.force_rate {
        ForceRateAcceleration::ModelPrediction => *qdd_pred,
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
    desired_force_rate(model, params, &x, rates)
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
) -> ArcOutput<S, N> {
    let dof = model.dof();
    let period = params.period;
    let t = S::from_f64(period);
    let hyd = &model.hydraulics;
    let tank = S::from_f64(hyd.tank);
    let kind = params.variant.friction_kind();
    let mut next = *state;
    let cx = Period {
        model,
        m,
        params,
        state,
        r,
        dof,
        period,
        t,
        tank,
        kind,
    };

    S::begin_stage(
        "1: velocity estimator, cylinder kinematics and measured forces",
        None,
    );
    let qd = estimate_velocity(&cx, &mut next);
    let q = m.q;
    let cyl = cylinders(model, &q, &qd, m);

    S::begin_stage(
        "2: spool models over the last period, supply pressure and flows",
        None,
    );
    let (ps, flow_head_act, flow_rod_act) = supply_and_flows(&cx, &mut next);

    S::begin_stage(
        "3: rigid-body terms M, G, the bias C + G, the momentum M q̇ and its rate",
        None,
    );
    let rb = rigid_body(&cx, &qd);

    S::begin_stage("4: adaptation on filtered regressors (§6.6)", None);
    adapt(
        &cx,
        &mut next,
        &cyl,
        &rb,
        &flow_head_act,
        &flow_rod_act,
        &qd,
    );
    let theta = next.theta_mech;

    S::begin_stage(
        "5: errors, observer and compensation rates, predicted acceleration (§6.1, §6.3)",
        None,
    );
    let (mut rates, e2, qdd_pred) = observer_rates(&cx, &cyl, &rb, &theta, &qd);

    S::begin_stage("6: desired load force F_Ld and its rate (§6.2)", None);
    let (fo, force_rate) = desired_force_stage(&cx, &mut rates, &theta, &qd, &qdd_pred);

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
    for (i, j) in model.joints().iter().enumerate() {
        let (Some(a), Some(y)) = (&j.actuator, &cyl[i]) else {
            continue;
        };
        let demand = ForceDemand {
            force: fo.force[i],
            rate: force_rate[i],
            e2: e2[i],
        };
        S::begin_stage(
            "7: force tracking, mode, offside regulation, flow to spool (§6.4, §6.5)",
            Some(i),
        );
        cylinder_command(&cx, i, a, y, demand, ps, &mut next, &mut cmd, &mut tel);
    }

    S::begin_stage(
        "8: observers and compensations integrated to the next period",
        None,
    );
    integrate(&cx, &mut next, &rates, &e2, &qd);
    ArcOutput {
        state: next,
        command: cmd,
        telemetry: tel,
    }
}
