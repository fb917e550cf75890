//! Observers of a simulation run: the CSV log ([`CsvLog`]) and the traces
//! kept in memory for the figures ([`SeriesRecorder`]).
//!
//! The CSV is a [`RunLog`] — same header rules, same
//! number format, same column order — for the *tracked* joints only (a
//! model of capacity `N` may have unused or passive slots). After the standard columns come the true
//! plant's, per tracked joint `<j>` in this order:
//!
//! | column | unit | what |
//! |---|---|---|
//! | `true_q_<j>` | rad or m | true joint position |
//! | `true_qd_<j>` | rad/s or m/s | true joint velocity |
//! | `true_e_<j>` | rad or m | true tracking error `q − q_d` |
//! | `true_p_head_<j>` | Pa | true head-chamber pressure |
//! | `true_p_rod_<j>` | Pa | true rod-chamber pressure |
//! | `spool_head_<j>` | 1 | head spool position x_v |
//! | `spool_rod_<j>` | 1 | rod spool position x_v |
//! | `z_<j>` | rad or m | LuGre bristle state |
//! | `force_<j>` | N | piston force F_L = A_i·P_i − A_o·P_o |
//! | `flow_head_<j>` | m³/s | flow into the head chamber Q_i |
//! | `flow_rod_<j>` | m³/s | flow out of the rod chamber Q_o |
//!
//! and last `supply_pressure` (Pa) and `supply_flow` (m³/s).

use std::io::{self, Write};

use crate::log::{FloatFormat, RunLog};
use crate::sim::{Observer, SimInstant};

/// The per-joint true-plant column groups, in order.
pub const TRUE_SIGNALS: [&str; 11] = [
    "true_q",
    "true_qd",
    "true_e",
    "true_p_head",
    "true_p_rod",
    "spool_head",
    "spool_rod",
    "z",
    "force",
    "flow_head",
    "flow_rod",
];

/// The names of the extra (true-plant) columns for these joints.
pub fn extra_columns<J: AsRef<str>>(joints: &[J]) -> Vec<String> {
    let mut cols = Vec::with_capacity(TRUE_SIGNALS.len() * joints.len() + 2);
    for sig in TRUE_SIGNALS {
        for j in joints {
            cols.push(format!("{sig}_{}", j.as_ref()));
        }
    }
    cols.push("supply_pressure".into());
    cols.push("supply_flow".into());
    cols
}

/// The extra values of one record, in [`extra_columns`] order.
pub fn extra_values<const N: usize>(r: &SimInstant<'_, N>, out: &mut Vec<f64>) {
    out.clear();
    let x = r.state;
    let s = r.signals;
    let idx = &r.setup.tracked;
    let groups: [&dyn Fn(usize) -> f64; 11] = [
        &|i| x.q[i],
        &|i| x.qd[i],
        &|i| x.q[i] - r.reference.q[i],
        &|i| x.p_head[i],
        &|i| x.p_rod[i],
        &|i| x.spool_head[i],
        &|i| x.spool_rod[i],
        &|i| x.z[i],
        &|i| s.force[i],
        &|i| s.q_head[i],
        &|i| s.q_rod[i],
    ];
    for g in groups {
        out.extend(idx.iter().map(|&i| g(i)));
    }
    out.push(s.supply_pressure);
    out.push(s.supply_flow);
}

/// Writes the run's CSV (see the [module docs](self)): a [`RunLog`] over
/// the tracked joint slots with the true plant's columns as its extra ones.
pub struct CsvLog<W: Write> {
    log: RunLog<W>,
    extra: Vec<f64>,
}

impl<W: Write> CsvLog<W> {
    /// Starts a log for the tracked `joints` and writes the header. Fails,
    /// like [`RunLog::new`], if two columns would get the same name.
    pub fn new<J: AsRef<str>>(out: W, joints: &[J], format: FloatFormat) -> io::Result<Self> {
        Ok(CsvLog {
            log: RunLog::new(out, joints, &extra_columns(joints), format)?,
            extra: Vec::new(),
        })
    }

    /// Rows written (header excluded).
    pub fn rows(&self) -> usize {
        self.log.rows()
    }

    /// Flushes and returns the writer.
    pub fn into_inner(self) -> io::Result<W> {
        self.log.finish()
    }
}

impl<const N: usize, W: Write> Observer<N> for CsvLog<W> {
    fn period(&mut self, r: &SimInstant<'_, N>) -> io::Result<()> {
        extra_values(r, &mut self.extra);
        self.log.write_slots(
            r.measurement,
            r.reference,
            r.command,
            r.telemetry,
            &r.setup.tracked,
            &self.extra,
        )
    }

    fn finish(&mut self) -> io::Result<()> {
        self.log.flush()
    }
}

/// Time series of the tracked joints kept for the figures: the true
/// tracking error and chamber pressures at every control instant.
#[derive(Debug, Clone, Default)]
pub struct SeriesRecorder {
    /// Sample times, s.
    pub time: Vec<f64>,
    /// True `q − q_d` per tracked joint.
    pub error: Vec<Vec<f64>>,
    /// True head pressure per tracked joint, Pa.
    pub p_head: Vec<Vec<f64>>,
    /// True rod pressure per tracked joint, Pa.
    pub p_rod: Vec<Vec<f64>>,
}

impl<const N: usize> Observer<N> for SeriesRecorder {
    fn period(&mut self, r: &SimInstant<'_, N>) -> io::Result<()> {
        let idx = &r.setup.tracked;
        if self.error.len() != idx.len() {
            self.error = vec![Vec::new(); idx.len()];
            self.p_head = vec![Vec::new(); idx.len()];
            self.p_rod = vec![Vec::new(); idx.len()];
        }
        self.time.push(r.measurement.time);
        for (k, &i) in idx.iter().enumerate() {
            self.error[k].push(r.state.q[i] - r.reference.q[i]);
            self.p_head[k].push(r.state.p_head[i]);
            self.p_rod[k].push(r.state.p_rod[i]);
        }
        Ok(())
    }
}
