//! `hydrac sweep`: Monte-Carlo over plants drawn inside the spec's
//! uncertainty bounds, every controller on every experiment, in parallel,
//! with a progress bar (stderr, hidden when not a terminal or with `--json`).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use hydrac_runtime::controllers::{CONTENDERS, contender};
use hydrac_runtime::sim::SimOptions;
use hydrac_runtime::sweep::{self, SweepOptions, render_text, simulations, to_json};

use crate::compare_cmd::error_code;
use crate::load::load_checked;

/// The arguments of `hydrac sweep`.
#[derive(clap::Args, Debug)]
pub struct SweepArgs {
    /// The spec file (YAML).
    #[arg(default_value = "spec/manipulators/rig4.yaml")]
    pub spec: PathBuf,
    /// Number of plants to draw.
    #[arg(long, default_value_t = 10)]
    pub runs: usize,
    /// Base seed: run k uses seed S + k (`--runs 1 --seed S+k` repeats it).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Controllers, comma-separated (pid, c1, c2, coupled, c1_noadapt).
    /// Default: all.
    #[arg(long, value_delimiter = ',')]
    pub controllers: Vec<String>,
    /// Print the distributions, flags and drawn plants as JSON.
    #[arg(long)]
    pub json: bool,
    /// Integration steps per control period.
    #[arg(long, default_value_t = hydrac_runtime::sim::DEFAULT_SUBSTEPS)]
    pub substeps: u32,
    /// Which engine computes c1/c2/coupled: the shipped generated code where
    /// it was compiled from this very spec, else the direct engine.
    #[arg(long, value_enum, default_value_t = crate::engines::EngineChoice::Generated)]
    pub engine: crate::engines::EngineChoice,
    /// Sensor-to-valve latency of the simulated plants (`0`, `5 ms`,
    /// `1/300 s`). Default: the spec's `control.latency` (one control period
    /// when it gives none); `0` is the ideal timing.
    #[arg(long, value_parser = crate::load::parse_latency)]
    pub latency: Option<f64>,
}

/// `hydrac sweep`: exit 0, 1 for an invalid spec, 2 for usage or I/O
/// errors, 3 when a run diverged, hit an end stop or had a non-finite error.
pub fn sweep(args: &SweepArgs) -> ExitCode {
    let checked = match load_checked(&args.spec) {
        Ok(c) => c,
        Err(code) => return code,
    };
    dispatch!(checked, sweep_with, &checked, args)
}

fn sweep_with<const N: usize>(checked: &hydrac_spec::Checked, args: &SweepArgs) -> ExitCode {
    let mut contenders = Vec::new();
    for name in &args.controllers {
        match contender(name.trim()) {
            Some(c) => contenders.push(c),
            None => {
                let all: Vec<&str> = CONTENDERS.iter().map(|c| c.label).collect();
                eprintln!(
                    "error: no controller `{name}`; available: {}",
                    all.join(", ")
                );
                return ExitCode::from(2);
            }
        }
    }
    if contenders.is_empty() {
        contenders = CONTENDERS.to_vec();
    }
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
    let options = SweepOptions {
        runs: args.runs,
        seed: args.seed,
        experiments: Vec::new(),
        contenders,
        sim: SimOptions {
            substeps: args.substeps.max(1),
            latency: args.latency,
            ..SimOptions::default()
        },
    };
    if !args.json {
        eprintln!("{}", engine.describe(&options.contenders));
    }
    let total = simulations(checked, &options) as u64;
    let bar = if !args.json && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(total);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{spinner} sweeping [{bar:40}] {pos}/{len} runs {elapsed_precise} (eta {eta})",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let dir = checked.dir.as_path();
    let tick = || bar.inc(1);
    let result = sweep::sweep::<N, _>(checked, dir, &engine, &options, &tick);
    bar.finish_and_clear();
    let result = match result {
        Ok(r) => r,
        Err(e) => return error_code(&e),
    };
    if args.json {
        crate::load::emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&{
                let mut v = to_json(&result);
                if let Some(o) = v.as_object_mut() {
                    o.insert("engines".into(), engine.engines_json(&options.contenders));
                }
                v
            })
            .unwrap_or_default()
        ));
    } else {
        crate::load::emit(&render_text(&result));
    }
    let flags = result.flags();
    if flags.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!(
            "error: {} simulations diverged, hit an end stop or had a non-finite error",
            flags.len()
        );
        ExitCode::from(3)
    }
}
