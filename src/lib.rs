//! The `hydrac` command line: check a manipulator spec, inspect its dynamics
//! at a pose, generate its compiled crate, simulate an experiment, compare
//! and sweep the controllers, run the rig or its emulator, scaffold a new
//! manipulator crate, print the language's schema. Exit codes: 0 valid, 1
//! invalid spec, 2 usage or I/O error, 3 a simulation that diverged, 4 a rig
//! fault (`hydrac rig`: the safe state was entered).
//!
//! As a library it is that CLI for a user's own crate: [`main_with`] runs
//! it with extra compiled-in controllers ([`engines::Compiled`], from
//! `hydrac_macros::controller!`), which `sim`, `compare`, `sweep` and `rig`
//! use in place of the direct engine whenever their fingerprint matches
//! the spec (`hydrac new` scaffolds such a crate).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use serde_json::json;

use hydrac_spec::{reference, schema, summary};

/// Runs `f::<N>(args)` with the model capacity N that holds the checked
/// spec: [`capacity`] of its joint count. Compiled controllers of fewer
/// joints run there through [`engines::Widened`].
macro_rules! dispatch {
    ($checked:expr, $f:ident, $($arg:expr),*) => {
        match $crate::capacity($checked.joints.len()) {
            2 => $f::<2>($($arg),*),
            4 => $f::<4>($($arg),*),
            6 => $f::<6>($($arg),*),
            _ => $f::<{ hydrac_core::MAX_DOF }>($($arg),*),
        }
    };
}

/// The model capacity the commands run a spec of `joints` joints at: the
/// smallest of 2, 4, 6, 12 that holds them (12 beyond, where loading the
/// model reports the excess).
pub fn capacity(joints: usize) -> usize {
    match joints {
        0..=2 => 2,
        3..=4 => 4,
        5..=6 => 6,
        _ => hydrac_core::MAX_DOF,
    }
}

/// The `engine:` line `hydrac compare` prints for this spec under
/// `choice` (which engine runs each contender), found the way the commands
/// find it: at the spec's [`capacity`], among the shipped and the
/// [`engines::register`]ed compiled controllers.
pub fn compare_engines(
    checked: &hydrac_spec::Checked,
    choice: engines::EngineChoice,
) -> Result<String, hydrac_spec::model::FromSpecError> {
    fn at<const N: usize>(
        checked: &hydrac_spec::Checked,
        choice: engines::EngineChoice,
    ) -> Result<String, hydrac_spec::model::FromSpecError> {
        let nominal = hydrac_spec::model::model_with_capacity::<N>(checked)?;
        let contenders = hydrac_runtime::compare::CompareOptions::default().contenders;
        Ok(engines::Engines::new(choice, checked, &nominal).describe(&contenders))
    }
    dispatch!(checked, at, checked, choice)
}

mod compare_cmd;
pub mod engines;
mod new_cmd;
mod rig_cmd;
mod sweep_cmd;
mod tune_cmd;

#[derive(Parser)]
#[command(
    name = "hydrac",
    version,
    about = "Compiler for hydraulic manipulator controllers"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a manipulator spec and print an engineering summary.
    Check {
        /// The spec file (YAML).
        spec: PathBuf,
        /// Print the summary and diagnostics as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate the model at one pose: cylinder lengths x, J_h, chamber
    /// volumes, M(q), C(q,q̇)·q̇, G(q) and the RNEA torque.
    Inspect {
        /// The spec file (YAML).
        spec: PathBuf,
        /// Joint positions, comma-separated in joint order; units allowed
        /// (`"20 deg, -0.3, 0.1 m"`). Default: mid-range.
        #[arg(long, allow_hyphen_values = true)]
        q: Option<String>,
        /// Joint velocities (rad/s or m/s; units allowed). Default: 0.
        #[arg(long, allow_hyphen_values = true)]
        qd: Option<String>,
        /// Joint accelerations (rad/s² or m/s²; units allowed). Default: 0.
        #[arg(long, allow_hyphen_values = true)]
        qdd: Option<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Compile a spec's model functions (RNEA, Slotine–Li, M, G, x, J_h)
    /// and controllers (C1, C2, coupled) into a `no_std` crate,
    /// `generated/<name>/` by default.
    Generate {
        /// The spec file (YAML).
        spec: PathBuf,
        /// Directory of the generated crate. Default: `generated/<spec name>`.
        /// Outside this hydrac checkout the crate is stand-alone: it
        /// depends on this checkout's `core/` by absolute path and builds
        /// there with `cargo build`.
        #[arg(short = 'o', long = "out", value_name = "DIR")]
        out: Option<PathBuf>,
        /// Write nothing; exit 1 when the crate in DIR differs from what
        /// would be generated.
        #[arg(long)]
        check: bool,
        /// Print operation counts per function: as traced (the direct
        /// engine), after folding, after folding + CSE + DCE (emitted).
        #[arg(long)]
        stats: bool,
    },
    /// Simulate an experiment of the spec with a controller against the true
    /// plant and print the metrics (per joint e_max, ITAE, RMS; energies).
    Sim {
        /// The spec file (YAML).
        spec: PathBuf,
        /// The experiment to run (e.g. `set1`); the spec's `experiments`.
        #[arg(long)]
        experiment: Option<String>,
        /// The controller (`pid`).
        #[arg(long, default_value = "pid")]
        controller: String,
        /// Write the CSV log, the figures (SVG) and the metrics (JSON) into
        /// this directory (created if missing). Without it nothing is written.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print the metrics as JSON, keyed by experiment, controller and joint.
        #[arg(long)]
        json: bool,
        /// Noise seed. Default: the experiment's `seed`.
        #[arg(long)]
        seed: Option<u64>,
        /// Integration steps per control period.
        #[arg(long, default_value_t = hydrac_runtime::sim::DEFAULT_SUBSTEPS)]
        substeps: u32,
        /// Which engine computes c1/c2/coupled: the shipped generated code
        /// where it was compiled from this very spec, else the direct engine.
        #[arg(long, value_enum, default_value_t = engines::EngineChoice::Generated)]
        engine: engines::EngineChoice,
        /// Sensor-to-valve latency of the simulated plant (`0`, `5 ms`,
        /// `1/300 s`). Default: the spec's `control.latency` (one control
        /// period when it gives none); `0` is the ideal timing.
        #[arg(long, value_parser = parse_latency)]
        latency: Option<f64>,
    },
    /// Run every controller (pid, c1, c2, coupled, c1 without adaptation) on
    /// every experiment of a spec: the paper's Table 1 for the first joint,
    /// all joints, offside-pressure statistics and energies.
    Compare(compare_cmd::CompareArgs),
    /// Monte-Carlo over plants drawn inside the spec's uncertainty bounds:
    /// e_max/ITAE distributions per controller, flagged (diverging) runs.
    Sweep(sweep_cmd::SweepArgs),
    /// Refine C1's gains from the design rule by Nelder–Mead over the
    /// experiments on plants drawn from the uncertainty boxes (ITAE, e_max,
    /// chatter and offside penalties); writes the tuned `joint_gains`.
    Tune(tune_cmd::TuneArgs),
    /// Run a controller on the rig over CAN (SocketCAN, or `--iface mem`
    /// for the emulator in-process): deadline loop, safety, CSV + candump
    /// logs. Exit 4 when a fault put the rig into the safe state.
    Rig(rig_cmd::RigArgs),
    /// Emulate the rig: the simulated true plant behind the spec's CAN map,
    /// in real time on a CAN interface (e.g. vcan0).
    Emulate(rig_cmd::EmulateArgs),
    /// Scaffold a new manipulator: `<dir>/<name>.yaml` (a valid two-joint
    /// arm to edit) and a crate that compiles its controllers with
    /// `hydrac_macros::controller!` and runs them behind this CLI.
    New(new_cmd::NewArgs),
    /// Print the JSON Schema of the spec language (for editors).
    Schema {
        /// Print the Markdown reference (docs/spec-reference.md) instead.
        #[arg(long)]
        markdown: bool,
    },
}

/// Runs the `hydrac` command line on the process arguments, with `compiled`
/// controllers offered besides the shipped generated ones (see
/// [`engines::Compiled`]); returns the exit code.
pub fn main_with(compiled: Vec<engines::Compiled>) -> ExitCode {
    engines::register(compiled);
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli.command {
        Command::Check { spec, json } => check(&spec, json),
        Command::Inspect {
            spec,
            q,
            qd,
            qdd,
            json,
        } => inspect(&spec, [q, qd, qdd], json),
        Command::Generate {
            spec,
            out,
            check,
            stats,
        } => generate(&spec, out, check, stats),
        Command::Sim {
            spec,
            experiment,
            controller,
            out,
            json,
            seed,
            substeps,
            engine,
            latency,
        } => sim(&SimArgs {
            spec,
            experiment,
            controller,
            out,
            json,
            seed,
            substeps,
            engine,
            latency,
        }),
        Command::Compare(args) => compare_cmd::compare(&args),
        Command::New(args) => new_cmd::new(&args),
        Command::Sweep(args) => sweep_cmd::sweep(&args),
        Command::Tune(args) => tune_cmd::tune(&args),
        Command::Rig(args) => rig_cmd::rig(&args),
        Command::Emulate(args) => rig_cmd::emulate(&args),
        Command::Schema { markdown } => {
            let schema = schema::json_schema();
            if markdown {
                emit(&reference::markdown(schema));
            } else {
                emit(&format!(
                    "{}\n",
                    serde_json::to_string_pretty(schema).unwrap_or_default()
                ));
            }
            ExitCode::SUCCESS
        }
    }
}

fn check(path: &std::path::Path, as_json: bool) -> ExitCode {
    let outcome = match hydrac_spec::load(path) {
        Ok(o) => o,
        Err(e) => {
            if as_json {
                emit(&format!("{}\n", json!({ "valid": false, "io_error": e })));
            } else {
                eprintln!("error: {e}");
            }
            return ExitCode::from(2);
        }
    };
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    match &outcome.result {
        Ok(checked) => {
            let rows = summary::summarize(checked);
            if as_json {
                let out = json!({
                    "valid": true,
                    "name": checked.spec.name.value,
                    "diagnostics": checked.warnings.to_json(&outcome.sources),
                    "joints": summary::to_json(&rows),
                });
                emit(&format!(
                    "{}\n",
                    serde_json::to_string_pretty(&out).unwrap_or_default()
                ));
            } else {
                if !checked.warnings.items.is_empty() {
                    eprint!("{}", checked.warnings.render_with(&outcome.sources, color));
                }
                emit(&summary::render(checked, &rows));
                emit(&format!("\n{}: valid\n", path.display()));
            }
            ExitCode::SUCCESS
        }
        Err(diags) => {
            if as_json {
                let out = json!({ "valid": false, "diagnostics": diags.to_json(&outcome.sources) });
                emit(&format!(
                    "{}\n",
                    serde_json::to_string_pretty(&out).unwrap_or_default()
                ));
            } else {
                eprint!("{}", diags.render_with(&outcome.sources, color));
            }
            ExitCode::from(1)
        }
    }
}

/// Loads and checks a spec and builds its nominal model. On failure the
/// diagnostics are printed and the exit code returned: 2 for I/O errors, 1
/// for an invalid spec.
fn load_model(
    path: &std::path::Path,
) -> Result<(hydrac_spec::Checked, hydrac_core::model::Model), ExitCode> {
    let checked = load_checked(path)?;
    let model = hydrac_spec::model::model_from_checked(&checked).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(1)
    })?;
    Ok((checked, model))
}

/// `hydrac inspect`: exit 0, 1 for an invalid spec, 2 for I/O or argument errors.
fn inspect(path: &std::path::Path, lists: [Option<String>; 3], as_json: bool) -> ExitCode {
    use hydrac_spec::model::{JointQuantity, parse_joint_values};
    let (checked, model) = match load_model(path) {
        Ok(loaded) => loaded,
        Err(code) => return code,
    };
    let checked = &checked;
    let kinds: Vec<_> = checked.joints.iter().map(|j| j.kind.value).collect();
    let mut values: Vec<Vec<f64>> = Vec::new();
    let what = [
        ("--q", JointQuantity::Position),
        ("--qd", JointQuantity::Velocity),
        ("--qdd", JointQuantity::Acceleration),
    ];
    for (list, (flag, quantity)) in lists.iter().zip(what) {
        let v = match list {
            Some(text) => match parse_joint_values(text, &kinds, quantity) {
                Ok(v) => v,
                Err(e) => {
                    eprintln!("error: {flag}: {e}");
                    return ExitCode::from(2);
                }
            },
            None if quantity == JointQuantity::Position => {
                model.mid_range()[..model.dof()].to_vec()
            }
            None => vec![0.0; model.dof()],
        };
        values.push(v);
    }
    let r = summary::inspect(checked, &model, &values[0], &values[1], &values[2]);
    let name = &checked.spec.name.value;
    if as_json {
        let out = summary::inspection_json(name, &r);
        emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&out).unwrap_or_default()
        ));
    } else {
        emit(&summary::render_inspection(name, &r));
    }
    ExitCode::SUCCESS
}

/// Where a crate written to `dir` finds hydrac-core (which is not
/// published), so it builds where it is written: inside this checkout of
/// hydrac a workspace member with a relative path (`generated/<name>/`
/// reads `../../core`, wherever the checkout is), elsewhere stand-alone
/// with this checkout's `core/` by its absolute path. `(path, inside)`.
fn core_path_for(dir: &std::path::Path) -> (String, bool) {
    use std::path::{Component, Path};
    // `p` absolute, its longest existing ancestor resolved (symlinks), the
    // rest (what is to be created) with `.` and `..` applied.
    fn resolved(p: &Path) -> PathBuf {
        let p = std::env::current_dir().map_or_else(|_| p.to_path_buf(), |cwd| cwd.join(p));
        let mut base = p.as_path();
        let mut rest = Vec::new();
        let mut out = loop {
            if let Ok(c) = base.canonicalize() {
                break c;
            }
            match (base.parent(), base.file_name()) {
                (Some(parent), Some(name)) => {
                    rest.push(name.to_os_string());
                    base = parent;
                }
                _ => break p.clone(),
            }
        };
        for name in rest.iter().rev() {
            match Path::new(name).components().next() {
                Some(Component::ParentDir) => {
                    out.pop();
                }
                Some(Component::CurDir) | None => {}
                Some(_) => out.push(name),
            }
        }
        out
    }
    let root = resolved(Path::new(env!("CARGO_MANIFEST_DIR")));
    let dir = resolved(dir);
    match dir.strip_prefix(&root) {
        Ok(inside) => (
            format!("{}core", "../".repeat(inside.components().count())),
            true,
        ),
        Err(_) => (
            root.join("core").to_string_lossy().replace('\\', "/"),
            false,
        ),
    }
}

/// `hydrac generate`: exit 0, 1 for an invalid spec or (with `--check`) a
/// stale crate, 2 for I/O errors.
fn generate(path: &std::path::Path, out: Option<PathBuf>, check: bool, stats: bool) -> ExitCode {
    use hydrac_codegen::krate::{Home, stats_all};
    use hydrac_codegen::{CrateInput, generate_crate};
    let checked = match load_checked(path) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let g = match hydrac_spec::controller_params::generator_input(&checked) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let model = &g.model;
    let name = g.name.as_str();
    let default_dir = PathBuf::from("generated").join(name);
    let dir = out.unwrap_or_else(|| default_dir.clone());
    // The command as a user in this directory would type it, so the header
    // does not depend on how the path was spelled.
    let mut spec_arg = path.to_path_buf();
    if let Ok(cwd) = std::env::current_dir()
        && let Ok(rel) = path.strip_prefix(&cwd)
    {
        spec_arg = rel.to_path_buf();
    }
    let slash = |p: &std::path::Path| {
        let mut s = String::new();
        for c in p.components() {
            match c {
                std::path::Component::CurDir => {}
                std::path::Component::RootDir => s.push('/'),
                c => {
                    if !s.is_empty() && !s.ends_with('/') {
                        s.push('/');
                    }
                    s.push_str(&c.as_os_str().to_string_lossy());
                }
            }
        }
        s
    };
    let mut command = format!("hydrac generate {}", slash(&spec_arg));
    if slash(&dir) != slash(&default_dir) {
        command.push_str(&format!(" -o {}", slash(&dir)));
    }
    let (core, inside) = core_path_for(&dir);
    let input = CrateInput {
        name,
        description: g.description.as_deref(),
        command: &command,
        joints: &g.joints,
        controllers: &g.controllers,
        home: if inside {
            Home::Workspace { core: &core }
        } else {
            Home::Standalone { core: &core }
        },
    };
    let krate = match generate_crate(model, &input) {
        Ok(k) => k,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    if stats {
        let rows = match stats_all(model) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
        let mut text = format!(
            "{name}: operations per function (traced = direct engine; folded = constants \
             folded, snapped, simplified, no CSE; emitted = folded + CSE + DCE)\n\
             {:<20} {:>7} {:>7} {:>7} | emitted: {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}\n",
            "function", "traced", "folded", "emitted", "add", "mul", "div", "sqrt", "trig", "other"
        );
        let row = |name: &str,
                   traced: hydrac_codegen::OpCounts,
                   folded: hydrac_codegen::OpCounts,
                   e: hydrac_codegen::OpCounts| {
            format!(
                "{:<20} {:>7} {:>7} {:>7} |          {:>5} {:>5} {:>5} {:>5} {:>5} {:>5}\n",
                name,
                traced.total(),
                folded.total(),
                e.total(),
                e.add,
                e.mul,
                e.div,
                e.sqrt,
                e.trig,
                e.other
            )
        };
        for r in &rows {
            text.push_str(&row(r.function.name(), r.traced, r.folded, r.emitted));
        }
        let crows = match hydrac_codegen::krate::controller_stats_all(model, &g.controllers) {
            Ok(r) => r,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(1);
            }
        };
        for r in &crows {
            let name = format!("{}::{}", r.variant.name(), r.function.name());
            text.push_str(&row(&name, r.traced, r.folded, r.emitted));
        }
        let snapped: usize = rows.iter().map(|r| r.snapped).sum::<usize>()
            + crows.iter().map(|r| r.snapped).sum::<usize>();
        text.push_str(&format!(
            "constants snapped to 0 or ±1 (|c| or |c ∓ 1| < 1e-15): {snapped}\n"
        ));
        emit(&text);
    }
    if check {
        let stale: Vec<&str> = krate
            .files
            .iter()
            .filter(|f| {
                std::fs::read_to_string(dir.join(f.path)).ok().as_deref() != Some(&f.contents)
            })
            .map(|f| f.path)
            .collect();
        if stale.is_empty() {
            emit(&format!("{}: up to date\n", dir.display()));
            return ExitCode::SUCCESS;
        }
        eprintln!(
            "error: {} is stale ({} differ): run `{command}` and commit",
            dir.display(),
            stale.join(", ")
        );
        return ExitCode::from(1);
    }
    for f in &krate.files {
        let target = dir.join(f.path);
        if std::fs::read_to_string(&target).ok().as_deref() == Some(&f.contents) {
            continue;
        }
        let written = target
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| std::fs::write(&target, &f.contents));
        if let Err(e) = written {
            eprintln!("error: cannot write {}: {e}", target.display());
            return ExitCode::from(2);
        }
    }
    emit(&format!(
        "wrote {} (crate {}, {} model functions, {} controllers)\n",
        dir.display(),
        krate.package,
        krate.functions.len(),
        krate.controllers.len()
    ));
    ExitCode::SUCCESS
}

/// The arguments of `hydrac sim`.
struct SimArgs {
    spec: PathBuf,
    experiment: Option<String>,
    controller: String,
    out: Option<PathBuf>,
    json: bool,
    seed: Option<u64>,
    substeps: u32,
    engine: engines::EngineChoice,
    latency: Option<f64>,
}

/// A `--latency` value: a time with its unit (`5 ms`, `1/300 s`) or a bare
/// number in seconds, at least 0.
pub fn parse_latency(text: &str) -> Result<f64, String> {
    let q = hydrac_spec::units::parse_quantity(text).map_err(|e| e.to_string())?;
    if let Some(d) = q.dim
        && d != hydrac_spec::units::Dimension::TIME
    {
        return Err(format!("`{text}` is not a time (write e.g. `5 ms` or `0`)"));
    }
    if !(q.si.is_finite() && q.si >= 0.0) {
        return Err(format!("latency `{text}` must be a time ≥ 0"));
    }
    Ok(q.si)
}

/// `hydrac sim`: exit 0, 1 for an invalid spec, 2 for usage or I/O errors
/// (unknown experiment or controller included), 3 when the run diverged
/// (the log written so far is flushed).
fn sim(args: &SimArgs) -> ExitCode {
    let checked = match load_checked(&args.spec) {
        Ok(c) => c,
        Err(code) => return code,
    };
    dispatch!(checked, sim_with, &checked, args)
}

/// Loads and checks a spec; prints the diagnostics and returns the exit code
/// on failure (2 for I/O, 1 for an invalid spec).
fn load_checked(path: &std::path::Path) -> Result<hydrac_spec::Checked, ExitCode> {
    let outcome = hydrac_spec::load(path).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })?;
    match outcome.result {
        Ok(c) => Ok(c),
        Err(diags) => {
            let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
            eprint!("{}", diags.render_with(&outcome.sources, color));
            Err(ExitCode::from(1))
        }
    }
}

/// Says that `name` is no controller and lists those there are; exit 2.
fn unknown_controller(name: &str) -> ExitCode {
    eprintln!(
        "error: no controller `{name}`; available: {}",
        hydrac_runtime::controllers::CONTROLLERS.join(", ")
    );
    ExitCode::from(2)
}

fn sim_with<const N: usize>(checked: &hydrac_spec::Checked, args: &SimArgs) -> ExitCode {
    use hydrac_runtime::report::{RunInfo, figures, metrics_json, summary_table};
    use hydrac_runtime::sim::{Progress, SetupError, SimError, SimOptions, SimSetup, simulate};
    use hydrac_runtime::sim_log::{CsvLog, Traces};

    let names: Vec<&str> = checked
        .spec
        .experiments
        .iter()
        .map(|(k, _)| k.value.as_str())
        .collect();
    let Some(experiment) = args.experiment.as_deref() else {
        eprintln!(
            "error: name the experiment with --experiment; the spec defines: {}",
            if names.is_empty() {
                "none".to_string()
            } else {
                names.join(", ")
            }
        );
        return ExitCode::from(2);
    };
    let dir = checked.dir.as_path();
    let setup = match SimSetup::<N>::from_checked(checked, experiment, dir) {
        Ok(s) => s,
        Err(
            e @ SetupError::Experiment(hydrac_runtime::TrajectoryError::UnknownExperiment {
                ..
            }),
        ) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let built = engines::build_named::<N>(args.engine, &args.controller, checked, &setup.nominal);
    let (mut controller, engine) = match built {
        Ok(c) => c,
        Err(_) => return unknown_controller(&args.controller),
    };
    // Which engine runs the controller: on stderr, in the JSON with --json.
    if !args.json {
        eprintln!("engine: {engine}");
    }
    let stem = format!(
        "{}_{experiment}_{}",
        checked.spec.name.value, args.controller
    );
    let csv_path = args.out.as_ref().map(|d| d.join(format!("{stem}.csv")));
    let log = match &csv_path {
        Some(path) => {
            let made = args
                .out
                .as_ref()
                .map_or(Ok(()), std::fs::create_dir_all)
                .and_then(|()| std::fs::File::create(path))
                .and_then(|f| CsvLog::new(f, &setup.joint_names(), Default::default()));
            match made {
                Ok(l) => Some(l),
                Err(e) => {
                    eprintln!("error: cannot write {}: {e}", path.display());
                    return ExitCode::from(2);
                }
            }
        }
        None => None,
    };
    let bar = if !args.json && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(1000);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{spinner} simulating [{bar:40}] {percent:>3}% {elapsed_precise} (eta {eta})",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut last = u64::MAX;
    let progress = Progress(|f: f64| {
        let pos = (f * 1000.0) as u64;
        if pos != last {
            last = pos;
            bar.set_position(pos);
        }
    });
    let mut observers = (Traces::default(), (progress, log));
    let options = SimOptions {
        substeps: args.substeps.max(1),
        seed: args.seed,
        latency: args.latency,
        ..SimOptions::default()
    };
    let started = std::time::Instant::now();
    let result = simulate(&setup, &mut *controller, &options, &mut observers);
    let wall = started.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let (report, failure) = match result {
        Ok(r) => (r, None),
        Err(e @ SimError::Diverged { .. }) => {
            let msg = e.to_string();
            let SimError::Diverged { report, .. } = e else {
                unreachable!()
            };
            (*report, Some(msg))
        }
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let info = RunInfo {
        spec: &checked.spec.name.value,
        experiment,
        controller: &args.controller,
        joints: setup.joint_names(),
        prismatic: setup.prismatic.clone(),
        control_rate: setup.control_rate,
        latency: args.latency.unwrap_or(setup.latency),
        step: report.step,
        substeps: options.substeps,
        seed: args.seed.unwrap_or(setup.experiment.seed),
        wall_time: wall,
        end_stop_contacts: report.end_stop_contacts,
        failure: failure.clone(),
    };
    let mut json = metrics_json(&info, &report.metrics);
    if let Some(o) = json.as_object_mut() {
        o.insert("engine".into(), serde_json::Value::String(engine));
    }
    let mut written = Vec::new();
    if let Some(dir) = &args.out {
        let p_c = checked.spec.controller.offside_pressure.si;
        let mut files = vec![(
            dir.join(format!("{stem}.json")),
            serde_json::to_string_pretty(&json).unwrap_or_default() + "\n",
        )];
        match figures(&info, &observers.0, p_c) {
            Ok((errors, pressures)) => {
                files.push((dir.join(format!("{stem}_error.svg")), errors));
                files.push((dir.join(format!("{stem}_pressure.svg")), pressures));
            }
            Err(e) => eprintln!("warning: {e}"),
        }
        for (path, text) in files {
            if let Err(e) = std::fs::write(&path, text) {
                eprintln!("error: cannot write {}: {e}", path.display());
                return ExitCode::from(2);
            }
            written.push(path);
        }
        if let Some(p) = &csv_path {
            written.insert(0, p.clone());
        }
    }
    if args.json {
        emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&json).unwrap_or_default()
        ));
    } else {
        emit(&summary_table(&info, &report.metrics));
        for p in &written {
            emit(&format!("wrote {}\n", p.display()));
        }
    }
    match failure {
        Some(f) => {
            eprintln!("error: {f}");
            if let Some(p) = &csv_path {
                eprintln!("the log up to the failure is in {}", p.display());
            }
            ExitCode::from(3)
        }
        None => ExitCode::SUCCESS,
    }
}

/// Writes to stdout; a closed pipe (`hydrac schema | head`) is not an error.
fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}
