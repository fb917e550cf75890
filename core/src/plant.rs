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
//!
//! The parameters a simulated plant varies between runs of one spec — the
//! fluid's β, each cylinder's leakage, each friction element's
//! coefficients, the links' mass scale and a payload's mass — are a
//! [`PlantParams`] over the same scalar, read by the one derivative
//! [`plant_derivative_with`]; the rigid body is a [`RigidBody`]: a
//! [`Model`] itself (its links as they are) or a [`ScaledBody`] (the
//! nominal links × `mass_scale` plus a point payload). [`plant_derivative`]
//! is that derivative with the model's own numbers. Traced with every
//! parameter an input, it is the generated plant the simulator runs for
//! every drawn plant of a spec; [`frozen_jacobian_with`] is the same
//! plant's Jacobian parts the simulator's implicit integrator freezes over
//! a control period, traced alike.

use crate::dynamics::{JointMatrix, bias, forward_dynamics, ldlt_solve, mass_matrix};
use crate::hydraulics::{
    cavitation_limit, chamber_pressure_rates, cylinder_force, inlet_demand, leakage_flow_with,
    supply_flow,
};
use crate::model::{LinkInertia, Model};
use crate::scalar::{Dual, Scalar, derivative};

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

/// The parameters of a simulated plant that vary between the runs of one
/// spec (the true plant's deviations, a sweep's draws), as numbers of `S`
/// so that a traced plant takes them as inputs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantParams<S, const N: usize> {
    /// Fluid bulk modulus β, Pa.
    pub bulk_modulus: S,
    /// Per joint: the cylinder's internal leakage coefficient, m³/(s·Pa)
    /// (unused for a passive joint).
    pub leakage: [S; N],
    /// Per joint: the friction element's
    /// [`coefficients`](crate::friction::Friction::coefficients).
    pub friction: [[S; 3]; N],
    /// Every link's mass and inertia × this, read by a [`ScaledBody`] (a
    /// [`Model`] as the rigid body has its own links: 1).
    pub mass_scale: S,
    /// The payload's mass, kg, read by a [`ScaledBody`] (0 for a [`Model`]).
    pub payload_mass: S,
}

impl<S: Scalar, const N: usize> PlantParams<S, N> {
    /// The numbers of `m` itself: its β, leakages and friction
    /// coefficients, mass scale 1 and no payload.
    pub fn of(m: &Model<N>) -> Self {
        let mut p = PlantParams {
            bulk_modulus: S::from_f64(m.hydraulics.bulk_modulus),
            leakage: [S::zero(); N],
            friction: [[S::zero(); 3]; N],
            mass_scale: S::one(),
            payload_mass: S::zero(),
        };
        for (i, j) in m.joints().iter().enumerate() {
            if let Some(a) = &j.actuator {
                p.leakage[i] = S::from_f64(a.leakage);
            }
            p.friction[i] = j.friction.coefficients().map(S::from_f64);
        }
        p
    }
}

/// The rigid-body part of a plant: joint accelerations from joint torques,
/// and its mass matrix (the simulator's frozen Jacobian).
pub trait RigidBody<S: Scalar, const N: usize> {
    /// `q̈ = M(q)⁻¹·(τ − C(q,q̇)·q̇ − G(q))`.
    fn acceleration(&self, q: &[S; N], qd: &[S; N], tau: &[S; N]) -> [S; N];

    /// The joint-space mass matrix `M(q)` (leading `dof × dof` block).
    fn mass_matrix(&self, q: &[S; N]) -> JointMatrix<S, N>;
}

impl<S: Scalar, const N: usize> RigidBody<S, N> for Model<N> {
    #[inline]
    fn acceleration(&self, q: &[S; N], qd: &[S; N], tau: &[S; N]) -> [S; N] {
        forward_dynamics(self, q, qd, tau)
    }

    #[inline]
    fn mass_matrix(&self, q: &[S; N]) -> JointMatrix<S, N> {
        mass_matrix(self, q)
    }
}

/// Where a plant's payload sits: a point mass at `com` in the link of
/// `joint` (the structure of a generated plant; its mass is a parameter).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PayloadSite {
    /// Model index of the joint whose link carries it.
    pub joint: usize,
    /// Its position in that link's frame, m.
    pub com: [f64; 3],
}

/// The structure of a generated plant beyond the nominal model: where its
/// payload sits, if anywhere (every magnitude is a [`PlantParams`] input).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct PlantStructure {
    /// The payload's site.
    pub payload: Option<PayloadSite>,
}

/// FNV-1a over formatted text, without allocating.
struct Fnv(u64);

impl core::fmt::Write for Fnv {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for b in s.bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
        Ok(())
    }
}

/// A 64-bit FNV-1a hash of the nominal model and the plant structure (the
/// `Debug` text of `"plant"`, the model and the structure, one per line:
/// every number to the last bit). A generated plant records the one it was
/// traced for; a simulator runs it only for a plant with the same.
pub fn plant_fingerprint<const N: usize>(model: &Model<N>, structure: &PlantStructure) -> u64 {
    use core::fmt::Write;
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    // Writing into the hasher cannot fail.
    let _ = write!(h, "plant\n{model:?}\n{structure:?}");
    h.0
}

/// The [`plant_fingerprint`] a plant generated from `model` (of any
/// capacity `M`) records: the one of the model of capacity exactly
/// `model.dof()` (`None` for a joint count outside 1..=12).
pub fn exact_plant_fingerprint<const M: usize>(
    model: &Model<M>,
    structure: &PlantStructure,
) -> Option<u64> {
    fn at<const N: usize, const M: usize>(model: &Model<M>, s: &PlantStructure) -> Option<u64> {
        Some(plant_fingerprint(&model.to_capacity::<N>()?, s))
    }
    match model.dof() {
        1 => at::<1, M>(model, structure),
        2 => at::<2, M>(model, structure),
        3 => at::<3, M>(model, structure),
        4 => at::<4, M>(model, structure),
        5 => at::<5, M>(model, structure),
        6 => at::<6, M>(model, structure),
        7 => at::<7, M>(model, structure),
        8 => at::<8, M>(model, structure),
        9 => at::<9, M>(model, structure),
        10 => at::<10, M>(model, structure),
        11 => at::<11, M>(model, structure),
        12 => at::<12, M>(model, structure),
        _ => None,
    }
}

impl PayloadSite {
    /// A model with `nominal`'s joints whose only mass is a unit point mass
    /// at this site (every other link massless): `M(q)` and the bias of a
    /// payload of mass m are m times this model's.
    pub fn unit_model<const N: usize>(&self, nominal: &Model<N>) -> Model<N> {
        let mut m = nominal.clone();
        for (i, j) in m.joints_mut().iter_mut().enumerate() {
            j.link = LinkInertia {
                mass: if i == self.joint { 1.0 } else { 0.0 },
                com: if i == self.joint { self.com } else { [0.0; 3] },
                inertia: [[0.0; 3]; 3],
            };
        }
        m
    }
}

/// The rigid body of the nominal links with every mass and inertia ×
/// `mass_scale` and a point payload of `payload_mass` (at the site of
/// `payload`, the [`PayloadSite::unit_model`]): by the linearity of the
/// dynamics in the links' inertias, `M = s·M_nom + m_p·M_unit` and the
/// bias likewise, the same body as the nominal links scaled with the
/// point mass merged in (to rounding).
#[derive(Clone, Copy, Debug)]
pub struct ScaledBody<'a, S, const N: usize> {
    /// The nominal model.
    pub nominal: &'a Model<N>,
    /// The unit payload's model, if the plant has a payload.
    pub payload: Option<&'a Model<N>>,
    /// The links' mass scale.
    pub mass_scale: S,
    /// The payload's mass, kg.
    pub payload_mass: S,
}

impl<S: Scalar, const N: usize> RigidBody<S, N> for ScaledBody<'_, S, N> {
    fn acceleration(&self, q: &[S; N], qd: &[S; N], tau: &[S; N]) -> [S; N] {
        let n = self.nominal.dof();
        let mm = RigidBody::mass_matrix(self, q);
        let mut b = bias(self.nominal, q, qd);
        for v in &mut b[..n] {
            *v = self.mass_scale * *v;
        }
        if let Some(unit) = self.payload {
            let bp = bias(unit, q, qd);
            for i in 0..n {
                b[i] += self.payload_mass * bp[i];
            }
        }
        let mut rhs = [S::zero(); N];
        for i in 0..n {
            rhs[i] = tau[i] - b[i];
        }
        ldlt_solve(&mm, &rhs, n)
    }

    fn mass_matrix(&self, q: &[S; N]) -> JointMatrix<S, N> {
        let n = self.nominal.dof();
        let mut mm = mass_matrix(self.nominal, q);
        for row in &mut mm[..n] {
            for v in &mut row[..n] {
                *v = self.mass_scale * *v;
            }
        }
        if let Some(unit) = self.payload {
            let mp = mass_matrix(unit, q);
            for i in 0..n {
                for k in 0..n {
                    mm[i][k] += self.payload_mass * mp[i][k];
                }
            }
        }
        mm
    }
}

/// The time derivative of the plant state and the signals computed on the
/// way, with the model's own numbers (see [`plant_derivative_with`]).
pub fn plant_derivative<S: Scalar, const N: usize>(
    m: &Model<N>,
    x: &PlantState<S, N>,
    u: &PlantInput<S, N>,
) -> (PlantState<S, N>, PlantSignals<S, N>) {
    plant_derivative_with(m, m, &PlantParams::of(m), x, u)
}

/// Per actuated joint, the slopes of the metering edges' flows with their
/// chamber's pressure, `(∂Q_i/∂P_i, ∂Q_o/∂P_o)` at supply pressure
/// `supply` (by `Dual` on the valve equations; zero for a passive joint):
/// the pressure block of the simulator's implicit-integrator Jacobian.
pub fn orifice_slopes<S: Scalar, const N: usize>(
    m: &Model<N>,
    x: &PlantState<S, N>,
    supply: S,
) -> [[S; 2]; N] {
    let mut out = [[S::zero(); 2]; N];
    let (ps, pt) = (
        Dual::constant(supply),
        Dual::constant(S::from_f64(m.hydraulics.tank)),
    );
    for (i, j) in m.joints().iter().enumerate() {
        if let Some(a) = &j.actuator {
            let (xh, xr) = (
                Dual::constant(x.spool_head[i]),
                Dual::constant(x.spool_rod[i]),
            );
            out[i] = [
                derivative(|p| a.head_valve.head_flow(xh, ps, p, pt), x.p_head[i]).1,
                derivative(|p| a.rod_valve.rod_flow(xr, ps, p, pt), x.p_rod[i]).1,
            ];
        }
    }
    out
}

/// One full plant evaluation as the simulator's first stage needs it: the
/// derivative, the signals and the [`orifice_slopes`] at the supply
/// pressure of the evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantEvaluation<S, const N: usize> {
    /// The state derivative.
    pub rate: PlantState<S, N>,
    /// The signals.
    pub signals: PlantSignals<S, N>,
    /// `(∂Q_i/∂P_i, ∂Q_o/∂P_o)` per joint.
    pub slopes: [[S; 2]; N],
}

impl<S: Scalar, const N: usize> PlantEvaluation<S, N> {
    /// All zero.
    pub fn zero() -> Self {
        let z = [S::zero(); N];
        PlantEvaluation {
            rate: PlantState::zero(),
            signals: PlantSignals {
                supply_pressure: S::zero(),
                supply_flow: S::zero(),
                q_head: z,
                q_rod: z,
                force: z,
                friction: z,
                torque: z,
            },
            slopes: [[S::zero(); 2]; N],
        }
    }
}

/// [`plant_derivative_with`] and the [`orifice_slopes`] at its supply
/// pressure, in one evaluation.
pub fn plant_evaluation_with<S: Scalar, B: RigidBody<S, N>, const N: usize>(
    m: &Model<N>,
    body: &B,
    p: &PlantParams<S, N>,
    x: &PlantState<S, N>,
    u: &PlantInput<S, N>,
) -> PlantEvaluation<S, N> {
    let (rate, signals) = plant_derivative_with(m, body, p, x, u);
    PlantEvaluation {
        rate,
        signals,
        slopes: orifice_slopes(m, x, signals.supply_pressure),
    }
}

/// The time derivative of the plant state and the signals computed on the
/// way: `m` gives the structure (joints, cylinders, valves, friction
/// models, supply, tank), `p` the varying parameters (β, leakages,
/// friction coefficients) and `body` the rigid-body dynamics.
pub fn plant_derivative_with<S: Scalar, B: RigidBody<S, N>, const N: usize>(
    m: &Model<N>,
    body: &B,
    p: &PlantParams<S, N>,
    x: &PlantState<S, N>,
    u: &PlantInput<S, N>,
) -> (PlantState<S, N>, PlantSignals<S, N>) {
    let h = &m.hydraulics;
    let tank = S::from_f64(h.tank);
    let beta = p.bulk_modulus;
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
        (sig.friction[i], d.z[i]) = j.friction.joint_torque_with(
            &p.friction[i],
            j.friction_lever_with(jh),
            x.qd[i],
            x.z[i],
        );
        let mut tau = u.disturbance[i] - sig.friction[i];
        if let (Some(a), Some(jh)) = (&j.actuator, jh) {
            let g = &a.geometry;
            let (vi, vo) = a.chamber_volumes(x.q[i]);
            let y_rate = jh * x.qd[i];
            let qi = a
                .head_valve
                .head_flow(x.spool_head[i], ps, x.p_head[i], tank);
            let qo = a.rod_valve.rod_flow(x.spool_rod[i], ps, x.p_rod[i], tank);
            let ql = leakage_flow_with(p.leakage[i], x.p_head[i], x.p_rod[i]);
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
    d.qd = body.acceleration(&x.q, &x.qd, &sig.torque);
    (d, sig)
}

/// The parts of the plant's Jacobian an implicit integrator freezes over a
/// control period (the simulator's W-method), at the period's state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrozenJacobian<S, const N: usize> {
    /// The body's mass matrix `M(q)` ([`RigidBody::mass_matrix`]).
    pub mass: JointMatrix<S, N>,
    /// Per joint `∂τ/∂(P_i, P_o) = (J_h·A_i, −J_h·A_o)` (this and the next
    /// two are zero for a passive joint).
    pub tau_p: [[S; 2]; N],
    /// Per joint `∂(Ṗ_i, Ṗ_o)/∂q̇ = (−β/V_i·A_i·J_h, β/V_o·A_o·J_h)`.
    pub p_v: [[S; 2]; N],
    /// Per joint `(β/V_i, β/V_o)`.
    pub beta_v: [[S; 2]; N],
    /// Per joint `(∂ż/∂z, ∂ż/∂q̇, ∂T_f/∂z, ∂T_f/∂q̇)`.
    pub friction: [[S; 4]; N],
}

impl<S: Scalar, const N: usize> FrozenJacobian<S, N> {
    /// All zero.
    pub fn zero() -> Self {
        let z2 = [[S::zero(); 2]; N];
        FrozenJacobian {
            mass: [[S::zero(); N]; N],
            tau_p: z2,
            p_v: z2,
            beta_v: z2,
            friction: [[S::zero(); 4]; N],
        }
    }
}

/// The [`FrozenJacobian`] of the plant [`plant_derivative_with`] evaluates
/// (same `m`, `body`, `p`) at the positions, velocities and bristle states
/// of `x`: the mass matrix of `body`, the cylinders' pressure and velocity
/// couplings with the volumes at `x.q`, and the friction slopes by `Dual`
/// (the lever `J_h` held at `x.q`, like the volumes).
pub fn frozen_jacobian_with<S: Scalar, B: RigidBody<S, N>, const N: usize>(
    m: &Model<N>,
    body: &B,
    p: &PlantParams<S, N>,
    x: &PlantState<S, N>,
) -> FrozenJacobian<S, N> {
    let beta = p.bulk_modulus;
    let mut fr = FrozenJacobian::zero();
    fr.mass = body.mass_matrix(&x.q);
    for (i, j) in m.joints().iter().enumerate() {
        let (v, z) = (x.qd[i], x.z[i]);
        let jh = j.actuator.as_ref().map(|a| a.jacobian(x.q[i]));
        let lever = j.friction_lever_with(jh.map(Dual::constant));
        let c = p.friction[i].map(Dual::constant);
        // One `Dual` evaluation per seeded variable gives the slopes of both
        // outputs (torque, bristle rate).
        let tf = |v, z| j.friction.joint_torque_with(&c, lever, v, z);
        let (fz, zz) = tf(Dual::constant(v), Dual::variable(z));
        let (fv, zv) = tf(Dual::variable(v), Dual::constant(z));
        fr.friction[i] = [zz.eps, zv.eps, fz.eps, fv.eps];
        if let (Some(a), Some(jh)) = (&j.actuator, jh) {
            let (vi, vo) = a.chamber_volumes(x.q[i]);
            let (ai, ao) = (
                S::from_f64(a.geometry.head_area()),
                S::from_f64(a.geometry.rod_side_area()),
            );
            fr.tau_p[i] = [jh * ai, -(jh * ao)];
            fr.beta_v[i] = [beta / vi, beta / vo];
            fr.p_v[i] = [-(beta / vi) * ai * jh, beta / vo * ao * jh];
        }
    }
    fr
}
