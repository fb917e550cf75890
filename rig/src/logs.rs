//! The rig's logs: the per-period CSV, the event log, and an in-memory sink
//! for tests. Every writer here is flushed once per period (the CSV and the
//! bus log) or per event, so a crash or Ctrl-C loses at most the period
//! being written. Give them unbuffered files: each flush is one `write`.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::sync::{Arc, Mutex};

/// A `Write` into shared memory (tests read what the driver logged).
#[derive(Clone, Debug, Default)]
pub struct MemorySink(Arc<Mutex<Vec<u8>>>);

impl MemorySink {
    /// An empty sink.
    pub fn new() -> Self {
        Self::default()
    }

    /// Everything written so far, as text (lossy).
    pub fn text(&self) -> String {
        let v = self.0.lock().unwrap_or_else(|p| p.into_inner());
        String::from_utf8_lossy(&v).into_owned()
    }
}

impl Write for MemorySink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.0
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// One row of the period CSV (per joint slot: measured q, p_head, p_rod,
/// reference q, the controller's u_head/u_rod, what was sent, the mode).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RowJoint {
    /// Measured position.
    pub q: f64,
    /// Measured head pressure.
    pub p_head: f64,
    /// Measured rod pressure.
    pub p_rod: f64,
    /// Reference position.
    pub q_ref: f64,
    /// The controller's head-valve command.
    pub u_head: f64,
    /// The controller's rod-valve command.
    pub u_rod: f64,
    /// The head-valve command sent.
    pub sent_head: f64,
    /// The rod-valve command sent.
    pub sent_rod: f64,
    /// The controller's mode.
    pub mode: i8,
}

/// The per-period CSV log.
///
/// Columns: `time` (s since the driver started), `period`, `state`
/// (`waiting`, `running`, `safe`), `latency_us` (wake-up latency),
/// `experiment_time` (empty unless running), then per joint
/// `q_<j>, p_head_<j>, p_rod_<j>, q_ref_<j>, u_head_<j>, u_rod_<j>,
/// sent_head_<j>, sent_rod_<j>, mode_<j>` (SI; `q_ref` is `NaN` in periods
/// the controller did not step; `u_*` is what the controller asked, `sent_*`
/// what went on the bus), `rejected` (frames rejected so
/// far), `fault` (the trigger code in the period it latched).
pub struct PeriodCsv {
    out: Box<dyn Write + Send>,
    line: String,
    joints: usize,
}

impl PeriodCsv {
    /// A log of `joints` (names) into `out`; writes the header.
    pub fn new(mut out: Box<dyn Write + Send>, joints: &[String]) -> io::Result<Self> {
        let mut h = String::from("time,period,state,latency_us,experiment_time");
        for j in joints {
            for c in [
                "q",
                "p_head",
                "p_rod",
                "q_ref",
                "u_head",
                "u_rod",
                "sent_head",
                "sent_rod",
                "mode",
            ] {
                let _ = write!(h, ",{c}_{j}");
            }
        }
        h.push_str(",rejected,fault\n");
        out.write_all(h.as_bytes())?;
        out.flush()?;
        Ok(PeriodCsv {
            out,
            line: String::with_capacity(256 + joints.len() * 160),
            joints: joints.len(),
        })
    }

    /// Writes one row and flushes it.
    #[allow(clippy::too_many_arguments)]
    pub fn row(
        &mut self,
        time: f64,
        period: u64,
        state: &str,
        latency_us: f64,
        experiment_time: Option<f64>,
        joints: &[RowJoint],
        rejected: u64,
        fault: Option<&str>,
    ) -> io::Result<()> {
        let l = &mut self.line;
        l.clear();
        let _ = write!(l, "{time:.6},{period},{state},{latency_us:.1},");
        if let Some(t) = experiment_time {
            let _ = write!(l, "{t:.6}");
        }
        for j in joints.iter().take(self.joints) {
            let _ = write!(
                l,
                ",{},{},{},{},{},{},{},{},{}",
                j.q, j.p_head, j.p_rod, j.q_ref, j.u_head, j.u_rod, j.sent_head, j.sent_rod, j.mode
            );
        }
        let _ = writeln!(l, ",{rejected},{}", fault.unwrap_or(""));
        self.out.write_all(l.as_bytes())?;
        self.out.flush()
    }
}

/// The event log: one line per event (start, rejected frames, bus warnings,
/// the fault report, the summary), flushed at once.
pub struct EventLog {
    out: Box<dyn Write + Send>,
}

impl EventLog {
    /// A log into `out`.
    pub fn new(out: Box<dyn Write + Send>) -> Self {
        EventLog { out }
    }

    /// Writes `[time s] kind: message` and flushes.
    pub fn event(&mut self, time: f64, kind: &str, message: &str) -> io::Result<()> {
        writeln!(self.out, "[{time:>11.6} s] {kind}: {message}")?;
        self.out.flush()
    }
}
