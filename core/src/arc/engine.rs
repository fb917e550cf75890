//! Where a period is computed ([`ArcEngine`]: the direct engine or a generated one) and the controller that owns the state ([`ArcController`]).

use crate::controller::{Command, Controller, Measurement, Reference, Telemetry};
use crate::model::Model;

use super::params::*;
use super::state::*;
use super::step::*;

/// Where one period of the law is computed: the direct engine
/// ([`DirectEngine`], [`arc_step`] over `f64` on a model and parameters held
/// at run time) or a generated one (the same function traced for one spec
/// and emitted as straight-line code; each generated crate implements this
/// trait for its C1, C2 and coupled-valve engines).
pub trait ArcEngine<const N: usize> {
    /// Which controller of the family.
    fn variant(&self) -> ArcVariant;
    /// Number of joints of the model (entries beyond it stay zero).
    fn dof(&self) -> usize;
    /// The joints' mid-range positions: the pose the state is initialized at
    /// before the first [`Controller::reset`].
    fn rest_position(&self) -> [f64; N];
    /// [`arc_init`]: the state at rest from a measurement at rest.
    fn init(&self, m: &ArcMeasurement<f64, N>) -> ArcState<f64, N>;
    /// [`arc_step`]: one period.
    fn step(
        &self,
        state: &ArcState<f64, N>,
        m: &ArcMeasurement<f64, N>,
        r: &ArcReference<f64, N>,
    ) -> ArcOutput<f64, N>;
    /// [`step`](Self::step) writing into `out` (every number of it).
    /// Generated engines write each number as soon as it is computed, with
    /// no zeroing and no copy of the result; this default copies.
    fn step_into(
        &self,
        state: &ArcState<f64, N>,
        m: &ArcMeasurement<f64, N>,
        r: &ArcReference<f64, N>,
        out: &mut ArcOutput<f64, N>,
    ) {
        *out = self.step(state, m, r);
    }
}

/// The direct engine: [`arc_step`] over `f64` for any model and parameters.
#[derive(Clone, Debug)]
pub struct DirectEngine<const N: usize> {
    /// The model the law uses.
    pub model: Model<N>,
    /// The law's parameters.
    pub params: ArcParams<N>,
}

impl<const N: usize> ArcEngine<N> for DirectEngine<N> {
    fn variant(&self) -> ArcVariant {
        self.params.variant
    }

    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn rest_position(&self) -> [f64; N] {
        self.model.mid_range()
    }

    fn init(&self, m: &ArcMeasurement<f64, N>) -> ArcState<f64, N> {
        arc_init(&self.model, &self.params, m)
    }

    fn step(
        &self,
        state: &ArcState<f64, N>,
        m: &ArcMeasurement<f64, N>,
        r: &ArcReference<f64, N>,
    ) -> ArcOutput<f64, N> {
        arc_step(&self.model, &self.params, state, m, r)
    }
}

/// The law as a [`Controller`]: an engine (by default the direct one) and
/// the state; C1, C2 or the coupled-valve baseline by the engine's variant.
/// The conversion to [`Command`] and [`Telemetry`] is here, once, for every
/// engine.
#[derive(Clone, Debug)]
pub struct ArcController<const N: usize, E = DirectEngine<N>> {
    engine: E,
    /// Two period outputs: `buffers[current].state` is the state. A step reads
    /// it and writes the other buffer in place, so no state is copied.
    buffers: [ArcOutput<f64, N>; 2],
    current: usize,
}

impl<const N: usize> ArcController<N, DirectEngine<N>> {
    /// A direct-engine controller for `model`; its state is initialized at
    /// rest at the joints' mid-range with empty chambers until
    /// [`Controller::reset`].
    pub fn new(model: Model<N>, params: ArcParams<N>) -> Self {
        Self::with_engine(DirectEngine { model, params })
    }

    /// The parameters.
    pub fn params(&self) -> &ArcParams<N> {
        &self.engine.params
    }

    /// The model the law uses.
    pub fn model(&self) -> &Model<N> {
        &self.engine.model
    }
}

impl<const N: usize, E: ArcEngine<N>> ArcController<N, E> {
    /// A controller computing with `engine`; its state is initialized at
    /// rest at the joints' mid-range with empty chambers until
    /// [`Controller::reset`].
    pub fn with_engine(engine: E) -> Self {
        let m = ArcMeasurement {
            q: engine.rest_position(),
            p_head: [0.0; N],
            p_rod: [0.0; N],
        };
        let state = engine.init(&m);
        let empty = ArcOutput {
            state,
            command: ArcCommand::zero(),
            telemetry: ArcTelemetry::zero(),
        };
        ArcController {
            engine,
            buffers: [empty, empty],
            current: 0,
        }
    }

    /// The current state.
    pub fn state(&self) -> &ArcState<f64, N> {
        &self.buffers[self.current].state
    }

    /// The engine.
    pub fn engine(&self) -> &E {
        &self.engine
    }

    /// One period returning the full [`ArcTelemetry`] (what
    /// [`Controller::step`] does, with more detail).
    pub fn step_detailed(
        &mut self,
        m: &Measurement<N>,
        r: &Reference<N>,
    ) -> (Command<N>, ArcTelemetry<f64, N>) {
        let [a, b] = &mut self.buffers;
        let (from, to) = if self.current == 0 { (a, b) } else { (b, a) };
        self.engine.step_into(
            &from.state,
            &ArcMeasurement::from_measurement(m),
            &ArcReference::from_reference(r),
            to,
        );
        self.current = 1 - self.current;
        let out = &self.buffers[self.current];
        let c = Command {
            u_head: out.command.u_head,
            u_rod: out.command.u_rod,
        };
        (c.saturated(), out.telemetry)
    }
}

impl<const N: usize, E: ArcEngine<N>> Controller<N> for ArcController<N, E> {
    fn reset(&mut self, m: &Measurement<N>) {
        self.buffers[self.current].state = self.engine.init(&ArcMeasurement::from_measurement(m));
    }

    fn step(&mut self, m: &Measurement<N>, r: &Reference<N>) -> (Command<N>, Telemetry<N>) {
        let (c, tel) = self.step_detailed(m, r);
        let mut t = Telemetry::ZERO;
        for i in 0..self.engine.dof().min(N) {
            let (mode, offside) = if tel.mode[i] > 0.5 {
                (crate::controller::MODE_HEAD_WORKING, m.p_rod[i])
            } else if tel.mode[i] < -0.5 {
                (crate::controller::MODE_ROD_WORKING, m.p_head[i])
            } else {
                (crate::controller::MODE_NONE, 0.0)
            };
            t.mode[i] = mode;
            // The law's offside error is measured − set-point.
            if mode != crate::controller::MODE_NONE {
                t.offside_setpoint[i] = offside - tel.offside_error[i];
            }
        }
        t.qd_est = tel.qd_est;
        t.force_desired = tel.force_desired;
        t.friction_est = tel.friction_est;
        let state = self.state();
        t.disturbance_est = state.d1;
        for (t, s) in t.theta.iter_mut().zip(&state.theta_mech) {
            t.copy_from_slice(&s[..4]);
        }
        (c, t)
    }

    fn name(&self) -> &'static str {
        self.engine.variant().name()
    }
}
