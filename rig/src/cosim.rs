//! Driver and emulator on one in-memory bus in simulated time: the
//! deterministic whole-loop test bench.
//!
//! Period `k`: the bus time is set to `k·T`, the emulator runs (reads the
//! valve frames, publishes `x_k`, integrates), the time moves on by the
//! phase (default half a period: the sensor frames are that old when the
//! driver reads them), the driver runs. The tracking metrics are those of
//! the *true* plant state the emulator published against the driver's
//! reference at the same instant — what `hydrac sim` scores — so the two can
//! be compared directly.

use std::ops::ControlFlow;

use super::bus::MemBus;
use super::driver::{Driver, RigReport};
use super::emulator::{Emulator, EmulatorReport};
use super::rt::{SimClock, Tick};
use hydrac_runtime::metrics::{Metrics, MetricsRecorder, Sample};

/// The result of a co-simulation.
#[derive(Clone, Debug)]
pub struct CoSimResult {
    /// The driver's report.
    pub driver: RigReport,
    /// The emulator's report.
    pub emulator: EmulatorReport,
    /// Tracking metrics of the true plant over the periods the controller
    /// stepped (per tracked joint of the emulator's experiment).
    pub metrics: Metrics,
    /// Periods run.
    pub periods: u64,
}

/// Runs `driver` against `emulator` on their shared in-memory bus with
/// `clock` (whose counter the bus uses, [`MemTime::Simulated`]) for at most
/// `max_periods`, with the driver `phase` s after the emulator in every
/// period. `hook` runs after every period (fault injection, checks).
///
/// [`MemTime::Simulated`]: super::bus::MemTime::Simulated
pub fn cosimulate<const N: usize>(
    driver: &mut Driver<N, MemBus>,
    emulator: &mut Emulator<N, MemBus>,
    clock: &SimClock,
    phase: f64,
    max_periods: u64,
    mut hook: impl FnMut(u64, &mut Driver<N, MemBus>, &mut Emulator<N, MemBus>),
) -> CoSimResult {
    let setup = emulator.setup().clone();
    let period = (1e9 / setup.control_rate).round() as u64;
    let phase_ns = (phase.max(0.0) * 1e9).round() as u64;
    let tracked = setup.tracked.clone();
    let n = tracked.len();
    let mut metrics = MetricsRecorder::new(setup.metrics.clone());
    let (mut error, mut ph, mut pr, mut mode) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0i8; n]);
    let zeros = vec![0.0; n];
    let zeros2 = vec![[0.0; 2]; n];
    let mut spools = vec![[0.0; 2]; n];
    let mut setpoint = vec![0.0; n];
    let mut periods = 0;
    for k in 0..max_periods {
        periods = k + 1;
        let t = k * period;
        clock.set(t);
        let tick = Tick {
            index: k,
            deadline: t,
            woke: t,
            wall: std::time::Duration::from_nanos(t),
        };
        let emu = emulator.period(clock, tick);
        clock.set(t + phase_ns);
        let dtick = Tick {
            index: k,
            deadline: t,
            woke: t + phase_ns,
            wall: std::time::Duration::from_nanos(t + phase_ns),
        };
        let flow = driver.period(clock, dtick);
        let rec = *driver.last();
        if let (true, Some(te)) = (rec.stepped, rec.experiment_time) {
            let x = emulator.published();
            for (s, &i) in tracked.iter().enumerate() {
                error[s] = x.q[i] - rec.reference.q[i];
                ph[s] = x.p_head[i];
                pr[s] = x.p_rod[i];
                mode[s] = rec.telemetry.mode[i];
                setpoint[s] = rec.telemetry.offside_setpoint[i];
                spools[s] = [x.spool_head[i], x.spool_rod[i]];
            }
            metrics.record(&Sample {
                time: te,
                error: &error,
                p_head: &ph,
                p_rod: &pr,
                mode: &mode,
                offside_setpoint: &setpoint,
                velocity: &zeros,
                torque: &zeros,
                edge_flow: &zeros2,
                edge_drop: &zeros2,
                supply_pressure: 0.0,
                supply_flow: 0.0,
                demand_pressure: 0.0,
                spool: &spools,
            });
        }
        hook(k, driver, emulator);
        if flow.is_break() || matches!(emu, ControlFlow::Break(())) {
            break;
        }
    }
    CoSimResult {
        driver: driver.finish(None),
        emulator: emulator.report().clone(),
        metrics: metrics.finish(),
        periods,
    }
}
