//! The study: every contender on every experiment, the results and what is derived from them (Table 1, improvements, energy savings).

use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;

use hydrac_spec::Checked;
use hydrac_spec::model::model_with_capacity;

use crate::controllers::{C1, C2, CONTENDERS, Contender, ControllerFactory, UnknownController};
use crate::metrics::{JointMetrics, Metrics};
use crate::sim::observers::{CsvLog, SeriesRecorder};
use crate::sim::{Progress, SetupError, SimError, SimOptions, SimSetup, simulate};

/// The paper's Table 1 (swing joint, their rig): C1 e_max, C1 ITAE, and the
/// improvement of C1 over C2 in e_max and ITAE (%), for Set 1 and Set 2.
pub const PAPER_TABLE1: [(&str, PaperRow); 2] = [
    (
        "set1",
        PaperRow {
            c1_e_max: 0.0020,
            c2_e_max: 0.0092,
            c1_itae: 0.2313,
            c2_itae: 0.3188,
            e_max_improvement: 77.73,
            itae_improvement: 27.44,
        },
    ),
    (
        "set2",
        PaperRow {
            c1_e_max: 0.0025,
            c2_e_max: 0.0044,
            c1_itae: 0.2537,
            c2_itae: 0.2946,
            e_max_improvement: 41.94,
            itae_improvement: 13.87,
        },
    ),
];

/// The shipped spec that models the paper's rig: only its comparison shows
/// the paper's Table 1 beside its own.
pub const PAPER_SPEC: &str = "rig4";

/// The paper's Table 1 row for experiment `experiment` of spec `spec`
/// (`None` unless `spec` is [`PAPER_SPEC`]).
pub fn paper_row(spec: &str, experiment: &str) -> Option<&'static PaperRow> {
    (spec == PAPER_SPEC)
        .then(|| {
            PAPER_TABLE1
                .iter()
                .find(|(n, _)| *n == experiment)
                .map(|(_, p)| p)
        })
        .flatten()
}

/// One row of the paper's Table 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    /// C1 e_max, rad.
    pub c1_e_max: f64,
    /// C2 e_max, rad.
    pub c2_e_max: f64,
    /// C1 ITAE (the paper's unit, "rad·s").
    pub c1_itae: f64,
    /// C2 ITAE.
    pub c2_itae: f64,
    /// Improvement of C1 over C2 in e_max, %.
    pub e_max_improvement: f64,
    /// Improvement of C1 over C2 in ITAE, %.
    pub itae_improvement: f64,
}

/// What to compare and how.
#[derive(Debug, Clone)]
pub struct CompareOptions {
    /// Experiments to run, in order; empty: every experiment of the spec.
    pub experiments: Vec<String>,
    /// Controllers to run, in table order.
    pub contenders: Vec<Contender>,
    /// Simulator options of every run (the noise seed is each experiment's
    /// unless set here).
    pub sim: SimOptions,
    /// Keep the error and pressure traces of every run (for figures).
    pub keep_traces: bool,
    /// Write each run's CSV log into this directory while it runs.
    pub log_dir: Option<PathBuf>,
    /// Simulate this spec's true plant instead of the compared spec's own
    /// ([`SimSetup::on_plant_of`]).
    pub plant: Option<Checked>,
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            experiments: Vec::new(),
            contenders: CONTENDERS.to_vec(),
            sim: SimOptions::default(),
            keep_traces: false,
            log_dir: None,
            plant: None,
        }
    }
}

/// Why a comparison could not be run.
#[derive(Debug)]
pub enum CompareError {
    /// An experiment could not be set up (unknown name, model capacity,
    /// trajectory).
    Setup {
        /// The experiment.
        experiment: String,
        /// Why.
        error: SetupError,
    },
    /// The factory knows no such controller.
    Controller(UnknownController),
    /// A file could not be written.
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
    /// The tuner's optimizer failed.
    Tune(String),
}

impl std::fmt::Display for CompareError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CompareError::Setup { experiment, error } => {
                write!(f, "experiment `{experiment}`: {error}")
            }
            CompareError::Controller(e) => write!(f, "{e}"),
            CompareError::Tune(e) => write!(f, "tuning failed: {e}"),
            CompareError::Io { path, error } => {
                write!(f, "cannot write {}: {error}", path.display())
            }
        }
    }
}

impl std::error::Error for CompareError {}

/// One closed-loop run of a comparison.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The controller.
    pub contender: Contender,
    /// Metrics (up to the divergence, if the run diverged).
    pub metrics: Metrics,
    /// `None` for a completed run, else why it diverged.
    pub failure: Option<String>,
    /// Integration steps that ended on an end stop.
    pub end_stop_contacts: u64,
    /// Noise seed of the run.
    pub seed: u64,
    /// Integration step, s.
    pub step: f64,
    /// Wall-clock time of the run, s.
    pub wall_time: f64,
    /// The traces, with [`CompareOptions::keep_traces`].
    pub traces: Option<SeriesRecorder>,
    /// The CSV log written, with [`CompareOptions::log_dir`].
    pub log: Option<PathBuf>,
}

impl RunResult {
    /// The run completed, with finite errors and no end-stop contact.
    pub fn healthy(&self) -> bool {
        self.failure.is_none()
            && self.end_stop_contacts == 0
            && self.metrics.joints.iter().all(|j| j.non_finite == 0)
    }
}

/// All runs of one experiment.
#[derive(Debug, Clone)]
pub struct ExperimentResult {
    /// Experiment name.
    pub name: String,
    /// Tracked joint names, in the metrics' order.
    pub joints: Vec<String>,
    /// True for prismatic tracked joints.
    pub prismatic: Vec<bool>,
    /// Index (into `joints`) of the focus joint of Table 1 (see
    /// [`focus_joint`]).
    pub focus: usize,
    /// Simulated duration, s.
    pub duration: f64,
    /// Control rate, Hz.
    pub control_rate: f64,
    /// Sensor-to-valve latency simulated, s.
    pub latency: f64,
    /// Offside set-point `p_c`, Pa.
    pub offside_setpoint: f64,
    /// Half-width of the offside band, Pa.
    pub offside_band: f64,
    /// Offside samples are scored from this time on, s.
    pub offside_start: f64,
    /// The runs, in [`CompareOptions::contenders`] order.
    pub runs: Vec<RunResult>,
}

/// `100·(base − value)/base`: how much smaller `value` is than `base`, in %
/// (negative when it is larger; NaN when `base` is 0 or either is not finite).
pub fn improvement(base: f64, value: f64) -> f64 {
    if base == 0.0 || !base.is_finite() || !value.is_finite() {
        f64::NAN
    } else {
        100.0 * (base - value) / base
    }
}

/// Improvement of one controller over another on one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Improvement {
    /// In e_max, %.
    pub e_max: f64,
    /// In ITAE, %.
    pub itae: f64,
    /// In RMS, %.
    pub rms: f64,
}

impl Improvement {
    /// How much better `better` is than `base`.
    pub fn of(better: &JointMetrics, base: &JointMetrics) -> Self {
        Improvement {
            e_max: improvement(base.e_max, better.e_max),
            itae: improvement(base.itae, better.itae),
            rms: improvement(base.rms, better.rms),
        }
    }
}

/// Energy saving of one controller over another, %.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergySaving {
    /// Pump energy at the spec's supply, ∫P_s·Q_s dt.
    pub supply: f64,
    /// Energy of an ideal load-sensing pump for the same flows.
    pub load_sensing: f64,
    /// Throttling loss over all metering edges.
    pub throttling_loss: f64,
}

impl EnergySaving {
    /// How much less `better` uses than `base`.
    pub fn of(better: &Metrics, base: &Metrics) -> Self {
        EnergySaving {
            supply: improvement(base.supply_energy, better.supply_energy),
            load_sensing: improvement(base.load_sensing_energy, better.load_sensing_energy),
            throttling_loss: improvement(base.throttling_loss, better.throttling_loss),
        }
    }
}

/// One row of Table 1 (the focus joint, one experiment).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table1Row<'a> {
    /// The experiment.
    pub experiment: &'a str,
    /// The focus joint.
    pub joint: &'a str,
    /// C1's metrics on it.
    pub c1: &'a JointMetrics,
    /// C2's metrics on it.
    pub c2: &'a JointMetrics,
    /// C1 over C2.
    pub improvement: Improvement,
}

impl ExperimentResult {
    /// The run of the contender labelled `label`.
    pub fn run(&self, label: &str) -> Option<&RunResult> {
        self.runs.iter().find(|r| r.contender.label == label)
    }

    /// Per joint, how much better the run `better` is than the run `base`
    /// (`None` if either was not run).
    pub fn improvement(&self, better: &str, base: &str) -> Option<Vec<Improvement>> {
        let (b, a) = (self.run(better)?, self.run(base)?);
        Some(
            b.metrics
                .joints
                .iter()
                .zip(&a.metrics.joints)
                .map(|(b, a)| Improvement::of(b, a))
                .collect(),
        )
    }

    /// The energy saving of the run `better` over the run `base`.
    pub fn energy_saving(&self, better: &str, base: &str) -> Option<EnergySaving> {
        Some(EnergySaving::of(
            &self.run(better)?.metrics,
            &self.run(base)?.metrics,
        ))
    }

    /// Table 1's row: C1 against C2 on the focus joint.
    pub fn table1(&self) -> Option<Table1Row<'_>> {
        let (c1, c2) = (self.run(C1.label)?, self.run(C2.label)?);
        let (a, b) = (
            c1.metrics.joints.get(self.focus)?,
            c2.metrics.joints.get(self.focus)?,
        );
        Some(Table1Row {
            experiment: &self.name,
            joint: &self.joints[self.focus],
            c1: a,
            c2: b,
            improvement: Improvement::of(a, b),
        })
    }
}

/// A whole comparison.
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Spec name.
    pub spec: String,
    /// The simulator options used.
    pub sim: SimOptions,
    /// Per experiment, in order.
    pub experiments: Vec<ExperimentResult>,
    /// Wall-clock time of all runs, s.
    pub wall_time: f64,
}

impl Comparison {
    /// The experiment called `name`.
    pub fn experiment(&self, name: &str) -> Option<&ExperimentResult> {
        self.experiments.iter().find(|e| e.name == name)
    }

    /// Every run that diverged, hit an end stop or produced a non-finite
    /// error: (experiment, run).
    pub fn unhealthy(&self) -> Vec<(&str, &RunResult)> {
        self.experiments
            .iter()
            .flat_map(|e| {
                e.runs
                    .iter()
                    .filter(|r| !r.healthy())
                    .map(move |r| (e.name.as_str(), r))
            })
            .collect()
    }

    /// True if some run diverged (a non-finite or absurd state).
    pub fn diverged(&self) -> bool {
        self.experiments
            .iter()
            .any(|e| e.runs.iter().any(|r| r.failure.is_some()))
    }
}

/// The file stem of a run's outputs: `<spec>_<experiment>_<label>`.
pub fn run_stem(spec: &str, experiment: &str, label: &str) -> String {
    format!("{spec}_{experiment}_{label}")
}

/// Index into `setup.tracked` of Table 1's focus joint: the joint the spec
/// names first among those that move in the experiment (the first of all
/// when none moves), so a held joint is never the focus.
pub fn focus_joint<const N: usize>(setup: &SimSetup<N>) -> usize {
    let duration = setup.experiment.duration;
    let first = |moving_only: bool| {
        setup
            .tracked
            .iter()
            .enumerate()
            .filter(|&(k, _)| {
                !moving_only
                    || setup
                        .experiment
                        .joints
                        .get(k)
                        .is_some_and(|p| p.moves(duration))
            })
            .min_by_key(|&(_, &i)| i)
            .map(|(k, _)| k)
    };
    first(true).or_else(|| first(false)).unwrap_or(0)
}

/// Runs one contender on one setup (the building block of [`compare`] and
/// of the sweep). `log` receives the CSV log if given.
pub fn run_one<const N: usize, F: ControllerFactory<N> + ?Sized>(
    setup: &SimSetup<N>,
    factory: &F,
    contender: &Contender,
    options: &SimOptions,
    keep_traces: bool,
    log: Option<CsvLog<File>>,
) -> Result<RunResult, CompareError> {
    run_observed(
        setup,
        factory,
        contender,
        options,
        keep_traces,
        log,
        &|_| {},
    )
}

/// [`run_one`], calling `progress` with the thousandths of the run done
/// since its last call (1000 in all, the rest at once when it diverges).
fn run_observed<const N: usize, F: ControllerFactory<N> + ?Sized>(
    setup: &SimSetup<N>,
    factory: &F,
    contender: &Contender,
    options: &SimOptions,
    keep_traces: bool,
    log: Option<CsvLog<File>>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunResult, CompareError> {
    let mut controller = factory.build(contender).map_err(CompareError::Controller)?;
    let done = std::cell::Cell::new(0u64);
    let ticks = Progress(|f: f64| {
        let now = (f.clamp(0.0, 1.0) * 1000.0) as u64;
        if now > done.get() {
            progress(now - done.get());
            done.set(now);
        }
    });
    let mut observers = ((keep_traces.then(SeriesRecorder::default), log), ticks);
    let started = Instant::now();
    let result = simulate(setup, &mut *controller, options, &mut observers);
    // The rest of a run that ended early (diverged).
    if done.get() < 1000 {
        progress(1000 - done.get());
    }
    let wall_time = started.elapsed().as_secs_f64();
    let (report, failure) = match result {
        Ok(r) => (r, None),
        Err(SimError::Diverged { time, what, report }) => (
            *report,
            Some(format!(
                "the simulation diverged at t = {time:.4} s: {what}"
            )),
        ),
        Err(SimError::Observer(error)) => {
            return Err(CompareError::Io {
                path: PathBuf::from("(run log)"),
                error,
            });
        }
    };
    Ok(RunResult {
        contender: *contender,
        metrics: report.metrics,
        failure,
        end_stop_contacts: report.end_stop_contacts,
        seed: options.seed.unwrap_or(setup.experiment.seed),
        step: report.step,
        wall_time,
        traces: observers.0.0,
        log: None,
    })
}

/// The names of the spec's experiments, in spec order.
pub fn experiment_names(checked: &Checked) -> Vec<String> {
    checked
        .spec
        .experiments
        .iter()
        .map(|(k, _)| k.value.clone())
        .collect()
}

/// The experiments `requested` (all of the spec's when empty) and their
/// simulator setups, for a comparison or a sweep.
pub fn experiment_setups<const N: usize>(
    checked: &Checked,
    spec_dir: &Path,
    requested: &[String],
) -> Result<(Vec<String>, Vec<SimSetup<N>>), CompareError> {
    let names = if requested.is_empty() {
        experiment_names(checked)
    } else {
        requested.to_vec()
    };
    // One nominal model for every experiment of the study.
    let nominal = model_with_capacity::<N>(checked).map_err(|e| CompareError::Setup {
        experiment: names.first().cloned().unwrap_or_default(),
        error: SetupError::Model(e),
    })?;
    let setups = names
        .iter()
        .map(|n| {
            SimSetup::<N>::with_nominal(checked, &nominal, n, spec_dir).map_err(|error| {
                CompareError::Setup {
                    experiment: n.clone(),
                    error,
                }
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((names, setups))
}

/// Runs every contender of `options` on every experiment (see the
/// [module docs](crate::compare)); `spec_dir` resolves CSV trajectories. Runs that
/// diverge are reported in their [`RunResult::failure`], not as errors.
pub fn compare<const N: usize, F: ControllerFactory<N> + ?Sized>(
    checked: &Checked,
    spec_dir: &Path,
    factory: &F,
    options: &CompareOptions,
) -> Result<Comparison, CompareError> {
    compare_with_progress(checked, spec_dir, factory, options, &|_| {})
}

/// Number of runs a comparison makes (experiments × contenders; for a
/// progress bar of [`compare_with_progress`]).
pub fn runs(checked: &Checked, options: &CompareOptions) -> usize {
    let experiments = if options.experiments.is_empty() {
        checked.spec.experiments.iter().count()
    } else {
        options.experiments.len()
    };
    experiments * options.contenders.len()
}

/// [`compare`], calling `progress` (from the worker threads) with the
/// thousandths of a run done since the last call of the same run: the
/// calls add up to `1000 ×` [`runs`] (a run that diverges adds its rest
/// when it stops).
pub fn compare_with_progress<const N: usize, F: ControllerFactory<N> + ?Sized>(
    checked: &Checked,
    spec_dir: &Path,
    factory: &F,
    options: &CompareOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Comparison, CompareError> {
    let (names, mut setups) = experiment_setups::<N>(checked, spec_dir, &options.experiments)?;
    if let Some(plant) = &options.plant {
        for (setup, name) in setups.iter_mut().zip(&names) {
            setup
                .on_plant_of(plant, checked)
                .map_err(|error| CompareError::Setup {
                    experiment: name.clone(),
                    error,
                })?;
        }
    }
    let spec = checked.spec.name.value.clone();
    if let Some(dir) = &options.log_dir {
        std::fs::create_dir_all(dir).map_err(|error| CompareError::Io {
            path: dir.clone(),
            error,
        })?;
    }
    let jobs: Vec<(usize, Contender)> = (0..setups.len())
        .flat_map(|e| options.contenders.iter().map(move |c| (e, *c)))
        .collect();
    let started = Instant::now();
    let results: Vec<RunResult> = jobs
        .par_iter()
        .map(|&(e, c)| {
            let setup = &setups[e];
            let path = options
                .log_dir
                .as_ref()
                .map(|d| d.join(format!("{}.csv", run_stem(&spec, &names[e], c.label))));
            let log = match &path {
                Some(p) => Some(
                    File::create(p)
                        .and_then(|f| CsvLog::new(f, &setup.joint_names(), Default::default()))
                        .map_err(|error| CompareError::Io {
                            path: p.clone(),
                            error,
                        })?,
                ),
                None => None,
            };
            let mut r = run_observed(
                setup,
                factory,
                &c,
                &options.sim,
                options.keep_traces,
                log,
                progress,
            )
            .map_err(|err| match (err, &path) {
                (CompareError::Io { error, .. }, Some(p)) => CompareError::Io {
                    path: p.clone(),
                    error,
                },
                (err, _) => err,
            })?;
            r.log = path;
            Ok(r)
        })
        .collect::<Result<_, CompareError>>()?;
    let wall_time = started.elapsed().as_secs_f64();
    let mut results = results.into_iter();
    let experiments = setups
        .iter()
        .zip(&names)
        .map(|(s, name)| ExperimentResult {
            name: name.clone(),
            joints: s.joint_names().iter().map(|j| j.to_string()).collect(),
            prismatic: s.prismatic.clone(),
            focus: focus_joint(s),
            duration: options.sim.duration.unwrap_or(s.experiment.duration),
            control_rate: s.control_rate,
            latency: options.sim.latency.unwrap_or(s.latency),
            offside_setpoint: s.metrics.offside_setpoint.first().copied().unwrap_or(0.0),
            offside_band: s.metrics.offside_band,
            offside_start: s.metrics.offside_start,
            runs: results.by_ref().take(options.contenders.len()).collect(),
        })
        .collect();
    Ok(Comparison {
        spec,
        sim: options.sim,
        experiments,
        wall_time,
    })
}
