//! Generated plants: the straight-line code of a generated crate's `plant`
//! module, offered to the simulator by the front end ([`PlantCatalog`]) and
//! run in place of the direct plant for a spec whose plant it was traced
//! for (same [`plant_fingerprint`](hydrac_core::plant::plant_fingerprint)).

use core::any::Any;

use hydrac_core::plant::{FrozenJacobian, PlantEvaluation, PlantInput, PlantParams, PlantState};

/// `evaluate_into` of a generated plant.
pub type EvaluateFn<const N: usize> = fn(
    &PlantState<f64, N>,
    &PlantInput<f64, N>,
    &PlantParams<f64, N>,
    &mut PlantEvaluation<f64, N>,
);

/// `rates_into` of a generated plant.
pub type RatesFn<const N: usize> =
    fn(&PlantState<f64, N>, &PlantInput<f64, N>, &PlantParams<f64, N>, &mut PlantState<f64, N>);

/// `frozen_jacobian_into` of a generated plant.
pub type FrozenFn<const N: usize> =
    fn(&PlantState<f64, N>, &PlantParams<f64, N>, &mut FrozenJacobian<f64, N>);

/// A generated plant of exactly `N` joints.
#[derive(Clone, Copy, Debug)]
pub struct CompiledPlant<const N: usize> {
    /// Names it on the `plant:` line, e.g. `"hydrac_rig4"`.
    pub label: &'static str,
    /// Its `FINGERPRINT`.
    pub fingerprint: u64,
    /// Its `evaluate_into`.
    pub evaluate: EvaluateFn<N>,
    /// Its `rates_into`.
    pub rates: RatesFn<N>,
    /// Its `frozen_jacobian_into`.
    pub frozen: FrozenFn<N>,
}

/// The generated plants a run may use (of any joint count, as
/// `&'static CompiledPlant<N>` behind `Any`); empty: the direct plant
/// always.
#[derive(Clone, Copy, Default)]
pub struct PlantCatalog(pub &'static [&'static (dyn Any + Send + Sync)]);

impl PlantCatalog {
    /// No generated plant: the direct plant runs.
    pub const DIRECT: PlantCatalog = PlantCatalog(&[]);

    /// The plant of `N` joints with `fingerprint`, if the catalog has it.
    pub fn find<const N: usize>(&self, fingerprint: u64) -> Option<&'static CompiledPlant<N>> {
        self.0
            .iter()
            .filter_map(|p| p.downcast_ref::<CompiledPlant<N>>())
            .find(|p| p.fingerprint == fingerprint)
    }
}

impl PartialEq for PlantCatalog {
    fn eq(&self, other: &Self) -> bool {
        self.0.len() == other.0.len()
            && self
                .0
                .iter()
                .zip(other.0)
                .all(|(a, b)| core::ptr::addr_eq(*a, *b))
    }
}

impl core::fmt::Debug for PlantCatalog {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "PlantCatalog({} plants)", self.0.len())
    }
}
