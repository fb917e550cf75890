//! The law's state and its I/O records: [`ArcState`], [`ArcMeasurement`], [`ArcReference`], [`ArcCommand`], [`ArcTelemetry`].

use crate::controller::{Measurement, Reference};
use crate::scalar::Scalar;

use super::filter::FilterState;
use super::params::MECH_PARAMS;
use super::params::*;

/// Number of filtered channels of the mechanical regression: the torque
/// part `J_h F_L − G + Cᵀq̇`, the momentum `M q̇` (its filtered derivative),
/// the three velocity-dependent regressors (the fourth, −1 for D_Fn, is
/// constant) and `q̇` (its filtered derivative is the regressor of ΔM).
pub const MECH_CHANNELS: usize = 6;
/// Number of filtered channels of each chamber regression: the flow balance,
/// `V·P` (its filtered derivative) and `A·ẏ·P` (the constant regressor of
/// D_Q needs no filter).
pub const CHAMBER_CHANNELS: usize = 3;

/// Number of measured signals delayed like the velocity estimate before
/// they enter the regressions: `J_h F_L − G`, `Q_i − Q_l`, `Q_o − Q_l`,
/// `V_i P_i`, `V_o P_o`, `P_i`, `P_o`.
pub const LAG_CHANNELS: usize = 7;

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

/// Spool commands, in [−1, 1] (conventions of [`Command`](crate::controller::Command)).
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

/// What one period of the law produces: the next state, the spool commands
/// and the telemetry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcOutput<S, const N: usize> {
    /// The state of the next period.
    pub state: ArcState<S, N>,
    /// The spool commands.
    pub command: ArcCommand<S, N>,
    /// The period's internals.
    pub telemetry: ArcTelemetry<S, N>,
}

impl<S: Scalar, const N: usize> ArcOutput<S, N> {
    /// Every number zero.
    pub fn zero() -> Self {
        Self::splat(S::zero())
    }

    /// Every number `v`.
    pub fn splat(v: S) -> Self {
        ArcOutput {
            state: ArcState::splat(v),
            command: ArcCommand::splat(v),
            telemetry: ArcTelemetry::splat(v),
        }
    }
}
