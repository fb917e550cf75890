//! `hydrac sweep`: Monte-Carlo over plants drawn inside the spec's
//! uncertainty bounds, every controller on every experiment, in parallel,
//! with a progress bar (stderr, hidden when not a terminal or with `--json`).
//!
//! Sharded (`--shard K/N --out DIR`, or K from a batch engine's
//! environment): only the shard's block of runs, written as a shard file;
//! `hydrac sweep merge DIR...` checks the files and prints the report of
//! the unsharded sweep. Both paths build one `Sweep` from per-run results
//! and print it with [`report`].

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::ValueEnum;
use serde_json::{Value, json};

use hydrac_runtime::controllers::{CONTENDERS, contender};
use hydrac_runtime::sim::SimOptions;
use hydrac_runtime::sweep::shard::{self, ShardFile};
use hydrac_runtime::sweep::{self, Sweep, SweepOptions, render_text, simulations, to_json};

use crate::compare_cmd::error_code;
use crate::load::load_checked;

/// The arguments of `hydrac sweep`.
#[derive(clap::Args, Debug)]
#[command(
    args_conflicts_with_subcommands = true,
    after_long_help = SHARD_HELP
)]
pub struct SweepArgs {
    /// `merge`: the report of a sharded sweep from its shard files.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// The spec file (YAML). (A spec file named `merge` is `./merge`.)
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
    /// Experiments, comma-separated (the spec's `experiments`). Default: all.
    #[arg(long, value_delimiter = ',')]
    pub experiments: Vec<String>,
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
    /// Run only shard K of N (0-based K < N): the runs ⌊K·R/N⌋..⌊(K+1)·R/N⌋
    /// of the R of `--runs`, written to `--out DIR` as a shard file. Wins
    /// over the batch engine's environment (see below).
    #[arg(long, value_name = "K/N", value_parser = parse_shard, requires = "out")]
    pub shard: Option<(usize, usize)>,
    /// N when K comes from the environment: required with
    /// `JOB_COMPLETION_INDEX`; with Slurm it defaults to
    /// `SLURM_ARRAY_TASK_COUNT` (and must agree with it).
    #[arg(long, value_name = "N", requires = "out")]
    pub shard_count: Option<usize>,
    /// Write this shard's result file `DIR/shard-K-of-N.json` (created if
    /// missing; atomically: temporary file, then rename) instead of
    /// printing a report. Exit 0 once it is written, flagged runs or not:
    /// `hydrac sweep merge` reports them.
    #[arg(long, value_name = "DIR", conflicts_with = "json")]
    pub out: Option<PathBuf>,
}

/// The subcommands of `hydrac sweep`.
#[derive(clap::Subcommand, Debug)]
pub enum SweepCommand {
    /// Merge the shard files of a sharded sweep into its report.
    ///
    /// Reads the files `hydrac sweep --shard K/N --out DIR` wrote and prints
    /// the report the unsharded sweep prints (text or `--json`), with its
    /// exit code (3 when a run diverged, hit an end stop or had a
    /// non-finite error). The files must be of one sweep (same spec file
    /// bytes, hydrac and options; same N and R), every shard 0..N exactly
    /// once; else exit 2 naming the file and what is wrong.
    Merge(MergeArgs),
}

/// The arguments of `hydrac sweep merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// Directories holding `shard-*.json` files, or shard files.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Print the report as JSON (as `hydrac sweep --json`).
    #[arg(long)]
    pub json: bool,
}

/// `--help`'s section on sharding.
const SHARD_HELP: &str = "\
Sharding (batch engines, GNU parallel):
  hydrac sweep SPEC --runs R [options] --shard K/N --out DIR   for K = 0..N-1
  hydrac sweep merge DIR                                       the report
Every shard must get the same spec file and options. The shards are
contiguous blocks of run indices; a run's plant and seeds depend only on its
index, so the merged report equals the unsharded one number for number (the
wall time is the shards' sum).
Without --shard, with --out, K comes from the environment:
  SLURM_ARRAY_TASK_ID (Slurm job array): K = (ID - SLURM_ARRAY_TASK_MIN) /
    SLURM_ARRAY_TASK_STEP (MIN 0 and STEP 1 where unset), so --array=0-7 and
    --array=1-8 both give K = 0..7; N = --shard-count or SLURM_ARRAY_TASK_COUNT.
  JOB_COMPLETION_INDEX (Kubernetes Indexed Job): K as it is (0-based);
    N = --shard-count (the Job's completions), required.
--shard K/N wins over both; SLURM_ARRAY_TASK_ID is read before
JOB_COMPLETION_INDEX. See docs/batch.md.

Not sharded: `hydrac tune` (each Nelder-Mead step needs the previous one's
cost; see `hydrac tune --help`).";

/// `K/N` with K < N.
fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let usage = || format!("`{text}`: write the shard as K/N, 0 ≤ K < N (e.g. `0/8`)");
    let (k, n) = text.split_once('/').ok_or_else(usage)?;
    let k: usize = k.trim().parse().map_err(|_| usage())?;
    let n: usize = n.trim().parse().map_err(|_| usage())?;
    if k >= n {
        return Err(usage());
    }
    Ok((k, n))
}

/// The shard to run: `None` for the whole sweep, else (K, N) from
/// `--shard` or, with `--out`, from the batch engine's environment `env`
/// (see [`SHARD_HELP`]).
fn resolve_shard(
    args: &SweepArgs,
    env: impl Fn(&str) -> Option<String>,
) -> Result<Option<(usize, usize)>, String> {
    if let Some(s) = args.shard {
        return Ok(Some(s));
    }
    if args.out.is_none() {
        return Ok(None);
    }
    let var = |name: &str| env(name).filter(|v| !v.trim().is_empty());
    let number = |name: &str| -> Result<Option<usize>, String> {
        var(name)
            .map(|v| {
                v.trim()
                    .parse::<usize>()
                    .map_err(|_| format!("{name}=`{v}` is not a whole number ≥ 0"))
            })
            .transpose()
    };
    let (k, n) = if let Some(id) = number("SLURM_ARRAY_TASK_ID")? {
        let min = number("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
        let step = number("SLURM_ARRAY_TASK_STEP")?.unwrap_or(1).max(1);
        if id < min || (id - min) % step != 0 {
            return Err(format!(
                "SLURM_ARRAY_TASK_ID={id} is not SLURM_ARRAY_TASK_MIN={min} plus a multiple \
                 of SLURM_ARRAY_TASK_STEP={step}; submit the array as one range (--array=0-{})",
                args.shard_count
                    .map_or("N-1".into(), |n| n.saturating_sub(1).to_string())
            ));
        }
        let count = number("SLURM_ARRAY_TASK_COUNT")?;
        let n = match (args.shard_count, count) {
            (Some(n), Some(c)) if n != c => {
                return Err(format!(
                    "--shard-count {n} but SLURM_ARRAY_TASK_COUNT={c}: the array must have N \
                     tasks (--array=0-{})",
                    n.saturating_sub(1)
                ));
            }
            (Some(n), _) | (None, Some(n)) => n,
            (None, None) => {
                return Err("SLURM_ARRAY_TASK_ID is set but neither --shard-count nor \
                     SLURM_ARRAY_TASK_COUNT: give --shard-count N"
                    .into());
            }
        };
        ((id - min) / step, n)
    } else if let Some(k) = number("JOB_COMPLETION_INDEX")? {
        let n = args.shard_count.ok_or(
            "JOB_COMPLETION_INDEX is set: give --shard-count N (the Indexed Job's completions)",
        )?;
        (k, n)
    } else {
        return Err(
            "--out DIR writes a shard file: give --shard K/N, or run as a Slurm array \
                    task (SLURM_ARRAY_TASK_ID) or a Kubernetes Indexed Job pod \
                    (JOB_COMPLETION_INDEX, with --shard-count N)"
                .into(),
        );
    };
    if k >= n {
        return Err(format!(
            "shard {k} from the environment, but N = {n} shards: K must be below N \
             (check --shard-count and the array's range)"
        ));
    }
    Ok(Some((k, n)))
}

/// `hydrac sweep`: exit 0, 1 for an invalid spec, 2 for usage or I/O
/// errors, 3 when a run diverged, hit an end stop or had a non-finite error.
pub fn sweep(args: &SweepArgs) -> ExitCode {
    if let Some(SweepCommand::Merge(m)) = &args.command {
        return merge(m);
    }
    let shard = match resolve_shard(args, |name| std::env::var(name).ok()) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let checked = match load_checked(&args.spec) {
        Ok(c) => c,
        Err(code) => return code,
    };
    // A shard's fingerprint is of the bytes just checked (read again at
    // once, not after the runs).
    let spec_bytes = match shard {
        None => String::new(),
        Some(_) => {
            match hydrac_spec::files::read_text(&args.spec, hydrac_spec::files::MAX_FILE_BYTES) {
                Ok(t) => t,
                Err(e) => {
                    eprintln!("error: {}: {e}", args.spec.display());
                    return ExitCode::from(2);
                }
            }
        }
    };
    dispatch!(checked, sweep_with, &checked, args, shard, &spec_bytes)
}

/// The sweep at capacity N: the whole one reported, or shard `shard`
/// (of the spec text `spec_bytes`) written.
fn sweep_with<const N: usize>(
    checked: &hydrac_spec::Checked,
    args: &SweepArgs,
    shard: Option<(usize, usize)>,
    spec_bytes: &str,
) -> ExitCode {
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
        experiments: args
            .experiments
            .iter()
            .map(|e| e.trim().to_string())
            .collect(),
        contenders,
        sim: SimOptions {
            substeps: args.substeps.max(1),
            latency: args.latency,
            plants: crate::engines::plants(args.engine),
            ..SimOptions::default()
        },
    };
    let engines_text = engine.describe(&options.contenders);
    if !args.json {
        eprintln!("{engines_text}");
        eprintln!(
            "plant: {}",
            crate::engines::plant_label_of::<N>(args.engine, checked)
        );
    }
    let runs = shard.map_or(0..options.runs, |(k, n)| {
        shard::shard_runs(options.runs, k, n)
    });
    let total = simulations(
        checked,
        &SweepOptions {
            runs: runs.len(),
            ..options.clone()
        },
    ) as u64;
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
    let part = sweep::sweep_part::<N, _>(checked, dir, &engine, &options, runs, &tick);
    bar.finish_and_clear();
    let part = match part {
        Ok(r) => r,
        Err(e) => return error_code(&e),
    };
    let engines = engine.engines_json(&options.contenders);
    let (Some((k, n)), Some(out)) = (shard, &args.out) else {
        return report(&Sweep::from(part), &engines, args.json);
    };
    let fingerprinted = fingerprinted_options(args, &options);
    let file = ShardFile {
        kind: shard::SHARD_KIND.into(),
        format_version: shard::SHARD_FORMAT_VERSION,
        hydrac_version: env!("CARGO_PKG_VERSION").into(),
        fingerprint: shard::fingerprint(spec_bytes.as_bytes(), &fingerprinted),
        spec_path: args.spec.display().to_string(),
        options: fingerprinted,
        shard: k,
        shards: n,
        total_runs: options.runs,
        seed: options.seed,
        partition: shard::PARTITION.into(),
        run_indices: part.run_indices(),
        engines,
        engines_text,
        sweep: part,
    };
    match shard::write(out, &file) {
        Ok(path) => {
            let flagged = Sweep::from(file.sweep).flags().len();
            let block = shard::shard_runs(options.runs, k, n);
            eprintln!(
                "wrote {}: shard {k} of {n}, runs {}..{} of {} ({total} simulations, {flagged} \
                 flagged); merge with `hydrac sweep merge {}`",
                path.display(),
                block.start,
                block.end,
                options.runs,
                out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// Every option that changes a sweep's numbers, as the fingerprint hashes
/// it (and the shard file records it).
fn fingerprinted_options(args: &SweepArgs, options: &SweepOptions) -> Value {
    let engine = args
        .engine
        .to_possible_value()
        .map(|v| v.get_name().to_string());
    let controllers: Vec<&str> = options.contenders.iter().map(|c| c.label).collect();
    json!({
        "runs": options.runs,
        "seed": options.seed,
        "controllers": controllers,
        "experiments": options.experiments,
        "substeps": options.sim.substeps,
        "engine": engine,
        "latency": options.sim.latency,
    })
}

/// `hydrac sweep merge`: the report of the merged shards (exit codes as
/// `hydrac sweep`'s), or exit 2 naming the file and what is wrong.
fn merge(args: &MergeArgs) -> ExitCode {
    let merged = match shard::merge(&args.dirs) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    if !args.json {
        eprintln!("{}", merged.engines_text);
    }
    report(&merged.sweep, &merged.engines, args.json)
}

/// Prints a sweep's report (text, or JSON with `engines`) and returns the
/// exit code: 3 when a simulation was flagged, else 0. The one report of
/// the unsharded and the merged sweep.
fn report(result: &Sweep, engines: &Value, json: bool) -> ExitCode {
    if json {
        let mut v = to_json(result);
        if let Some(o) = v.as_object_mut() {
            o.insert("engines".into(), engines.clone());
        }
        crate::load::emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&v).unwrap_or_default()
        ));
    } else {
        crate::load::emit(&render_text(result));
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

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        args: SweepArgs,
    }

    fn shard_of(argv: &[&str], env: &[(&str, &str)]) -> Result<Option<(usize, usize)>, String> {
        let cli = Cli::try_parse_from([&["sweep"], argv].concat()).map_err(|e| e.to_string())?;
        resolve_shard(&cli.args, |name| {
            env.iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| v.to_string())
        })
    }

    #[test]
    fn shard_from_flag_and_environment() {
        let out = ["--out", "d"];
        assert_eq!(shard_of(&[], &[("SLURM_ARRAY_TASK_ID", "3")]), Ok(None));
        let flag = [&out[..], &["--shard", "2/8"]].concat();
        assert_eq!(
            shard_of(&flag, &[("JOB_COMPLETION_INDEX", "5")]),
            Ok(Some((2, 8)))
        );
        let slurm = |id: &str, min: &str, step: &str| {
            shard_of(
                &out,
                &[
                    ("SLURM_ARRAY_TASK_ID", id),
                    ("SLURM_ARRAY_TASK_MIN", min),
                    ("SLURM_ARRAY_TASK_STEP", step),
                    ("SLURM_ARRAY_TASK_COUNT", "4"),
                ],
            )
        };
        assert_eq!(slurm("1", "1", "1"), Ok(Some((0, 4))));
        assert_eq!(slurm("4", "1", ""), Ok(Some((3, 4))));
        assert_eq!(slurm("16", "10", "2"), Ok(Some((3, 4))));
        assert!(slurm("11", "10", "2").is_err_and(|e| e.contains("multiple")));
        assert!(slurm("5", "1", "1").is_err_and(|e| e.contains("below N")));
        assert!(slurm("x", "1", "1").is_err_and(|e| e.contains("SLURM_ARRAY_TASK_ID=`x`")));
        let k8s = [&out[..], &["--shard-count", "3"]].concat();
        assert_eq!(
            shard_of(&k8s, &[("JOB_COMPLETION_INDEX", "2")]),
            Ok(Some((2, 3)))
        );
        // Slurm is read first.
        assert_eq!(
            shard_of(
                &k8s,
                &[("JOB_COMPLETION_INDEX", "2"), ("SLURM_ARRAY_TASK_ID", "0")]
            ),
            Ok(Some((0, 3)))
        );
        assert!(shard_of(&out, &[]).is_err_and(|e| e.contains("--shard K/N")));
    }

    #[test]
    fn shard_flag_syntax() {
        assert_eq!(parse_shard("0/1"), Ok((0, 1)));
        assert_eq!(parse_shard(" 7 / 8 "), Ok((7, 8)));
        for bad in ["8/8", "1/0", "-1/2", "1", "a/b", "1/2/3"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }
}
