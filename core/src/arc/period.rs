//! What the stages of one period share: the context every stage reads
//! ([`Period`]), the per-cylinder signals ([`Cylinder`]) and the offside
//! constants; below both `step` (the stage order) and `cylinder_law`
//! (stage 7), so neither imports the other's internals.

use super::params::{ArcParams, FrictionKind};
use super::state::{ArcMeasurement, ArcReference, ArcState};
use crate::friction::FrictionLever;
use crate::model::Model;
use crate::scalar::Scalar;

/// Opening (share of the spool's saturation) a metering-out working valve
/// is sized for when the offside set-point rises for an overrunning load.
pub const METER_OUT_OPENING: f64 = 0.7;
/// The offside set-point rises to at most this share of the supply.
pub const OFFSIDE_CEILING: f64 = 0.6;

/// `F0 = (A_i − A_o)·p_c`: the force with both chambers at the offside
/// pressure, the centre of the mode hysteresis band.
pub fn offside_force(a: &crate::model::Actuator, offside_pressure: f64) -> f64 {
    (a.geometry.head_area() - a.geometry.rod_side_area()) * offside_pressure
}

/// What the stages of one period read besides their own inputs.
pub(super) struct Period<'a, S, const N: usize> {
    pub(super) model: &'a Model<N>,
    pub(super) m: &'a ArcMeasurement<S, N>,
    pub(super) params: &'a ArcParams<N>,
    pub(super) state: &'a ArcState<S, N>,
    pub(super) r: &'a ArcReference<S, N>,
    pub(super) dof: usize,
    pub(super) period: f64,
    pub(super) t: S,
    pub(super) tank: S,
    pub(super) kind: FrictionKind,
}

impl<S: Scalar, const N: usize> Period<'_, S, N> {
    /// Joint `i`'s friction lever at the measured pose (`J_h(q)` for
    /// friction at the cylinder).
    #[inline]
    pub(super) fn friction_lever(&self, i: usize) -> FrictionLever<S> {
        self.model.joints()[i].friction_lever(self.m.q[i])
    }
}

/// Per-cylinder signals that several stages use.
#[derive(Clone, Copy)]
pub(super) struct Cylinder<S> {
    pub(super) jh: S,
    pub(super) vi: S,
    pub(super) vo: S,
    pub(super) y_rate: S,
    pub(super) force: S,
    pub(super) leak: S,
}
