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

mod draw;
mod report;

pub use draw::*;
pub use report::*;

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;

use hydrac_spec::Checked;

use crate::compare::{CompareError, run_one};
use crate::compare::{RunResult, focus_joint};
use crate::controllers::{C1, C2, CONTENDERS, Contender, ControllerFactory};
use crate::metrics::JointMetrics;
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
