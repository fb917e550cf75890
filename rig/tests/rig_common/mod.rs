//! Shared set-up of the rig tests: rig4 loaded, a driver and an emulator on
//! one in-memory bus in simulated time, test controllers, and checks of the
//! bus transcript.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use hydrac_core::{Command, Controller, Measurement, Reference, Telemetry};
use hydrac_rig::bus::{End, MemBus, MemBusControl, MemTime, WireRecord, mem_bus};
use hydrac_rig::candump::CandumpLog;
use hydrac_rig::cosim::{CoSimResult, cosimulate};
use hydrac_rig::logs::{EventLog, MemorySink, PeriodCsv};
use hydrac_rig::rt::SimClock;
use hydrac_rig::safety::Fault;
use hydrac_rig::{
    CanMap, Driver, DriverConfig, DriverLogs, Emulator, EmulatorConfig, ReferencePlan, SafetyConfig,
};
use hydrac_runtime::controllers;
use hydrac_runtime::sim::SimSetup;
use hydrac_spec::{Checked, FileReader};

/// rig4's valve frames.
pub const VALVE_IDS: [u32; 2] = [0x201, 0x202];
/// rig4's control period, s.
pub const T: f64 = 1.0 / 300.0;
/// The driver runs this long after the emulator in every period, s.
pub const PHASE: f64 = 0.5 / 300.0;

pub fn spec_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators")
}

pub fn rig4_text() -> String {
    std::fs::read_to_string(spec_dir().join("rig4.yaml")).expect("rig4.yaml")
}

/// Serves files from memory (a DBC next to an in-memory spec).
pub struct Files(pub HashMap<String, String>);

impl FileReader for Files {
    fn read(&self, path: &str) -> Result<String, String> {
        self.0
            .get(path)
            .cloned()
            .ok_or_else(|| format!("no file `{path}`"))
    }
}

pub fn check(text: &str, files: &Files) -> Checked {
    let out = hydrac_spec::check("rig4.yaml", text, files);
    match out.result {
        Ok(c) => c,
        Err(d) => panic!("{}", d.render_with(&out.sources, false)),
    }
}

pub fn rig4() -> (Checked, CanMap) {
    let files = Files(HashMap::new());
    let c = check(&rig4_text(), &files);
    let map = CanMap::from_checked(&c, &files).expect("map");
    (c, map)
}

/// rig4 with its CAN map from the DBC below instead of inline frames.
pub fn rig4_dbc() -> (Checked, CanMap) {
    let text = rig4_text();
    let rig = text.find("\nrig:\n").expect("rig section");
    let frames = rig + text[rig..].find("\n  frames:\n").expect("frames");
    let mut spec = text[..frames + 1].to_string();
    spec.push_str(DBC_BINDINGS);
    let files = Files(HashMap::from([(
        "rig4.dbc".to_string(),
        RIG4_DBC.to_string(),
    )]));
    let c = check(&spec, &files);
    let map = CanMap::from_checked(&c, &files).expect("map");
    (c, map)
}

/// Bindings of [`RIG4_DBC`].
pub const DBC_BINDINGS: &str = include_str!("../fixtures/rig4_dbc_bindings.yaml");
/// A DBC for rig4 that uses every layout option: Intel and Motorola,
/// signed and unsigned (a signed pressure that can read below vacuum), an
/// offset, float32 (`SIG_VALTYPE_`), 24-bit signals, an extended id, DBC
/// ranges, an unbound signal.
pub const RIG4_DBC: &str = include_str!("../fixtures/rig4.dbc");

/// The driver's logs in memory.
#[derive(Clone, Default)]
pub struct Logs {
    pub csv: MemorySink,
    pub candump: MemorySink,
    pub events: MemorySink,
}

/// Driver and emulator on one in-memory bus in simulated time.
pub struct Bench {
    pub driver: Driver<4, MemBus>,
    pub emulator: Emulator<4, MemBus>,
    pub control: MemBusControl,
    pub clock: SimClock,
    pub logs: Logs,
    pub checked: Checked,
}

/// What a bench is built from.
pub struct BenchOptions {
    pub dbc: bool,
    pub experiment: Option<&'static str>,
    pub controller: Option<Box<dyn Controller<4>>>,
    pub controller_name: &'static str,
    pub emulator: EmulatorConfig,
    pub driver: Box<dyn Fn(&mut DriverConfig)>,
    pub safety: Box<dyn Fn(&mut SafetyConfig)>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            dbc: false,
            experiment: Some("set1"),
            controller: None,
            controller_name: "c1",
            emulator: EmulatorConfig::default(),
            driver: Box::new(|_| {}),
            safety: Box::new(|_| {}),
        }
    }
}

pub fn bench(o: BenchOptions) -> Bench {
    let (checked, map) = if o.dbc { rig4_dbc() } else { rig4() };
    let setup = SimSetup::<4>::from_checked(&checked, "set1", &spec_dir()).expect("setup");
    let clock = SimClock::new();
    let (a, b, control) = mem_bus("mem", MemTime::Simulated(clock.counter()));
    control.record(true);
    let controller = match o.controller {
        Some(c) => c,
        None => controllers::build::<4>(o.controller_name, &checked, &setup.nominal).expect("c1"),
    };
    let mut safety = SafetyConfig::from_checked(&checked, &map).expect("safety");
    (o.safety)(&mut safety);
    let mut config = DriverConfig::new(1.0 / setup.control_rate);
    (o.driver)(&mut config);
    let plan = match o.experiment {
        Some(e) => ReferencePlan::experiment(&checked, e, &spec_dir()).expect("plan"),
        None => ReferencePlan::hold(),
    };
    let logs = Logs::default();
    let joints = map.joints.clone();
    let dlogs = DriverLogs {
        csv: Some(PeriodCsv::new(Box::new(logs.csv.clone()), &joints).expect("csv")),
        candump: Some(CandumpLog::new(Box::new(logs.candump.clone()), "mem")),
        events: Some(EventLog::new(Box::new(logs.events.clone()))),
    };
    let actuated = [true; 4];
    let driver = Driver::new(
        map.clone(),
        a,
        controller,
        safety,
        config,
        plan,
        actuated,
        dlogs,
    );
    let emulator = Emulator::new(setup, map, b, o.emulator);
    Bench {
        driver,
        emulator,
        control,
        clock,
        logs,
        checked,
    }
}

impl Bench {
    /// Runs up to `seconds` (or until the driver stops), `hook` after every
    /// period.
    pub fn run(
        &mut self,
        seconds: f64,
        hook: impl FnMut(u64, &mut Driver<4, MemBus>, &mut Emulator<4, MemBus>),
    ) -> CoSimResult {
        let periods = (seconds / T).round() as u64;
        cosimulate(
            &mut self.driver,
            &mut self.emulator,
            &self.clock,
            PHASE,
            periods,
            hook,
        )
    }

    /// Valve frames that went on the wire, with their time.
    pub fn valve_frames(&self) -> Vec<WireRecord> {
        self.control
            .transcript()
            .into_iter()
            .filter(|r| r.from == Some(End::A) && VALVE_IDS.contains(&r.frame.id()))
            .collect()
    }
}

/// The period index of a bus time at which the driver ran.
pub fn driver_period(time: f64) -> u64 {
    ((time - PHASE) / T).round() as u64
}

/// The safe state was commanded in the fault's period and held after it;
/// before it the controller commanded open valves. Returns the fault.
pub fn assert_safe_state(b: &Bench, expect: hydrac_rig::Trigger) -> Fault {
    let f = b
        .driver
        .fault()
        .cloned()
        .unwrap_or_else(|| panic!("no fault; events:\n{}", b.logs.events.text()));
    assert_eq!(f.trigger, expect, "{f}");
    let valves = b.valve_frames();
    let after: Vec<&WireRecord> = valves
        .iter()
        .filter(|r| driver_period(r.time) >= f.period)
        .collect();
    // In the fault's own period both valve frames end with zeros (a frame
    // sent before the fault was found in the same period may precede) ...
    for id in VALVE_IDS {
        let last = after
            .iter()
            .rfind(|r| driver_period(r.time) == f.period && r.frame.id() == id)
            .unwrap_or_else(|| {
                panic!(
                    "no valve frame {id:#x} in the fault period {}: {f}",
                    f.period
                )
            });
        assert_eq!(
            last.frame.data(),
            &[0u8; 8],
            "not closed in the fault period: {f}"
        );
    }
    let later: Vec<_> = after
        .iter()
        .filter(|r| driver_period(r.time) > f.period)
        .collect();
    // ... and every later one too (latched, held, no restart).
    assert!(
        later.iter().all(|r| r.frame.data() == [0u8; 8]),
        "a valve opened after the fault"
    );
    assert_eq!(
        later.len(),
        2 * (hydrac_rig::driver::DEFAULT_SAFE_HOLD as usize),
        "the closed command is held for the safe hold"
    );
    // Logged: the event log has the report, the CSV the trigger in its row.
    let code = f.trigger.code();
    assert!(
        b.logs
            .events
            .text()
            .contains(&format!("fault: FAULT {code}")),
        "{}",
        b.logs.events.text()
    );
    let csv = b.logs.csv.text();
    let row = csv
        .lines()
        .find(|l| l.ends_with(&format!(",{code}")))
        .unwrap_or_else(|| panic!("no CSV row with the fault"));
    assert_eq!(row.split(',').nth(1), Some(f.period.to_string().as_str()));
    assert_eq!(b.driver.state(), hydrac_rig::driver::State::Done);
    f
}

/// Before the fault the controller did open valves (so closing is a change).
pub fn assert_valves_were_open(b: &Bench, f: &Fault) {
    let open = b
        .valve_frames()
        .iter()
        .any(|r| driver_period(r.time) < f.period && r.frame.data() != [0u8; 8]);
    assert!(open, "the controller never opened a valve before the fault");
}

/// A controller that wraps another and misbehaves from a period on.
pub struct Faulty {
    pub inner: Box<dyn Controller<4>>,
    pub from: u64,
    pub steps: u64,
    pub nan: bool,
    pub push: Option<(usize, f64)>,
}

impl Controller<4> for Faulty {
    fn reset(&mut self, m: &Measurement<4>) {
        self.inner.reset(m);
        self.steps = 0;
    }
    fn step(&mut self, m: &Measurement<4>, r: &Reference<4>) -> (Command<4>, Telemetry<4>) {
        let (mut c, t) = self.inner.step(m, r);
        if self.steps >= self.from {
            if self.nan {
                c.u_rod[2] = f64::NAN;
            }
            if let Some((j, u)) = self.push {
                c = Command::CLOSED;
                c.u_head[j] = u;
                c.u_rod[j] = u;
            }
        }
        self.steps += 1;
        (c, t)
    }
    fn name(&self) -> &'static str {
        "faulty"
    }
}
