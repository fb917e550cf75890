//! `hydrac sim`: one controller on one experiment, its report, log and figures.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use crate::engines;
use crate::load::{emit, load_checked, unknown_controller};

/// The arguments of `hydrac sim`.
pub(crate) struct SimArgs {
    pub(crate) spec: PathBuf,
    pub(crate) experiment: Option<String>,
    pub(crate) controller: String,
    pub(crate) out: Option<PathBuf>,
    pub(crate) json: bool,
    pub(crate) seed: Option<u64>,
    pub(crate) substeps: u32,
    pub(crate) engine: engines::EngineChoice,
    pub(crate) latency: Option<f64>,
}

/// `hydrac sim`: exit 0, 1 for an invalid spec, 2 for usage or I/O errors
/// (unknown experiment or controller included), 3 when the run diverged
/// (the log written so far is flushed).
pub(crate) fn sim(args: &SimArgs) -> ExitCode {
    let checked = match load_checked(&args.spec) {
        Ok(c) => c,
        Err(code) => return code,
    };
    dispatch!(checked, sim_with, &checked, args)
}

fn sim_with<const N: usize>(checked: &hydrac_spec::Checked, args: &SimArgs) -> ExitCode {
    use hydrac_runtime::report::{RunInfo, figures, metrics_json, summary_table};
    use hydrac_runtime::sim::observers::{CsvLog, SeriesRecorder};
    use hydrac_runtime::sim::{Progress, SetupError, SimError, SimOptions, SimSetup, simulate};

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
        eprintln!("plant: {}", engines::plant_label(args.engine, &setup));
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
    let mut observers = (SeriesRecorder::default(), (progress, log));
    let options = SimOptions {
        substeps: args.substeps.max(1),
        seed: args.seed,
        latency: args.latency,
        plants: engines::plants(args.engine),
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
