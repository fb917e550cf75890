//! `hydrac compare`: every controller on every experiment of a spec against
//! the same true plant, and the paper's comparison (DESIGN §7, the paper's
//! Table 1, Fig. 4 and Fig. 5).
//!
//! A comparison runs the [`CONTENDERS`] — `pid`, `c1`, `c2`, `coupled`, and
//! `c1` with adaptation off (`c1_noadapt`, to show what adaptation buys) —
//! on each experiment, in parallel (rayon; every run is independent and
//! deterministic, results are collected in a fixed order). From the runs it
//! derives:
//!
//! - the paper's Table 1 for the *focus joint* (the spec's first joint that the
//!   experiment tracks: the swing on rig4): e_max and ITAE of C1 and C2 and the
//!   improvement of C1 over C2, `100·(C2 − C1)/C2` %;
//! - the same improvement for every joint, and the adaptation gain
//!   (`c1` over `c1_noadapt`);
//! - offside-pressure statistics per cylinder (fraction of the control
//!   instants after [`OFFSIDE_START`](crate::sim::OFFSIDE_START) with the
//!   offside chamber within the band around its set-point: the law's, which
//!   rises above `p_c` for a metering-out valve, or `p_c` for the PID);
//! - energies: pump (supply), ideal load-sensing pump, throttling loss,
//!   mechanical work, and the saving of independent metering (`c1`) over the
//!   coupled 4-way valve (`coupled`), `100·(coupled − c1)/coupled` %.
//!
//! Controllers come from a [`ControllerFactory`] (contender → boxed
//! [`Controller`]); [`DirectEngine`] runs the law of hydrac-core directly.
//! Another engine (generated code) only has to implement the factory.
//!
//! [`render_text`] and [`to_json`] render a [`Comparison`];
//! [`write_outputs`] writes per-run CSV logs, the figures (SVG) and the JSON.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use serde_json::{Value, json};

use hydrac_core::arc::adaptation::AdaptationSettings;
use hydrac_core::arc::{ArcController, ArcVariant};
use hydrac_core::{Controller, Model};
use hydrac_spec::Checked;
use hydrac_spec::controller_params::arc_params;

use crate::controllers::{self, UnknownController};
use crate::figures::{ErrorPanel, ErrorScale, PressurePanel, Trace};
use crate::metrics::{JointMetrics, Metrics};
use crate::sim::{Progress, SetupError, SimError, SimOptions, SimSetup, simulate};
use crate::sim_log::{CsvLog, Traces};

/// One controller of a comparison: a registry name ([`controllers::CONTROLLERS`])
/// and whether the spec's parameter adaptation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Contender {
    /// Label in tables, JSON keys and file names.
    pub label: &'static str,
    /// The controller's registry name.
    pub controller: &'static str,
    /// Parameter adaptation as the spec says (`true`) or off (`false`: every
    /// estimate stays at its nominal value; always `false` for a controller
    /// without adaptation, the PID).
    pub adaptation: bool,
}

/// The PID baseline (no parameter adaptation).
pub const PID: Contender = Contender {
    label: "pid",
    controller: "pid",
    adaptation: false,
};
/// The paper's C1: adaptive robust control with LuGre compensation.
pub const C1: Contender = Contender {
    label: "c1",
    controller: "c1",
    adaptation: true,
};
/// The paper's C2: the same law with Coulomb + viscous friction.
pub const C2: Contender = Contender {
    label: "c2",
    controller: "c2",
    adaptation: true,
};
/// The same force design with one coupled 4-way valve per cylinder.
pub const COUPLED: Contender = Contender {
    label: "coupled",
    controller: "coupled",
    adaptation: true,
};
/// C1 with adaptation off.
pub const C1_NO_ADAPTATION: Contender = Contender {
    label: "c1_noadapt",
    controller: "c1",
    adaptation: false,
};

/// Every controller `hydrac compare` runs, in table order.
pub const CONTENDERS: [Contender; 5] = [PID, C1, C2, COUPLED, C1_NO_ADAPTATION];

/// The contender called `label`, if any.
pub fn contender(label: &str) -> Option<Contender> {
    CONTENDERS.iter().copied().find(|c| c.label == label)
}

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

/// Builds the controller of a contender. Implemented by [`DirectEngine`] and
/// by any `Fn(&Contender) -> Result<Box<dyn Controller<N>>, UnknownController>`
/// closure that may be shared between threads.
pub trait ControllerFactory<const N: usize>: Sync {
    /// A fresh controller for `c`.
    fn build(&self, c: &Contender) -> Result<Box<dyn Controller<N>>, UnknownController>;
}

impl<const N: usize, F> ControllerFactory<N> for F
where
    F: Fn(&Contender) -> Result<Box<dyn Controller<N>>, UnknownController> + Sync,
{
    fn build(&self, c: &Contender) -> Result<Box<dyn Controller<N>>, UnknownController> {
        self(c)
    }
}

/// The direct engine: the law of hydrac-core built from the spec
/// ([`controllers::build`]); with `adaptation: false` the ARC variants get
/// [`AdaptationSettings::OFF`].
#[derive(Debug, Clone, Copy)]
pub struct DirectEngine<'a, const N: usize> {
    /// The checked spec.
    pub checked: &'a Checked,
    /// Its nominal model.
    pub nominal: &'a Model<N>,
}

impl<'a, const N: usize> DirectEngine<'a, N> {
    /// The direct engine of a spec and its nominal model.
    pub fn new(checked: &'a Checked, nominal: &'a Model<N>) -> Self {
        DirectEngine { checked, nominal }
    }
}

/// The ARC variant of a registry name (`None` for `pid` and unknown names).
fn arc_variant(name: &str) -> Option<ArcVariant> {
    match name {
        "c1" => Some(ArcVariant::C1Lugre),
        "c2" => Some(ArcVariant::C2CoulombViscous),
        "coupled" => Some(ArcVariant::CoupledValve),
        _ => None,
    }
}

impl<const N: usize> ControllerFactory<N> for DirectEngine<'_, N> {
    fn build(&self, c: &Contender) -> Result<Box<dyn Controller<N>>, UnknownController> {
        match (c.adaptation, arc_variant(c.controller)) {
            (false, Some(variant)) => {
                let mut p = arc_params(self.checked, self.nominal, variant);
                p.adaptation = AdaptationSettings::OFF;
                Ok(Box::new(ArcController::new(self.nominal.clone(), p)))
            }
            _ => controllers::build::<N>(c.controller, self.checked, self.nominal),
        }
    }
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
}

impl Default for CompareOptions {
    fn default() -> Self {
        CompareOptions {
            experiments: Vec::new(),
            contenders: CONTENDERS.to_vec(),
            sim: SimOptions::default(),
            keep_traces: false,
            log_dir: None,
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
    pub traces: Option<Traces>,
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
    let mut observers = ((keep_traces.then(Traces::default), log), ticks);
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
    let setups = names
        .iter()
        .map(|n| {
            SimSetup::<N>::from_checked(checked, n, spec_dir).map_err(|error| CompareError::Setup {
                experiment: n.clone(),
                error,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok((names, setups))
}

/// Runs every contender of `options` on every experiment (see the
/// [module docs](self)); `spec_dir` resolves CSV trajectories. Runs that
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
    let (names, setups) = experiment_setups::<N>(checked, spec_dir, &options.experiments)?;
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

// ------------------------------------------------------------------ text

fn unit(prismatic: bool) -> &'static str {
    if prismatic { "mm" } else { "mrad" }
}

fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.1} %")
    } else {
        "-".into()
    }
}

/// The comparison as plain text: Table 1 for the focus joint (with the
/// paper's numbers beside it), then per experiment all joints (e_max, ITAE,
/// RMS per controller, C1 over C2, adaptation gain), offside statistics and
/// energies, and any unhealthy run.
pub fn render_text(c: &Comparison) -> String {
    let mut s = String::new();
    let runs: usize = c.experiments.iter().map(|e| e.runs.len()).sum();
    s.push_str(&format!(
        "{} · hydrac compare: {runs} closed-loop runs against the true plant, {} integration \
         steps per control period, {:.2} s wall\n",
        c.spec, c.sim.substeps, c.wall_time
    ));
    s.push_str(
        "improvement of A over B = 100·(B − A)/B: positive means A has the smaller error\n\n",
    );
    // Table 1.
    let rows: Vec<Table1Row<'_>> = c.experiments.iter().filter_map(|e| e.table1()).collect();
    if !rows.is_empty() {
        s.push_str(&format!(
            "Table 1 — {} joint, C1 (LuGre) against C2 (Coulomb–viscous); paper: the paper's rig\n",
            rows[0].joint
        ));
        s.push_str(&format!(
            "{:<10}  {:<13}  {:>10}  {:>10}  {:>11}  {:>10}  {:>11}\n",
            "experiment", "metric", "C1", "C2", "C1 over C2", "paper C1", "paper impr."
        ));
        for r in &rows {
            let (pe, pei, pi, pii) = match paper_row(&c.spec, r.experiment) {
                Some(p) => (
                    format!("{:.4}", p.c1_e_max),
                    format!("{:.2} %", p.e_max_improvement),
                    format!("{:.4}", p.c1_itae),
                    format!("{:.2} %", p.itae_improvement),
                ),
                None => ("-".into(), "-".into(), "-".into(), "-".into()),
            };
            s.push_str(&format!(
                "{:<10}  {:<13}  {:>10.5}  {:>10.5}  {:>11}  {pe:>10}  {pei:>11}\n",
                r.experiment,
                "e_max [rad]",
                r.c1.e_max,
                r.c2.e_max,
                pct(r.improvement.e_max),
            ));
            s.push_str(&format!(
                "{:<10}  {:<13}  {:>10.5}  {:>10.5}  {:>11}  {pi:>10}  {pii:>11}\n",
                "",
                "ITAE [rad·s²]",
                r.c1.itae,
                r.c2.itae,
                pct(r.improvement.itae),
            ));
        }
        s.push_str(
            "ITAE = ∫t·|e1|dt over the whole run (T below); the paper states its unit as rad·s \
             and gives no T.\n\n",
        );
    }
    for e in &c.experiments {
        s.push_str(&render_experiment(e));
    }
    let bad = c.unhealthy();
    if !bad.is_empty() {
        s.push_str("UNHEALTHY RUNS\n");
        for (exp, r) in bad {
            s.push_str(&format!(
                "  {exp} {}: {}{} (seed {})\n",
                r.contender.label,
                r.failure.as_deref().unwrap_or("completed"),
                if r.end_stop_contacts > 0 {
                    format!(", {} end-stop steps", r.end_stop_contacts)
                } else {
                    String::new()
                },
                r.seed
            ));
        }
    }
    s
}

fn render_experiment(e: &ExperimentResult) -> String {
    let mut s = String::new();
    let w = e.joints.iter().map(|j| j.len()).max().unwrap_or(5).max(6);
    let labels: Vec<&str> = e.runs.iter().map(|r| r.contender.label).collect();
    let cw = labels.iter().map(|l| l.len()).max().unwrap_or(8).max(10);
    s.push_str(&format!(
        "{} — all joints, T = {:.3} s at {} Hz, sensor-to-valve latency {:.3} ms\n",
        e.name,
        e.duration,
        e.control_rate,
        e.latency * 1e3
    ));
    let c1c2 = e.improvement(C1.label, C2.label);
    let adapt = e.improvement(C1.label, C1_NO_ADAPTATION.label);
    type Pick = fn(&JointMetrics) -> f64;
    type PickImp = fn(&Improvement) -> f64;
    let tables: [(&str, bool, Pick, PickImp); 3] = [
        ("e_max", true, |j| j.e_max, |i| i.e_max),
        ("ITAE [rad·s²]", false, |j| j.itae, |i| i.itae),
        ("RMS", true, |j| j.rms, |i| i.rms),
    ];
    for (title, milli, pick, pick_imp) in tables {
        s.push_str(&format!("{}\n{:<w$}", title_cell(title, milli, e), "joint"));
        for l in &labels {
            s.push_str(&format!("  {l:>cw$}"));
        }
        s.push_str(&format!("  {:>11}  {:>11}\n", "C1 over C2", "adaptation"));
        for (k, joint) in e.joints.iter().enumerate() {
            s.push_str(&format!("{joint:<w$}"));
            for r in &e.runs {
                let v = r.metrics.joints.get(k).map_or(f64::NAN, pick);
                if milli {
                    s.push_str(&format!("  {:>cw$.3}", v * 1e3));
                } else {
                    s.push_str(&format!("  {v:>cw$.5}"));
                }
            }
            let imp = |i: &Option<Vec<Improvement>>| {
                i.as_ref()
                    .and_then(|v| v.get(k))
                    .map_or("-".to_string(), |i| pct(pick_imp(i)))
            };
            s.push_str(&format!("  {:>11}  {:>11}\n", imp(&c1c2), imp(&adapt)));
        }
    }
    s.push_str(&format!(
        "(e_max and RMS in {}; adaptation = c1 over c1_noadapt)\n\n",
        if e.prismatic.iter().any(|&p| p) {
            "mrad or mm"
        } else {
            "mrad"
        }
    ));
    // Offside pressure.
    let with_offside: Vec<&RunResult> = e
        .runs
        .iter()
        .filter(|r| r.metrics.joints.iter().any(|j| j.offside.is_some()))
        .collect();
    if !with_offside.is_empty() {
        s.push_str(&format!(
            "offside chamber within ±{:.2} MPa of its set-point (the law's, raised from p_c = {:.2} MPa where a metering-out valve needs the drop; p_c for the PID; the band: ±{:.0} % of p_c, at least {:.2} MPa) after {:.1} s (mean |p − set-point| in MPa)\n",
            e.offside_band * 1e-6,
            e.offside_setpoint * 1e-6,
            100.0 * crate::sim::OFFSIDE_BAND_FRACTION,
            crate::sim::OFFSIDE_BAND_MIN * 1e-6,
            e.offside_start
        ));
        s.push_str(&format!("{:<w$}", "cylinder"));
        for r in &with_offside {
            s.push_str(&format!("  {:>16}", r.contender.label));
        }
        s.push('\n');
        for (k, joint) in e.joints.iter().enumerate() {
            s.push_str(&format!("{joint:<w$}"));
            for r in &with_offside {
                let cell = match r.metrics.joints.get(k).and_then(|j| j.offside) {
                    Some(o) => format!(
                        "{:.1} % ({:.3})",
                        100.0 * o.within_band,
                        o.mean_abs_deviation * 1e-6
                    ),
                    None => "-".into(),
                };
                s.push_str(&format!("  {cell:>16}"));
            }
            s.push('\n');
        }
        s.push('\n');
    }
    // Chatter.
    s.push_str(
        "chatter per cylinder: mode switches / share of time a spool is saturated / \
         spool travel in full openings\n",
    );
    s.push_str(&format!("{:<w$}", "cylinder"));
    for l in &labels {
        s.push_str(&format!("  {l:>20}"));
    }
    s.push('\n');
    for (k, joint) in e.joints.iter().enumerate() {
        s.push_str(&format!("{joint:<w$}"));
        for r in &e.runs {
            let cell = r.metrics.joints.get(k).map_or("-".into(), |j| {
                let c = &j.chatter;
                format!(
                    "{} / {:.1} % / {:.0}",
                    c.mode_switches,
                    100.0 * c.saturated,
                    c.valve_travel
                )
            });
            s.push_str(&format!("  {cell:>20}"));
        }
        s.push('\n');
    }
    s.push('\n');
    // Energy.
    s.push_str(&format!(
        "{:<cw$}  {:>12}  {:>14}  {:>14}  {:>12}\n",
        "energy [kJ]", "supply", "load-sensing", "throttling", "mechanical"
    ));
    for r in &e.runs {
        let m = &r.metrics;
        s.push_str(&format!(
            "{:<cw$}  {:>12.3}  {:>14.3}  {:>14.3}  {:>12.3}\n",
            r.contender.label,
            m.supply_energy * 1e-3,
            m.load_sensing_energy * 1e-3,
            m.throttling_loss * 1e-3,
            m.mechanical_work * 1e-3
        ));
    }
    if let Some(sv) = e.energy_saving(C1.label, COUPLED.label) {
        s.push_str(&format!(
            "independent metering (c1) against the coupled valve (c1 − coupled)/coupled: \
             load-sensing pump {}, throttling {}, supply {}\n",
            pct(-sv.load_sensing),
            pct(-sv.throttling_loss),
            pct(-sv.supply)
        ));
    }
    s.push('\n');
    s
}

fn title_cell(title: &str, milli: bool, e: &ExperimentResult) -> String {
    if milli {
        format!(
            "{title} [{}]",
            if e.prismatic.iter().all(|&p| p) {
                unit(true)
            } else {
                unit(false)
            }
        )
    } else {
        title.to_string()
    }
}

// ------------------------------------------------------------------ JSON

fn finite(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn improvement_json(i: &Improvement) -> Value {
    json!({ "e_max": finite(i.e_max), "itae": finite(i.itae), "rms": finite(i.rms) })
}

fn joint_json(j: &JointMetrics) -> Value {
    json!({
        "e_max": finite(j.e_max),
        "e_max_time": j.e_max_time,
        "itae": finite(j.itae),
        "rms": finite(j.rms),
        "offside": j.offside.map(|o| json!({
            "samples": o.samples,
            "within_band": o.within_band,
            "mean_abs_deviation": o.mean_abs_deviation,
            "max_abs_deviation": o.max_abs_deviation,
            "mean_deviation": o.mean_deviation,
        })),
        "work": j.work,
        "throttling_loss": j.throttling_loss,
        "non_finite": j.non_finite,
        "chatter": crate::report::chatter_json(j),
    })
}

fn energy_json(m: &Metrics) -> Value {
    json!({
        "supply": m.supply_energy,
        "load_sensing": m.load_sensing_energy,
        "throttling_loss": m.throttling_loss,
        "mechanical_work": m.mechanical_work,
    })
}

fn per_joint(joints: &[String], imp: Option<Vec<Improvement>>) -> Value {
    match imp {
        Some(v) => Value::Object(
            joints
                .iter()
                .zip(&v)
                .map(|(j, i)| (j.clone(), improvement_json(i)))
                .collect(),
        ),
        None => Value::Null,
    }
}

/// The comparison as JSON:
///
/// ```text
/// { "spec", "status": "ok" | "diverged" | "unhealthy", "wall_time",
///   "table1": { experiment: { "joint", "c1": {"e_max","itae","rms"}, "c2": {...},
///               "improvement": {"e_max","itae","rms"} (%), "paper": {...} | null } },
///   "experiments": { experiment: {
///       "duration", "control_rate", "joints": [..], "focus_joint",
///       "offside": {"setpoint","band","start"},
///       "runs": { label: { "controller", "adaptation", "status", "failure", "seed",
///                          "end_stop_contacts", "wall_time",
///                          "joints": { joint: {e_max, e_max_time, itae, rms, offside,
///                                              work, throttling_loss, non_finite} },
///                          "energy": {supply, load_sensing, throttling_loss, mechanical_work} } },
///       "c1_over_c2": { joint: {e_max, itae, rms} },
///       "adaptation_gain": { joint: {...} },           // c1 over c1_noadapt
///       "energy_saving": {supply, load_sensing, throttling_loss} } },   // c1 over coupled
///   "files": [..] }
/// ```
///
/// Energies in J, errors in rad or m, ITAE in rad·s² or m·s², improvements in
/// %. Non-finite numbers are `null`.
pub fn to_json(c: &Comparison, files: &[PathBuf]) -> Value {
    let mut table1 = serde_json::Map::new();
    let mut experiments = serde_json::Map::new();
    for e in &c.experiments {
        if let Some(r) = e.table1() {
            let paper = paper_row(&c.spec, &e.name).map(|p| {
                json!({
                    "c1_e_max": p.c1_e_max, "c2_e_max": p.c2_e_max,
                    "c1_itae": p.c1_itae, "c2_itae": p.c2_itae,
                    "e_max_improvement": p.e_max_improvement,
                    "itae_improvement": p.itae_improvement,
                })
            });
            table1.insert(
                e.name.clone(),
                json!({
                    "joint": r.joint,
                    "c1": { "e_max": finite(r.c1.e_max), "itae": finite(r.c1.itae), "rms": finite(r.c1.rms) },
                    "c2": { "e_max": finite(r.c2.e_max), "itae": finite(r.c2.itae), "rms": finite(r.c2.rms) },
                    "improvement": improvement_json(&r.improvement),
                    "paper": paper,
                }),
            );
        }
        let mut runs = serde_json::Map::new();
        for r in &e.runs {
            let joints: serde_json::Map<String, Value> = e
                .joints
                .iter()
                .zip(&r.metrics.joints)
                .map(|(n, j)| (n.clone(), joint_json(j)))
                .collect();
            runs.insert(
                r.contender.label.to_string(),
                json!({
                    "controller": r.contender.controller,
                    "adaptation": r.contender.adaptation,
                    "status": if r.failure.is_some() { "diverged" } else { "ok" },
                    "failure": r.failure,
                    "seed": r.seed,
                    "step": r.step,
                    "end_stop_contacts": r.end_stop_contacts,
                    "wall_time": r.wall_time,
                    "joints": joints,
                    "energy": energy_json(&r.metrics),
                }),
            );
        }
        let saving = e.energy_saving(C1.label, COUPLED.label).map(|s| {
            json!({
                "supply": finite(s.supply),
                "load_sensing": finite(s.load_sensing),
                "throttling_loss": finite(s.throttling_loss),
            })
        });
        experiments.insert(
            e.name.clone(),
            json!({
                "duration": e.duration,
                "control_rate": e.control_rate,
                "latency": e.latency,
                "joints": e.joints,
                "focus_joint": e.joints.get(e.focus),
                "offside": {
                    "setpoint": e.offside_setpoint,
                    "band": e.offside_band,
                    "start": e.offside_start,
                },
                "runs": runs,
                "c1_over_c2": per_joint(&e.joints, e.improvement(C1.label, C2.label)),
                "adaptation_gain": per_joint(&e.joints, e.improvement(C1.label, C1_NO_ADAPTATION.label)),
                "energy_saving": saving,
            }),
        );
    }
    let status = if c.diverged() {
        "diverged"
    } else if c.unhealthy().is_empty() {
        "ok"
    } else {
        "unhealthy"
    };
    json!({
        "spec": c.spec,
        "status": status,
        "substeps": c.sim.substeps,
        "wall_time": c.wall_time,
        "table1": table1,
        "experiments": experiments,
        "files": files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    })
}

// ------------------------------------------------------------------ files

/// The figures of one experiment as (file name, SVG): the tracking error of
/// C1 against C2 per joint (paper Fig. 4) and, for each independent-metering
/// ARC run, its chamber pressures against `p_c` (Fig. 5). Runs without
/// traces are skipped.
pub fn figures(spec: &str, e: &ExperimentResult) -> Result<Vec<(String, String)>, CompareError> {
    let mut out = Vec::new();
    let fail = |err: crate::figures::FigureError| CompareError::Io {
        path: PathBuf::from(format!("{spec}_{} figure", e.name)),
        error: std::io::Error::other(err.to_string()),
    };
    let pair: Vec<&RunResult> = [C1.label, C2.label]
        .iter()
        .filter_map(|l| e.run(l))
        .filter(|r| r.traces.is_some())
        .collect();
    if !pair.is_empty() {
        let panels: Vec<ErrorPanel<'_>> = e
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| ErrorPanel {
                joint: j,
                prismatic: e.prismatic.get(k).copied().unwrap_or(false),
                traces: pair
                    .iter()
                    .filter_map(|r| {
                        let t = r.traces.as_ref()?;
                        Some(Trace {
                            label: r.contender.label,
                            time: &t.time,
                            values: t.error.get(k).map_or(&[][..], |v| v.as_slice()),
                        })
                    })
                    .collect(),
            })
            .collect();
        let labels: Vec<&str> = pair.iter().map(|r| r.contender.label).collect();
        out.push((
            format!(
                "{}_error.svg",
                run_stem(spec, &e.name, &labels.join("_vs_"))
            ),
            crate::figures::tracking_error_svg(
                &format!("{spec} {}: tracking error, {}", e.name, labels.join(" vs ")),
                &panels,
                ErrorScale::Milli,
            )
            .map_err(fail)?,
        ));
    }
    for r in &e.runs {
        let Some(t) = &r.traces else { continue };
        let independent = arc_variant(r.contender.controller)
            .is_some_and(|v| v.independent_metering() && r.contender.adaptation);
        if !independent {
            continue;
        }
        let panels: Vec<PressurePanel<'_>> = e
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| PressurePanel {
                cylinder: j,
                time: &t.time,
                p_head: t.p_head.get(k).map_or(&[][..], |v| v.as_slice()),
                p_rod: t.p_rod.get(k).map_or(&[][..], |v| v.as_slice()),
                p_c: e.offside_setpoint,
            })
            .collect();
        out.push((
            format!(
                "{}_pressure.svg",
                run_stem(spec, &e.name, r.contender.label)
            ),
            crate::figures::pressures_svg(
                &format!(
                    "{spec} {}: chamber pressures, {}",
                    e.name, r.contender.label
                ),
                &panels,
            )
            .map_err(fail)?,
        ));
    }
    Ok(out)
}

/// Writes the figures of every experiment and `<spec>_compare.json` into
/// `dir`; returns every file of the comparison (the CSV logs written during
/// the runs first).
pub fn write_outputs(c: &Comparison, dir: &Path) -> Result<Vec<PathBuf>, CompareError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| CompareError::Io { path, error }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut files: Vec<PathBuf> = c
        .experiments
        .iter()
        .flat_map(|e| e.runs.iter().filter_map(|r| r.log.clone()))
        .collect();
    for e in &c.experiments {
        for (name, svg) in figures(&c.spec, e)? {
            let p = dir.join(name);
            std::fs::write(&p, svg).map_err(io(&p))?;
            files.push(p);
        }
    }
    let p = dir.join(format!("{}_compare.json", c.spec));
    files.push(p.clone());
    let text = serde_json::to_string_pretty(&to_json(c, &files)).unwrap_or_default() + "\n";
    std::fs::write(&p, text).map_err(io(&p))?;
    Ok(files)
}
