//! Joint trajectories with analytic derivatives up to jerk, and experiments.
//!
//! A [`JointTrajectory`] is built once from a spec [`Trajectory`] and then
//! evaluated at any time as `[q, q̇, q̈, q⃛]` ([`JointTrajectory::eval`]); no
//! derivative is computed numerically. An [`Experiment`] holds one trajectory
//! per actuated joint and produces the controller's
//! [`Reference`].
//!
//! The shapes:
//!
//! - **Moves** (`point_to_point`, `segments.move`): a *smooth trapezoidal
//!   velocity profile*. The velocity rises from 0 to the peak `v_p` along a
//!   quintic smoothstep `v = v_p·s5(τ/T_a)`, `s5(u) = 10u³ − 15u⁴ + 6u⁵`,
//!   cruises at `v_p`, and falls along the mirrored ramp. The ramp time is
//!   `T_a = (15/8)·v_p/a_max`, so the peak acceleration (at mid-ramp, where
//!   `s5' = 15/8`) is exactly `a_max`; `v_p = min(v_max, √(a_max·D/(15/8)))`
//!   for a distance `D`, so short moves skip the cruise instead of breaking a
//!   limit. Velocity, acceleration and jerk are continuous (jerk is 0 at both
//!   ends of each ramp); the snap is bounded and jumps at the ramp ends. The
//!   peak jerk is `(10/√3)·v_p/T_a² = 3.079·a_max/T_a`.
//! - **Point-to-point** repeats forever: dwell at `from`, move to `to`, dwell
//!   at `to`, move back; it starts at rest at `from` at t = 0.
//! - **Sine**: `center + A·s7(t/T_r)·sin(ωt + φ)` with the septic smoothstep
//!   `s7(u) = 35u⁴ − 84u⁵ + 70u⁶ − 20u⁷` over the ramp-in `T_r`, whose first
//!   three derivatives vanish at both ends: the motion starts at rest with zero
//!   acceleration *and* jerk whatever the phase, and q…q⃛ are continuous where
//!   the ramp ends. Derivatives follow from the product rule.
//! - **CSV**: a natural cubic spline through the samples (C², second derivative
//!   0 at both ends); the jerk is piecewise constant. Before the first and after
//!   the last sample the position holds at the end sample at rest, so a file
//!   should start and end at rest for a smooth reference.
//! - **Hold**: a constant.
//!
//! Times before 0 evaluate as the start at rest.

mod experiment;

pub use experiment::*;

use std::fmt;
use std::path::Path;

use hydrac_core::Reference;
use hydrac_spec::schema::{self, Segment, Trajectory};
use hydrac_spec::{Checked, DirReader, FileReader};

/// `[q, q̇, q̈, q⃛]` of one joint at one instant: rad, rad/s, rad/s², rad/s³
/// (or m, m/s, m/s², m/s³ for a prismatic joint).
pub type JointState = [f64; 4];

/// Peak of `s5'` on [0, 1], the ratio of a ramp's peak to mean acceleration.
const S5_PEAK_SLOPE: f64 = 15.0 / 8.0;

/// Dwell at each end of a point-to-point motion when the spec gives none, s.
pub const DEFAULT_DWELL: f64 = 1.0;
/// Ramp-in time of a sine when the spec gives none, s.
pub const DEFAULT_RAMP_IN: f64 = 2.0;
/// Time column of a CSV trajectory when the spec names none.
pub const DEFAULT_TIME_COLUMN: &str = "t";

/// Why a trajectory or experiment could not be built.
#[derive(Debug, Clone, PartialEq)]
pub enum TrajectoryError {
    /// A parameter is out of its range (the spec checker normally catches it).
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// The value given (SI).
        value: f64,
    },
    /// The CSV file of a trajectory could not be read or is malformed.
    Csv {
        /// The path as written in the spec.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// The spec has no experiment of this name.
    UnknownExperiment {
        /// The name asked for.
        name: String,
        /// The experiments the spec defines.
        available: Vec<String>,
    },
    /// An experiment names a joint that is not an actuated joint of the spec.
    UnknownJoint {
        /// The experiment.
        experiment: String,
        /// The joint name.
        joint: String,
    },
    /// A joint's trajectory failed to build.
    Joint {
        /// The joint name.
        joint: String,
        /// Why.
        source: Box<TrajectoryError>,
    },
}

impl fmt::Display for TrajectoryError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TrajectoryError::InvalidParameter { what, value } => {
                write!(f, "invalid trajectory parameter {what} = {value}")
            }
            TrajectoryError::Csv { file, message } => {
                write!(f, "trajectory file `{file}`: {message}")
            }
            TrajectoryError::UnknownExperiment { name, available } => {
                if available.is_empty() {
                    write!(f, "no experiment `{name}`: the spec defines no experiments")
                } else {
                    write!(
                        f,
                        "no experiment `{name}`; the spec defines: {}",
                        available.join(", ")
                    )
                }
            }
            TrajectoryError::UnknownJoint { experiment, joint } => write!(
                f,
                "experiment `{experiment}` moves `{joint}`, which is not an actuated joint"
            ),
            TrajectoryError::Joint { joint, source } => write!(f, "joint `{joint}`: {source}"),
        }
    }
}

impl std::error::Error for TrajectoryError {}

fn invalid(what: &'static str, value: f64) -> TrajectoryError {
    TrajectoryError::InvalidParameter { what, value }
}

// ------------------------------------------------------------------ smoothsteps

/// Quintic smoothstep on [0, 1] and its derivatives with respect to `u`:
/// `[s, s', s'', s''']`; clamped outside.
fn s5(u: f64) -> [f64; 4] {
    if u <= 0.0 {
        return [0.0; 4];
    }
    if u >= 1.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let u2 = u * u;
    [
        u2 * u * (10.0 + u * (-15.0 + 6.0 * u)),
        30.0 * u2 * (1.0 - u) * (1.0 - u),
        60.0 * u * (1.0 - u) * (1.0 - 2.0 * u),
        60.0 - 360.0 * u + 360.0 * u2,
    ]
}

/// `∫₀ᵘ s5 = 2.5u⁴ − 3u⁵ + u⁶` on [0, 1].
fn s5_integral(u: f64) -> f64 {
    let u4 = u * u * u * u;
    u4 * (2.5 + u * (-3.0 + u))
}

/// Septic smoothstep on [0, 1] (first three derivatives zero at both ends) and
/// its derivatives `[s, s', s'', s''']`; clamped outside.
fn s7(u: f64) -> [f64; 4] {
    if u <= 0.0 {
        return [0.0; 4];
    }
    if u >= 1.0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let u2 = u * u;
    let u3 = u2 * u;
    let v = 1.0 - u;
    [
        u3 * u * (35.0 + u * (-84.0 + u * (70.0 - 20.0 * u))),
        140.0 * u3 * v * v * v,
        420.0 * u2 * v * v * (1.0 - 2.0 * u),
        840.0 * u * v * (1.0 - 5.0 * u + 5.0 * u2),
    ]
}

// ------------------------------------------------------------------------ moves

/// One move between two positions along the smooth trapezoidal velocity
/// profile described in the [module docs](self).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothMove {
    /// Start position.
    pub from: f64,
    /// End position.
    pub to: f64,
    /// Peak speed actually reached, `≤ v_max`.
    pub v_peak: f64,
    /// Duration of each velocity ramp `T_a`, s.
    pub ramp: f64,
    /// Duration of the constant-speed phase `T_c`, s (0 for a short move).
    pub cruise: f64,
}

impl SmoothMove {
    /// The fastest move from `from` to `to` whose speed never exceeds `v_max`
    /// and whose acceleration never exceeds `a_max`.
    pub fn new(from: f64, to: f64, v_max: f64, a_max: f64) -> Result<Self, TrajectoryError> {
        if !from.is_finite() {
            return Err(invalid("from", from));
        }
        if !to.is_finite() {
            return Err(invalid("to", to));
        }
        if !(v_max > 0.0 && v_max.is_finite()) {
            return Err(invalid("v_max", v_max));
        }
        if !(a_max > 0.0 && a_max.is_finite()) {
            return Err(invalid("a_max", a_max));
        }
        let d = (to - from).abs();
        if d == 0.0 {
            return Ok(SmoothMove {
                from,
                to,
                v_peak: 0.0,
                ramp: 0.0,
                cruise: 0.0,
            });
        }
        let v_peak = v_max.min((a_max * d / S5_PEAK_SLOPE).sqrt());
        let ramp = S5_PEAK_SLOPE * v_peak / a_max;
        let cruise = (d / v_peak - ramp).max(0.0);
        Ok(SmoothMove {
            from,
            to,
            v_peak,
            ramp,
            cruise,
        })
    }

    /// Total duration `2·T_a + T_c`, s.
    pub fn duration(&self) -> f64 {
        2.0 * self.ramp + self.cruise
    }

    /// `[q, q̇, q̈, q⃛]` at time `tau` after the start (held outside the move).
    pub fn eval(&self, tau: f64) -> JointState {
        let total = self.duration();
        if total == 0.0 || tau <= 0.0 {
            return [self.from, 0.0, 0.0, 0.0];
        }
        if tau >= total {
            return [self.to, 0.0, 0.0, 0.0];
        }
        let dir = if self.to >= self.from { 1.0 } else { -1.0 };
        let d = (self.to - self.from).abs();
        // Distance covered, speed, acceleration and jerk along the path.
        let [s, v, a, j] = if tau <= 0.5 * total {
            self.first_half(tau)
        } else {
            // Mirror image of the first half about the middle of the move.
            let [s, v, a, j] = self.first_half(total - tau);
            [d - s, v, -a, j]
        };
        [self.from + dir * s, dir * v, dir * a, dir * j]
    }

    /// Path distance and its derivatives during ramp-up and cruise.
    fn first_half(&self, tau: f64) -> [f64; 4] {
        let (vp, ta) = (self.v_peak, self.ramp);
        if tau < ta {
            let u = tau / ta;
            let [s, ds, dds, _] = s5(u);
            [
                vp * ta * s5_integral(u),
                vp * s,
                vp / ta * ds,
                vp / (ta * ta) * dds,
            ]
        } else {
            [vp * (0.5 * ta + (tau - ta)), vp, 0.0, 0.0]
        }
    }
}

// ----------------------------------------------------------------- piecewise

/// One piece of a [`Piecewise`] motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    /// Rest at a position for a time, s.
    Dwell {
        /// The position held.
        at: f64,
        /// How long, s.
        duration: f64,
    },
    /// A smooth move.
    Move(SmoothMove),
}

impl Piece {
    fn duration(&self) -> f64 {
        match self {
            Piece::Dwell { duration, .. } => *duration,
            Piece::Move(m) => m.duration(),
        }
    }
    fn eval(&self, tau: f64) -> JointState {
        match self {
            Piece::Dwell { at, .. } => [*at, 0.0, 0.0, 0.0],
            Piece::Move(m) => m.eval(tau),
        }
    }
    fn end(&self) -> f64 {
        match self {
            Piece::Dwell { at, .. } => *at,
            Piece::Move(m) => m.to,
        }
    }
}

/// Dwells and moves one after the other from t = 0, optionally repeating.
#[derive(Debug, Clone, PartialEq)]
pub struct Piecewise {
    pieces: Vec<Piece>,
    /// Start time of each piece, s.
    starts: Vec<f64>,
    /// Where the motion starts.
    start: f64,
    /// Sum of the piece durations, s.
    total: f64,
    /// Repeat with period `total` instead of holding the last position.
    periodic: bool,
}

impl Piecewise {
    /// Pieces from `start`; zero-length pieces are dropped.
    pub fn new(start: f64, pieces: Vec<Piece>, periodic: bool) -> Self {
        let pieces: Vec<Piece> = pieces.into_iter().filter(|p| p.duration() > 0.0).collect();
        let mut starts = Vec::with_capacity(pieces.len());
        let mut t = 0.0;
        for p in &pieces {
            starts.push(t);
            t += p.duration();
        }
        Piecewise {
            pieces,
            starts,
            start,
            total: t,
            periodic,
        }
    }

    /// The pieces, in order.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// Duration of one pass through the pieces (the period when repeating), s.
    pub fn period(&self) -> f64 {
        self.total
    }

    fn eval(&self, t: f64) -> JointState {
        if self.pieces.is_empty() || t <= 0.0 {
            return [self.start, 0.0, 0.0, 0.0];
        }
        let tau = if self.periodic {
            t.rem_euclid(self.total)
        } else if t >= self.total {
            let last = self.pieces[self.pieces.len() - 1];
            return [last.end(), 0.0, 0.0, 0.0];
        } else {
            t
        };
        // Last piece starting at or before tau.
        let i = self.starts.partition_point(|&s| s <= tau).saturating_sub(1);
        self.pieces[i].eval(tau - self.starts[i])
    }

    fn breakpoints(&self, until: f64) -> Vec<f64> {
        let mut out = Vec::new();
        let mut offset = 0.0;
        loop {
            for (p, s) in self.pieces.iter().zip(&self.starts) {
                let t0 = offset + s;
                if t0 > until {
                    return out;
                }
                out.push(t0);
                if let Piece::Move(m) = p {
                    for dt in [m.ramp, m.ramp + m.cruise] {
                        out.push(t0 + dt);
                    }
                }
            }
            offset += self.total;
            if !self.periodic || self.total <= 0.0 {
                if offset <= until {
                    out.push(offset);
                }
                return out;
            }
        }
    }
}

// ------------------------------------------------------------------------ sine

/// `center + amplitude·s7(t/ramp_in)·sin(omega·t + phase)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SineWave {
    /// Mid position.
    pub center: f64,
    /// Amplitude (same unit as the position).
    pub amplitude: f64,
    /// Angular frequency ω, rad/s.
    pub omega: f64,
    /// Phase φ, rad.
    pub phase: f64,
    /// Ramp-in time `T_r`, s (0: no ramp).
    pub ramp_in: f64,
}

impl SineWave {
    fn eval(&self, t: f64) -> JointState {
        let (s, ds, dds, ddds) = if self.ramp_in > 0.0 {
            let r = self.ramp_in;
            let [s, a, b, c] = s7(t / r);
            (s, a / r, b / (r * r), c / (r * r * r))
        } else if t >= 0.0 {
            (1.0, 0.0, 0.0, 0.0)
        } else {
            (0.0, 0.0, 0.0, 0.0)
        };
        if s == 0.0 && ds == 0.0 && dds == 0.0 && ddds == 0.0 {
            return [self.center, 0.0, 0.0, 0.0];
        }
        let (w, a) = (self.omega, self.amplitude);
        let (sin, cos) = (w * t + self.phase).sin_cos();
        let f = [a * sin, a * w * cos, -a * w * w * sin, -a * w * w * w * cos];
        [
            self.center + s * f[0],
            ds * f[0] + s * f[1],
            dds * f[0] + 2.0 * ds * f[1] + s * f[2],
            ddds * f[0] + 3.0 * dds * f[1] + 3.0 * ds * f[2] + s * f[3],
        ]
    }
}

// ---------------------------------------------------------------------- spline

/// A natural cubic spline through samples `(t_i, q_i)`.
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    t: Vec<f64>,
    q: Vec<f64>,
    /// Second derivatives at the knots (0 at both ends).
    m: Vec<f64>,
}

impl CubicSpline {
    /// The natural spline through the samples; times must be finite and
    /// strictly increasing, and there must be at least one sample.
    pub fn natural(t: Vec<f64>, q: Vec<f64>) -> Result<Self, String> {
        if t.len() != q.len() {
            return Err(format!("{} times but {} positions", t.len(), q.len()));
        }
        if t.is_empty() {
            return Err("no samples".into());
        }
        if let Some(i) = t.iter().chain(&q).position(|v| !v.is_finite()) {
            return Err(format!("non-finite value in sample {}", i % t.len() + 1));
        }
        if let Some(i) = t.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!("time does not increase at sample {}", i + 2));
        }
        let n = t.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for the interior second derivatives (Thomas).
            let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
            let k = n - 2;
            let mut diag = vec![0.0; k];
            let mut rhs = vec![0.0; k];
            for i in 0..k {
                diag[i] = 2.0 * (h[i] + h[i + 1]);
                rhs[i] = 6.0 * ((q[i + 2] - q[i + 1]) / h[i + 1] - (q[i + 1] - q[i]) / h[i]);
            }
            for i in 1..k {
                let w = h[i] / diag[i - 1];
                diag[i] -= w * h[i];
                rhs[i] -= w * rhs[i - 1];
            }
            m[k] = rhs[k - 1] / diag[k - 1];
            for i in (0..k - 1).rev() {
                m[i + 1] = (rhs[i] - h[i + 1] * m[i + 2]) / diag[i];
            }
        }
        Ok(CubicSpline { t, q, m })
    }

    /// The sample times.
    pub fn knots(&self) -> &[f64] {
        &self.t
    }

    fn eval(&self, t: f64) -> JointState {
        let n = self.t.len();
        if t <= self.t[0] {
            return [self.q[0], 0.0, 0.0, 0.0];
        }
        if t >= self.t[n - 1] {
            return [self.q[n - 1], 0.0, 0.0, 0.0];
        }
        let i = self
            .t
            .partition_point(|&k| k <= t)
            .saturating_sub(1)
            .min(n - 2);
        let h = self.t[i + 1] - self.t[i];
        let (a, b) = (self.t[i + 1] - t, t - self.t[i]);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        let c0 = self.q[i] / h - m0 * h / 6.0;
        let c1 = self.q[i + 1] / h - m1 * h / 6.0;
        [
            (m0 * a * a * a + m1 * b * b * b) / (6.0 * h) + c0 * a + c1 * b,
            (m1 * b * b - m0 * a * a) / (2.0 * h) + c1 - c0,
            (m0 * a + m1 * b) / h,
            (m1 - m0) / h,
        ]
    }
}

/// Reads a time column and a position column from CSV text: a header line,
/// then one sample per line; blank lines and lines starting with `#` are
/// skipped (the same rules as the spec checker).
pub fn read_csv_samples(
    text: &str,
    time_column: &str,
    column: &str,
) -> Result<(Vec<f64>, Vec<f64>), String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let header: Vec<&str> = lines
        .next()
        .map_or("", |(_, l)| l)
        .split(',')
        .map(str::trim)
        .collect();
    let find = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| format!("no column `{name}`; the header has: {}", header.join(", ")))
    };
    let (tc, qc) = (find(time_column)?, find(column)?);
    let (mut ts, mut qs) = (Vec::new(), Vec::new());
    for (n, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let cell = |i: usize| {
            cells
                .get(i)
                .and_then(|s| s.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("line {} has no number in column {}", n + 1, header[i]))
        };
        ts.push(cell(tc)?);
        qs.push(cell(qc)?);
    }
    Ok((ts, qs))
}

// ------------------------------------------------------------ JointTrajectory

/// The trajectory of one joint, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub enum JointTrajectory {
    /// Rest at a position.
    Hold(f64),
    /// Dwells and smooth moves (point-to-point repeats, segments hold at the end).
    Piecewise(Piecewise),
    /// Sine with ramp-in.
    Sine(SineWave),
    /// Natural cubic spline through CSV samples.
    Spline(CubicSpline),
}

impl JointTrajectory {
    /// Builds the trajectory a spec describes; `files` reads CSV files (paths
    /// relative to the spec file, e.g. [`DirReader`] on the spec's directory).
    pub fn from_spec(t: &Trajectory, files: &dyn FileReader) -> Result<Self, TrajectoryError> {
        Ok(match t {
            Trajectory::Hold(h) => {
                let q = h.position.si;
                if !q.is_finite() {
                    return Err(invalid("position", q));
                }
                JointTrajectory::Hold(q)
            }
            Trajectory::PointToPoint(p) => {
                let dwell = p.dwell.map_or(DEFAULT_DWELL, |d| d.si);
                Self::point_to_point(p.from.si, p.to.si, p.v_max.si, p.a_max.si, dwell)?
            }
            Trajectory::Sine(s) => Self::sine(
                s.center.si,
                s.amplitude.si,
                s.omega.si,
                s.phase.map_or(0.0, |p| p.si),
                s.ramp_in.map_or(DEFAULT_RAMP_IN, |r| r.si),
            )?,
            Trajectory::Segments(s) => {
                let mut at = s.start.si;
                if !at.is_finite() {
                    return Err(invalid("start", at));
                }
                let mut pieces = Vec::with_capacity(s.steps.len());
                for step in &s.steps {
                    match &step.value {
                        Segment::Move(m) => {
                            let mv = SmoothMove::new(at, m.to.si, m.v_max.si, m.a_max.si)?;
                            at = m.to.si;
                            pieces.push(Piece::Move(mv));
                        }
                        Segment::Dwell(d) => {
                            if !(d.si >= 0.0 && d.si.is_finite()) {
                                return Err(invalid("dwell", d.si));
                            }
                            pieces.push(Piece::Dwell { at, duration: d.si });
                        }
                    }
                }
                JointTrajectory::Piecewise(Piecewise::new(s.start.si, pieces, false))
            }
            Trajectory::Csv(c) => Self::csv(c, files)?,
        })
    }

    /// Back and forth between `from` and `to` forever: dwell, move, dwell, move
    /// back; starts at rest at `from`.
    pub fn point_to_point(
        from: f64,
        to: f64,
        v_max: f64,
        a_max: f64,
        dwell: f64,
    ) -> Result<Self, TrajectoryError> {
        if !(dwell >= 0.0 && dwell.is_finite()) {
            return Err(invalid("dwell", dwell));
        }
        let there = SmoothMove::new(from, to, v_max, a_max)?;
        let back = SmoothMove::new(to, from, v_max, a_max)?;
        let pieces = vec![
            Piece::Dwell {
                at: from,
                duration: dwell,
            },
            Piece::Move(there),
            Piece::Dwell {
                at: to,
                duration: dwell,
            },
            Piece::Move(back),
        ];
        Ok(JointTrajectory::Piecewise(Piecewise::new(
            from, pieces, true,
        )))
    }

    /// `center + amplitude·s7(t/ramp_in)·sin(omega·t + phase)`.
    pub fn sine(
        center: f64,
        amplitude: f64,
        omega: f64,
        phase: f64,
        ramp_in: f64,
    ) -> Result<Self, TrajectoryError> {
        for (what, v) in [
            ("center", center),
            ("amplitude", amplitude),
            ("omega", omega),
            ("phase", phase),
        ] {
            if !v.is_finite() {
                return Err(invalid(what, v));
            }
        }
        if !(ramp_in >= 0.0 && ramp_in.is_finite()) {
            return Err(invalid("ramp_in", ramp_in));
        }
        Ok(JointTrajectory::Sine(SineWave {
            center,
            amplitude,
            omega,
            phase,
            ramp_in,
        }))
    }

    /// A natural cubic spline through CSV samples read through `files`.
    pub fn csv(c: &schema::CsvTrajectory, files: &dyn FileReader) -> Result<Self, TrajectoryError> {
        let file = c.file.value.clone();
        let fail = |message: String| TrajectoryError::Csv {
            file: file.clone(),
            message,
        };
        let text = files
            .read(&c.file.value)
            .map_err(|e| fail(format!("cannot read: {e}")))?;
        let time_column = c.time_column.as_deref().unwrap_or(DEFAULT_TIME_COLUMN);
        let (t, q) = read_csv_samples(&text, time_column, &c.column.value).map_err(fail)?;
        Ok(JointTrajectory::Spline(
            CubicSpline::natural(t, q).map_err(fail)?,
        ))
    }

    /// `[q, q̇, q̈, q⃛]` at time `t`, s.
    pub fn eval(&self, t: f64) -> JointState {
        match self {
            JointTrajectory::Hold(q) => [*q, 0.0, 0.0, 0.0],
            JointTrajectory::Piecewise(p) => p.eval(t),
            JointTrajectory::Sine(s) => s.eval(t),
            JointTrajectory::Spline(s) => s.eval(t),
        }
    }

    /// Times in `[0, until]` where the profile changes its formula: piece
    /// boundaries, ramp ends, the end of a sine's ramp-in, spline knots. The
    /// highest derivative (snap for moves and sines, jerk for splines) may
    /// jump there; everything below it is continuous.
    pub fn breakpoints(&self, until: f64) -> Vec<f64> {
        match self {
            JointTrajectory::Hold(_) => Vec::new(),
            JointTrajectory::Piecewise(p) => p.breakpoints(until),
            JointTrajectory::Sine(s) => [0.0, s.ramp_in]
                .into_iter()
                .filter(|&t| t <= until)
                .collect(),
            JointTrajectory::Spline(s) => {
                s.t.iter()
                    .copied()
                    .filter(|&t| (0.0..=until).contains(&t))
                    .collect()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn smoothsteps_have_the_stated_end_conditions() {
        assert_eq!(s5(0.0), [0.0; 4]);
        assert_eq!(s5(1.0), [1.0, 0.0, 0.0, 0.0]);
        let just_in = s5(1e-9);
        assert!(
            just_in[1].abs() < 1e-15 && just_in[2].abs() < 1e-6 && (just_in[3] - 60.0).abs() < 1e-6
        );
        assert!((s5(0.5)[1] - S5_PEAK_SLOPE).abs() < 1e-15);
        assert!((s5_integral(1.0) - 0.5).abs() < 1e-15);
        let e = s7(1e-9);
        assert!(e.iter().all(|v| v.abs() < 1e-6), "{e:?}");
        let e = s7(1.0 - 1e-9);
        assert!(
            (e[0] - 1.0).abs() < 1e-12 && e[1..].iter().all(|v| v.abs() < 1e-6),
            "{e:?}"
        );
        assert!((s7(0.5)[0] - 0.5).abs() < 1e-15);
    }

    #[test]
    fn a_long_move_cruises_at_v_max() {
        // set1 swing: 0.61 rad at 0.43 rad/s, 0.6 rad/s².
        let m = SmoothMove::new(0.2, 0.81, 0.43, 0.6).unwrap();
        assert_eq!(m.v_peak, 0.43);
        assert!((m.ramp - 1.875 * 0.43 / 0.6).abs() < 1e-12);
        // distance = v·(T_a + T_c)
        assert!((m.v_peak * (m.ramp + m.cruise) - 0.61).abs() < 1e-12);
        let mid = m.eval(0.5 * m.duration());
        assert!(
            (mid[0] - 0.505).abs() < 1e-12 && (mid[1] - 0.43).abs() < 1e-12,
            "{mid:?}"
        );
    }

    #[test]
    fn a_short_move_peaks_below_v_max() {
        let m = SmoothMove::new(1.0, 0.9, 1.0, 0.5).unwrap();
        assert_eq!(m.cruise, 0.0);
        let vp = (0.5 * 0.1 / 1.875f64).sqrt();
        assert!((m.v_peak - vp).abs() < 1e-15);
        let mid = m.eval(m.ramp);
        assert!(
            (mid[0] - 0.95).abs() < 1e-12 && (mid[1] + vp).abs() < 1e-12,
            "{mid:?}"
        );
        assert_eq!(m.eval(m.duration() + 1.0), [0.9, 0.0, 0.0, 0.0]);
    }
}
