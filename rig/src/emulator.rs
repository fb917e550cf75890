//! The rig emulator: the simulator's true plant (nominal model plus
//! `uncertainty.plant`, sensor noise and quantization exactly as
//! `hydrac sim` has them) behind the rig's CAN map, so the whole loop runs
//! with no hardware — over an in-memory bus in simulated time (tests) or
//! over SocketCAN in real time (`hydrac emulate`).
//!
//! Every period `k` ([`Emulator::period`], plant time `t_k = k·T`):
//!
//! 1. drain the bus: valve frames update the held command of their joints
//!    (zero-order hold); other frames are counted (rejects as in the codec);
//! 2. publish: measure the true state `x_k` (the simulator's noise stream and
//!    draw order, encoder quantization), encode and send the sensor frames
//!    (the operator status frame every [`EmulatorConfig::status_every`]
//!    periods, at once when the stop changes);
//! 3. integrate the plant over one period with the held command.
//!
//! With [`CommandTiming::NextPeriod`] (the default) step 3 integrates
//! `[t_k, t_{k+1}]` right after publishing `x_k`, with the command held at
//! `t_k` — computed by the driver from `x_{k−1}`: one period of transport
//! delay, as on a rig where the sensors sample, the controller computes and
//! the valves act in successive periods. This is the simulator's default
//! timing (`control.latency` defaults to one control period, see
//! [`hydrac_runtime::sim`]'s latency section): `hydrac sim` with a spec that gives no
//! latency and this emulator run the same loop. [`CommandTiming::SamePeriod`]
//! integrates `[t_{k−1}, t_k]` at tick `k` before publishing, with the command
//! the driver computed from `x_{k−1}`: no delay, the simulator at
//! `SimOptions { latency: Some(0.0), .. }` (`control.latency: 0 s`). With
//! either timing a run differs from the simulation at the same latency only
//! by the bus quantization (`runtime/tests/rig_e2e.rs` checks both, per
//! joint).
//!
//! A valve amplifier's command watchdog is modelled: when no valve frame
//! arrived for [`EmulatorConfig::watchdog`] the held command becomes closed.

use std::io;
use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use hydrac_core::plant::PlantState;
use hydrac_core::{Command, Measurement};
use hydrac_spec::schema::Direction;
use serde::Serialize;

use super::bus::{Bus, CanFrame};
use super::codec::{CanMap, Quantity, RejectCounts};
use super::logs::EventLog;
use super::rt::{Clock, Tick, TimingStats, TimingSummary, run_periodic};
use hydrac_runtime::noise::Gaussian;
use hydrac_runtime::sim::{Integrator, Method, SimSetup};

/// When a received command acts on the plant (see the [module docs](self)).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CommandTiming {
    /// From the period after it arrived: one period of transport delay (the
    /// simulator's default latency).
    #[default]
    NextPeriod,
    /// Over the period that just ended: no delay (the simulator at zero
    /// latency).
    SamePeriod,
}

/// Default valve-amplifier command watchdog, s.
pub const DEFAULT_WATCHDOG: f64 = 0.1;

/// How the emulator runs.
#[derive(Clone, Debug, PartialEq)]
pub struct EmulatorConfig {
    /// When commands act.
    pub timing: CommandTiming,
    /// Integration steps per period.
    pub substeps: u32,
    /// Sensor noise on.
    pub noise: bool,
    /// Noise seed (`None`: the experiment's).
    pub seed: Option<u64>,
    /// From this plant time on the operator stop is pressed, s.
    pub stop_at: Option<f64>,
    /// The held command closes when no valve frame came for this long, s.
    pub watchdog: Option<f64>,
    /// The operator status frame is sent every this many periods.
    pub status_every: u32,
    /// Run length, s (`None`: until stopped).
    pub duration: Option<f64>,
}

impl Default for EmulatorConfig {
    fn default() -> Self {
        EmulatorConfig {
            timing: CommandTiming::default(),
            substeps: hydrac_runtime::sim::DEFAULT_SUBSTEPS,
            noise: true,
            seed: None,
            stop_at: None,
            watchdog: Some(DEFAULT_WATCHDOG),
            status_every: 10,
            duration: None,
        }
    }
}

/// What an emulator run did.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct EmulatorReport {
    /// Periods run.
    pub periods: u64,
    /// Frames received.
    pub frames_received: u64,
    /// Frames sent.
    pub frames_sent: u64,
    /// Valve frames applied.
    pub commands: u64,
    /// Rejected frames by reason.
    pub rejected: RejectCounts,
    /// Bus errors seen (the emulator goes on).
    pub bus_errors: u64,
    /// Times the command watchdog closed the valves.
    pub watchdog_trips: u64,
    /// Integration steps that ended on an end stop.
    pub end_stop_contacts: u64,
    /// Why the plant state became unusable, if it did.
    pub diverged: Option<String>,
    /// Loop timing (real clock runs).
    pub timing: Option<TimingSummary>,
}

/// The rig emulator (see the [module docs](self)).
pub struct Emulator<const N: usize, B: Bus> {
    setup: SimSetup<N>,
    map: CanMap,
    bus: B,
    config: EmulatorConfig,
    integ: Integrator<N>,
    x: PlantState<f64, N>,
    published: PlantState<f64, N>,
    measured: Measurement<N>,
    held: Command<N>,
    noise: Gaussian,
    actuated: [bool; N],
    last_command: Option<u64>,
    watchdog_open: bool,
    stop_sent: Option<bool>,
    tx: Vec<CanFrame>,
    has_sensors: Vec<bool>,
    events: Option<EventLog>,
    csv: Option<Box<dyn io::Write + Send>>,
    line: String,
    stop: Arc<AtomicBool>,
    report: EmulatorReport,
}

impl<const N: usize, B: Bus> Emulator<N, B> {
    /// An emulator of `setup` (true plant, sensors, experiment start pose)
    /// behind `map` on `bus`.
    pub fn new(setup: SimSetup<N>, map: CanMap, bus: B, config: EmulatorConfig) -> Self {
        let substeps = config.substeps.max(1);
        let h = 1.0 / setup.control_rate / f64::from(substeps);
        let integ = Integrator::new(
            setup.plant.clone(),
            setup.disturbance,
            Method::default(),
            h,
            substeps,
        );
        let x = setup.initial_state();
        let noise = Gaussian::new(config.seed.unwrap_or(setup.experiment.seed));
        let actuated = setup.plant.actuated();
        let rx_indices: Vec<usize> = map.frames_of(Direction::Rx).collect();
        let has_sensors = rx_indices
            .iter()
            .map(|&i| map.frames[i].is_sensor_frame())
            .collect();
        Emulator {
            setup,
            map,
            bus,
            config,
            integ,
            x,
            published: x,
            measured: Measurement::ZERO,
            held: Command::CLOSED,
            noise,
            actuated,
            last_command: None,
            watchdog_open: false,
            stop_sent: None,
            tx: Vec::with_capacity(16),
            has_sensors,
            events: None,
            csv: None,
            line: String::with_capacity(1024),
            stop: Arc::new(AtomicBool::new(false)),
            report: EmulatorReport::default(),
        }
    }

    /// Writes events (start, watchdog, rejects, bus errors) to `log`.
    pub fn set_events(&mut self, log: EventLog) {
        self.events = Some(log);
    }

    /// Writes the true plant state every period to `out` as CSV: `time`,
    /// then per joint `q, qd, p_head, p_rod, held_head, held_rod` (SI).
    pub fn set_csv(&mut self, mut out: Box<dyn io::Write + Send>) -> io::Result<()> {
        let mut h = String::from("time");
        for name in self.map.joints.iter().take(N) {
            for c in ["q", "qd", "p_head", "p_rod", "held_head", "held_rod"] {
                h.push_str(&format!(",{c}_{name}"));
            }
        }
        h.push('\n');
        out.write_all(h.as_bytes())?;
        out.flush()?;
        self.csv = Some(out);
        Ok(())
    }

    /// The stop flag (SIGINT/SIGTERM end the emulator).
    pub fn stop_flag(&self) -> Arc<AtomicBool> {
        self.stop.clone()
    }

    /// The true state published in the last period.
    pub fn published(&self) -> &PlantState<f64, N> {
        &self.published
    }

    /// The measurement published in the last period.
    pub fn measured(&self) -> &Measurement<N> {
        &self.measured
    }

    /// The command held now.
    pub fn held(&self) -> &Command<N> {
        &self.held
    }

    /// The setup.
    pub fn setup(&self) -> &SimSetup<N> {
        &self.setup
    }

    /// The report so far.
    pub fn report(&self) -> &EmulatorReport {
        &self.report
    }

    /// The bus.
    pub fn bus(&mut self) -> &mut B {
        &mut self.bus
    }

    /// Replaces the plant state (tests start near a limit, for instance).
    pub fn set_state(&mut self, x: PlantState<f64, N>) {
        self.x = x;
        self.published = x;
    }

    fn event(&mut self, time: f64, kind: &str, msg: &str) {
        if let Some(e) = &mut self.events {
            let _ = e.event(time, kind, msg);
        }
    }

    fn measure(&mut self, time: f64) -> Measurement<N> {
        hydrac_runtime::sim::measure(
            &self.setup,
            &self.x,
            time,
            &mut self.noise,
            self.config.noise,
        )
    }

    fn drain(&mut self, now: u64, time: f64) {
        for _ in 0..super::driver::MAX_FRAMES_PER_PERIOD {
            match self.bus.recv(None) {
                Ok(None) => break,
                Ok(Some(rx)) => {
                    self.report.frames_received += 1;
                    match self.map.decode(&rx.frame, Direction::Tx) {
                        Ok(d) => {
                            let mut valve = false;
                            for &(q, v) in d.values() {
                                match q {
                                    Quantity::HeadValve(j) if j < N => {
                                        self.held.u_head[j] = v;
                                        valve = true;
                                    }
                                    Quantity::RodValve(j) if j < N => {
                                        self.held.u_rod[j] = v;
                                        valve = true;
                                    }
                                    _ => {}
                                }
                            }
                            if valve {
                                self.report.commands += 1;
                                self.last_command = Some(now);
                                if self.watchdog_open {
                                    self.watchdog_open = false;
                                    self.event(time, "watchdog", "valve frames again");
                                }
                            }
                        }
                        Err(r) => {
                            let n = self.report.rejected.count(&r);
                            if n <= 10 {
                                let msg = r.describe(&self.map, &rx.frame);
                                self.event(time, &format!("rejected {}", r.code()), &msg);
                            }
                        }
                    }
                }
                Err(e) => {
                    self.report.bus_errors += 1;
                    if self.report.bus_errors <= 10 {
                        self.event(time, "bus_error", &e.to_string());
                    }
                    if !e.is_fatal() {
                        continue;
                    }
                    break;
                }
            }
        }
        if let (Some(w), Some(last)) = (self.config.watchdog, self.last_command)
            && !self.watchdog_open
            && now.saturating_sub(last) as f64 * 1e-9 > w
        {
            self.watchdog_open = true;
            self.held = Command::CLOSED;
            self.report.watchdog_trips += 1;
            self.event(
                time,
                "watchdog",
                &format!("no valve frame for {:.0} ms: valves closed", w * 1e3),
            );
        }
    }

    fn integrate(&mut self) {
        let mut cmd = self.held.saturated();
        for (i, a) in self.actuated.iter().enumerate() {
            if !a {
                cmd.u_head[i] = 0.0;
                cmd.u_rod[i] = 0.0;
            }
        }
        let u = self.integ.input(&cmd);
        for _ in 0..self.config.substeps.max(1) {
            self.integ.step(&mut self.x, &u);
        }
        self.report.end_stop_contacts = self.integ.end_stop_contacts();
        let bad = (0..N).find(|&i| {
            ![self.x.q[i], self.x.qd[i], self.x.p_head[i], self.x.p_rod[i]]
                .iter()
                .all(|v| v.is_finite())
        });
        if let Some(i) = bad
            && self.report.diverged.is_none()
        {
            self.report.diverged = Some(format!("the plant state of joint {i} is not finite"));
        }
    }

    fn publish(&mut self, k: u64, time: f64) {
        self.published = self.x;
        let m = self.measure(time);
        self.measured = m;
        let stop = self.config.stop_at.is_some_and(|s| time >= s);
        self.map.encode_sensors(&m, stop, k, &mut self.tx);
        let status_due = self.stop_sent != Some(stop)
            || k.is_multiple_of(u64::from(self.config.status_every.max(1)));
        for i in 0..self.tx.len() {
            let f = self.tx[i];
            if !self.has_sensors.get(i).copied().unwrap_or(true) && !status_due {
                continue;
            }
            match self.bus.send(&f) {
                Ok(()) => self.report.frames_sent += 1,
                Err(e) => {
                    self.report.bus_errors += 1;
                    if self.report.bus_errors <= 10 {
                        self.event(time, "bus_error", &e.to_string());
                    }
                }
            }
        }
        if status_due {
            self.stop_sent = Some(stop);
        }
    }

    fn write_row(&mut self, time: f64) {
        let Some(out) = &mut self.csv else { return };
        use std::fmt::Write as _;
        let l = &mut self.line;
        l.clear();
        let _ = write!(l, "{time:.6}");
        for i in 0..self.map.joints.len().min(N) {
            let x = &self.published;
            let _ = write!(
                l,
                ",{},{},{},{},{},{}",
                x.q[i], x.qd[i], x.p_head[i], x.p_rod[i], self.held.u_head[i], self.held.u_rod[i]
            );
        }
        l.push('\n');
        if out
            .write_all(l.as_bytes())
            .and_then(|()| out.flush())
            .is_err()
        {
            self.csv = None;
        }
    }

    /// One period at `tick` (see the [module docs](self)); `Break` at the
    /// end of the duration, on the stop flag or when the plant diverged.
    pub fn period<C: Clock + ?Sized>(&mut self, _clock: &C, tick: Tick) -> ControlFlow<()> {
        let k = self.report.periods;
        let period = 1.0 / self.setup.control_rate;
        let time = k as f64 * period;
        if k == 0 {
            let msg = format!(
                "emulating `{}` on {} ({} frames, commands act {})",
                self.setup.spec_name,
                self.bus.interface(),
                self.map.frames.len(),
                match self.config.timing {
                    CommandTiming::NextPeriod => "in the next period",
                    CommandTiming::SamePeriod => "over the period that ended (no latency)",
                }
            );
            self.event(0.0, "start", &msg);
        }
        self.report.periods += 1;
        self.drain(tick.woke, time);
        match self.config.timing {
            CommandTiming::NextPeriod => {
                self.publish(k, time);
                self.write_row(time);
                self.integrate();
            }
            CommandTiming::SamePeriod => {
                if k > 0 {
                    self.integrate();
                }
                self.publish(k, time);
                self.write_row(time);
            }
        }
        let over = self
            .config
            .duration
            .is_some_and(|d| time + 0.5 * period >= d);
        if over || self.stop.load(Ordering::SeqCst) || self.report.diverged.is_some() {
            if let Some(d) = self.report.diverged.clone() {
                self.event(time, "diverged", &d);
            }
            self.event(time, "end", &format!("{} periods", self.report.periods));
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }

    /// Runs in real time on `clock` until the duration, the stop flag or a
    /// divergence.
    pub fn run<C: Clock + ?Sized>(&mut self, clock: &mut C, start: Option<u64>) -> EmulatorReport {
        let period = (1e9 / self.setup.control_rate).round() as u64;
        let mut stats = TimingStats::new(period);
        run_periodic(clock, period, start, &mut stats, |c, tick| {
            self.period(&*c, tick)
        });
        self.report.timing = Some(stats.summary());
        self.report.clone()
    }
}
