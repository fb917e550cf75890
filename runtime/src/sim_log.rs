//! Observers of a simulation run: the CSV log ([`CsvLog`]) and the traces
//! kept in memory for the figures ([`Traces`]).
//!
//! The CSV has exactly the layout of [`RunLog`](crate::log::RunLog) — same
//! header rules, same number format, same column order — for the *tracked*
//! joints only (a model of capacity `N` may have unused or passive slots;
//! `RunLog` always writes all `N`). After the standard columns come the true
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

use std::io::{self, BufWriter, Write};

use crate::log::{FloatFormat, column_names, push_number};
use crate::sim::{Observer, PeriodRecord};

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
pub fn extra_values<const N: usize>(r: &PeriodRecord<'_, N>, out: &mut Vec<f64>) {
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

/// Writes the run's CSV (see the [module docs](self)).
pub struct CsvLog<W: Write> {
    out: BufWriter<W>,
    format: FloatFormat,
    line: String,
    extra: Vec<f64>,
    rows: usize,
}

impl<W: Write> CsvLog<W> {
    /// Starts a log for the tracked `joints` and writes the header. Fails,
    /// like `RunLog`, if two columns would get the same name.
    pub fn new<J: AsRef<str>>(out: W, joints: &[J], format: FloatFormat) -> io::Result<Self> {
        let cols = column_names(joints, &extra_columns(joints));
        let mut seen = std::collections::HashSet::new();
        if let Some(dup) = cols.iter().find(|c| !seen.insert(c.as_str())) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "two log columns would be named `{dup}` (names are sanitized to [A-Za-z0-9_])"
                ),
            ));
        }
        let mut out = BufWriter::with_capacity(1 << 16, out);
        out.write_all(cols.join(",").as_bytes())?;
        out.write_all(b"\n")?;
        Ok(CsvLog {
            out,
            format,
            line: String::with_capacity(8192),
            extra: Vec::new(),
            rows: 0,
        })
    }

    /// Rows written (header excluded).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes and returns the writer.
    pub fn into_inner(self) -> io::Result<W> {
        self.out.into_inner().map_err(|e| e.into_error())
    }

    fn num(&mut self, x: f64) {
        self.line.push(',');
        push_number(&mut self.line, self.format, x);
    }
}

impl<const N: usize, W: Write> Observer<N> for CsvLog<W> {
    fn period(&mut self, r: &PeriodRecord<'_, N>) -> io::Result<()> {
        use std::fmt::Write as _;
        let (m, re, c, t) = (r.measurement, r.reference, r.command, r.telemetry);
        self.line.clear();
        push_number(&mut self.line, self.format, m.time);
        let idx = &r.setup.tracked;
        let e: [f64; N] = core::array::from_fn(|k| m.q[k] - re.q[k]);
        let before_mode: [&[f64; N]; 8] = [
            &m.q, &re.q, &re.qd, &e, &m.p_head, &m.p_rod, &c.u_head, &c.u_rod,
        ];
        for g in before_mode {
            for &i in idx {
                self.num(g[i]);
            }
        }
        for &i in idx {
            let _ = write!(self.line, ",{}", t.mode[i]);
        }
        let after_mode: [&[f64; N]; 4] = [
            &t.qd_est,
            &t.force_desired,
            &t.friction_est,
            &t.disturbance_est,
        ];
        for g in after_mode {
            for &i in idx {
                self.num(g[i]);
            }
        }
        for p in 0..4 {
            for &i in idx {
                self.num(t.theta[i][p]);
            }
        }
        for &i in idx {
            self.num(t.offside_setpoint[i]);
        }
        let mut extra = std::mem::take(&mut self.extra);
        extra_values(r, &mut extra);
        for &x in &extra {
            self.num(x);
        }
        self.extra = extra;
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())?;
        self.rows += 1;
        Ok(())
    }

    fn finish(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

/// Time series of the tracked joints kept for the figures: the true
/// tracking error and chamber pressures at every control instant.
#[derive(Debug, Clone, Default)]
pub struct Traces {
    /// Sample times, s.
    pub time: Vec<f64>,
    /// True `q − q_d` per tracked joint.
    pub error: Vec<Vec<f64>>,
    /// True head pressure per tracked joint, Pa.
    pub p_head: Vec<Vec<f64>>,
    /// True rod pressure per tracked joint, Pa.
    pub p_rod: Vec<Vec<f64>>,
}

impl<const N: usize> Observer<N> for Traces {
    fn period(&mut self, r: &PeriodRecord<'_, N>) -> io::Result<()> {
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
