//! The baseline controller of DESIGN §6.7: a joint PID with flow
//! feed-forward, direct engine.
//!
//! Per actuated joint `k`, every control period `T`:
//!
//! 1. `e = q − q_d`; velocity estimate by a filtered difference,
//!    `q̇̂ ← q̇̂ + α·((q − q_prev)/T − q̇̂)` with `α = 1 − exp(−ω_v·T)`.
//! 2. Joint velocity command `ω_c = q̇_d − k_p·e − k_i·∫e − k_d·(q̇̂ − q̇_d)`,
//!    piston velocity command `ẏ_c = J_h(q)·ω_c`. The term `q̇_d` is the flow
//!    feed-forward: `Q_ff = A·J_h·q̇_d`.
//! 3. Flows `Q_i = A_i·ẏ_c` into the head and `Q_o = A_o·ẏ_c` out of the rod
//!    chamber (the paper's sign convention makes both the same expression for
//!    either direction). The *driving* chamber — the head when `ẏ_c ≥ 0`, the
//!    rod otherwise — gets its flow through the pressure-compensated inversion
//!    of DESIGN §6.5 ([`Valve::head_command`](crate::hydraulics::Valve::head_command), [`Valve::rod_command`](crate::hydraulics::Valve::rod_command)) using
//!    the measured pressures. The other chamber *meters out* through an
//!    opening sized for its flow at the drop `max(p_c − P_t, Δp_min)`, so in
//!    steady motion its pressure settles near the offside set-point `p_c`
//!    (an orifice, not a pressure loop: an overrunning load raises it as
//!    needed to hold the load). At `ẏ_c = 0` both valves close, which holds
//!    the load.
//! 4. Anti-windup: the integrator stops when either valve command is at its
//!    saturation and integrating would push `ω_c` further in its direction,
//!    and `|k_i·∫e|` is limited to `integral_limit` (a velocity).
//!
//! Passive joints (no cylinder) get zero commands. The law is written once,
//! generic over [`Scalar`] with branch-free selection ([`pid_step`]); the
//! [`Pid`] controller runs it on `f64` behind the [`Controller`] trait.
//! Gains come from the caller (the runtime derives them from the spec's
//! `k1`, see `hydrac_runtime::controllers`).

use crate::controller::{Command, Controller, MODE_NONE, Measurement, Reference, Telemetry};
use crate::model::Model;
use crate::scalar::Scalar;

/// PID gains of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidGains {
    /// Proportional gain `k_p` on the position error, 1/s (joint velocity per
    /// unit of position error).
    pub kp: f64,
    /// Integral gain `k_i`, 1/s².
    pub ki: f64,
    /// Derivative gain `k_d` on the velocity error, dimensionless.
    pub kd: f64,
    /// Largest contribution `|k_i·∫e|` of the integrator to `ω_c`, rad/s or
    /// m/s (≥ 0).
    pub integral_limit: f64,
}

impl PidGains {
    /// All gains zero (the joint gets only the feed-forward).
    pub const ZERO: Self = Self {
        kp: 0.0,
        ki: 0.0,
        kd: 0.0,
        integral_limit: 0.0,
    };
}

/// Everything the PID needs besides the model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidConfig<const N: usize> {
    /// Gains per joint (indexed like the model's joints; passive ones unused).
    pub gains: [PidGains; N],
    /// Control period `T`, s.
    pub period: f64,
    /// Velocity-estimator bandwidth `ω_v`, rad/s.
    pub velocity_bandwidth: f64,
    /// Offside set-point `p_c` the meter-out opening is sized for, Pa.
    pub offside_pressure: f64,
    /// Smallest pressure drop of the flow-to-spool inversion `Δp_min`, Pa.
    pub min_pressure_drop: f64,
}

/// The PID's internal state per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidState<S, const N: usize> {
    /// Previous measured position.
    pub q_prev: [S; N],
    /// Filtered velocity estimate `q̇̂`.
    pub qd_est: [S; N],
    /// Integral of the position error `∫e dt`, rad·s or m·s.
    pub integral: [S; N],
}

impl<S: Scalar, const N: usize> PidState<S, N> {
    /// At rest at `q` with an empty integrator.
    pub fn at_rest(q: &[S; N]) -> Self {
        PidState {
            q_prev: *q,
            qd_est: [S::zero(); N],
            integral: [S::zero(); N],
        }
    }
}

/// What one PID step computes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PidOutput<S, const N: usize> {
    /// Head-valve commands.
    pub u_head: [S; N],
    /// Rod-valve commands.
    pub u_rod: [S; N],
    /// +1 when the head is the driving chamber (`ẏ_c ≥ 0`), −1 when the rod
    /// is, 0 for passive joints.
    pub drive: [S; N],
    /// Joint velocity command `ω_c`.
    pub velocity_command: [S; N],
}

/// One PID period (the law in the [module docs](self)), generic over
/// [`Scalar`] and branch-free in the values. `q`, `p_head`, `p_rod` are the
/// measurement, `q_d`, `qd_d` the reference; `st` is updated.
#[allow(clippy::too_many_arguments)]
pub fn pid_step<S: Scalar, const N: usize>(
    m: &Model<N>,
    cfg: &PidConfig<N>,
    st: &mut PidState<S, N>,
    q: &[S; N],
    p_head: &[S; N],
    p_rod: &[S; N],
    q_d: &[S; N],
    qd_d: &[S; N],
) -> PidOutput<S, N> {
    let h = &m.hydraulics;
    let tank = S::from_f64(h.tank);
    let period = S::from_f64(cfg.period);
    let alpha = S::from_f64(1.0 - libm::exp(-cfg.velocity_bandwidth * cfg.period));
    // Supply pressure as the controller sees it: the constant supply, or a
    // load-sensing pump at the highest measured chamber pressure + margin.
    let mut demand = S::zero();
    for (i, j) in m.joints().iter().enumerate() {
        if j.actuator.is_some() {
            demand = demand.max(p_head[i]).max(p_rod[i]);
        }
    }
    let supply = h.supply.pressure(demand);
    let meter_out_drop = S::from_f64((cfg.offside_pressure - h.tank).max(cfg.min_pressure_drop));
    let zero = [S::zero(); N];
    let mut out = PidOutput {
        u_head: zero,
        u_rod: zero,
        drive: zero,
        velocity_command: zero,
    };
    for (k, j) in m.joints().iter().enumerate() {
        let g = &cfg.gains[k];
        let e = q[k] - q_d[k];
        let raw = (q[k] - st.q_prev[k]) / period;
        st.qd_est[k] += alpha * (raw - st.qd_est[k]);
        st.q_prev[k] = q[k];
        let Some(a) = &j.actuator else {
            continue;
        };
        let ki = S::from_f64(g.ki);
        let wc = qd_d[k]
            - S::from_f64(g.kp) * e
            - ki * st.integral[k]
            - S::from_f64(g.kd) * (st.qd_est[k] - qd_d[k]);
        let yc = a.jacobian(q[k]) * wc;
        let qi = S::from_f64(a.geometry.head_area()) * yc;
        let qo = S::from_f64(a.geometry.rod_side_area()) * yc;
        let hv = &a.head_valve;
        let rv = &a.rod_valve;
        // Driving side: pressure-compensated inversion; other side: meter-out
        // orifice sized for p_c.
        let head_drive = hv.head_command(qi, supply, p_head[k], tank, cfg.min_pressure_drop);
        let rod_drive = rv.rod_command(qo, supply, p_rod[k], tank, cfg.min_pressure_drop);
        let head_out = hv.saturate(qi / (S::from_f64(hv.coefficient) * meter_out_drop.sqrt()));
        let rod_out = rv.saturate(qo / (S::from_f64(rv.coefficient) * meter_out_drop.sqrt()));
        let one = S::one();
        let ui = S::select_ge(yc, S::zero(), head_drive, head_out);
        let uo = S::select_ge(yc, S::zero(), rod_out, rod_drive);
        // Anti-windup: freeze when a valve is saturated and e would push ω_c
        // further out.
        let ratio =
            (ui.abs() / S::from_f64(hv.saturation)).max(uo.abs() / S::from_f64(rv.saturation));
        let saturated = S::select_ge(ratio, S::from_f64(1.0 - 1e-9), one, S::zero());
        let pushes_out = S::select_ge(-(e * wc), S::zero(), one, S::zero());
        let gate = one - saturated * pushes_out;
        let bound = S::from_f64(if g.ki > 0.0 {
            g.integral_limit / g.ki
        } else {
            0.0
        });
        st.integral[k] = (st.integral[k] + gate * period * e).clamp(-bound, bound);
        out.u_head[k] = ui;
        out.u_rod[k] = uo;
        out.drive[k] = S::select_ge(yc, S::zero(), one, -one);
        out.velocity_command[k] = wc;
    }
    out
}

/// The PID controller on `f64` (the direct engine), for a model of capacity
/// `N` (the same `N` as the plant; passive joints get closed valves).
#[derive(Clone, Debug)]
pub struct Pid<const N: usize> {
    model: Model<N>,
    config: PidConfig<N>,
    state: PidState<f64, N>,
}

impl<const N: usize> Pid<N> {
    /// A PID for the nominal `model` with `config`.
    pub fn new(model: Model<N>, config: PidConfig<N>) -> Self {
        Pid {
            model,
            config,
            state: PidState::at_rest(&[0.0; N]),
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &PidConfig<N> {
        &self.config
    }

    /// The internal state (for tests and logs).
    pub fn state(&self) -> &PidState<f64, N> {
        &self.state
    }
}

impl<const N: usize> Controller<N> for Pid<N> {
    fn reset(&mut self, m: &Measurement<N>) {
        self.state = PidState::at_rest(&m.q);
    }

    fn step(&mut self, m: &Measurement<N>, r: &Reference<N>) -> (Command<N>, Telemetry<N>) {
        let out = pid_step(
            &self.model,
            &self.config,
            &mut self.state,
            &m.q,
            &m.p_head,
            &m.p_rod,
            &r.q,
            &r.qd,
        );
        let mut t = Telemetry::ZERO;
        for k in 0..N {
            // drive is exactly +1, −1 or 0.
            t.mode[k] = if out.drive[k] > 0.5 {
                1
            } else if out.drive[k] < -0.5 {
                -1
            } else {
                MODE_NONE
            };
        }
        t.qd_est = self.state.qd_est;
        let c = Command {
            u_head: out.u_head,
            u_rod: out.u_rod,
        };
        (c.saturated(), t)
    }

    fn name(&self) -> &'static str {
        "pid"
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cylinder::CylinderGeometry;
    use crate::friction::Friction;
    use crate::hydraulics::{Supply, Valve};
    use crate::model::{Actuator, HydraulicSupply, JointModel};
    use crate::mounting::Mounting;

    fn one_joint() -> Model<2> {
        let mut m = Model::<2>::new(
            [0.0, 0.0, -9.81],
            HydraulicSupply {
                supply: Supply::ConstantPressure(10e6),
                tank: 0.2e6,
                bulk_modulus: 0.8e9,
            },
        );
        let valve = Valve::from_rating(25.0 / 60_000.0, 35e5, 60.0, 0.7, 1.0, 0.0, 0.5e5);
        let geometry = CylinderGeometry {
            bore: 0.05,
            rod: 0.028,
            stroke: 0.24,
            dead_volume_head: 1e-4,
            dead_volume_rod: 0.9e-4,
            retracted_length: 0.0,
        };
        m.push(JointModel {
            limits: [-0.2, 1.2],
            actuator: Some(Actuator {
                geometry,
                mounting: Mounting::Linear {
                    radius: 0.15,
                    x0: 0.045,
                },
                leakage: 0.0,
                head_valve: valve,
                rod_valve: valve,
                min_volume_head: 1e-5,
                min_volume_rod: 1e-5,
            }),
            friction: Friction::None,
            ..JointModel::EMPTY
        })
        .unwrap();
        // A passive second joint.
        m.push(JointModel {
            parent: Some(0),
            ..JointModel::EMPTY
        })
        .unwrap();
        m
    }

    fn config(ki: f64) -> PidConfig<2> {
        PidConfig {
            gains: [
                PidGains {
                    kp: 20.0,
                    ki,
                    kd: 0.0,
                    integral_limit: 0.1,
                },
                PidGains::ZERO,
            ],
            period: 1.0 / 300.0,
            velocity_bandwidth: 2.0 * core::f64::consts::PI * 25.0,
            offside_pressure: 1.5e6,
            min_pressure_drop: 0.5e6,
        }
    }

    #[test]
    fn feed_forward_alone_meters_in_and_out() {
        let m = one_joint();
        let mut pid = Pid::new(m.clone(), config(0.0));
        let meas = Measurement {
            time: 0.0,
            q: [0.5, 0.0],
            p_head: [4e6, 0.0],
            p_rod: [1.5e6, 0.0],
        };
        pid.reset(&meas);
        // Moving forward at 0.2 rad/s, no error: head driving.
        let r = Reference {
            q: [0.5, 0.0],
            qd: [0.2, 0.0],
            ..Reference::ZERO
        };
        let (c, t) = pid.step(&meas, &r);
        let a = m.joints()[0].actuator.unwrap();
        let k = a.head_valve.coefficient;
        let yc = 0.15 * 0.2;
        let want_head = a.geometry.head_area() * yc / (k * libm::sqrt(10e6 - 4e6));
        let want_rod = a.geometry.rod_side_area() * yc / (k * libm::sqrt(1.5e6 - 0.2e6));
        assert!((c.u_head[0] - want_head).abs() < 1e-12, "{c:?}");
        assert!((c.u_rod[0] - want_rod).abs() < 1e-12, "{c:?}");
        assert_eq!(t.mode, [1, 0]);
        assert_eq!(
            (c.u_head[1], c.u_rod[1]),
            (0.0, 0.0),
            "passive joint closed"
        );
        // Backwards: the rod drives (flow from supply into the rod, u_rod < 0),
        // the head meters out to tank (u_head < 0).
        let r = Reference {
            qd: [-0.2, 0.0],
            ..r
        };
        let (c, t) = pid.step(&meas, &r);
        assert_eq!(t.mode[0], -1);
        let want_rod = -a.geometry.rod_side_area() * yc / (k * libm::sqrt(10e6 - 1.5e6));
        let want_head = -a.geometry.head_area() * yc / (k * libm::sqrt(1.5e6 - 0.2e6));
        assert!((c.u_rod[0] - want_rod).abs() < 1e-12, "{c:?}");
        assert!((c.u_head[0] - want_head).abs() < 1e-12, "{c:?}");
        // At rest on target both valves close.
        let (c, _) = pid.step(&meas, &Reference::hold([0.5, 0.0]));
        assert_eq!((c.u_head[0], c.u_rod[0]), (0.0, 0.0));
    }

    #[test]
    fn integrator_is_limited_and_freezes_in_saturation() {
        let m = one_joint();
        let mut pid = Pid::new(m, config(100.0));
        let meas = Measurement {
            time: 0.0,
            q: [0.5, 0.0],
            p_head: [4e6, 0.0],
            p_rod: [1.5e6, 0.0],
        };
        pid.reset(&meas);
        // A small constant error: the integrator grows until |k_i·∫e| = 0.1.
        let r = Reference::hold([0.501, 0.0]);
        for _ in 0..2000 {
            pid.step(&meas, &r);
        }
        assert!((pid.state().integral[0] * 100.0 + 0.1).abs() < 1e-12);
        // A huge error saturates the head valve: no further integration.
        let mut pid = Pid::new(pid.model.clone(), config(100.0));
        pid.reset(&meas);
        let r = Reference::hold([1.1, 0.0]);
        let (c, _) = pid.step(&meas, &r);
        assert_eq!(c.u_head[0], 1.0);
        assert_eq!(pid.state().integral[0], 0.0);
    }

    #[test]
    fn velocity_estimate_is_a_filtered_difference() {
        let m = one_joint();
        let mut pid = Pid::new(m, config(0.0));
        let mut meas = Measurement::<2>::ZERO;
        pid.reset(&meas);
        let cfg = *pid.config();
        let alpha = 1.0 - libm::exp(-cfg.velocity_bandwidth * cfg.period);
        // A ramp at 0.3 rad/s: the estimate converges geometrically.
        let mut want = 0.0;
        for i in 1..40 {
            meas.q[0] = 0.3 * cfg.period * i as f64;
            let (_, t) = pid.step(&meas, &Reference::hold(meas.q));
            want += alpha * (0.3 - want);
            assert!((t.qd_est[0] - want).abs() < 1e-9, "{i}");
        }
        assert!((want - 0.3).abs() < 1e-6);
    }
}
