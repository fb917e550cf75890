//! `hydrac rig` (the controller on the rig over CAN) and `hydrac emulate`
//! (the simulated rig behind the same CAN map).
//!
//! Exit codes of both: 0 the run ended normally (experiment or `--duration`
//! done; for `emulate` also SIGINT/SIGTERM), 1 invalid spec (or no usable
//! `rig` section), 2 usage or I/O error (unknown experiment/controller,
//! interface cannot be opened, output not writable), 4 (`rig` only) a fault
//! put the rig into the safe state — including an operator stop (stop frame,
//! SIGINT/SIGTERM), 3 (`emulate` only) the emulated plant diverged. A second
//! SIGINT while the first is being handled exits at once with 130.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Args, ValueEnum};

use hydrac_core::{Controller, Model};
use hydrac_rig::bus::{Bus, MemTime, mem_bus};
use hydrac_rig::candump::CandumpLog;
use hydrac_rig::logs::{EventLog, PeriodCsv};
use hydrac_rig::rt::{Clock, MonotonicClock, REALTIME_PRIORITY, enable_realtime, stop_on_signals};
use hydrac_rig::{
    CanMap, CommandTiming, Driver, DriverConfig, DriverLogs, Emulator, EmulatorConfig,
    ReferencePlan, RigReport, SafetyConfig,
};
use hydrac_runtime::sim::SimSetup;
use hydrac_spec::{Checked, DirReader};

use crate::load::{load_checked, unknown_controller};

/// Exit code: a fault put the rig into the safe state.
const EXIT_FAULT: u8 = 4;

/// The controller `name` for the rig: the shipped generated code where it
/// was compiled from this very spec (c1, c2, coupled; see
/// [`crate::engines`]), else the direct engine of `hydrac sim`.
fn controller_factory<const N: usize>(
    name: &str,
    checked: &Checked,
    nominal: &Model<N>,
) -> Result<Box<dyn Controller<N>>, String> {
    let (c, engine) = crate::engines::build_named(
        crate::engines::EngineChoice::Generated,
        name,
        checked,
        nominal,
    )
    .map_err(|e| e.to_string())?;
    eprintln!("engine: {engine}");
    Ok(c)
}

/// When the emulator applies a received valve command.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Timing {
    /// From the next period on: one period of transport delay (a real rig;
    /// the simulator's default latency).
    Next,
    /// Over the period that just ended: no delay (the simulator at zero
    /// latency).
    Same,
}

impl From<Timing> for CommandTiming {
    fn from(t: Timing) -> Self {
        match t {
            Timing::Next => CommandTiming::NextPeriod,
            Timing::Same => CommandTiming::SamePeriod,
        }
    }
}

/// Arguments of `hydrac rig`.
#[derive(Args, Debug)]
pub struct RigArgs {
    /// The spec file (YAML) with a `rig` section.
    pub spec: PathBuf,
    /// CAN interface (`can0`, `vcan0`); default `rig.interface`. `mem` runs
    /// the emulator in this process on an in-memory bus in real time (no
    /// kernel CAN needed; measures the loop timing).
    #[arg(long)]
    pub iface: Option<String>,
    /// The experiment to run (`set1`); without it the controller holds the
    /// pose it finds until `--duration` or a stop.
    #[arg(long)]
    pub experiment: Option<String>,
    /// The controller: pid, c1, c2 or coupled (generated when a compiled
    /// controller's fingerprint matches the spec, else the direct engine).
    #[arg(long, default_value = "c1")]
    pub controller: String,
    /// Run everything (sensors, controller, safety, logs) but send the
    /// closed command (all valves 0) in every valve frame instead of the
    /// controller's; the controller's command is in the CSV.
    #[arg(long)]
    pub dry_run: bool,
    /// SCHED_FIFO (priority 80) and mlockall; when not permitted, says so and
    /// continues.
    #[arg(long)]
    pub realtime: bool,
    /// Run length after the start, s (default: the experiment's).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Output directory for `rig.csv`, `rig_bus.log` (candump -L),
    /// `rig_events.log`, `rig_report.json`. Default `hydrac-rig-<unix time>`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Seconds to wait for every sensor frame before reporting them missing.
    #[arg(long, default_value_t = hydrac_rig::driver::DEFAULT_STARTUP_TIMEOUT)]
    pub startup_timeout: f64,
    /// Largest start-pose error, rad or m.
    #[arg(long, default_value_t = hydrac_rig::safety::DEFAULT_START_TOLERANCE)]
    pub start_tolerance: f64,
    /// With `--iface mem`: when the emulator applies commands.
    #[arg(long, value_enum, default_value = "next")]
    pub emulator_timing: Timing,
}

/// Arguments of `hydrac emulate`.
#[derive(Args, Debug)]
pub struct EmulateArgs {
    /// The spec file (YAML) with a `rig` section.
    pub spec: PathBuf,
    /// CAN interface (`vcan0`); default `rig.interface`.
    #[arg(long)]
    pub iface: Option<String>,
    /// The experiment whose start pose, seed and plant deviations to use
    /// (default: the spec's first).
    #[arg(long)]
    pub experiment: Option<String>,
    /// Run length, s (default: until SIGINT/SIGTERM).
    #[arg(long)]
    pub duration: Option<f64>,
    /// Noise seed (default: the experiment's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Press the operator stop (in the operator frame) at this plant time, s.
    #[arg(long)]
    pub stop_at: Option<f64>,
    /// When a received valve command acts on the plant.
    #[arg(long, value_enum, default_value = "next")]
    pub timing: Timing,
    /// SCHED_FIFO and mlockall (when permitted).
    #[arg(long)]
    pub realtime: bool,
    /// Write `emulator.csv` (true plant state per period) and
    /// `emulator_events.log` here.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// [`load_checked`], and the spec must have a `rig` section.
fn load(path: &Path) -> Result<Checked, ExitCode> {
    let c = load_checked(path)?;
    if c.spec.rig.is_none() {
        eprintln!(
            "error: {} has no `rig` section (the CAN map)",
            path.display()
        );
        return Err(ExitCode::from(1));
    }
    Ok(c)
}

fn map_of(checked: &Checked) -> Result<CanMap, ExitCode> {
    CanMap::from_checked(checked, &DirReader(&checked.dir)).map_err(|e| {
        eprintln!("error: the CAN map: {e}");
        ExitCode::from(1)
    })
}

fn create(dir: &Path, name: &str) -> Result<Box<dyn std::io::Write + Send>, ExitCode> {
    let path = dir.join(name);
    std::fs::File::create(&path)
        .map(|f| Box::new(f) as Box<dyn std::io::Write + Send>)
        .map_err(|e| {
            eprintln!("error: cannot write {}: {e}", path.display());
            ExitCode::from(2)
        })
}

fn open_bus(iface: &str) -> Result<Box<dyn Bus>, ExitCode> {
    #[cfg(target_os = "linux")]
    {
        hydrac_rig::bus::SocketCanBus::open(iface)
            .map(|b| Box::new(b) as Box<dyn Bus>)
            .map_err(|e| {
                eprintln!("error: {e}");
                eprintln!(
                    "hint: is the interface up (`ip link set {iface} up`; for a virtual bus \
                     `ip link add dev {iface} type vcan`)? `--iface mem` runs the emulator in-process"
                );
                ExitCode::from(2)
            })
    }
    #[cfg(not(target_os = "linux"))]
    {
        eprintln!(
            "error: SocketCAN needs Linux; `--iface mem` runs the emulator in-process ({iface})"
        );
        Err(ExitCode::from(2))
    }
}

/// `hydrac rig` (see the [module docs](self) for the exit codes).
pub fn rig(args: &RigArgs) -> ExitCode {
    let checked = match load(&args.spec) {
        Ok(c) => c,
        Err(code) => return code,
    };
    dispatch!(checked, rig_with, &checked, args)
}

/// `hydrac emulate` (see the [module docs](self) for the exit codes).
pub fn emulate(args: &EmulateArgs) -> ExitCode {
    let checked = match load(&args.spec) {
        Ok(c) => c,
        Err(code) => return code,
    };
    dispatch!(checked, emulate_with, &checked, args)
}

fn sim_setup<const N: usize>(
    checked: &Checked,
    experiment: Option<&str>,
) -> Result<SimSetup<N>, ExitCode> {
    let names = hydrac_runtime::compare::experiment_names(checked);
    let Some(name) = experiment.or(names.first().map(String::as_str)) else {
        eprintln!("error: the emulator needs an experiment (start pose, seed); the spec has none");
        return Err(ExitCode::from(2));
    };
    SimSetup::<N>::from_checked(checked, name, &checked.dir).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })
}

fn rig_with<const N: usize>(checked: &Checked, args: &RigArgs) -> ExitCode {
    let map = match map_of(checked) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let nominal = match hydrac_spec::model::model_with_capacity::<N>(checked) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let controller = match controller_factory::<N>(&args.controller, checked, &nominal) {
        Ok(c) => c,
        Err(_) => return unknown_controller(&args.controller),
    };
    let plan = match &args.experiment {
        Some(name) => match ReferencePlan::experiment(checked, name, &checked.dir) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        },
        None => ReferencePlan::hold(),
    };
    let mut safety = match SafetyConfig::from_checked(checked, &map) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    if args.start_tolerance.is_nan() || args.start_tolerance < 0.0 {
        eprintln!("error: --start-tolerance must be ≥ 0");
        return ExitCode::from(2);
    }
    safety.start_tolerance = args.start_tolerance;
    if args.duration.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
        eprintln!("error: --duration must be a positive number of seconds");
        return ExitCode::from(2);
    }
    let period = 1.0 / checked.spec.control.rate.si;
    let mut config = DriverConfig::new(period);
    config.duration = args.duration;
    config.dry_run = args.dry_run;
    config.startup_timeout = args.startup_timeout.max(period);
    let actuated = nominal.actuated();
    let iface = args.iface.clone().unwrap_or_else(|| {
        checked
            .spec
            .rig
            .as_ref()
            .map_or_else(|| "can0".to_string(), |r| r.interface.value.clone())
    });
    let out = args.out.clone().unwrap_or_else(|| {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        PathBuf::from(format!("hydrac-rig-{secs}"))
    });
    // Open the bus before any file is created: a missing interface leaves
    // nothing behind.
    let socket_bus = if iface == "mem" {
        None
    } else {
        match open_bus(&iface) {
            Ok(b) => Some(b),
            Err(code) => return code,
        }
    };
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("error: cannot create {}: {e}", out.display());
        return ExitCode::from(2);
    }
    let joints = map.joints.clone();
    let logs = (|| -> Result<DriverLogs, ExitCode> {
        Ok(DriverLogs {
            csv: Some(
                PeriodCsv::new(create(&out, "rig.csv")?, &joints[..joints.len().min(N)]).map_err(
                    |e| {
                        eprintln!("error: cannot write {}: {e}", out.join("rig.csv").display());
                        ExitCode::from(2)
                    },
                )?,
            ),
            candump: Some(CandumpLog::new(create(&out, "rig_bus.log")?, &iface)),
            events: Some(EventLog::new(create(&out, "rig_events.log")?)),
        })
    })();
    let logs = match logs {
        Ok(l) => l,
        Err(code) => return code,
    };
    let stop = Arc::new(AtomicBool::new(false));
    if let Err(e) = stop_on_signals(&stop) {
        eprintln!("warning: cannot handle SIGINT/SIGTERM: {e}");
    }
    let mut clock = MonotonicClock;
    let report = if let Some(bus) = socket_bus {
        let mut driver = Driver::new(map, bus, controller, safety, config, plan, actuated, logs);
        driver.set_stop_flag(stop.clone());
        if args.realtime {
            let status = enable_realtime(REALTIME_PRIORITY);
            eprintln!("realtime: {status}");
            driver.set_realtime(status);
        }
        eprintln!("rig: driver on {iface}; logs in {}", out.display());
        driver.run(&mut clock, None)
    } else {
        let setup = match sim_setup::<N>(checked, args.experiment.as_deref()) {
            Ok(s) => s,
            Err(code) => return code,
        };
        let (a, b, _control) = mem_bus("mem", MemTime::Real(std::time::Instant::now()));
        let ecfg = EmulatorConfig {
            timing: args.emulator_timing.into(),
            ..EmulatorConfig::default()
        };
        let mut emulator = Emulator::new(setup, map.clone(), b, ecfg);
        let emu_stop = emulator.stop_flag();
        let mut driver = Driver::new(map, a, controller, safety, config, plan, actuated, logs);
        driver.set_stop_flag(stop.clone());
        let period_ns = (period * 1e9).round() as u64;
        // The emulator ticks at t0 + k·T, the driver half a period later.
        let t0 = clock.now() + 2 * period_ns;
        let realtime = args.realtime;
        let emu = std::thread::spawn(move || {
            if realtime {
                let _ = enable_realtime(REALTIME_PRIORITY);
            }
            let mut c = MonotonicClock;
            emulator.run(&mut c, Some(t0))
        });
        if args.realtime {
            let status = enable_realtime(REALTIME_PRIORITY);
            eprintln!("realtime: {status}");
            driver.set_realtime(status);
        }
        eprintln!(
            "rig: driver on an in-memory bus with the emulator in-process; logs in {}",
            out.display()
        );
        let report = driver.run(&mut clock, Some(t0 + period_ns / 2));
        emu_stop.store(true, Ordering::SeqCst);
        match emu.join() {
            Ok(er) => {
                if let Some(t) = er.timing {
                    eprintln!("emulator loop: {t}");
                }
            }
            Err(_) => eprintln!("warning: the emulator thread panicked"),
        }
        report
    };
    finish_rig(&report, &out)
}

fn finish_rig(report: &RigReport, out: &Path) -> ExitCode {
    let json = serde_json::to_string_pretty(report).unwrap_or_default() + "\n";
    let path = out.join("rig_report.json");
    if let Err(e) = std::fs::write(&path, json) {
        eprintln!("error: cannot write {}: {e}", path.display());
    }
    if let Some(t) = &report.timing {
        println!("loop: {t}");
    }
    let r = &report.rejected;
    println!(
        "{} periods, controller `{}` stepped {}{}; frames {} received, {} sent; rejected {} \
         (unknown id {}, wrong direction {}, remote {}, wrong DLC {}, out of range {})",
        report.periods,
        report.controller,
        report.running_periods,
        if report.dry_run { " (dry run)" } else { "" },
        report.frames_received,
        report.frames_sent,
        r.total(),
        r.unknown_id,
        r.wrong_direction,
        r.remote_frame,
        r.wrong_dlc,
        r.out_of_range
    );
    println!("logs: {}", out.display());
    match &report.fault {
        Some(f) => {
            eprintln!("{f}");
            eprintln!("the rig is in the safe state (all valves closed); no automatic restart");
            ExitCode::from(EXIT_FAULT)
        }
        None => ExitCode::SUCCESS,
    }
}

fn emulate_with<const N: usize>(checked: &Checked, args: &EmulateArgs) -> ExitCode {
    let map = match map_of(checked) {
        Ok(m) => m,
        Err(code) => return code,
    };
    let setup = match sim_setup::<N>(checked, args.experiment.as_deref()) {
        Ok(s) => s,
        Err(code) => return code,
    };
    if args.duration.is_some_and(|d| !(d > 0.0 && d.is_finite())) {
        eprintln!("error: --duration must be a positive number of seconds");
        return ExitCode::from(2);
    }
    let iface = args.iface.clone().unwrap_or_else(|| {
        checked
            .spec
            .rig
            .as_ref()
            .map_or_else(|| "can0".to_string(), |r| r.interface.value.clone())
    });
    let bus = match open_bus(&iface) {
        Ok(b) => b,
        Err(code) => return code,
    };
    let config = EmulatorConfig {
        timing: args.timing.into(),
        seed: args.seed,
        stop_at: args.stop_at,
        duration: args.duration,
        ..EmulatorConfig::default()
    };
    let mut emulator = Emulator::new(setup, map, bus, config);
    if let Some(dir) = &args.out {
        if let Err(e) = std::fs::create_dir_all(dir) {
            eprintln!("error: cannot create {}: {e}", dir.display());
            return ExitCode::from(2);
        }
        let files = create(dir, "emulator.csv").and_then(|csv| {
            let events = create(dir, "emulator_events.log")?;
            Ok((csv, events))
        });
        match files {
            Ok((csv, events)) => {
                if let Err(e) = emulator.set_csv(csv) {
                    eprintln!("error: cannot write the emulator CSV: {e}");
                    return ExitCode::from(2);
                }
                emulator.set_events(EventLog::new(events));
            }
            Err(code) => return code,
        }
    }
    if let Err(e) = stop_on_signals(&emulator.stop_flag()) {
        eprintln!("warning: cannot handle SIGINT/SIGTERM: {e}");
    }
    if args.realtime {
        eprintln!("realtime: {}", enable_realtime(REALTIME_PRIORITY));
    }
    eprintln!("emulate: the simulated rig on {iface}");
    let mut clock = MonotonicClock;
    let report = emulator.run(&mut clock, None);
    if let Some(t) = &report.timing {
        println!("loop: {t}");
    }
    println!(
        "{} periods; frames {} received ({} valve commands, {} rejected), {} sent; {} bus errors; {} watchdog trips",
        report.periods,
        report.frames_received,
        report.commands,
        report.rejected.total(),
        report.frames_sent,
        report.bus_errors,
        report.watchdog_trips
    );
    if let Some(d) = &report.diverged {
        eprintln!("error: the emulated plant diverged: {d}");
        return ExitCode::from(3);
    }
    ExitCode::SUCCESS
}
