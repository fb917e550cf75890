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
//! The drawn values replace those of the *true* plant ([`true_model`](crate::true_plant::true_model): the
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
//!
//! A sweep is computed as one or more [`SweepPart`]s (the runs of a range of
//! run indices, [`sweep_part`]) and reported as the [`Sweep`] they make
//! together ([`Sweep::from_parts`]): the unsharded sweep is one part, a
//! sharded one ([`shard`]) is one part per shard file, merged. Only the
//! numbers the report reads are kept per simulation ([`RunOutcome`]), so the
//! two paths give the same report number for number.

mod draw;
mod exact;
mod report;
pub mod shard;

pub use draw::*;
pub use report::*;

use std::ops::Range;
use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use hydrac_spec::Checked;

use crate::compare::{CompareError, run_one};
use crate::compare::{RunResult, focus_joint};
use crate::controllers::{C1, C2, CONTENDERS, Contender, ControllerFactory};
use crate::sim::SimOptions;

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

/// What a sweep's report reads of one tracked joint's run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct JointOutcome {
    /// Largest |e1|, rad or m (NaN if the error ever was).
    #[serde(with = "exact::f64")]
    pub e_max: f64,
    /// ITAE, rad·s² or m·s².
    #[serde(with = "exact::f64")]
    pub itae: f64,
    /// Share of the offside pressure's samples within the band (`None`:
    /// no sample scored, e.g. no cylinder).
    #[serde(with = "exact::opt_f64")]
    pub offside_within_band: Option<f64>,
    /// Samples whose error was not finite.
    pub non_finite: usize,
}

/// What a sweep's report reads of one closed-loop run: the controller, why
/// it diverged, its end-stop contacts and per tracked joint the errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunOutcome {
    /// The controller (its label in files).
    #[serde(with = "exact::contender")]
    pub contender: Contender,
    /// `None` for a completed run, else why it diverged.
    pub failure: Option<String>,
    /// Integration steps that ended on an end stop.
    pub end_stop_contacts: u64,
    /// Per tracked joint, in the experiment's joint order.
    pub joints: Vec<JointOutcome>,
}

impl From<&RunResult> for RunOutcome {
    fn from(r: &RunResult) -> Self {
        RunOutcome {
            contender: r.contender,
            failure: r.failure.clone(),
            end_stop_contacts: r.end_stop_contacts,
            joints: r
                .metrics
                .joints
                .iter()
                .map(|j| JointOutcome {
                    e_max: j.e_max,
                    itae: j.itae,
                    offside_within_band: j.offside.as_ref().map(|o| o.within_band),
                    non_finite: j.non_finite,
                })
                .collect(),
        }
    }
}

/// One simulation of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRun {
    /// Run index.
    pub run: usize,
    /// Run seed.
    pub seed: u64,
    /// Index into [`Sweep::experiments`].
    pub experiment: usize,
    /// What the report reads of the run.
    pub result: RunOutcome,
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
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    /// Wall-clock time, s (of a merged sweep: the sum of its parts').
    pub wall_time: f64,
}

/// A share of a sweep: the plants and simulations of the runs of a range of
/// run indices ([`sweep_part`]), what a shard file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepPart {
    /// Spec name.
    pub spec: String,
    /// Base seed of the whole sweep.
    pub seed: u64,
    /// Experiments, in order.
    pub experiments: Vec<SweepExperiment>,
    /// Controllers, in order (their labels in files).
    #[serde(with = "exact::contenders")]
    pub contenders: Vec<Contender>,
    /// The plants, one per run of the part, in run order.
    pub draws: Vec<PlantDraw>,
    /// Every simulation of the part, ordered by run, experiment, controller.
    pub runs: Vec<SweepRun>,
    /// Wall-clock time of the part's simulations, s.
    #[serde(with = "exact::f64")]
    pub wall_time: f64,
}

impl SweepPart {
    /// The run indices the part holds, in order.
    pub fn run_indices(&self) -> Vec<usize> {
        self.draws.iter().map(|d| d.run).collect()
    }
}

impl From<SweepPart> for Sweep {
    /// The sweep of one part (of every run when the part holds them all).
    fn from(p: SweepPart) -> Self {
        Sweep {
            spec: p.spec,
            seed: p.seed,
            draws: p.draws,
            experiments: p.experiments,
            contenders: p.contenders,
            runs: p.runs,
            wall_time: p.wall_time,
        }
    }
}

impl Sweep {
    /// The sweep the parts make together: their plants and simulations in
    /// run order (the parts are sorted by their first run), the wall times
    /// added up; spec, seed, experiments and controllers from the first.
    /// `None` without a part. The parts are expected to be of one sweep
    /// with disjoint runs ([`shard::merge`] checks that for shard files).
    pub fn from_parts(mut parts: Vec<SweepPart>) -> Option<Sweep> {
        parts.sort_by_key(|p| p.draws.first().map_or(usize::MAX, |d| d.run));
        let mut parts = parts.into_iter();
        let mut sweep = Sweep::from(parts.next()?);
        for p in parts {
            sweep.draws.extend(p.draws);
            sweep.runs.extend(p.runs);
            sweep.wall_time += p.wall_time;
        }
        Some(sweep)
    }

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
        metric: fn(&JointOutcome) -> f64,
    ) -> Distribution {
        Distribution::of(
            self.of(experiment, label)
                .map(|r| r.result.joints.get(k).map_or(f64::NAN, metric)),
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
            let nf: usize = res.joints.iter().map(|j| j.non_finite).sum();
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
        metric: fn(&JointOutcome) -> f64,
    ) -> (usize, usize) {
        let a: Vec<f64> = self
            .of(experiment, better)
            .map(|r| r.result.joints.get(k).map_or(f64::NAN, metric))
            .collect();
        let b: Vec<f64> = self
            .of(experiment, base)
            .map(|r| r.result.joints.get(k).map_or(f64::NAN, metric))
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

/// Runs the sweep (see the [module docs](self)): [`sweep_part`] of every
/// run, as a [`Sweep`]. `progress` is called once after each simulation,
/// from the worker threads.
pub fn sweep<const N: usize, F: ControllerFactory<N> + ?Sized>(
    checked: &Checked,
    spec_dir: &Path,
    factory: &F,
    options: &SweepOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<Sweep, CompareError> {
    sweep_part::<N, F>(
        checked,
        spec_dir,
        factory,
        options,
        0..options.runs,
        progress,
    )
    .map(Sweep::from)
}

/// Runs the runs `runs` of the sweep `options` describes (indices into
/// `0..options.runs`; run `k` has the plant and seed it has in the whole
/// sweep), every experiment and controller on each, in parallel.
/// `progress` is called once after each simulation, from the worker threads.
pub fn sweep_part<const N: usize, F: ControllerFactory<N> + ?Sized>(
    checked: &Checked,
    spec_dir: &Path,
    factory: &F,
    options: &SweepOptions,
    runs: Range<usize>,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepPart, CompareError> {
    let (names, setups) =
        crate::compare::experiment_setups::<N>(checked, spec_dir, &options.experiments)?;
    let plants = draw_plants::<N>(checked, &names, runs.clone(), options.seed)?;
    let jobs: Vec<(usize, usize, Contender)> = (0..plants.len())
        .flat_map(|i| {
            (0..setups.len()).flat_map(move |e| options.contenders.iter().map(move |c| (i, e, *c)))
        })
        .collect();
    let started = Instant::now();
    let sims: Vec<SweepRun> = jobs
        .par_iter()
        .map(|&(i, e, c)| {
            let (plant, dist, draw) = &plants[i];
            let (setup, sim) = drawn_setup(&setups[e], plant, dist, draw.seed, &options.sim);
            let result = run_one(&setup, factory, &c, &sim, false, None);
            progress();
            result.map(|result| SweepRun {
                run: draw.run,
                seed: draw.seed,
                experiment: e,
                result: RunOutcome::from(&result),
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
    Ok(SweepPart {
        spec: checked.spec.name.value.clone(),
        seed: options.seed,
        experiments,
        contenders: options.contenders.clone(),
        draws: plants.into_iter().map(|(_, _, d)| d).collect(),
        runs: sims,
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
