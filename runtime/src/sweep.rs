//! `hydrac sweep`: Monte-Carlo over plants drawn inside the spec's
//! uncertainty bounds.
//!
//! Run `k` of a sweep with base seed `S` has the *run seed* `S + k`
//! ([`run_seed`]); a sweep of one run with `--seed S + k` repeats it exactly.
//! From the run seed a ChaCha8 stream ([`rand_chacha`], the same numbers on
//! every platform) draws the plant, in a fixed order whether or not a bound
//! exists (so adding a bound to one joint does not change the others' draws):
//!
//! 1. one uniform for the fluid's bulk modulus β, drawn in the intersection
//!    of every joint's `bulk_modulus_head` and `bulk_modulus_rod` box (the
//!    plant has one β; the per-chamber boxes are the estimators' boxes, so
//!    their common range is the β every estimator covers);
//! 2. per joint, in spec order, six uniforms: LuGre σ0, σ1, σ2, Coulomb and
//!    viscous coefficient (the plant's friction kind uses its own), and the
//!    constant joint disturbance D_F, each in its box `[min, max]`.
//!
//! The drawn values replace those of the *true* plant ([`true_model`]: the
//! payload, mass scale and extra leakage of `uncertainty.plant` stay, they
//! have no bounds); a joint without a box keeps its true value. LuGre σ0 is
//! drawn with the bristle deflections α_s, α_c kept, so breakaway and
//! Coulomb torques scale with σ0 as under `friction_scale`. The flow
//! disturbances' boxes are not drawn: the plant model has no flow
//! disturbance input. The sensor noise seed of a run is the run seed plus
//! the experiment's `seed`.
//!
//! Every (run, experiment, controller) is one closed-loop simulation; they
//! run in parallel with rayon and are collected in a fixed order, so the
//! report does not depend on the thread count. A run is *flagged* when it
//! diverges (non-finite or absurd state), ends a step on an end stop, or has
//! a non-finite error sample; its seed is reported.

use std::path::Path;
use std::time::Instant;

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rayon::prelude::*;
use serde_json::{Value, json};

use hydrac_core::Model;
use hydrac_core::friction::Friction;
use hydrac_spec::Checked;
use hydrac_spec::schema::{Bound, JointBounds};

use crate::compare::{CompareError, run_one};
use crate::compare::{RunResult, focus_joint};
use crate::controllers::{C1, C2, CONTENDERS, Contender, ControllerFactory};
use crate::metrics::JointMetrics;
use crate::sim::{SimOptions, SimSetup};
use crate::true_plant::true_model;

/// The seed of run `k` of a sweep with base seed `base`.
pub fn run_seed(base: u64, k: usize) -> u64 {
    base.wrapping_add(k as u64)
}

/// What the sweep runs.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    /// Number of plants drawn.
    pub runs: usize,
    /// Base seed (run `k` uses [`run_seed`]`(seed, k)`).
    pub seed: u64,
    /// Experiments; empty: every experiment of the spec.
    pub experiments: Vec<String>,
    /// Controllers, in table order.
    pub contenders: Vec<Contender>,
    /// Simulator options (the noise seed is set per run).
    pub sim: SimOptions,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            runs: 10,
            seed: 1,
            experiments: Vec::new(),
            contenders: CONTENDERS.to_vec(),
            sim: SimOptions::default(),
        }
    }
}

/// The drawn parameters of one joint (`None`: no box, the true value kept).
#[derive(Debug, Clone, PartialEq)]
pub struct JointDraw {
    /// Joint name.
    pub joint: String,
    /// LuGre σ0.
    pub sigma0: Option<f64>,
    /// LuGre σ1.
    pub sigma1: Option<f64>,
    /// LuGre σ2.
    pub sigma2: Option<f64>,
    /// Coulomb coefficient.
    pub coulomb: Option<f64>,
    /// Viscous coefficient.
    pub viscous: Option<f64>,
    /// Constant joint disturbance D_F (N·m or N).
    pub disturbance: Option<f64>,
}

/// The plant of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct PlantDraw {
    /// Run index.
    pub run: usize,
    /// Run seed.
    pub seed: u64,
    /// Fluid bulk modulus, Pa (`None`: no common box, the true value kept).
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

/// Draws the plant of run seed `seed` (see the [module docs](self)): the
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

/// min / median / p90 / max of a sample (finite values only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distribution {
    /// Number of finite values.
    pub n: usize,
    /// Smallest.
    pub min: f64,
    /// Median (mean of the middle two for even `n`).
    pub median: f64,
    /// 90th percentile, nearest rank (`⌈0.9·n⌉`-th smallest).
    pub p90: f64,
    /// Largest.
    pub max: f64,
}

impl Distribution {
    /// The distribution of the finite values of `values` (NaN fields when
    /// there are none).
    pub fn of(values: impl IntoIterator<Item = f64>) -> Self {
        let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n == 0 {
            return Distribution {
                n,
                min: f64::NAN,
                median: f64::NAN,
                p90: f64::NAN,
                max: f64::NAN,
            };
        }
        let median = if n % 2 == 1 {
            v[n / 2]
        } else {
            0.5 * (v[n / 2 - 1] + v[n / 2])
        };
        let rank = (0.9 * n as f64).ceil() as usize;
        Distribution {
            n,
            min: v[0],
            median,
            p90: v[rank.clamp(1, n) - 1],
            max: v[n - 1],
        }
    }
}

/// One simulation of a sweep.
#[derive(Debug, Clone)]
pub struct SweepRun {
    /// Run index.
    pub run: usize,
    /// Run seed.
    pub seed: u64,
    /// Index into [`Sweep::experiments`].
    pub experiment: usize,
    /// The run.
    pub result: RunResult,
}

/// A run that diverged, hit an end stop or produced a non-finite error.
#[derive(Debug, Clone, PartialEq)]
pub struct Flag {
    /// Run index.
    pub run: usize,
    /// Run seed (reproduce with `--runs 1 --seed <seed>`).
    pub seed: u64,
    /// Experiment.
    pub experiment: String,
    /// Controller label.
    pub controller: String,
    /// What happened.
    pub what: String,
}

/// Per experiment: what it tracked.
#[derive(Debug, Clone)]
pub struct SweepExperiment {
    /// Experiment name.
    pub name: String,
    /// Tracked joints.
    pub joints: Vec<String>,
    /// True for prismatic tracked joints.
    pub prismatic: Vec<bool>,
    /// Index of the focus joint (the spec's first tracked joint).
    pub focus: usize,
}

/// A whole sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Spec name.
    pub spec: String,
    /// Base seed.
    pub seed: u64,
    /// The plants, one per run.
    pub draws: Vec<PlantDraw>,
    /// Experiments, in order.
    pub experiments: Vec<SweepExperiment>,
    /// Controllers, in order.
    pub contenders: Vec<Contender>,
    /// Every simulation, ordered by run, experiment, controller.
    pub runs: Vec<SweepRun>,
    /// Wall-clock time, s.
    pub wall_time: f64,
}

impl Sweep {
    /// The simulations of one experiment and controller, in run order.
    pub fn of(&self, experiment: usize, label: &str) -> impl Iterator<Item = &SweepRun> {
        self.runs
            .iter()
            .filter(move |r| r.experiment == experiment && r.result.contender.label == label)
    }

    /// The distribution of `metric` on joint `k` of an experiment for one
    /// controller.
    pub fn distribution(
        &self,
        experiment: usize,
        label: &str,
        k: usize,
        metric: fn(&JointMetrics) -> f64,
    ) -> Distribution {
        Distribution::of(
            self.of(experiment, label)
                .map(|r| r.result.metrics.joints.get(k).map_or(f64::NAN, metric)),
        )
    }

    /// Every flagged simulation.
    pub fn flags(&self) -> Vec<Flag> {
        let mut out = Vec::new();
        for r in &self.runs {
            let res = &r.result;
            let mut what = Vec::new();
            if let Some(f) = &res.failure {
                what.push(f.clone());
            }
            if res.end_stop_contacts > 0 {
                what.push(format!(
                    "{} integration steps ended on an end stop",
                    res.end_stop_contacts
                ));
            }
            let nf: usize = res.metrics.joints.iter().map(|j| j.non_finite).sum();
            if nf > 0 {
                what.push(format!("{nf} non-finite error samples"));
            }
            if !what.is_empty() {
                out.push(Flag {
                    run: r.run,
                    seed: r.seed,
                    experiment: self.experiments[r.experiment].name.clone(),
                    controller: res.contender.label.to_string(),
                    what: what.join("; "),
                });
            }
        }
        out
    }

    /// True if some simulation diverged.
    pub fn diverged(&self) -> bool {
        self.runs.iter().any(|r| r.result.failure.is_some())
    }

    /// In how many runs `better` has a smaller `metric` than `base` on joint
    /// `k` of an experiment, and out of how many runs both finished.
    pub fn wins(
        &self,
        experiment: usize,
        better: &str,
        base: &str,
        k: usize,
        metric: fn(&JointMetrics) -> f64,
    ) -> (usize, usize) {
        let a: Vec<f64> = self
            .of(experiment, better)
            .map(|r| r.result.metrics.joints.get(k).map_or(f64::NAN, metric))
            .collect();
        let b: Vec<f64> = self
            .of(experiment, base)
            .map(|r| r.result.metrics.joints.get(k).map_or(f64::NAN, metric))
            .collect();
        let pairs = a
            .iter()
            .zip(&b)
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let (mut wins, mut n) = (0, 0);
        for (x, y) in pairs {
            n += 1;
            if x < y {
                wins += 1;
            }
        }
        (wins, n)
    }
}

/// Runs the sweep (see the [module docs](self)). `progress` is called once
/// after each simulation, from the worker threads.
pub fn sweep<const N: usize, F: ControllerFactory<N> + ?Sized>(
    checked: &Checked,
    spec_dir: &Path,
    factory: &F,
    options: &SweepOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Sweep, CompareError> {
    let (names, setups) =
        crate::compare::experiment_setups::<N>(checked, spec_dir, &options.experiments)?;
    let plants = draw_plants::<N>(checked, &names, 0..options.runs, options.seed)?;
    let jobs: Vec<(usize, usize, Contender)> = (0..options.runs)
        .flat_map(|k| {
            (0..setups.len()).flat_map(move |e| options.contenders.iter().map(move |c| (k, e, *c)))
        })
        .collect();
    let started = Instant::now();
    let runs: Vec<SweepRun> = jobs
        .par_iter()
        .map(|&(k, e, c)| {
            let (plant, dist, draw) = &plants[k];
            let (setup, sim) = drawn_setup(&setups[e], plant, dist, draw.seed, &options.sim);
            let result = run_one(&setup, factory, &c, &sim, false, None);
            progress();
            result.map(|result| SweepRun {
                run: k,
                seed: draw.seed,
                experiment: e,
                result,
            })
        })
        .collect::<Result<_, CompareError>>()?;
    let wall_time = started.elapsed().as_secs_f64();
    let experiments = setups
        .iter()
        .zip(&names)
        .map(|(s, n)| SweepExperiment {
            name: n.clone(),
            joints: s.joint_names().iter().map(|j| j.to_string()).collect(),
            prismatic: s.prismatic.clone(),
            focus: focus_joint(s),
        })
        .collect();
    Ok(Sweep {
        spec: checked.spec.name.value.clone(),
        seed: options.seed,
        draws: plants.into_iter().map(|(_, _, d)| d).collect(),
        experiments,
        contenders: options.contenders.clone(),
        runs,
        wall_time,
    })
}

/// Number of simulations a sweep runs (for a progress bar).
pub fn simulations(checked: &Checked, options: &SweepOptions) -> usize {
    let experiments = if options.experiments.is_empty() {
        checked.spec.experiments.iter().count()
    } else {
        options.experiments.len()
    };
    options.runs * experiments * options.contenders.len()
}

// ------------------------------------------------------------------ text

fn e_max(j: &JointMetrics) -> f64 {
    j.e_max
}

fn itae(j: &JointMetrics) -> f64 {
    j.itae
}

/// Share of the offside pressure's samples within the band (NaN without a
/// cylinder).
fn offside_within(j: &JointMetrics) -> f64 {
    j.offside.as_ref().map_or(f64::NAN, |o| o.within_band)
}

fn cells(d: &Distribution, scale: f64, prec: usize) -> String {
    let f = |v: f64| {
        if v.is_finite() {
            format!("{:>9.prec$}", v * scale)
        } else {
            format!("{:>9}", "-")
        }
    };
    format!("{} {} {} {}", f(d.min), f(d.median), f(d.p90), f(d.max))
}

/// The sweep as text: the drawn ranges, per experiment the focus joint's
/// e_max and ITAE distributions per controller, a summary of every joint
/// (median / p90 / max e_max per controller), how often C1 beats C2, and
/// the flagged runs.
pub fn render_text(s: &Sweep) -> String {
    let mut out = String::new();
    let sims = s.runs.len();
    out.push_str(&format!(
        "{} · hydrac sweep: {} plants (run seeds {}…{}), {} experiment(s) × {} controller(s) = \
         {sims} simulations, {:.1} s wall\n",
        s.spec,
        s.draws.len(),
        s.seed,
        run_seed(s.seed, s.draws.len().saturating_sub(1)),
        s.experiments.len(),
        s.contenders.len(),
        s.wall_time
    ));
    if let Some(d) = Distribution::of(s.draws.iter().filter_map(|d| d.bulk_modulus)).into_finite() {
        out.push_str(&format!(
            "drawn β: {:.2} … {:.2} GPa; friction and disturbance uniformly in each joint's box\n",
            d.min * 1e-9,
            d.max * 1e-9
        ));
    }
    out.push('\n');
    let cw = s
        .contenders
        .iter()
        .map(|c| c.label.len())
        .max()
        .unwrap_or(8)
        .max(10);
    for (e, ex) in s.experiments.iter().enumerate() {
        let k = ex.focus;
        let joint = ex.joints.get(k).map_or("?", String::as_str);
        let unit = if ex.prismatic.get(k).copied().unwrap_or(false) {
            "mm"
        } else {
            "mrad"
        };
        out.push_str(&format!(
            "{} — {joint}: e_max [{unit}] and ITAE [rad·s² or m·s²] over {} plants\n",
            ex.name,
            s.draws.len()
        ));
        out.push_str(&format!(
            "{:<cw$}  {:>9} {:>9} {:>9} {:>9}  {:>9} {:>9} {:>9} {:>9}\n",
            "controller", "min", "median", "p90", "max", "min", "median", "p90", "max"
        ));
        for c in &s.contenders {
            out.push_str(&format!(
                "{:<cw$}  {}  {}\n",
                c.label,
                cells(&s.distribution(e, c.label, k, e_max), 1e3, 3),
                cells(&s.distribution(e, c.label, k, itae), 1.0, 5)
            ));
        }
        let has = |l: &str| s.contenders.iter().any(|c| c.label == l);
        if has(C1.label) && has(C2.label) {
            let (we, n) = s.wins(e, C1.label, C2.label, k, e_max);
            let (wi, _) = s.wins(e, C1.label, C2.label, k, itae);
            out.push_str(&format!(
                "C1 beats C2 on {joint}: e_max in {we}/{n} plants, ITAE in {wi}/{n}\n"
            ));
        }
        let shown = |v: f64, scale: f64, digits: usize| {
            if v.is_finite() {
                format!("{:.digits$}", v * scale)
            } else {
                "-".into()
            }
        };
        joint_table(
            &mut out,
            s,
            e,
            cw,
            &format!("all joints — e_max [{unit}] median / p90 / max"),
            e_max,
            |d| {
                let f = |v| shown(v, 1e3, 2);
                format!("{} / {} / {}", f(d.median), f(d.p90), f(d.max))
            },
        );
        joint_table(
            &mut out,
            s,
            e,
            cw,
            "offside in band, worst run [%]",
            offside_within,
            |d| shown(d.min, 100.0, 1),
        );
        out.push('\n');
    }
    let flags = s.flags();
    if flags.is_empty() {
        out.push_str("no run diverged, hit an end stop or produced a non-finite error\n");
    } else {
        out.push_str(&format!("{} flagged simulations:\n", flags.len()));
        for f in &flags {
            out.push_str(&format!(
                "  run {} (seed {}) {} {}: {}\n",
                f.run, f.seed, f.experiment, f.controller, f.what
            ));
        }
        out.push_str("reproduce one with `hydrac sweep <spec> --runs 1 --seed <seed>`\n");
    }
    out
}

/// One row per controller, one column per joint of experiment `e`: `cell`
/// of the distribution of `metric`, under `title`.
fn joint_table(
    out: &mut String,
    s: &Sweep,
    e: usize,
    cw: usize,
    title: &str,
    metric: fn(&JointMetrics) -> f64,
    cell: impl Fn(&Distribution) -> String,
) {
    let ex = &s.experiments[e];
    out.push_str(&format!("{title}\n{:<cw$}", "controller"));
    for j in &ex.joints {
        out.push_str(&format!("  {j:>24}"));
    }
    out.push('\n');
    for c in &s.contenders {
        out.push_str(&format!("{:<cw$}", c.label));
        for k in 0..ex.joints.len() {
            out.push_str(&format!(
                "  {:>24}",
                cell(&s.distribution(e, c.label, k, metric))
            ));
        }
        out.push('\n');
    }
}

impl Distribution {
    /// `Some(self)` when it has at least one value.
    fn into_finite(self) -> Option<Self> {
        (self.n > 0).then_some(self)
    }
}

fn dist_json(d: &Distribution) -> Value {
    let f = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    json!({ "n": d.n, "min": f(d.min), "median": f(d.median), "p90": f(d.p90), "max": f(d.max) })
}

/// The sweep as JSON:
///
/// ```text
/// { "spec", "status": "ok" | "flagged" | "diverged", "seed", "runs", "simulations", "wall_time",
///   "experiments": { experiment: { "focus_joint", "joints": [..],
///       "controllers": { label: { joint: { "e_max": {n,min,median,p90,max},
///                                          "itae": {...}, "offside_within_band": {...} } } },
///       "c1_beats_c2": { "e_max": wins, "itae": wins, "of": n } } },
///   "flags": [ {run, seed, experiment, controller, what} ],
///   "plants": [ {run, seed, bulk_modulus, joints: {joint: {sigma0, sigma1, sigma2,
///                                                  coulomb, viscous, disturbance}}} ] }
/// ```
pub fn to_json(s: &Sweep) -> Value {
    let mut experiments = serde_json::Map::new();
    for (e, ex) in s.experiments.iter().enumerate() {
        let mut ctl = serde_json::Map::new();
        for c in &s.contenders {
            let joints: serde_json::Map<String, Value> = ex
                .joints
                .iter()
                .enumerate()
                .map(|(k, j)| {
                    (
                        j.clone(),
                        json!({
                            "e_max": dist_json(&s.distribution(e, c.label, k, e_max)),
                            "itae": dist_json(&s.distribution(e, c.label, k, itae)),
                            "offside_within_band": dist_json(&s.distribution(e, c.label, k, offside_within)),
                        }),
                    )
                })
                .collect();
            ctl.insert(c.label.to_string(), Value::Object(joints));
        }
        let k = ex.focus;
        let (we, n) = s.wins(e, C1.label, C2.label, k, e_max);
        let (wi, _) = s.wins(e, C1.label, C2.label, k, itae);
        experiments.insert(
            ex.name.clone(),
            json!({
                "focus_joint": ex.joints.get(k),
                "joints": ex.joints,
                "controllers": ctl,
                "c1_beats_c2": { "e_max": we, "itae": wi, "of": n },
            }),
        );
    }
    let flags: Vec<Value> = s
        .flags()
        .iter()
        .map(|f| {
            json!({
                "run": f.run, "seed": f.seed, "experiment": f.experiment,
                "controller": f.controller, "what": f.what,
            })
        })
        .collect();
    let plants: Vec<Value> = s
        .draws
        .iter()
        .map(|d| {
            let joints: serde_json::Map<String, Value> = d
                .joints
                .iter()
                .map(|j| {
                    (
                        j.joint.clone(),
                        json!({
                            "sigma0": j.sigma0, "sigma1": j.sigma1, "sigma2": j.sigma2,
                            "coulomb": j.coulomb, "viscous": j.viscous,
                            "disturbance": j.disturbance,
                        }),
                    )
                })
                .collect();
            json!({ "run": d.run, "seed": d.seed, "bulk_modulus": d.bulk_modulus, "joints": joints })
        })
        .collect();
    let status = if s.diverged() {
        "diverged"
    } else if flags.is_empty() {
        "ok"
    } else {
        "flagged"
    };
    json!({
        "spec": s.spec,
        "status": status,
        "seed": s.seed,
        "runs": s.draws.len(),
        "simulations": s.runs.len(),
        "wall_time": s.wall_time,
        "experiments": experiments,
        "flags": flags,
        "plants": plants,
    })
}
