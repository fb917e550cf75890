//! `hydrac tune`: refines the designed gains of C1 over the spec's
//! experiments on plants drawn from its uncertainty boxes (argmin's
//! Nelder–Mead, runs in parallel), prints the tuned `joint_gains` block and
//! a before/after table, and writes the tuned spec with `--out` or
//! `--in-place` (every other line of the YAML, comments included, kept).

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use hydrac_runtime::sim::SimOptions;
use hydrac_runtime::tune::{self, TuneOptions, TuneResult, joint_gains_yaml, replace_joint_gains};

use crate::compare_cmd::error_code;
use crate::load::load_checked;

/// The arguments of `hydrac tune`.
#[derive(clap::Args, Debug)]
#[command(after_long_help = NOT_SHARDED)]
pub struct TuneArgs {
    /// The spec file (YAML).
    #[arg(default_value = "spec/manipulators/rig4.yaml")]
    pub spec: PathBuf,
    /// Nelder–Mead iterations at most (each costs one or a few evaluations
    /// of every experiment on every plant).
    #[arg(long, default_value_t = 120)]
    pub budget: u64,
    /// Plants to tune on: the true plant plus plants drawn in the
    /// uncertainty boxes as `hydrac sweep` draws them.
    #[arg(long, default_value_t = 3)]
    pub plants: usize,
    /// Base seed of the drawn plants and their noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Sensor-to-valve latency (`0`, `5 ms`). Default: the spec's.
    #[arg(long, value_parser = crate::load::parse_latency)]
    pub latency: Option<f64>,
    /// Write the tuned spec here (the spec with its `controller.joint_gains`
    /// replaced).
    #[arg(long, value_name = "FILE", conflicts_with = "in_place")]
    pub out: Option<PathBuf>,
    /// Replace `controller.joint_gains` in the spec file itself.
    #[arg(long)]
    pub in_place: bool,
    /// Which plant the candidate gains are simulated on: the shipped
    /// generated plant where one was traced for this spec's plant (any
    /// drawn parameters are its inputs), else the direct one.
    #[arg(long, value_enum, default_value_t = crate::engines::EngineChoice::Generated)]
    pub plant: crate::engines::EngineChoice,
}

/// Why `hydrac tune` has no `--shard` (its `--help`).
const NOT_SHARDED: &str = "\
Not shardable (unlike `hydrac sweep --shard K/N`): Nelder-Mead is sequential,
each iteration's candidate gains come from the costs of the previous
iteration's, and one cost evaluation is only plants x experiments
simulations (a few to a few dozen), which this command already runs in
parallel on every core. A batch engine would need one scheduling round trip
per iteration (up to --budget of them), costing more than it saves. To use
many machines, run independent tunes (different --seed or --plants) as array
tasks and compare their tuned specs with `hydrac sweep`.";

/// `hydrac tune`: exit 0, 1 for an invalid spec, 2 for usage or I/O errors.
pub fn tune(args: &TuneArgs) -> ExitCode {
    let checked = match load_checked(&args.spec) {
        Ok(c) => c,
        Err(code) => return code,
    };
    dispatch!(checked, tune_with, &checked, args)
}

fn tune_with<const N: usize>(checked: &hydrac_spec::Checked, args: &TuneArgs) -> ExitCode {
    let nominal = match hydrac_spec::model::model_with_capacity::<N>(checked) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let options = TuneOptions {
        budget: args.budget,
        plants: args.plants.max(1),
        seed: args.seed,
        sim: SimOptions {
            latency: args.latency,
            plants: crate::engines::plants(args.plant),
            ..SimOptions::default()
        },
    };
    eprintln!(
        "tuning C1 of `{}`: {} plants × every experiment per evaluation, at most {} Nelder–Mead iterations (direct engine; plant: {})",
        checked.spec.name.value,
        options.plants,
        options.budget,
        crate::engines::plant_label_of::<N>(args.plant, checked)
    );
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new_spinner();
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{spinner} {msg} {elapsed_precise}")
        {
            b.set_style(style);
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let progress = |n: usize, best: f64| {
        bar.set_message(format!("{n} evaluations, best cost {best:.4}"));
        bar.tick();
    };
    let dir = checked.dir.as_path();
    let result = tune::tune::<N>(checked, dir, &nominal, &options, &progress);
    bar.finish_and_clear();
    let result = match result {
        Ok(r) => r,
        Err(e) => return error_code(&e),
    };
    let prismatic: Vec<bool> = checked
        .joints
        .iter()
        .map(|j| j.kind.value == hydrac_spec::schema::JointKind::Prismatic)
        .collect();
    let block = joint_gains_yaml(&result, &prismatic);
    crate::load::emit(&report(&result, &block));
    let target = if args.in_place {
        Some(args.spec.clone())
    } else {
        args.out.clone()
    };
    if let Some(path) = target {
        let text = match std::fs::read_to_string(&args.spec) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("error: cannot read {}: {e}", args.spec.display());
                return ExitCode::from(2);
            }
        };
        let Some(tuned) = replace_joint_gains(&text, &block) else {
            eprintln!(
                "error: {} has no top-level `controller:` section to put the gains in",
                args.spec.display()
            );
            return ExitCode::from(2);
        };
        if let Err(e) = std::fs::write(&path, tuned) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(2);
        }
        eprintln!("wrote {}", path.display());
    }
    ExitCode::SUCCESS
}

fn report(r: &TuneResult, block: &str) -> String {
    let mut s = format!(
        "cost {:.4} → {:.4} ({} evaluations, {} iterations, {:.1} s wall)\n\n",
        r.cost_before, r.cost_after, r.evaluations, r.iterations, r.wall_time
    );
    s.push_str("true plant, before → after (e_max in mrad or mm, ITAE in rad·s² or m·s²)\n");
    s.push_str(&format!(
        "{:<10} {:<14} {:>9} {:>9} {:>10} {:>10}\n",
        "experiment", "joint", "e_max", "tuned", "ITAE", "tuned"
    ));
    for o in &r.outcomes {
        s.push_str(&format!(
            "{:<10} {:<14} {:>9.3} {:>9.3} {:>10.5} {:>10.5}{}\n",
            o.experiment,
            o.joint,
            o.before.e_max * 1e3,
            o.after.e_max * 1e3,
            o.before.itae,
            o.after.itae,
            if o.moves { "" } else { "  (held)" }
        ));
    }
    s.push_str("\ntuned controller.joint_gains (apply with --out FILE or --in-place):\n");
    s.push_str(block);
    s
}
