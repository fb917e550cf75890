//! The rig driver: the control loop on the bus.
//!
//! Every period ([`Driver::period`]):
//!
//! 1. drain the bus (non-blocking): log every frame (candump format), decode
//!    sensor frames into the latest measurement and their receive times,
//!    count and log rejected frames, note the operator stop signal and bus
//!    errors;
//! 2. check SIGINT/SIGTERM (the stop flag);
//! 3. *waiting* (before the first complete set of sensor frames): send the
//!    safe command; fault if a sensor frame is still missing after the
//!    start-up time;
//! 4. *running*: check freshness (every sensor frame younger than
//!    `rig.sensor_timeout`; a frame whose `rig.sample_counter` did not
//!    advance is a repeated sample and does not count as received) and the
//!    values ([`Safety`]; the plausible position step spans the sensor
//!    periods the sample counters count, else the driver's); at the first running
//!    period check the start pose and reset the controller; step it with the
//!    reference at the experiment time `k·T`; check its command; send the
//!    valve frames (saturated, passive joints zero; `--dry-run`: the closed
//!    command) and the heartbeat;
//! 5. any fault latches: the closed command is sent in the same period, then
//!    every period of the safe hold ([`DriverConfig::safe_hold`], heartbeat
//!    stopped so the valve amplifiers' own watchdog trips too); then the
//!    driver stops. The end of the experiment enters the same hold, without
//!    a fault.
//! 6. log one CSV row and flush the bus log.
//!
//! The driver never sleeps itself: [`Driver::run`] calls it from
//! [`run_periodic`] on any [`Clock`], so tests run it in simulated time.

use std::ops::ControlFlow;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use hydrac_core::{Command, Controller, Measurement, Reference, Telemetry};
use hydrac_spec::Checked;
use hydrac_spec::schema::Direction;
use serde::Serialize;

use super::bus::{Bus, BusError, CanFrame};
use super::candump::CandumpLog;
use super::codec::{CanMap, Quantity, RejectCounts};
use super::logs::{EventLog, PeriodCsv, RowJoint};
use super::rt::{Clock, RealtimeStatus, Tick, TimingStats, TimingSummary, run_periodic};
use super::safety::{Fault, Safety, SafetyConfig, Trigger};
use hydrac_runtime::trajectory::{Experiment, TrajectoryError};

/// Seconds the driver waits for every sensor frame before it reports them
/// missing, by default.
pub const DEFAULT_STARTUP_TIMEOUT: f64 = 1.0;
/// Periods the closed command is repeated after a fault or the end, by default.
pub const DEFAULT_SAFE_HOLD: u32 = 30;
/// Frames read per period at most (a babbling node cannot stall the loop).
pub const MAX_FRAMES_PER_PERIOD: usize = 512;
/// Rejected frames of one reason logged one by one before only every
/// 1000th is.
pub const REJECTS_LOGGED: u64 = 10;

/// How the driver runs.
#[derive(Clone, Debug, PartialEq)]
pub struct DriverConfig {
    /// Control period, s.
    pub period: f64,
    /// Run length after the start, s (`None`: the experiment's, or until
    /// stopped when there is no experiment).
    pub duration: Option<f64>,
    /// Send the closed command instead of the controller's (the controller
    /// still runs and is logged).
    pub dry_run: bool,
    /// Seconds to wait for the first complete set of sensor frames.
    pub startup_timeout: f64,
    /// Periods the closed command is repeated after a fault or the end.
    pub safe_hold: u32,
}

impl DriverConfig {
    /// Defaults for a control period `period` s.
    pub fn new(period: f64) -> Self {
        DriverConfig {
            period,
            duration: None,
            dry_run: false,
            startup_timeout: DEFAULT_STARTUP_TIMEOUT,
            safe_hold: DEFAULT_SAFE_HOLD,
        }
    }
}

/// What the controller tracks: an experiment's trajectories, or holding the
/// pose it starts in.
#[derive(Clone, Debug)]
pub struct ReferencePlan {
    /// The experiment (`None`: hold).
    pub experiment: Option<Experiment>,
    /// Model slot of each trajectory of the experiment.
    pub tracked: Vec<usize>,
}

impl ReferencePlan {
    /// Hold the start pose.
    pub fn hold() -> Self {
        ReferencePlan {
            experiment: None,
            tracked: Vec::new(),
        }
    }

    /// Experiment `name` of a checked spec (CSV trajectories relative to
    /// `spec_dir`).
    pub fn experiment(
        checked: &Checked,
        name: &str,
        spec_dir: &Path,
    ) -> Result<Self, TrajectoryError> {
        let e = Experiment::from_checked(checked, name, spec_dir)?;
        let tracked = e.joint_slots(checked);
        Ok(ReferencePlan {
            experiment: Some(e),
            tracked,
        })
    }

    /// The experiment's duration.
    pub fn duration(&self) -> Option<f64> {
        self.experiment.as_ref().map(|e| e.duration)
    }

    /// The reference at `t`: tracked joints follow their trajectory, the
    /// others hold `hold`.
    pub fn at<const N: usize>(&self, t: f64, hold: &[f64; N]) -> Reference<N> {
        let mut r = Reference::hold(*hold);
        if let Some(e) = &self.experiment {
            for (plan, &i) in e.joints.iter().zip(&self.tracked) {
                if i < N {
                    let [q, qd, qdd, qddd] = plan.trajectory.eval(t);
                    r.q[i] = q;
                    r.qd[i] = qd;
                    r.qdd[i] = qdd;
                    r.qddd[i] = qddd;
                }
            }
        }
        r
    }
}

/// The driver's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    /// Waiting for the first complete set of sensor frames.
    Waiting,
    /// The controller runs.
    Running,
    /// The closed command is being held (after a fault or the end).
    Safe,
    /// Stopped.
    Done,
}

impl State {
    fn name(self) -> &'static str {
        match self {
            State::Waiting => "waiting",
            State::Running => "running",
            State::Safe => "safe",
            State::Done => "done",
        }
    }
}

/// What happened in the last period (for tests and the co-simulation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PeriodRecord<const N: usize> {
    /// The period index.
    pub period: u64,
    /// Time since the driver started, s.
    pub time: f64,
    /// The state at the end of the period.
    pub state: State,
    /// Experiment time, s, when the controller stepped.
    pub experiment_time: Option<f64>,
    /// The latest measurement.
    pub measurement: Measurement<N>,
    /// The reference.
    pub reference: Reference<N>,
    /// The controller's command (zero when it did not step).
    pub command: Command<N>,
    /// What was sent on the bus.
    pub sent: Command<N>,
    /// The controller's telemetry.
    pub telemetry: Telemetry<N>,
    /// True when the valve frames of this period carried the closed command.
    pub sent_closed: bool,
    /// True when the fault latched in this period.
    pub fault_now: bool,
    /// True when the controller stepped in this period.
    pub stepped: bool,
}

/// The result of a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RigReport {
    /// The fault that stopped the run, if any.
    pub fault: Option<Fault>,
    /// Periods run.
    pub periods: u64,
    /// Periods the controller stepped.
    pub running_periods: u64,
    /// Frames received.
    pub frames_received: u64,
    /// Frames sent.
    pub frames_sent: u64,
    /// Rejected frames by reason.
    pub rejected: RejectCounts,
    /// Non-fatal bus warnings (lost arbitration, error counters).
    pub bus_warnings: u64,
    /// Signals that saturated when encoded.
    pub saturated_signals: u64,
    /// Sensor frames whose sample counter did not advance (a repeated or
    /// out-of-order sample): not used, and not fresh.
    pub repeated_samples: u64,
    /// Loop timing (real clock runs).
    pub timing: Option<TimingSummary>,
    /// What `--realtime` achieved, if asked.
    pub realtime: Option<RealtimeStatus>,
    /// The controller's name.
    pub controller: String,
    /// True for a dry run.
    pub dry_run: bool,
}

/// The logs a driver writes (each optional).
#[derive(Default)]
pub struct DriverLogs {
    /// The per-period CSV.
    pub csv: Option<PeriodCsv>,
    /// The bus log (candump format).
    pub candump: Option<CandumpLog>,
    /// The event log.
    pub events: Option<EventLog>,
}

/// The rig driver (see the [module docs](self)).
pub struct Driver<const N: usize, B: Bus> {
    map: CanMap,
    bus: B,
    controller: Box<dyn Controller<N>>,
    safety: Safety<N>,
    config: DriverConfig,
    plan: ReferencePlan,
    logs: DriverLogs,
    stop: Arc<AtomicBool>,
    // The latest sensor values and when each rx frame last arrived (ns).
    latest: Measurement<N>,
    last_rx: Vec<Option<u64>>,
    sensor_frames: Vec<usize>,
    // Per frame: its sample counter (signal index, modulus), the newest
    // sample index received, and the one at the last safety check.
    counters: Vec<Option<(usize, u64)>>,
    sample_last: Vec<Option<u64>>,
    sample_at_check: Vec<Option<u64>>,
    // Per joint: the frame carrying its position.
    position_frame: [Option<usize>; N],
    stop_pressed: bool,
    pending: Option<Fault>,
    state: State,
    started: Option<u64>,
    run_start: u64,
    last_check: u64,
    hold: [f64; N],
    fault: Option<Fault>,
    hold_left: u32,
    heartbeat: u64,
    heartbeat_only: Vec<bool>,
    tx_indices: Vec<usize>,
    actuated: [bool; N],
    tx: Vec<CanFrame>,
    record: PeriodRecord<N>,
    report: RigReport,
    rows: Vec<RowJoint>,
}

impl<const N: usize, B: Bus> Driver<N, B> {
    /// A driver of `controller` on `bus` with the map and safety checks.
    /// `actuated` marks the model slots with a cylinder (others get zero
    /// commands).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        map: CanMap,
        bus: B,
        controller: Box<dyn Controller<N>>,
        safety: SafetyConfig,
        config: DriverConfig,
        plan: ReferencePlan,
        actuated: [bool; N],
        logs: DriverLogs,
    ) -> Self {
        let sensor_frames = map
            .frames_of(Direction::Rx)
            .filter(|&i| map.frames[i].is_sensor_frame())
            .collect();
        let heartbeat_only = map
            .frames
            .iter()
            .map(|f| f.signals.iter().all(|s| s.quantity == Quantity::Heartbeat))
            .collect();
        let tx_indices = map.frames_of(Direction::Tx).collect();
        let frames = map.frames.len();
        let joints = map.joints.len();
        let name = controller.name().to_string();
        let dry = config.dry_run;
        let counters = (0..frames).map(|i| map.sample_counter(i)).collect();
        let position_frame =
            std::array::from_fn(|j| map.find(Quantity::Position(j)).map(|(fi, _)| fi));
        Driver {
            last_rx: vec![None; frames],
            sensor_frames,
            counters,
            sample_last: vec![None; frames],
            sample_at_check: vec![None; frames],
            position_frame,
            heartbeat_only,
            tx_indices,
            map,
            bus,
            controller,
            safety: Safety::new(safety),
            config,
            plan,
            logs,
            stop: Arc::new(AtomicBool::new(false)),
            latest: Measurement::ZERO,
            stop_pressed: false,
            pending: None,
            state: State::Waiting,
            started: None,
            run_start: 0,
            last_check: 0,
            hold: [0.0; N],
            fault: None,
            hold_left: 0,
            heartbeat: 0,
            actuated,
            tx: Vec::with_capacity(16),
            record: PeriodRecord {
                period: 0,
                time: 0.0,
                state: State::Waiting,
                experiment_time: None,
                measurement: Measurement::ZERO,
                reference: Reference::ZERO,
                command: Command::CLOSED,
                sent: Command::CLOSED,
                telemetry: Telemetry::ZERO,
                sent_closed: true,
                fault_now: false,
                stepped: false,
            },
            report: RigReport {
                fault: None,
                periods: 0,
                running_periods: 0,
                frames_received: 0,
                frames_sent: 0,
                rejected: RejectCounts::default(),
                bus_warnings: 0,
                saturated_signals: 0,
                repeated_samples: 0,
                timing: None,
                realtime: None,
                controller: name,
                dry_run: dry,
            },
            rows: vec![RowJoint::default(); joints.min(N)],
        }
    }

    /// The flag SIGINT/SIGTERM set (register it with signal-hook); the
    /// driver checks it every period.
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// Uses `flag` as the stop flag.
    pub fn set_stop_flag(&mut self, flag: Arc<AtomicBool>) {
        self.stop = flag;
    }

    /// The last period.
    pub fn last(&self) -> &PeriodRecord<N> {
        &self.record
    }

    /// The state.
    pub fn state(&self) -> State {
        self.state
    }

    /// The latched fault.
    pub fn fault(&self) -> Option<&Fault> {
        self.fault.as_ref()
    }

    /// The report so far.
    pub fn report(&self) -> &RigReport {
        &self.report
    }

    /// The CAN map.
    pub fn map(&self) -> &CanMap {
        &self.map
    }

    /// Notes `--realtime`'s result in the report and the event log.
    pub fn set_realtime(&mut self, status: RealtimeStatus) {
        self.event(0.0, "realtime", &status.to_string());
        self.report.realtime = Some(status);
    }

    /// Writes an event (log errors are reported once, on stderr, by the
    /// caller's summary; the loop goes on).
    pub fn event(&mut self, time: f64, kind: &str, message: &str) {
        if let Some(e) = &mut self.logs.events {
            let _ = e.event(time, kind, message);
        }
    }

    fn secs(&self, now: u64) -> f64 {
        self.started
            .map_or(0.0, |s| now.saturating_sub(s) as f64 * 1e-9)
    }

    /// Latches a fault (the first wins; later ones are only logged).
    fn raise(&mut self, mut f: Fault, now: u64, period: u64, experiment_time: Option<f64>) {
        f.time = self.secs(now);
        f.period = period;
        f.experiment_time = experiment_time;
        if self.fault.is_some() || matches!(self.state, State::Safe | State::Done) {
            let msg = format!("(after the latched fault) {}", f.message);
            self.event(f.time, f.trigger.code(), &msg);
            return;
        }
        let text = f.to_string();
        self.event(f.time, "fault", &text);
        self.fault = Some(f.clone());
        self.report.fault = Some(f);
        self.record.fault_now = true;
        self.state = State::Safe;
        self.hold_left = self.config.safe_hold;
    }

    fn drain<C: Clock + ?Sized>(&mut self, clock: &C, now: u64) {
        for _ in 0..MAX_FRAMES_PER_PERIOD {
            match self.bus.recv(None) {
                Ok(None) => break,
                Ok(Some(rx)) => {
                    self.report.frames_received += 1;
                    let stamp = rx.timestamp.unwrap_or_else(|| clock.wall());
                    if let Some(l) = &mut self.logs.candump {
                        l.frame(stamp, &rx.frame);
                    }
                    self.apply(&rx.frame, now);
                }
                Err(e) => {
                    if let (Some(l), Some(ef)) = (&mut self.logs.candump, e.error_frame()) {
                        l.error(clock.wall(), &ef);
                    }
                    self.bus_error(e);
                }
            }
        }
    }

    fn bus_error(&mut self, e: BusError) {
        if !e.is_fatal() {
            self.report.bus_warnings += 1;
            let t = self.record.time;
            self.event(t, "bus_warning", &e.to_string());
            return;
        }
        if self.pending.is_none() {
            let trigger = if e == BusError::BusOff {
                Trigger::BusOff
            } else {
                Trigger::BusError
            };
            let iface = self.bus.interface().to_string();
            self.pending = Some(Fault::new(trigger, format!("{iface}: {e}")));
        }
    }

    /// True when frame `d` carries a sample counter that did not advance
    /// past the newest sample of that frame (repeated or out of order);
    /// otherwise records its sample index.
    fn stale_sample(&mut self, d: &super::codec::Decoded) -> bool {
        let Some((si, modulus)) = self.counters[d.frame] else {
            return false;
        };
        let c = d.values()[si].1 as u64 % modulus;
        if let Some(prev) = self.sample_last[d.frame] {
            let ahead = (c + modulus - prev) % modulus;
            // Half the counter's range ahead is behind (wrapped).
            if ahead == 0 || ahead > modulus / 2 {
                self.report.repeated_samples += 1;
                return true;
            }
        }
        self.sample_last[d.frame] = Some(c);
        false
    }

    /// Sample periods between the positions of this check and the last,
    /// per joint, from the position frames' sample counters (`None` where a
    /// joint's frame has no counter or no earlier sample).
    fn sample_spans(&self) -> [Option<u32>; N] {
        std::array::from_fn(|j| {
            let fi = self.position_frame[j]?;
            let (_, modulus) = self.counters[fi]?;
            let (now, then) = (self.sample_last[fi]?, self.sample_at_check[fi]?);
            u32::try_from((now + modulus - then) % modulus).ok()
        })
    }

    fn apply(&mut self, frame: &CanFrame, now: u64) {
        match self.map.decode(frame, Direction::Rx) {
            Ok(d) if self.stale_sample(&d) => {}
            Ok(d) => {
                self.last_rx[d.frame] = Some(now);
                for &(q, v) in d.values() {
                    match q {
                        Quantity::Position(j) if j < N => self.latest.q[j] = v,
                        Quantity::HeadPressure(j) if j < N => self.latest.p_head[j] = v,
                        Quantity::RodPressure(j) if j < N => self.latest.p_rod[j] = v,
                        Quantity::Stop if v >= 0.5 && !self.stop_pressed => {
                            self.stop_pressed = true;
                            let label = self.map.frames[d.frame].label();
                            if self.pending.is_none() {
                                self.pending = Some(
                                    Fault::new(
                                        Trigger::OperatorStopFrame,
                                        format!("operator stop in frame {label}"),
                                    )
                                    .frame(label)
                                    .quantity("stop")
                                    .value(v, Some(0.5)),
                                );
                            }
                        }
                        _ => {}
                    }
                }
            }
            Err(r) => {
                let n = self.report.rejected.count(&r);
                if n <= REJECTS_LOGGED || n.is_multiple_of(1000) {
                    let mut msg = r.describe(&self.map, frame);
                    if n == REJECTS_LOGGED {
                        msg.push_str(" (further ones of this reason: every 1000th)");
                    } else if n > REJECTS_LOGGED {
                        msg.push_str(&format!(" ({n} so far)"));
                    }
                    let t = self.record.time;
                    self.event(t, &format!("rejected {}", r.code()), &msg);
                }
            }
        }
    }

    fn send_all<C: Clock + ?Sized>(
        &mut self,
        clock: &C,
        cmd: &Command<N>,
        heartbeat: bool,
    ) -> Option<BusError> {
        let clipped = self.map.encode_command(cmd, self.heartbeat, &mut self.tx);
        self.report.saturated_signals += u64::from(clipped);
        let mut first_err = None;
        for (f, &fi) in self.tx.iter().zip(&self.tx_indices) {
            if !heartbeat && self.heartbeat_only.get(fi).copied().unwrap_or(false) {
                continue;
            }
            match self.bus.send(f) {
                Ok(()) => {
                    self.report.frames_sent += 1;
                    if let Some(l) = &mut self.logs.candump {
                        l.frame(clock.wall(), f);
                    }
                }
                Err(e) => {
                    // Stop here: the caller enters the safe state and sends
                    // the closed command in this period.
                    first_err = Some(e);
                    break;
                }
            }
        }
        if heartbeat {
            self.heartbeat = self.heartbeat.wrapping_add(1);
        }
        first_err
    }

    /// One period at `tick` (see the [module docs](self)); `Break` when the
    /// driver stopped.
    pub fn period<C: Clock + ?Sized>(&mut self, clock: &C, tick: Tick) -> ControlFlow<()> {
        let now = tick.woke;
        if self.started.is_none() {
            self.started = Some(tick.deadline);
            let msg = format!(
                "driver on {} with controller `{}`{}, {} frames in the map",
                self.bus.interface(),
                self.controller.name(),
                if self.config.dry_run {
                    " (dry run: valves held closed)"
                } else {
                    ""
                },
                self.map.frames.len()
            );
            self.event(0.0, "start", &msg);
        }
        let time = self.secs(now);
        self.record.period = tick.index;
        self.record.time = time;
        self.record.fault_now = false;
        self.record.stepped = false;
        self.record.experiment_time = None;
        self.record.command = Command::CLOSED;
        self.report.periods += 1;

        self.drain(clock, now);
        if self.stop.load(Ordering::SeqCst) && self.pending.is_none() && self.fault.is_none() {
            self.pending = Some(Fault::new(
                Trigger::OperatorStopSignal,
                "operator stop: SIGINT/SIGTERM",
            ));
        }
        let mut exp_time = None;
        if self.state == State::Running {
            exp_time = Some((tick.index - self.run_start) as f64 * self.config.period);
        }
        if let Some(f) = self.pending.take() {
            self.raise(f, now, tick.index, exp_time);
        }

        let mut command = Command::CLOSED;
        let mut telemetry = Telemetry::ZERO;
        let mut reference = Reference::hold(self.hold);
        if self.state == State::Waiting {
            let all = self
                .sensor_frames
                .iter()
                .all(|&i| self.last_rx[i].is_some());
            if all {
                self.state = State::Running;
                self.run_start = tick.index;
                self.last_check = tick.index;
                exp_time = Some(0.0);
                self.event(
                    time,
                    "running",
                    "every sensor frame received; controller starts",
                );
            } else if time > self.config.startup_timeout {
                let missing: Vec<String> = self
                    .sensor_frames
                    .iter()
                    .filter(|&&i| self.last_rx[i].is_none())
                    .map(|&i| self.map.frames[i].label())
                    .collect();
                let f = Fault::new(
                    Trigger::SensorMissing,
                    format!(
                        "no frame {} within the start-up time {:.3} s",
                        missing.join(", "),
                        self.config.startup_timeout
                    ),
                )
                .frame(missing.join(", "));
                self.raise(f, now, tick.index, None);
            }
        }
        if self.state == State::Running {
            let t = exp_time.unwrap_or(0.0);
            let first = tick.index == self.run_start;
            let mut fault = self.stale(now);
            let mut m = self.latest;
            m.time = t;
            if fault.is_none() && first {
                self.hold = m.q;
                let start = self.plan.at(0.0, &self.hold).q;
                fault = self.safety.check_start(&m, &start, &self.plan.tracked);
                if fault.is_none() {
                    self.controller.reset(&m);
                    self.safety.reset();
                }
            }
            if fault.is_none() {
                let periods = u32::try_from(tick.index - self.last_check).unwrap_or(u32::MAX);
                let samples = self.sample_spans();
                fault = self.safety.check_measurement_timed(&m, periods, &samples);
                self.last_check = tick.index;
                self.sample_at_check.clone_from(&self.sample_last);
            }
            reference = self.plan.at(t, &self.hold);
            if fault.is_none() {
                let (c, tel) = self.controller.step(&m, &reference);
                self.record.command = c;
                self.record.stepped = true;
                telemetry = tel;
                self.report.running_periods += 1;
                fault = self.safety.check_command(&c);
                if fault.is_none() {
                    let mut c = c.saturated();
                    for (i, a) in self.actuated.iter().enumerate() {
                        if !a {
                            c.u_head[i] = 0.0;
                            c.u_rod[i] = 0.0;
                        }
                    }
                    command = if self.config.dry_run {
                        Command::CLOSED
                    } else {
                        c
                    };
                }
            }
            match fault {
                Some(f) => self.raise(f, now, tick.index, Some(t)),
                None => {
                    let end = self.config.duration.or(self.plan.duration());
                    if end.is_some_and(|d| t >= d - 0.5 * self.config.period) {
                        self.event(
                            time,
                            "end",
                            &format!("experiment time {t:.4} s reached; valves closed"),
                        );
                        self.state = State::Safe;
                        self.hold_left = self.config.safe_hold;
                    }
                }
            }
            self.record.measurement = m;
        }
        let heartbeat = match self.state {
            State::Running | State::Waiting => true,
            State::Safe | State::Done => false,
        };
        if self.state != State::Running {
            command = Command::CLOSED;
        }
        let send_err = if self.state == State::Done {
            None
        } else {
            self.send_all(clock, &command, heartbeat)
        };
        if let Some(e) = send_err {
            self.bus_error(e);
            if let Some(f) = self.pending.take() {
                let was_running = self.state == State::Running;
                self.raise(f, now, tick.index, exp_time);
                if was_running {
                    // The safe state within this period: send it now.
                    command = Command::CLOSED;
                    let _ = self.send_all(clock, &command, false);
                }
            }
        }
        self.record.state = self.state;
        self.record.experiment_time = exp_time;
        self.record.reference = reference;
        self.record.sent = command;
        self.record.telemetry = telemetry;
        self.record.sent_closed = command == Command::CLOSED;
        self.write_row(tick, time, exp_time);
        if self.state == State::Safe {
            if self.hold_left == 0 {
                self.state = State::Done;
            } else {
                self.hold_left -= 1;
            }
        }
        if self.state == State::Done {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    fn stale(&self, now: u64) -> Option<Fault> {
        let timeout = self.safety.config.sensor_timeout;
        for &i in &self.sensor_frames {
            let age =
                self.last_rx[i].map_or(f64::INFINITY, |t| now.saturating_sub(t) as f64 * 1e-9);
            if age > timeout {
                let label = self.map.frames[i].label();
                return Some(
                    Fault::new(
                        Trigger::SensorStale,
                        format!(
                            "frame {label} last received {:.2} ms ago > rig.sensor_timeout {:.2} ms",
                            age * 1e3,
                            timeout * 1e3
                        ),
                    )
                    .frame(label)
                    .value(age, Some(timeout)),
                );
            }
        }
        None
    }

    fn write_row(&mut self, tick: Tick, time: f64, exp_time: Option<f64>) {
        let r = &self.record;
        for (k, row) in self.rows.iter_mut().enumerate() {
            *row = RowJoint {
                q: self.latest.q[k],
                p_head: self.latest.p_head[k],
                p_rod: self.latest.p_rod[k],
                // No reference is tracked unless the controller stepped.
                q_ref: if r.stepped {
                    r.reference.q[k]
                } else {
                    f64::NAN
                },
                u_head: r.command.u_head[k],
                u_rod: r.command.u_rod[k],
                sent_head: r.sent.u_head[k],
                sent_rod: r.sent.u_rod[k],
                mode: r.telemetry.mode[k],
            };
        }
        let fault = if r.fault_now {
            self.fault.as_ref().map(|f| f.trigger.code())
        } else {
            None
        };
        let state = r.state.name();
        let latency = tick.woke.saturating_sub(tick.deadline) as f64 * 1e-3;
        let rejected = self.report.rejected.total();
        if let Some(csv) = &mut self.logs.csv {
            let _ = csv.row(
                time, tick.index, state, latency, exp_time, &self.rows, rejected, fault,
            );
        }
        if let Some(l) = &mut self.logs.candump {
            let _ = l.flush();
        }
    }

    /// Runs the loop on `clock` until the driver stops, with the first
    /// deadline at `start` (ns; `None`: one period from now); returns the
    /// report (with the loop timing).
    pub fn run<C: Clock + ?Sized>(&mut self, clock: &mut C, start: Option<u64>) -> RigReport {
        let period = (self.config.period * 1e9).round() as u64;
        let mut stats = TimingStats::new(period);
        run_periodic(clock, period, start, &mut stats, |c, tick| {
            self.period(&*c, tick)
        });
        self.finish(Some(stats.summary()))
    }

    /// Ends the run: writes the summary to the event log, flushes, returns
    /// the report.
    pub fn finish(&mut self, timing: Option<TimingSummary>) -> RigReport {
        self.report.timing = timing;
        let t = self.record.time;
        if let Some(s) = timing {
            self.event(t, "timing", &s.to_string());
        }
        let r = self.report.rejected;
        let msg = format!(
            "{} periods ({} running), {} frames received, {} sent, rejected: {} unknown id, {} wrong direction, {} remote, {} wrong DLC, {} out of range; {} bus warnings; {} saturated signals",
            self.report.periods,
            self.report.running_periods,
            self.report.frames_received,
            self.report.frames_sent,
            r.unknown_id,
            r.wrong_direction,
            r.remote_frame,
            r.wrong_dlc,
            r.out_of_range,
            self.report.bus_warnings,
            self.report.saturated_signals
        );
        self.event(t, "summary", &msg);
        if let Some(l) = &mut self.logs.candump {
            let _ = l.flush();
        }
        self.report.clone()
    }

    /// The bus (tests inspect an in-memory one).
    pub fn bus(&mut self) -> &mut B {
        &mut self.bus
    }
}
