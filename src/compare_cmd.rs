//! `hydrac compare`: every controller on every experiment of a spec (the
//! paper's Table 1, all joints, offside statistics, energies), optionally
//! writing CSV logs, SVG figures and the JSON into a directory.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::load::load_checked;

use hydrac_runtime::compare::{
    self, CompareError, CompareOptions, render_text, to_json, write_outputs,
};
use hydrac_runtime::sim::{SetupError, SimOptions};

/// The arguments of `hydrac compare`.
#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// The spec file (YAML).
    #[arg(default_value = "spec/manipulators/rig4.yaml")]
    pub spec: PathBuf,
    /// Print the comparison as JSON (Table 1, every run's metrics, savings).
    #[arg(long)]
    pub json: bool,
    /// Write per-run CSV logs, the figures (C1 vs C2 tracking errors, chamber
    /// pressures; SVG) and the comparison JSON into this directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Noise seed of every run. Default: each experiment's `seed`.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Integration steps per control period.
    #[arg(long, default_value_t = hydrac_runtime::sim::DEFAULT_SUBSTEPS)]
    pub substeps: u32,
    /// Which engine computes c1/c2/coupled: the shipped generated code where
    /// it was compiled from this very spec, else the direct engine.
    #[arg(long, value_enum, default_value_t = crate::engines::EngineChoice::Generated)]
    pub engine: crate::engines::EngineChoice,
    /// Sensor-to-valve latency of the simulated plant (`0`, `5 ms`,
    /// `1/300 s`). Default: the spec's `control.latency` (one control period
    /// when it gives none); `0` is the ideal timing.
    #[arg(long, value_parser = crate::load::parse_latency)]
    pub latency: Option<f64>,
    /// Simulate the true plant of this spec instead of SPEC's own, with
    /// SPEC's controllers: a model-mismatch study (same joints, same order),
    /// e.g. joint-space friction in the controller, cylinder friction in
    /// the plant.
    #[arg(long, value_name = "PLANT_SPEC")]
    pub plant: Option<PathBuf>,
}

/// The exit code of a failed comparison or sweep: 2 for an unknown
/// experiment or controller and I/O, 1 for a spec the simulator cannot set up.
pub fn error_code(e: &CompareError) -> ExitCode {
    eprintln!("error: {e}");
    match e {
        CompareError::Setup {
            error: SetupError::Experiment(hydrac_runtime::TrajectoryError::UnknownExperiment { .. }),
            ..
        }
        | CompareError::Controller(_)
        | CompareError::Io { .. }
        | CompareError::Tune(_) => ExitCode::from(2),
        CompareError::Setup { .. } => ExitCode::from(1),
    }
}

/// `hydrac compare`: exit 0, 1 for an invalid spec, 2 for usage or I/O
/// errors, 3 when a run diverged, hit an end stop or had a non-finite error.
pub fn compare(args: &CompareArgs) -> ExitCode {
    let checked = match load_checked(&args.spec) {
        Ok(c) => c,
        Err(code) => return code,
    };
    dispatch!(checked, compare_with, &checked, args)
}

fn compare_with<const N: usize>(checked: &hydrac_spec::Checked, args: &CompareArgs) -> ExitCode {
    let nominal = match hydrac_spec::model::model_with_capacity::<N>(checked) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    // The engines that build the controllers: generated code where it
    // matches the spec, the law run directly otherwise.
    let engine = crate::engines::Engines::new(args.engine, checked, &nominal);
    let plant = match &args.plant {
        Some(path) => match load_checked(path) {
            Ok(c) => Some(c),
            Err(code) => return code,
        },
        None => None,
    };
    let options = CompareOptions {
        plant,
        sim: SimOptions {
            substeps: args.substeps.max(1),
            seed: args.seed,
            latency: args.latency,
            plants: crate::engines::plants(args.engine),
            ..SimOptions::default()
        },
        keep_traces: args.out.is_some(),
        log_dir: args.out.clone(),
        ..CompareOptions::default()
    };
    if !args.json {
        eprintln!("{}", engine.describe(&options.contenders));
        eprintln!(
            "plant: {}",
            crate::engines::plant_label_of::<N>(
                args.engine,
                options.plant.as_ref().unwrap_or(checked)
            )
        );
        if let (Some(p), Some(path)) = (&options.plant, &args.plant) {
            eprintln!(
                "plant: the true plant of `{}` ({}), not `{}`'s own",
                p.spec.name.value,
                path.display(),
                checked.spec.name.value
            );
        }
    }
    let dir = checked.dir.as_path();
    // Progress on stderr, only on a terminal (and not with --json): the
    // runs' simulated time, in thousandths of a run.
    let runs = compare::runs(checked, &options) as u64;
    let bar = if !args.json && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(runs * 1000);
        if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
            "{{spinner}} comparing [{{bar:30}}] {{percent:>3}}% of {runs} runs {{elapsed_precise}} (eta {{eta}})"
        )) {
            b.set_style(style.progress_chars("=> "));
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let tick = |n: u64| bar.inc(n);
    let result = compare::compare_with_progress::<N, _>(checked, dir, &engine, &options, &tick);
    bar.finish_and_clear();
    let result = match result {
        Ok(r) => r,
        Err(e) => return error_code(&e),
    };
    let files = match &args.out {
        Some(d) => match write_outputs(&result, d) {
            Ok(f) => f,
            Err(e) => return error_code(&e),
        },
        None => Vec::new(),
    };
    if args.json {
        let mut v = to_json(&result, &files);
        if let Some(o) = v.as_object_mut() {
            o.insert("engines".into(), engine.engines_json(&options.contenders));
            if let Some(p) = &options.plant {
                o.insert("plant_spec".into(), p.spec.name.value.clone().into());
            }
        }
        crate::load::emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&v).unwrap_or_default()
        ));
    } else {
        crate::load::emit(&render_text(&result));
        for f in &files {
            crate::load::emit(&format!("wrote {}\n", f.display()));
        }
    }
    let bad = result.unhealthy();
    if bad.is_empty() {
        ExitCode::SUCCESS
    } else {
        for (exp, r) in bad {
            eprintln!(
                "error: {exp} {} did not run cleanly: {}{}",
                r.contender.label,
                r.failure
                    .as_deref()
                    .unwrap_or("end stop or non-finite error"),
                if r.end_stop_contacts > 0 {
                    format!(" ({} end-stop steps)", r.end_stop_contacts)
                } else {
                    String::new()
                }
            );
        }
        ExitCode::from(3)
    }
}
