//! Time for the rig loop: the [`Clock`] abstraction (the monotonic clock
//! with absolute-deadline sleeps, or simulated time for tests), the
//! periodic loop with its jitter and overrun statistics, and the optional
//! real-time setup (SCHED_FIFO, mlockall).
//!
//! [`MonotonicClock::sleep_until`] is `clock_nanosleep(CLOCK_MONOTONIC,
//! TIMER_ABSTIME, deadline)`: the deadline is absolute, so the period does not
//! drift with the loop's own run time, and a sleep interrupted by a signal
//! resumes to the same deadline.
//!
//! [`run_periodic`] wakes at `start + k·T`. The **latency** of a period is
//! its wake-up time minus its deadline (what cyclictest reports); an
//! **overrun** is a period whose work ended after the next deadline. After
//! an overrun the deadlines already missed are skipped (counted in
//! [`TimingSummary::skipped`]) and the loop stays on the `start + k·T` grid.

use std::ops::ControlFlow;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use serde::Serialize;

/// A clock for the periodic loop.
pub trait Clock {
    /// Monotonic time, ns.
    fn now(&self) -> u64;
    /// Sleeps until `now() ≥ deadline` (returns at once when it is past).
    fn sleep_until(&mut self, deadline: u64);
    /// Wall-clock time since the Unix epoch (for log timestamps).
    fn wall(&self) -> Duration;
}

/// CLOCK_MONOTONIC with `clock_nanosleep(TIMER_ABSTIME)`.
#[derive(Clone, Copy, Debug, Default)]
pub struct MonotonicClock;

impl Clock for MonotonicClock {
    fn now(&self) -> u64 {
        use nix::time::{ClockId, clock_gettime};
        match clock_gettime(ClockId::CLOCK_MONOTONIC) {
            Ok(t) => (t.tv_sec() as u64)
                .saturating_mul(1_000_000_000)
                .saturating_add(t.tv_nsec() as u64),
            Err(_) => 0,
        }
    }

    fn sleep_until(&mut self, deadline: u64) {
        use nix::sys::time::TimeSpec;
        use nix::time::{ClockId, ClockNanosleepFlags, clock_nanosleep};
        let ts = TimeSpec::new(
            (deadline / 1_000_000_000) as nix::libc::time_t,
            (deadline % 1_000_000_000) as nix::libc::c_long,
        );
        loop {
            match clock_nanosleep(
                ClockId::CLOCK_MONOTONIC,
                ClockNanosleepFlags::TIMER_ABSTIME,
                &ts,
            ) {
                // Interrupted by a signal: the deadline is absolute, sleep on.
                Err(nix::errno::Errno::EINTR) => continue,
                _ => return,
            }
        }
    }

    fn wall(&self) -> Duration {
        SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .unwrap_or_default()
    }
}

/// Simulated time: a shared nanosecond counter; sleeping jumps to the
/// deadline. Share the counter with an in-memory bus
/// ([`MemTime::Simulated`](crate::bus::MemTime)) so frame times agree.
#[derive(Clone, Debug, Default)]
pub struct SimClock {
    now: Arc<AtomicU64>,
}

impl SimClock {
    /// A clock at 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// The shared counter.
    pub fn counter(&self) -> Arc<AtomicU64> {
        self.now.clone()
    }

    /// Sets the time (ns); never goes backwards.
    pub fn set(&self, ns: u64) {
        self.now.fetch_max(ns, Ordering::SeqCst);
    }
}

impl Clock for SimClock {
    fn now(&self) -> u64 {
        self.now.load(Ordering::SeqCst)
    }
    fn sleep_until(&mut self, deadline: u64) {
        self.set(deadline);
    }
    fn wall(&self) -> Duration {
        Duration::from_nanos(self.now())
    }
}

/// Latency histogram resolution, ns.
pub const HISTOGRAM_BIN_NS: u64 = 50;
/// Latencies up to this are binned (longer ones only counted and in `max`), ns.
pub const HISTOGRAM_RANGE_NS: u64 = 20_000_000;

/// Period statistics with bounded memory (a 50 ns histogram up to 20 ms):
/// nothing is allocated while the loop runs.
#[derive(Clone, Debug)]
pub struct TimingStats {
    period: u64,
    latency: Vec<u32>,
    latency_max: u64,
    exec: Vec<u32>,
    exec_max: u64,
    periods: u64,
    overruns: u64,
    skipped: u64,
}

/// Percentiles of the period statistics, µs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TimingSummary {
    /// Nominal period, µs.
    pub period_us: f64,
    /// Periods run.
    pub periods: u64,
    /// Wake-up latency (wake − deadline), median, µs.
    pub latency_p50_us: f64,
    /// Wake-up latency, 99th percentile, µs.
    pub latency_p99_us: f64,
    /// Wake-up latency, largest, µs.
    pub latency_max_us: f64,
    /// Work per period (wake → done), median, µs.
    pub exec_p50_us: f64,
    /// Work per period, 99th percentile, µs.
    pub exec_p99_us: f64,
    /// Work per period, largest, µs.
    pub exec_max_us: f64,
    /// Periods whose work ended after the next deadline.
    pub overruns: u64,
    /// Deadlines skipped after overruns.
    pub skipped: u64,
}

impl TimingStats {
    /// Statistics for a loop with period `period` ns.
    pub fn new(period: u64) -> Self {
        let bins = (HISTOGRAM_RANGE_NS / HISTOGRAM_BIN_NS) as usize;
        TimingStats {
            period,
            latency: vec![0; bins],
            latency_max: 0,
            exec: vec![0; bins],
            exec_max: 0,
            periods: 0,
            overruns: 0,
            skipped: 0,
        }
    }

    fn bin(hist: &mut [u32], max: &mut u64, ns: u64) {
        *max = (*max).max(ns);
        // Beyond the histogram only the maximum is kept; percentiles that
        // fall there report it.
        if let Some(b) = hist.get_mut((ns / HISTOGRAM_BIN_NS) as usize) {
            *b = b.saturating_add(1);
        }
    }

    /// Records one period: wake-up latency and work time, ns; whether it
    /// overran and how many deadlines were skipped after it.
    pub fn record(&mut self, latency: u64, exec: u64, overrun: bool, skipped: u64) {
        self.periods += 1;
        Self::bin(&mut self.latency, &mut self.latency_max, latency);
        Self::bin(&mut self.exec, &mut self.exec_max, exec);
        self.overruns += u64::from(overrun);
        self.skipped += skipped;
    }

    fn percentile(hist: &[u32], max: u64, total: u64, p: f64) -> f64 {
        if total == 0 {
            return 0.0;
        }
        let rank = ((p * total as f64).ceil() as u64).clamp(1, total);
        let mut seen = 0u64;
        for (i, c) in hist.iter().enumerate() {
            seen += u64::from(*c);
            if seen >= rank {
                // The bin's upper edge, but never above the exact maximum.
                return (((i as u64 + 1) * HISTOGRAM_BIN_NS).min(max)) as f64 * 1e-3;
            }
        }
        max as f64 * 1e-3
    }

    /// The summary.
    pub fn summary(&self) -> TimingSummary {
        let n = self.periods;
        let lat = |p| Self::percentile(&self.latency, self.latency_max, n, p);
        let exe = |p| Self::percentile(&self.exec, self.exec_max, n, p);
        TimingSummary {
            period_us: self.period as f64 * 1e-3,
            periods: n,
            latency_p50_us: lat(0.5),
            latency_p99_us: lat(0.99),
            latency_max_us: self.latency_max as f64 * 1e-3,
            exec_p50_us: exe(0.5),
            exec_p99_us: exe(0.99),
            exec_max_us: self.exec_max as f64 * 1e-3,
            overruns: self.overruns,
            skipped: self.skipped,
        }
    }
}

impl std::fmt::Display for TimingSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} periods of {:.1} µs: wake-up latency p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs; \
             work p50 {:.1} µs, p99 {:.1} µs, max {:.1} µs; {} overruns, {} deadlines skipped",
            self.periods,
            self.period_us,
            self.latency_p50_us,
            self.latency_p99_us,
            self.latency_max_us,
            self.exec_p50_us,
            self.exec_p99_us,
            self.exec_max_us,
            self.overruns,
            self.skipped
        )
    }
}

/// One wake-up of the periodic loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Tick {
    /// Period index on the `start + k·T` grid (skipped deadlines included).
    pub index: u64,
    /// The deadline, ns (clock time).
    pub deadline: u64,
    /// When the loop woke, ns.
    pub woke: u64,
    /// Wall-clock time at the wake-up.
    pub wall: Duration,
}

/// Runs `body` every `period` ns on absolute deadlines, from `start` (ns;
/// `None`: one period from now), until it returns `Break`. Records every
/// period in `stats`.
pub fn run_periodic<C: Clock + ?Sized, R>(
    clock: &mut C,
    period: u64,
    start: Option<u64>,
    stats: &mut TimingStats,
    mut body: impl FnMut(&mut C, Tick) -> ControlFlow<R>,
) -> R {
    let period = period.max(1);
    let start = start.unwrap_or_else(|| clock.now() + period);
    let mut k = 0u64;
    loop {
        let deadline = start + k * period;
        clock.sleep_until(deadline);
        let woke = clock.now();
        let tick = Tick {
            index: k,
            deadline,
            woke,
            wall: clock.wall(),
        };
        let flow = body(clock, tick);
        let done = clock.now();
        let next = deadline + period;
        let (overrun, skip) = if done > next {
            (true, (done - next) / period)
        } else {
            (false, 0)
        };
        stats.record(
            woke.saturating_sub(deadline),
            done.saturating_sub(woke),
            overrun,
            skip,
        );
        if let ControlFlow::Break(r) = flow {
            return r;
        }
        k += 1 + skip;
    }
}

/// Makes SIGINT and SIGTERM set `flag` (the loops check it every period:
/// operator stop → safe state → flush → exit). A second signal while the
/// flag is already set exits the process at once with status 130.
pub fn stop_on_signals(flag: &Arc<std::sync::atomic::AtomicBool>) -> std::io::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    for sig in [SIGINT, SIGTERM] {
        // Registered first, so it sees the flag as it was before this signal.
        signal_hook::flag::register_conditional_shutdown(sig, 130, flag.clone())?;
        signal_hook::flag::register(sig, flag.clone())?;
    }
    Ok(())
}

/// What `--realtime` achieved.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RealtimeStatus {
    /// SCHED_FIFO at this priority, or why not.
    pub fifo: Result<u8, String>,
    /// mlockall(MCL_CURRENT | MCL_FUTURE), or why not.
    pub mlockall: Result<(), String>,
}

impl std::fmt::Display for RealtimeStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.fifo {
            Ok(p) => write!(f, "SCHED_FIFO priority {p}")?,
            Err(e) => write!(
                f,
                "SCHED_FIFO not set ({e}); running with the normal scheduler"
            )?,
        }
        match &self.mlockall {
            Ok(()) => write!(f, "; memory locked (mlockall)"),
            Err(e) => write!(f, "; memory not locked ({e})"),
        }
    }
}

/// Real-time priority `--realtime` asks for (of SCHED_FIFO's 1..=99).
pub const REALTIME_PRIORITY: u8 = 80;

/// Puts the calling thread under SCHED_FIFO at `priority` (1..=99) and
/// locks the process's memory. Failures (no CAP_SYS_NICE / RLIMIT_RTPRIO,
/// RLIMIT_MEMLOCK) are reported, not fatal: the loop runs anyway.
pub fn enable_realtime(priority: u8) -> RealtimeStatus {
    let fifo = set_fifo(priority);
    let mlockall = {
        use nix::sys::mman::{MlockAllFlags, mlockall};
        mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE)
            .map_err(|e| format!("{e}; raise `ulimit -l` or run with CAP_IPC_LOCK"))
    };
    RealtimeStatus { fifo, mlockall }
}

fn set_fifo(priority: u8) -> Result<u8, String> {
    use thread_priority::unix::{
        RealtimeThreadSchedulePolicy, ThreadSchedulePolicy, set_thread_priority_and_policy,
        thread_native_id,
    };
    use thread_priority::{ThreadPriority, ThreadPriorityValue};
    let p = priority.clamp(1, 99);
    let value = ThreadPriorityValue::try_from(p).map_err(|e| e.to_string())?;
    set_thread_priority_and_policy(
        thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map(|()| p)
    .map_err(|e| match e {
        thread_priority::Error::OS(code) if code == nix::libc::EPERM => {
            "not permitted: needs CAP_SYS_NICE or an RLIMIT_RTPRIO (`ulimit -r`) ≥ the priority"
                .to_string()
        }
        other => other.to_string(),
    })
}
