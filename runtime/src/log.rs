//! CSV log of one run: one row per control period, one column per signal.
//!
//! The file reads directly in PlotJuggler ("CSV" data loader, `time` as the
//! time axis) and pandas (`pd.read_csv(path)`): plain ASCII, comma separated,
//! `\n` line ends, one header line, the first column `time`, no units in the
//! names. Column names are `<signal>_<joint>`, grouped by signal in this order
//! (joint names are sanitized to `[A-Za-z0-9_]`):
//!
//! | column | unit | what |
//! |---|---|---|
//! | `time` | s | measurement time |
//! | `q_<j>` | rad or m | measured joint position |
//! | `q_d_<j>` | rad or m | desired position |
//! | `qd_d_<j>` | rad/s or m/s | desired velocity |
//! | `e_<j>` | rad or m | tracking error `q − q_d` (measured) |
//! | `p_head_<j>` | Pa | head-chamber pressure |
//! | `p_rod_<j>` | Pa | rod-chamber pressure |
//! | `u_head_<j>` | 1 | head-valve spool command, [−1, 1] |
//! | `u_rod_<j>` | 1 | rod-valve spool command, [−1, 1] |
//! | `mode_<j>` | 1 | +1 head working, −1 rod working, 0 none (integer) |
//! | `qd_est_<j>` | rad/s or m/s | controller's velocity estimate |
//! | `force_desired_<j>` | N | desired cylinder force F_Ld |
//! | `friction_est_<j>` | N·m or N | friction estimate T̂_f |
//! | `disturbance_est_<j>` | N·m or N | disturbance estimate d̂1 |
//! | `sigma0_est_<j>` | N·m/rad or N/m | θ̂: LuGre bristle stiffness |
//! | `sigma1_est_<j>` | N·m·s/rad or N·s/m | θ̂: bristle damping |
//! | `sigma2_est_<j>` | N·m·s/rad or N·s/m | θ̂: viscous coefficient |
//! | `dfn_est_<j>` | N·m or N | θ̂: nominal lumped disturbance |
//!
//! then any extra columns the caller names (the simulator adds its own, e.g.
//! true states), documented by the caller.
//!
//! Numbers are written deterministically, so the same inputs give a
//! byte-identical file: by default as the shortest decimal that reads back to
//! the same `f64` (Rust's `{:e}`, e.g. `4.3e-1`, `1e7`, `-2.5e-4`; lossless),
//! or with a fixed number of significant digits ([`FloatFormat`]). Non-finite
//! values are written `NaN`, `inf`, `-inf` (pandas reads all three). Output is
//! buffered; it is flushed by [`RunLog::finish`] and, ignoring errors, on drop.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use hydrac_core::{Command, Measurement, Reference, Telemetry};

/// The per-joint signal groups, in column order.
pub const SIGNALS: [&str; 18] = [
    "q",
    "q_d",
    "qd_d",
    "e",
    "p_head",
    "p_rod",
    "u_head",
    "u_rod",
    "mode",
    "qd_est",
    "force_desired",
    "friction_est",
    "disturbance_est",
    "sigma0_est",
    "sigma1_est",
    "sigma2_est",
    "dfn_est",
    "offside_setpoint",
];

/// How floating-point numbers are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FloatFormat {
    /// Shortest round-trip decimal in exponent form (lossless).
    #[default]
    Shortest,
    /// This many significant digits (1..=17) in exponent form, e.g. 6 →
    /// `1.23457e-1`.
    Significant(u8),
}

/// Makes a joint name safe as part of a column name: ASCII letters, digits and
/// `_` are kept, everything else becomes `_`.
pub fn sanitize(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() { "_".to_string() } else { s }
}

/// The header of a log for these joints and extra columns.
pub fn column_names<J: AsRef<str>, X: AsRef<str>>(joints: &[J], extra: &[X]) -> Vec<String> {
    let mut cols = Vec::with_capacity(1 + SIGNALS.len() * joints.len() + extra.len());
    cols.push("time".to_string());
    for sig in SIGNALS {
        for j in joints {
            cols.push(format!("{sig}_{}", sanitize(j.as_ref())));
        }
    }
    cols.extend(extra.iter().map(|x| sanitize(x.as_ref())));
    cols
}

/// A CSV log being written.
pub struct RunLog<W: Write> {
    out: Option<BufWriter<W>>,
    joints: usize,
    extra: usize,
    format: FloatFormat,
    line: String,
    rows: usize,
}

impl RunLog<File> {
    /// Creates (truncates) the file at `path` and writes the header.
    pub fn create<J: AsRef<str>, X: AsRef<str>>(
        path: &Path,
        joints: &[J],
        extra: &[X],
    ) -> io::Result<Self> {
        RunLog::new(File::create(path)?, joints, extra, FloatFormat::default())
    }
}

/// Appends `x` to `line` in `format` (see the [module docs](self)).
pub fn push_number(line: &mut String, format: FloatFormat, x: f64) {
    // Writing to a String cannot fail.
    let _ = match format {
        FloatFormat::Shortest => write!(line, "{x:e}"),
        FloatFormat::Significant(d) => write!(line, "{x:.*e}", usize::from(d.clamp(1, 17) - 1)),
    };
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

impl<W: Write> RunLog<W> {
    /// Starts a log on `out` and writes the header. Fails if two columns would
    /// get the same name or a format is out of range.
    pub fn new<J: AsRef<str>, X: AsRef<str>>(
        out: W,
        joints: &[J],
        extra: &[X],
        format: FloatFormat,
    ) -> io::Result<Self> {
        if let FloatFormat::Significant(d) = format
            && !(1..=17).contains(&d)
        {
            return Err(invalid(format!(
                "significant digits must be 1..=17, not {d}"
            )));
        }
        let cols = column_names(joints, extra);
        let mut seen = std::collections::HashSet::new();
        if let Some(dup) = cols.iter().find(|c| !seen.insert(c.as_str())) {
            return Err(invalid(format!(
                "two log columns would be named `{dup}` (names are sanitized to [A-Za-z0-9_])"
            )));
        }
        let mut out = BufWriter::with_capacity(1 << 16, out);
        out.write_all(cols.join(",").as_bytes())?;
        out.write_all(b"\n")?;
        Ok(RunLog {
            out: Some(out),
            joints: joints.len(),
            extra: extra.len(),
            format,
            line: String::with_capacity(4096),
            rows: 0,
        })
    }

    /// Rows written so far (header excluded).
    pub fn rows(&self) -> usize {
        self.rows
    }

    fn num(&mut self, x: f64) {
        self.line.push(',');
        push_number(&mut self.line, self.format, x);
    }

    /// Appends one row: the controller's inputs and outputs of one period and
    /// `extra` values for the extra columns. `N` and `extra.len()` must match
    /// the header.
    pub fn write_row<const N: usize>(
        &mut self,
        m: &Measurement<N>,
        r: &Reference<N>,
        c: &Command<N>,
        t: &Telemetry<N>,
        extra: &[f64],
    ) -> io::Result<()> {
        let all: [usize; N] = core::array::from_fn(|k| k);
        self.write_slots(m, r, c, t, &all, extra)
    }

    /// Appends one row for the joint slots `slots` only (in that order; the
    /// simulator logs its tracked joints). `slots.len()` and `extra.len()`
    /// must match the header.
    pub fn write_slots<const N: usize>(
        &mut self,
        m: &Measurement<N>,
        r: &Reference<N>,
        c: &Command<N>,
        t: &Telemetry<N>,
        slots: &[usize],
        extra: &[f64],
    ) -> io::Result<()> {
        if slots.len() != self.joints || extra.len() != self.extra || slots.iter().any(|&i| i >= N)
        {
            return Err(invalid(format!(
                "log row with {} of {N} joint slots and {} extra values, header has {} and {}",
                slots.len(),
                extra.len(),
                self.joints,
                self.extra
            )));
        }
        self.line.clear();
        push_number(&mut self.line, self.format, m.time);
        let e: [f64; N] = core::array::from_fn(|k| m.q[k] - r.q[k]);
        let before_mode: [&[f64; N]; 8] = [
            &m.q, &r.q, &r.qd, &e, &m.p_head, &m.p_rod, &c.u_head, &c.u_rod,
        ];
        for g in before_mode {
            for &i in slots {
                self.num(g[i]);
            }
        }
        for &i in slots {
            let _ = write!(self.line, ",{}", t.mode[i]);
        }
        let after_mode: [&[f64; N]; 4] = [
            &t.qd_est,
            &t.force_desired,
            &t.friction_est,
            &t.disturbance_est,
        ];
        for g in after_mode {
            for &i in slots {
                self.num(g[i]);
            }
        }
        for p in 0..4 {
            for &i in slots {
                self.num(t.theta[i][p]);
            }
        }
        for &i in slots {
            self.num(t.offside_setpoint[i]);
        }
        for &x in extra {
            self.num(x);
        }
        self.line.push('\n');
        let out = self
            .out
            .as_mut()
            .ok_or_else(|| io::Error::other("log already finished"))?;
        out.write_all(self.line.as_bytes())?;
        self.rows += 1;
        Ok(())
    }

    /// Flushes what is buffered (the log stays open).
    pub fn flush(&mut self) -> io::Result<()> {
        match self.out.as_mut() {
            Some(out) => out.flush(),
            None => Ok(()),
        }
    }

    /// Flushes and returns the underlying writer.
    pub fn finish(mut self) -> io::Result<W> {
        let out = self
            .out
            .take()
            .ok_or_else(|| io::Error::other("log already finished"))?;
        out.into_inner().map_err(|e| e.into_error())
    }
}

impl<W: Write> Drop for RunLog<W> {
    fn drop(&mut self) {
        if let Some(out) = self.out.as_mut() {
            let _ = out.flush();
        }
    }
}

/// A log read back: column names and numeric rows.
#[derive(Debug, Clone, PartialEq)]
pub struct LogTable {
    /// Header, in order.
    pub columns: Vec<String>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<f64>>,
}

impl LogTable {
    /// Parses a log written by [`RunLog`] (or any all-numeric CSV with a header).
    pub fn parse(text: &str) -> Result<LogTable, String> {
        let mut lines = text.lines();
        let columns: Vec<String> = lines
            .next()
            .ok_or("empty log")?
            .split(',')
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (i, line) in lines.enumerate() {
            let row = line
                .split(',')
                .map(|c| {
                    c.parse::<f64>()
                        .map_err(|e| format!("row {}: `{c}`: {e}", i + 1))
                })
                .collect::<Result<Vec<f64>, String>>()?;
            if row.len() != columns.len() {
                return Err(format!(
                    "row {} has {} cells, the header {}",
                    i + 1,
                    row.len(),
                    columns.len()
                ));
            }
            rows.push(row);
        }
        Ok(LogTable { columns, rows })
    }

    /// One column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| r[i]).collect())
    }
}
