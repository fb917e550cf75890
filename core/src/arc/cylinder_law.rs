//! Stage 7 of one period (DESIGN §6.3–6.5), per cylinder: working-side
//! force tracking, the mode and the offside's pressure regulation (or the
//! 4-way spool of C2) and the flow-to-spool inversion.

use super::law;
use super::mode;
use super::params::COMMAND_QUEUE;
use super::period::{Cylinder, METER_OUT_OPENING, OFFSIDE_CEILING, Period, offside_force};
use super::state::{ArcCommand, ArcState, ArcTelemetry};
use crate::model::Actuator;
use crate::scalar::Scalar;

/// What stage 6 asks of one cylinder: F_Ld, Ḟ_Ldc and the joint's e2.
#[derive(Clone, Copy)]
pub(super) struct ForceDemand<S> {
    pub(super) force: S,
    pub(super) rate: S,
    pub(super) e2: S,
}

/// One cylinder's chamber terms at the adapted estimates: areas, measured
/// pressures, β̂, the stiffnesses `c = A·β̂/V` and the flow balances without
/// the commanded flow (head `A_i ẏ + Q_l − D̂_Qi`, rod `A_o ẏ + Q_l − D̂_Qo`).
#[derive(Clone, Copy)]
struct Chambers<S> {
    ai: S,
    ao: S,
    pi: S,
    po: S,
    beta_i: S,
    beta_o: S,
    ci: S,
    co: S,
    head_base: S,
    rod_base: S,
}

/// Stage 7: one cylinder's force tracking, mode and offside regulation (or
/// the 4-way spool) and spool commands; shifts its command queues.
#[allow(clippy::too_many_arguments)]
pub(super) fn cylinder_command<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    i: usize,
    a: &Actuator,
    y: &Cylinder<S>,
    demand: ForceDemand<S>,
    ps: S,
    next: &mut ArcState<S, N>,
    cmd: &mut ArcCommand<S, N>,
    tel: &mut ArcTelemetry<S, N>,
) {
    let Period {
        model,
        m,
        params,
        state,
        ..
    } = *cx;
    let hyd = &model.hydraulics;
    let geo = &a.geometry;
    let ai = S::from_f64(geo.head_area());
    let ao = S::from_f64(geo.rod_side_area());
    let (pi, po) = (m.p_head[i], m.p_rod[i]);
    let beta_i = S::one() / next.theta_head[i][0];
    let beta_o = S::one() / next.theta_rod[i][0];
    let dqi = next.theta_head[i][1];
    let dqo = next.theta_rod[i][1];
    let inv_beta_nominal = S::from_f64(1.0 / hyd.bulk_modulus);
    let ci = ai * beta_i / y.vi;
    let co = ao * beta_o / y.vo;
    let beta_ratio = BetaRatio {
        beta: beta_i,
        inv_nominal: inv_beta_nominal,
    };
    let f_star = force_tracking(cx, i, y, demand, beta_ratio, next);
    tel.force[i] = y.force;
    let ch = Chambers {
        ai,
        ao,
        pi,
        po,
        beta_i,
        beta_o,
        ci,
        co,
        head_base: ai * y.y_rate + y.leak - dqi,
        rod_base: ao * y.y_rate + y.leak - dqo,
    };
    let (qi, qo) = if params.variant.independent_metering() {
        independent_metering(cx, i, a, y, &ch, demand.force, f_star, ps, next, cmd, tel)
    } else {
        four_way_spool(cx, i, a, &ch, f_star, ps, cmd)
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

/// The head chamber's β̂ and 1/β at the nominal oil (kept as two factors so
/// the product is evaluated as the law writes it).
#[derive(Clone, Copy)]
struct BetaRatio<S> {
    beta: S,
    inv_nominal: S,
}

/// Stage 7a, working-side force tracking: the desired force rate
/// `Ḟ* = Ḟ_Ldc − k_F·e_F − d̂_m − w·(β̂/β)·J_h·e2`; advances d̂_m.
fn force_tracking<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    i: usize,
    y: &Cylinder<S>,
    demand: ForceDemand<S>,
    beta_ratio: BetaRatio<S>,
    next: &mut ArcState<S, N>,
) -> S {
    let Period {
        params, state, t, ..
    } = *cx;
    let p = &params.joints[i];
    let g = &p.gains;
    // The coupling weight is a stiffness at the nominal β: it follows β̂ so
    // that its flow −(w/c_i)·J_h·e2 keeps cancelling A_i·ẏ̂ when β̂ adapts
    // (at β̂ = β/2 a fixed weight doubled it: velocity feedback of the
    // wrong sign).
    let e_f = y.force - demand.force;
    let f_star = demand.rate
        - S::from_f64(g.k_force) * e_f
        - state.dm[i]
        - S::from_f64(g.coupling_weight)
            * beta_ratio.beta
            * beta_ratio.inv_nominal
            * y.jh
            * demand.e2;
    let bound_m = S::from_f64(p.force_rate_bound);
    let dm_rate = law::project_rate(
        state.dm[i],
        S::from_f64(g.gamma_mismatch) * e_f,
        -bound_m,
        bound_m,
    );
    next.dm[i] = (state.dm[i] + t * dm_rate).clamp(-bound_m, bound_m);
    f_star
}

/// The offside pressure set-points `(head, rod)` of one cylinder: p_c,
/// raised where a metering-out valve needs more drop for the reference flow
/// at [`METER_OUT_OPENING`] — the offside's own (a fast move out of a large
/// chamber; at p_c its valve nears saturation and the regulation loses
/// authority) or the working one's (an overrunning load: at F_Ld the
/// working pressure follows the offside one; else the working valve
/// saturates and the joint falls behind) — and capped at
/// [`OFFSIDE_CEILING`] of the supply.
fn offside_setpoints<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    i: usize,
    a: &Actuator,
    y: &Cylinder<S>,
    ch: &Chambers<S>,
    force_desired: S,
    ps: S,
) -> (S, S) {
    let Period {
        params, r, tank, ..
    } = *cx;
    let pc = S::from_f64(params.offside_pressure);
    let yd = y.jh * r.qd[i];
    let zero = S::zero();
    let need = |flow: S, v: &crate::hydraulics::Valve| {
        let q = flow.max(zero) / S::from_f64(v.coefficient * v.saturation * METER_OUT_OPENING);
        q * q
    };
    let p_head_min = tank + need(-(ch.ai * yd), &a.head_valve);
    let p_rod_min = tank + need(ch.ao * yd, &a.rod_valve);
    let ceiling = ps * S::from_f64(OFFSIDE_CEILING);
    let pc_rod = ((ch.ai * p_head_min - force_desired) / ch.ao)
        .max(p_rod_min)
        .max(pc)
        .min(ceiling);
    let pc_head = ((force_desired + ch.ao * p_rod_min) / ch.ai)
        .max(p_head_min)
        .max(pc)
        .min(ceiling);
    (pc_head, pc_rod)
}

/// Stage 7b, independent metering: the mode (which chamber works), the
/// offside's pressure regulation, the working side's flow for Ḟ* given the
/// offside's, d̂_p of the offside chamber, and the two spool commands.
/// Returns the commanded flows `(Q_i, Q_o)`.
#[allow(clippy::too_many_arguments)]
fn independent_metering<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    i: usize,
    a: &Actuator,
    y: &Cylinder<S>,
    ch: &Chambers<S>,
    force_desired: S,
    f_star: S,
    ps: S,
    next: &mut ArcState<S, N>,
    cmd: &mut ArcCommand<S, N>,
    tel: &mut ArcTelemetry<S, N>,
) -> (S, S) {
    let Period {
        params,
        state,
        period,
        t,
        tank,
        ..
    } = *cx;
    let p = &params.joints[i];
    let g = &p.gains;
    let (mode, timer) = mode::select_mode(
        state.mode[i],
        state.mode_timer[i],
        force_desired,
        offside_force(a, params.offside_pressure),
        params.mode_hysteresis,
        params.mode_dwell,
        period,
    );
    next.mode[i] = mode;
    next.mode_timer[i] = timer;
    tel.mode[i] = mode;
    let (pc_head, pc_rod) = offside_setpoints(cx, i, a, y, ch, force_desired, ps);
    let Chambers {
        pi,
        po,
        beta_i,
        beta_o,
        ci,
        co,
        head_base,
        rod_base,
        ..
    } = *ch;
    let zero = S::zero();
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
    // Flow to spool: invert each valve's orifice law at its pressure drop.
    let one = S::one();
    let dp_min = params.min_pressure_drop;
    cmd.u_head[i] = a
        .head_valve
        .head_command(qi, ps, pi, tank, dp_min)
        .clamp(-one, one);
    cmd.u_rod[i] = a
        .rod_valve
        .rod_command(qo, ps, po, tank, dp_min)
        .clamp(-one, one);
    (qi, qo)
}

/// Stage 7b, one 4-way spool u: `Q_i = k_i·u·√Δp_i`, `Q_o = k_o·u·√Δp_o`
/// with the drops of u's sign, solved for `Ḟ_L = c_i Q_i + c_o Q_o + rest =
/// Ḟ*`. Returns the flows `(Q_i, Q_o)` at the saturated u.
fn four_way_spool<S: Scalar, const N: usize>(
    cx: &Period<'_, S, N>,
    i: usize,
    a: &Actuator,
    ch: &Chambers<S>,
    f_star: S,
    ps: S,
    cmd: &mut ArcCommand<S, N>,
) -> (S, S) {
    let Period { params, tank, .. } = *cx;
    let Chambers {
        pi,
        po,
        ci,
        co,
        head_base,
        rod_base,
        ..
    } = *ch;
    let dmin = S::from_f64(params.min_pressure_drop);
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
}
