//! Run metrics (DESIGN.md §7): tracking error, offside pressure regulation and
//! energy, accumulated sample by sample.
//!
//! A [`MetricsRecorder`] is fed one [`Sample`] per logged instant, with every
//! input explicit (so the simulator, the rig loop or a log replay can all feed
//! it), and [`MetricsRecorder::finish`] returns the [`Metrics`]. Integrals use
//! the trapezoidal rule between consecutive samples, so they are exact for
//! piecewise-linear signals and need no uniform sampling. Times are experiment
//! times (0 at the start of the run): ITAE = ∫ t·|e1| dt weights by absolute
//! time, so a run recorded over [0, T] with a constant error `c` has
//! ITAE = c·T²/2.

use serde::Serialize;

use hydrac_core::controller::{MODE_HEAD_WORKING, MODE_ROD_WORKING};

/// How pressure regulation and load sensing are scored.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetricsConfig {
    /// Offside pressure set-point `p_c` per joint, Pa.
    pub offside_setpoint: Vec<f64>,
    /// Half-width of the band around `p_c` that counts as regulated, Pa.
    pub offside_band: f64,
    /// Offside samples before this time are not scored (start-up transient), s.
    pub offside_start: f64,
    /// Load-sensing margin above the highest inlet demand, Pa.
    pub load_sensing_margin: f64,
    /// Highest pressure the load-sensing pump can give, Pa (∞: unlimited).
    pub load_sensing_max: f64,
}

impl MetricsConfig {
    /// The same set-point `p_c` for all `joints`, a ±`band` regulation band
    /// scored from `start` on, and a load-sensing `margin` with no pressure cap.
    pub fn uniform(joints: usize, p_c: f64, band: f64, start: f64, margin: f64) -> Self {
        MetricsConfig {
            offside_setpoint: vec![p_c; joints],
            offside_band: band,
            offside_start: start,
            load_sensing_margin: margin,
            load_sensing_max: f64::INFINITY,
        }
    }
}

/// One instant of a run, every signal explicit. Per-joint slices must all have
/// the recorder's joint count; shorter slices are read as far as they go.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Experiment time, s; must not decrease from one sample to the next.
    pub time: f64,
    /// Tracking error `e1 = q − q_d` per joint, rad or m.
    pub error: &'a [f64],
    /// Head-chamber pressure per cylinder, Pa.
    pub p_head: &'a [f64],
    /// Rod-chamber pressure per cylinder, Pa.
    pub p_rod: &'a [f64],
    /// Working mode per cylinder (+1 head works, so the rod is the offside;
    /// −1 rod works, head is the offside; 0 none, not scored).
    pub mode: &'a [i8],
    /// Per cylinder, the set-point the controller regulated the offside to,
    /// Pa; where it is missing or 0 the configured `p_c` is scored against.
    pub offside_setpoint: &'a [f64],
    /// Joint velocity per joint, rad/s or m/s.
    pub velocity: &'a [f64],
    /// Actuator joint force `τ = J_h·F_L` per joint, N·m or N (positive in
    /// the direction of positive q).
    pub torque: &'a [f64],
    /// Per cylinder, the flow through the open metering edge of the head valve
    /// and of the rod valve, m³/s (any sign convention).
    pub edge_flow: &'a [[f64; 2]],
    /// Per cylinder, the pressure drop across those two edges, Pa (any sign
    /// convention: the dissipated power is taken as |Q·Δp|).
    pub edge_drop: &'a [[f64; 2]],
    /// Supply pressure `P_s` the pump delivers at, Pa.
    pub supply_pressure: f64,
    /// Pump flow `Q_s` into the supply line, m³/s.
    pub supply_flow: f64,
    /// Highest inlet pressure demanded by any open supply edge, Pa (what an
    /// ideal load-sensing pump senses; the recorder adds the margin).
    pub demand_pressure: f64,
    /// Per cylinder, the head and rod spool positions (−1 … 1); empty when
    /// unknown (then no saturation or valve travel is scored).
    pub spool: &'a [[f64; 2]],
}

/// A spool at or beyond this fraction of its travel counts as saturated.
pub const SPOOL_SATURATED: f64 = 0.98;

/// What shows a chattering loop: mode switches, saturated spools and how
/// far the spools travel.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ChatterStats {
    /// Working-mode switches (head ↔ rod working) over the run.
    pub mode_switches: usize,
    /// Share of the run's time either spool was saturated (|x_v| ≥
    /// [`SPOOL_SATURATED`]).
    pub saturated: f64,
    /// Total spool travel of both valves, Σ∫|ẋ_v| dt in full openings (one
    /// closed → fully open stroke = 1).
    pub valve_travel: f64,
}

/// Offside pressure statistics of one cylinder against its set-point: the
/// controller's ([`Sample::offside_setpoint`]) where it reports one, else `p_c`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct OffsideStats {
    /// Samples scored (after `offside_start`, with a mode selected).
    pub samples: usize,
    /// Fraction of scored samples with |p_offside − p_c| ≤ band.
    pub within_band: f64,
    /// Mean |p_offside − p_c| over the scored samples, Pa.
    pub mean_abs_deviation: f64,
    /// Largest |p_offside − p_c|, Pa.
    pub max_abs_deviation: f64,
    /// Mean signed p_offside − p_c, Pa.
    pub mean_deviation: f64,
}

/// Metrics of one joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointMetrics {
    /// Largest |e1| over the run, rad or m (NaN if the error ever was).
    pub e_max: f64,
    /// When `e_max` occurred, s.
    pub e_max_time: f64,
    /// ITAE = ∫ t·|e1| dt over [t_start, t_end], rad·s² or m·s².
    pub itae: f64,
    /// Root mean square of e1 over time, √(∫e1² dt / duration), rad or m.
    pub rms: f64,
    /// Offside pressure regulation, `None` if no sample was scored.
    pub offside: Option<OffsideStats>,
    /// Mechanical work done by the actuator on the joint, ∫ τ·q̇ dt, J.
    pub work: f64,
    /// Positive part of that work, ∫ max(τ·q̇, 0) dt, J.
    pub work_positive: f64,
    /// Throttling loss in this cylinder's two valves, Σ ∫ |Q·Δp| dt, J.
    pub throttling_loss: f64,
    /// Samples whose error was not finite.
    pub non_finite: usize,
    /// Mode switches, spool saturation and valve travel.
    pub chatter: ChatterStats,
}

impl JointMetrics {
    /// Every error and energy 1, nothing else recorded: a neutral
    /// reference for ratios.
    pub fn unit() -> Self {
        JointMetrics {
            e_max: 1.0,
            e_max_time: 0.0,
            itae: 1.0,
            rms: 1.0,
            offside: None,
            work: 1.0,
            work_positive: 1.0,
            throttling_loss: 1.0,
            non_finite: 0,
            chatter: ChatterStats {
                mode_switches: 0,
                saturated: 0.0,
                valve_travel: 1.0,
            },
        }
    }
}

/// Everything a run measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Time of the first sample, s.
    pub t_start: f64,
    /// Time of the last sample, s.
    pub t_end: f64,
    /// `t_end − t_start`, the T of ITAE and RMS, s.
    pub duration: f64,
    /// Number of samples recorded.
    pub samples: usize,
    /// Per joint, in the recorder's joint order.
    pub joints: Vec<JointMetrics>,
    /// Energy the pump delivered, ∫ P_s·Q_s dt, J.
    pub supply_energy: f64,
    /// Energy an ideal load-sensing pump would have delivered for the same
    /// flow, ∫ min(p_demand + margin, p_max)·Q_s dt, J.
    pub load_sensing_energy: f64,
    /// Throttling loss over all metering edges, Σ ∫ |Q·Δp| dt, J.
    pub throttling_loss: f64,
    /// Mechanical work on all joints, Σ ∫ τ·q̇ dt, J.
    pub mechanical_work: f64,
}

#[derive(Debug, Clone, Copy, Default)]
struct JointAcc {
    e_max: f64,
    e_max_time: f64,
    itae: f64,
    e2: f64,
    work: f64,
    work_positive: f64,
    throttling: f64,
    non_finite: usize,
    off_n: usize,
    off_within: usize,
    off_abs: f64,
    off_signed: f64,
    off_max: f64,
    mode_prev: i8,
    mode_switches: usize,
    saturated_time: f64,
    saturated_prev: bool,
    spool_prev: [f64; 2],
    travel: f64,
    /// Integrands at the previous sample: t|e|, e², τq̇, max(τq̇,0), Σ|QΔp|.
    prev: [f64; 5],
}

/// Which metrics a [`MetricsRecorder`] accumulates (the others stay at
/// their start values in its [`Metrics`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MetricParts {
    /// Tracking and regulation: e_max, ITAE, RMS, non-finite errors, mode
    /// switches, offside statistics (read `error`, `mode`, the pressures
    /// and `offside_setpoint`).
    pub tracking: bool,
    /// Energy and valves: work, throttling loss, supply and load-sensing
    /// energy, spool saturation and travel (read `velocity`, `torque`, the
    /// edges, the supply and `spool`).
    pub energy: bool,
}

impl MetricParts {
    /// Every metric.
    pub const ALL: Self = Self {
        tracking: true,
        energy: true,
    };
    /// Tracking and regulation only (the simulator's control instants).
    pub const TRACKING: Self = Self {
        tracking: true,
        energy: false,
    };
    /// Energy and valves only (the simulator's integration steps).
    pub const ENERGY: Self = Self {
        tracking: false,
        energy: true,
    };
}

/// Accumulates [`Metrics`] one sample at a time.
#[derive(Debug, Clone)]
pub struct MetricsRecorder {
    config: MetricsConfig,
    parts: MetricParts,
    joints: Vec<JointAcc>,
    samples: usize,
    t_start: f64,
    t_prev: f64,
    /// P_s·Q_s and p_LS·Q_s at the previous sample.
    prev_supply: [f64; 2],
    supply: f64,
    load_sensing: f64,
}

fn at<T: Copy + Default>(s: &[T], k: usize) -> T {
    s.get(k).copied().unwrap_or_default()
}

impl MetricsRecorder {
    /// A recorder of every metric for as many joints as
    /// `config.offside_setpoint` has.
    pub fn new(config: MetricsConfig) -> Self {
        Self::with_parts(config, MetricParts::ALL)
    }

    /// A recorder of `parts` of the metrics (the simulator keeps one for
    /// the control instants and one for the integration steps).
    pub fn with_parts(config: MetricsConfig, parts: MetricParts) -> Self {
        let n = config.offside_setpoint.len();
        MetricsRecorder {
            config,
            parts,
            joints: vec![JointAcc::default(); n],
            samples: 0,
            t_start: 0.0,
            t_prev: 0.0,
            prev_supply: [0.0; 2],
            supply: 0.0,
            load_sensing: 0.0,
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &MetricsConfig {
        &self.config
    }

    /// Adds one sample.
    pub fn record(&mut self, s: &Sample<'_>) {
        let t = s.time;
        let first = self.samples == 0;
        let dt = if first { 0.0 } else { t - self.t_prev };
        if first {
            self.t_start = t;
        }
        let trap = |prev: f64, now: f64| 0.5 * (prev + now) * dt;
        let cfg = &self.config;
        let MetricParts { tracking, energy } = self.parts;
        for (k, j) in self.joints.iter_mut().enumerate() {
            if tracking {
                let e = at(s.error, k);
                let ae = e.abs();
                if !e.is_finite() {
                    j.non_finite += 1;
                }
                // NaN propagates into e_max: a diverged run must not look good.
                if first || ae > j.e_max || (ae.is_nan() && !j.e_max.is_nan()) {
                    j.e_max = ae;
                    j.e_max_time = t;
                }
                let now = [t * ae, e * e];
                if !first {
                    j.itae += trap(j.prev[0], now[0]);
                    j.e2 += trap(j.prev[1], now[1]);
                }
                j.prev[..2].copy_from_slice(&now);

                let mode = at(s.mode, k);
                if !first && mode != 0 && j.mode_prev != 0 && mode != j.mode_prev {
                    j.mode_switches += 1;
                }
                if mode != 0 {
                    j.mode_prev = mode;
                }

                let p_c = match s.offside_setpoint.get(k) {
                    Some(&p) if p > 0.0 => p,
                    _ => cfg.offside_setpoint[k],
                };
                let offside = match mode {
                    MODE_HEAD_WORKING => Some(at(s.p_rod, k)),
                    MODE_ROD_WORKING => Some(at(s.p_head, k)),
                    _ => None,
                };
                if let Some(p) = offside
                    && t >= cfg.offside_start
                {
                    let dev = p - p_c;
                    j.off_n += 1;
                    if dev.abs() <= cfg.offside_band {
                        j.off_within += 1;
                    }
                    j.off_abs += dev.abs();
                    j.off_signed += dev;
                    j.off_max = j.off_max.max(dev.abs());
                }
            }
            if energy {
                let power = at(s.torque, k) * at(s.velocity, k);
                let flows = at(s.edge_flow, k);
                let drops = at(s.edge_drop, k);
                let throttle = (flows[0] * drops[0]).abs() + (flows[1] * drops[1]).abs();
                let now = [power, power.max(0.0), throttle];
                if !first {
                    j.work += trap(j.prev[2], now[0]);
                    j.work_positive += trap(j.prev[3], now[1]);
                    j.throttling += trap(j.prev[4], now[2]);
                }
                j.prev[2..].copy_from_slice(&now);

                if let Some(&x) = s.spool.get(k) {
                    let sat = x[0].abs() >= SPOOL_SATURATED || x[1].abs() >= SPOOL_SATURATED;
                    if !first {
                        if j.saturated_prev {
                            j.saturated_time += dt;
                        }
                        j.travel += (x[0] - j.spool_prev[0]).abs() + (x[1] - j.spool_prev[1]).abs();
                    }
                    j.saturated_prev = sat;
                    j.spool_prev = x;
                }
            }
        }
        if energy {
            let p_ls = (s.demand_pressure + cfg.load_sensing_margin).min(cfg.load_sensing_max);
            let now = [s.supply_pressure * s.supply_flow, p_ls * s.supply_flow];
            if !first {
                self.supply += trap(self.prev_supply[0], now[0]);
                self.load_sensing += trap(self.prev_supply[1], now[1]);
            }
            self.prev_supply = now;
        }
        self.t_prev = t;
        self.samples += 1;
    }

    /// The metrics of the samples recorded so far.
    pub fn finish(&self) -> Metrics {
        let duration = if self.samples > 0 {
            self.t_prev - self.t_start
        } else {
            0.0
        };
        let joints: Vec<JointMetrics> = self
            .joints
            .iter()
            .map(|j| JointMetrics {
                e_max: j.e_max,
                e_max_time: j.e_max_time,
                itae: j.itae,
                rms: if duration > 0.0 {
                    (j.e2 / duration).sqrt()
                } else {
                    j.e_max
                },
                offside: (j.off_n > 0).then(|| OffsideStats {
                    samples: j.off_n,
                    within_band: j.off_within as f64 / j.off_n as f64,
                    mean_abs_deviation: j.off_abs / j.off_n as f64,
                    max_abs_deviation: j.off_max,
                    mean_deviation: j.off_signed / j.off_n as f64,
                }),
                work: j.work,
                work_positive: j.work_positive,
                throttling_loss: j.throttling,
                non_finite: j.non_finite,
                chatter: ChatterStats {
                    mode_switches: j.mode_switches,
                    saturated: if duration > 0.0 {
                        j.saturated_time / duration
                    } else {
                        0.0
                    },
                    valve_travel: j.travel,
                },
            })
            .collect();
        Metrics {
            t_start: self.t_start,
            t_end: self.t_prev,
            duration,
            samples: self.samples,
            throttling_loss: joints.iter().map(|j| j.throttling_loss).sum(),
            mechanical_work: joints.iter().map(|j| j.work).sum(),
            joints,
            supply_energy: self.supply,
            load_sensing_energy: self.load_sensing,
        }
    }
}
