//! The plants of a sweep: each drawn from its run seed inside the spec's
//! uncertainty boxes (see the [parent module](super) for the draw order).

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

use serde::{Deserialize, Serialize};

use hydrac_core::Model;
use hydrac_core::friction::Friction;
use hydrac_spec::Checked;
use hydrac_spec::schema::{Bound, JointBounds};

use crate::compare::CompareError;
use crate::sim::{SimOptions, SimSetup};
use crate::true_plant::true_model;

use super::run_seed;

/// The drawn parameters of one joint (`None`: no box, the true value kept).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointDraw {
    /// Joint name.
    pub joint: String,
    /// LuGre σ0.
    #[serde(with = "super::exact::opt_f64")]
    pub sigma0: Option<f64>,
    /// LuGre σ1.
    #[serde(with = "super::exact::opt_f64")]
    pub sigma1: Option<f64>,
    /// LuGre σ2.
    #[serde(with = "super::exact::opt_f64")]
    pub sigma2: Option<f64>,
    /// Coulomb coefficient.
    #[serde(with = "super::exact::opt_f64")]
    pub coulomb: Option<f64>,
    /// Viscous coefficient.
    #[serde(with = "super::exact::opt_f64")]
    pub viscous: Option<f64>,
    /// Constant joint disturbance D_F (N·m or N).
    #[serde(with = "super::exact::opt_f64")]
    pub disturbance: Option<f64>,
}

/// The plant of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantDraw {
    /// Run index.
    pub run: usize,
    /// Run seed.
    pub seed: u64,
    /// Fluid bulk modulus, Pa (`None`: no common box, the true value kept).
    #[serde(with = "super::exact::opt_f64")]
    pub bulk_modulus: Option<f64>,
    /// Per joint, in spec order.
    pub joints: Vec<JointDraw>,
}

/// Uniform numbers in [0, 1) with 53 random bits from ChaCha8.
struct Uniform(ChaCha8Rng);

impl Uniform {
    fn next(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

fn within<K>(u: f64, b: Option<&Bound<K>>) -> Option<f64> {
    b.map(|b| b.min.si + u * (b.max.si - b.min.si))
}

/// The intersection of every joint's bulk-modulus boxes, if not empty.
pub fn common_bulk_modulus_box(checked: &Checked) -> Option<(f64, f64)> {
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    let mut any = false;
    for (_, b) in checked.spec.uncertainty.joints.iter() {
        for bound in [&b.bulk_modulus_head, &b.bulk_modulus_rod]
            .into_iter()
            .flatten()
        {
            lo = lo.max(bound.min.si);
            hi = hi.min(bound.max.si);
            any = true;
        }
    }
    (any && lo <= hi).then_some((lo, hi))
}

/// Draws the plant of run seed `seed` (see the [module docs](super)): the
/// true model with the drawn parameters, the joint disturbance per model
/// joint, and what was drawn.
pub fn draw_plant<const N: usize>(
    checked: &Checked,
    truth: &Model<N>,
    true_disturbance: &[f64; N],
    run: usize,
    seed: u64,
) -> (Model<N>, [f64; N], PlantDraw) {
    let mut u = Uniform(ChaCha8Rng::seed_from_u64(seed));
    let mut model = truth.clone();
    let mut disturbance = *true_disturbance;
    let ub = u.next();
    let bulk_modulus = common_bulk_modulus_box(checked).map(|(lo, hi)| lo + ub * (hi - lo));
    if let Some(beta) = bulk_modulus {
        model.hydraulics.bulk_modulus = beta;
    }
    let empty = JointBounds::default();
    let mut joints = Vec::new();
    for (i, j) in checked.joints.iter().enumerate() {
        let draws: [f64; 6] = core::array::from_fn(|_| u.next());
        let b = checked
            .spec
            .uncertainty
            .joints
            .get(&j.name.value)
            .unwrap_or(&empty);
        let mut d = JointDraw {
            joint: j.name.value.clone(),
            sigma0: None,
            sigma1: None,
            sigma2: None,
            coulomb: None,
            viscous: None,
            disturbance: within(draws[5], b.disturbance.as_ref()),
        };
        let Some(jm) = model.joints_mut().get_mut(i) else {
            continue;
        };
        match &mut jm.friction {
            Friction::Lugre(l) => {
                d.sigma0 = within(draws[0], b.sigma0.as_ref());
                d.sigma1 = within(draws[1], b.sigma1.as_ref());
                d.sigma2 = within(draws[2], b.sigma2.as_ref());
                l.sigma0 = d.sigma0.unwrap_or(l.sigma0);
                l.sigma1 = d.sigma1.unwrap_or(l.sigma1);
                l.sigma2 = d.sigma2.unwrap_or(l.sigma2);
            }
            Friction::CoulombViscous(c) => {
                d.coulomb = within(draws[3], b.coulomb.as_ref());
                d.viscous = within(draws[4], b.viscous.as_ref());
                c.coulomb = d.coulomb.unwrap_or(c.coulomb);
                c.viscous = d.viscous.unwrap_or(c.viscous);
            }
            Friction::None => {}
        }
        if let (Some(v), Some(slot)) = (d.disturbance, disturbance.get_mut(i)) {
            *slot = v;
        }
        joints.push(d);
    }
    model.refresh();
    (
        model,
        disturbance,
        PlantDraw {
            run,
            seed,
            bulk_modulus,
            joints,
        },
    )
}

/// The plants of runs `runs` with base seed `seed` ([`draw_plant`] on the
/// true model); `names` are the experiments, for the error when the true
/// model does not build.
pub fn draw_plants<const N: usize>(
    checked: &Checked,
    names: &[String],
    runs: std::ops::Range<usize>,
    seed: u64,
) -> Result<Vec<(Model<N>, [f64; N], PlantDraw)>, CompareError> {
    let truth = true_model::<N>(checked).map_err(|e| CompareError::Setup {
        experiment: names.first().cloned().unwrap_or_default(),
        error: crate::sim::SetupError::Model(e),
    })?;
    let true_dist = crate::true_plant::true_disturbance::<N>(checked);
    Ok(runs
        .map(|k| draw_plant(checked, &truth, &true_dist, k, run_seed(seed, k)))
        .collect())
}

/// `setup` on a drawn plant: its model and joint disturbance replaced, the
/// noise seeded with the run seed plus the experiment's seed.
pub fn drawn_setup<const N: usize>(
    setup: &SimSetup<N>,
    plant: &Model<N>,
    disturbance: &[f64; N],
    run_seed: u64,
    sim: &SimOptions,
) -> (SimSetup<N>, SimOptions) {
    let mut setup = setup.clone();
    setup.plant = plant.clone();
    setup.disturbance = *disturbance;
    let sim = SimOptions {
        seed: Some(run_seed.wrapping_add(setup.experiment.seed)),
        ..*sim
    };
    (setup, sim)
}
