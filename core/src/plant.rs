//! The complete plant model of DESIGN §5 as one state derivative: rigid-body
//! dynamics with every coupling, cylinder kinematics, chamber pressures,
//! regularized orifice flows on both metering edges, second-order spools,
//! leakage, LuGre or Coulomb+viscous friction and the supply model.
//!
//! This is "the full model evaluation": one call of [`plant_derivative`]
//! evaluates everything a simulator integrates. State limits that are not
//! smooth (spool travel `|x_v| ≤ 1`, `P ≥ 0`, end stops) are the
//! integrator's job; the derivative only applies the cavitation limit and
//! the minimum chamber volumes.

use crate::dynamics::forward_dynamics;
use crate::hydraulics::{
    cavitation_limit, chamber_pressure_rates, cylinder_force, inlet_demand, leakage_flow,
    supply_flow,
};
use crate::model::Model;
use crate::scalar::Scalar;

/// State of the plant, per joint (entries of passive joints' hydraulic
/// states are unused and get zero rates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantState<S, const N: usize> {
    /// Joint positions q.
    pub q: [S; N],
    /// Joint velocities q̇.
    pub qd: [S; N],
    /// LuGre bristle states z.
    pub z: [S; N],
    /// Head-chamber pressures P_i, Pa.
    pub p_head: [S; N],
    /// Rod-chamber pressures P_o, Pa.
    pub p_rod: [S; N],
    /// Head spool positions x_v,i (fraction of full opening).
    pub spool_head: [S; N],
    /// Head spool velocities, 1/s.
    pub spool_head_rate: [S; N],
    /// Rod spool positions x_v,o.
    pub spool_rod: [S; N],
    /// Rod spool velocities, 1/s.
    pub spool_rod_rate: [S; N],
}

impl<S: Scalar, const N: usize> PlantState<S, N> {
    /// All zero.
    pub fn zero() -> Self {
        let z = [S::zero(); N];
        PlantState {
            q: z,
            qd: z,
            z,
            p_head: z,
            p_rod: z,
            spool_head: z,
            spool_head_rate: z,
            spool_rod: z,
            spool_rod_rate: z,
        }
    }
}

/// Inputs of the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantInput<S, const N: usize> {
    /// Head valve commands u_i.
    pub u_head: [S; N],
    /// Rod valve commands u_o.
    pub u_rod: [S; N],
    /// External joint disturbance D_F (N·m or N).
    pub disturbance: [S; N],
}

/// Intermediate signals of one evaluation (for logs and energy accounting).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantSignals<S, const N: usize> {
    /// Supply pressure P_s, Pa.
    pub supply_pressure: S,
    /// Total flow drawn from supply, m³/s.
    pub supply_flow: S,
    /// Flow into each head chamber Q_i, m³/s.
    pub q_head: [S; N],
    /// Flow out of each rod chamber Q_o, m³/s.
    pub q_rod: [S; N],
    /// Piston forces F_L, N.
    pub force: [S; N],
    /// Friction torques T_f.
    pub friction: [S; N],
    /// Net joint torques `J_h·F_L − T_f + D_F`.
    pub torque: [S; N],
}

/// The time derivative of the plant state and the signals computed on the way.
pub fn plant_derivative<S: Scalar, const N: usize>(
    m: &Model<N>,
    x: &PlantState<S, N>,
    u: &PlantInput<S, N>,
) -> (PlantState<S, N>, PlantSignals<S, N>) {
    let h = &m.hydraulics;
    let tank = S::from_f64(h.tank);
    let beta = S::from_f64(h.bulk_modulus);
    let mut demand = S::zero();
    for (i, j) in m.joints().iter().enumerate() {
        if j.actuator.is_some() {
            let d = inlet_demand(x.spool_head[i], x.p_head[i], x.spool_rod[i], x.p_rod[i]);
            demand = demand.max(d);
        }
    }
    let ps = h.supply.pressure(demand);
    let mut d = PlantState::zero();
    let zero = [S::zero(); N];
    let mut sig = PlantSignals {
        supply_pressure: ps,
        supply_flow: S::zero(),
        q_head: zero,
        q_rod: zero,
        force: zero,
        friction: zero,
        torque: zero,
    };
    for (i, j) in m.joints().iter().enumerate() {
        d.q[i] = x.qd[i];
        let jh = j.actuator.as_ref().map(|a| a.jacobian(x.q[i]));
        (sig.friction[i], d.z[i]) =
            j.friction
                .joint_torque(j.friction_lever_with(jh), x.qd[i], x.z[i]);
        let mut tau = u.disturbance[i] - sig.friction[i];
        if let (Some(a), Some(jh)) = (&j.actuator, jh) {
            let g = &a.geometry;
            let (vi, vo) = a.chamber_volumes(x.q[i]);
            let y_rate = jh * x.qd[i];
            let qi = a
                .head_valve
                .head_flow(x.spool_head[i], ps, x.p_head[i], tank);
            let qo = a.rod_valve.rod_flow(x.spool_rod[i], ps, x.p_rod[i], tank);
            let ql = leakage_flow(a.leakage, x.p_head[i], x.p_rod[i]);
            let (dpi, dpo) = chamber_pressure_rates(g, beta, vi, vo, y_rate, qi, qo, ql);
            d.p_head[i] = cavitation_limit(x.p_head[i], dpi);
            d.p_rod[i] = cavitation_limit(x.p_rod[i], dpo);
            d.spool_head[i] = x.spool_head_rate[i];
            d.spool_head_rate[i] =
                a.head_valve
                    .spool_acceleration(x.spool_head[i], x.spool_head_rate[i], u.u_head[i]);
            d.spool_rod[i] = x.spool_rod_rate[i];
            d.spool_rod_rate[i] =
                a.rod_valve
                    .spool_acceleration(x.spool_rod[i], x.spool_rod_rate[i], u.u_rod[i]);
            let f = cylinder_force(g, x.p_head[i], x.p_rod[i]);
            tau += jh * f;
            sig.force[i] = f;
            sig.q_head[i] = qi;
            sig.q_rod[i] = qo;
            sig.supply_flow += supply_flow(x.spool_head[i], qi, x.spool_rod[i], qo);
        }
        sig.torque[i] = tau;
    }
    d.qd = forward_dynamics(m, &x.q, &x.qd, &sig.torque);
    (d, sig)
}
