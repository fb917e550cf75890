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

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use hydrac_spec::{reference, schema};

/// Runs `f::<N>(args)` with the model capacity N that holds the checked
/// spec: [`capacity`] of its joint count. Compiled controllers of fewer
/// joints run there through [`engines::Widened`].
macro_rules! dispatch {
    ($checked:expr, $f:ident, $($arg:expr),*) => {
        match $crate::load::capacity($checked.joints.len()) {
            2 => $f::<2>($($arg),*),
            4 => $f::<4>($($arg),*),
            6 => $f::<6>($($arg),*),
            _ => $f::<{ hydrac_core::MAX_DOF }>($($arg),*),
        }
    };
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

mod check_cmd;
mod compare_cmd;
pub mod engines;
mod generate_cmd;
mod inspect_cmd;
mod load;
mod mount_cmd;
mod new_cmd;
mod rig_cmd;
mod sim_cmd;
mod sweep_cmd;
mod tune_cmd;

use load::emit;
pub use load::{capacity, parse_latency};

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

/// What `hydrac generate --only` writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OnlyPart {
    /// The model functions (RNEA, Slotine–Li, M, G, x, J_h), no controllers.
    Model,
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
    /// Propose triangle mounts (pivots a, b, φ) for the spec's cylinders on
    /// revolute joints from their stroke, retracted length and joint range,
    /// and show J_h and the joint torque at supply over the range for the
    /// spec's mount and the proposal.
    Mount {
        /// The spec file (YAML).
        spec: PathBuf,
        /// Piston clearance to either end stop at the joint limits (`5 mm`).
        /// Default: 5 mm.
        #[arg(long)]
        margin: Option<String>,
        /// Print JSON (SI units).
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
        /// `model`: only the dynamics (RNEA, Slotine–Li, M, G, x, J_h), no
        /// controllers. The spec may then give only `name`, `description`,
        /// `gravity` and `joints` or `urdf`.
        #[arg(long, value_name = "PART")]
        only: Option<OnlyPart>,
        /// Also write the C ABI: the sibling crate `DIR-ffi/` (static and
        /// shared library of `extern "C"` init/reset/step functions) with
        /// its C header `include/hydrac_<name>.h` (docs/ffi.md). An existing
        /// `DIR-ffi/` is rewritten and checked without it.
        #[arg(long)]
        ffi: bool,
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
        Command::Check { spec, json } => check_cmd::check(&spec, json),
        Command::Inspect {
            spec,
            q,
            qd,
            qdd,
            json,
        } => inspect_cmd::inspect(&spec, [q, qd, qdd], json),
        Command::Mount { spec, margin, json } => mount_cmd::mount(&spec, margin.as_deref(), json),
        Command::Generate {
            spec,
            out,
            check,
            stats,
            only,
            ffi,
        } => generate_cmd::generate(&spec, out, check, stats, only == Some(OnlyPart::Model), ffi),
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
        } => sim_cmd::sim(&sim_cmd::SimArgs {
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
                emit(&reference::markdown(schema, schema::dynamics_json_schema()));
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
