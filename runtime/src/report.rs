//! A run's metrics as a summary table (text) and as JSON keyed by
//! experiment, controller and joint — what `hydrac sim` prints.

use serde_json::{Value, json};

use crate::figures::{
    ErrorPanel, ErrorScale, FigureError, PressurePanel, Series, pressures_svg, tracking_error_svg,
};
use crate::metrics::{JointMetrics, Metrics};
use crate::sim::observers::SeriesRecorder;

/// Everything about a run that the table and the JSON state besides the
/// metrics.
#[derive(Debug, Clone)]
pub struct RunInfo<'a> {
    /// Spec name.
    pub spec: &'a str,
    /// Experiment name.
    pub experiment: &'a str,
    /// Controller name.
    pub controller: &'a str,
    /// Tracked joint names, in the metrics' order.
    pub joints: Vec<&'a str>,
    /// True for prismatic joints (errors in m, shown in mm).
    pub prismatic: Vec<bool>,
    /// Control rate, Hz.
    pub control_rate: f64,
    /// Sensor-to-valve latency simulated, s.
    pub latency: f64,
    /// Integration step, s.
    pub step: f64,
    /// Integration steps per control period.
    pub substeps: u32,
    /// Noise seed.
    pub seed: u64,
    /// Wall-clock time of the run, s (0 if not measured).
    pub wall_time: f64,
    /// Steps that ended on an end stop.
    pub end_stop_contacts: u64,
    /// `None` for a completed run, else why it failed.
    pub failure: Option<String>,
}

fn offside_json(j: &JointMetrics) -> Value {
    match &j.offside {
        Some(o) => json!({
            "samples": o.samples,
            "within_band": o.within_band,
            "mean_abs_deviation": o.mean_abs_deviation,
            "max_abs_deviation": o.max_abs_deviation,
            "mean_deviation": o.mean_deviation,
        }),
        None => Value::Null,
    }
}

/// A joint's chatter statistics as JSON: `{"mode_switches", "saturated"
/// (share of time), "valve_travel" (full openings)}`.
pub fn chatter_json(j: &JointMetrics) -> Value {
    json!({
        "mode_switches": j.chatter.mode_switches,
        "saturated": j.chatter.saturated,
        "valve_travel": j.chatter.valve_travel,
    })
}

/// The metrics of one run as JSON:
/// `{"spec", "status", "metrics": {experiment: {controller: {...}}}}`, where
/// the innermost object holds the run settings, `"joints": {name: {"e_max",
/// "e_max_time", "itae", "rms", "offside", "work", "work_positive",
/// "throttling_loss", "non_finite", "chatter"}}` (see [`chatter_json`]) and `"energy"` (J).
pub fn metrics_json(info: &RunInfo<'_>, m: &Metrics) -> Value {
    let mut joints = serde_json::Map::new();
    for (name, j) in info.joints.iter().zip(&m.joints) {
        joints.insert(
            (*name).to_string(),
            json!({
                "e_max": j.e_max,
                "e_max_time": j.e_max_time,
                "itae": j.itae,
                "rms": j.rms,
                "offside": offside_json(j),
                "work": j.work,
                "work_positive": j.work_positive,
                "throttling_loss": j.throttling_loss,
                "non_finite": j.non_finite,
                "chatter": chatter_json(j),
            }),
        );
    }
    let run = json!({
        "duration": m.duration,
        "itae_horizon": m.duration,
        "samples": m.samples,
        "control_rate": info.control_rate,
        "latency": info.latency,
        "step": info.step,
        "substeps": info.substeps,
        "seed": info.seed,
        "wall_time": info.wall_time,
        "real_time_factor": if info.wall_time > 0.0 { m.duration / info.wall_time } else { 0.0 },
        "end_stop_contacts": info.end_stop_contacts,
        "joints": joints,
        "energy": {
            "supply": m.supply_energy,
            "load_sensing": m.load_sensing_energy,
            "throttling_loss": m.throttling_loss,
            "mechanical_work": m.mechanical_work,
        },
    });
    json!({
        "spec": info.spec,
        "status": if info.failure.is_some() { "diverged" } else { "ok" },
        "failure": info.failure,
        "metrics": { info.experiment: { info.controller: run } },
    })
}

/// The summary table of one run (plain text, one joint per row, then the
/// energies).
pub fn summary_table(info: &RunInfo<'_>, m: &Metrics) -> String {
    let mut s = String::new();
    let rtf = if info.wall_time > 0.0 {
        format!(
            ", {:.2} s wall ({:.0}× real time)",
            info.wall_time,
            m.duration / info.wall_time
        )
    } else {
        String::new()
    };
    s.push_str(&format!(
        "{} · {} · {}: {:.3} s simulated, {} samples at {} Hz, latency {:.3} ms; ROS2 step {:.3} ms ({} per period), seed {}{rtf}\n",
        info.spec,
        info.experiment,
        info.controller,
        m.duration,
        m.samples,
        info.control_rate,
        info.latency * 1e3,
        info.step * 1e3,
        info.substeps,
        info.seed,
    ));
    if let Some(f) = &info.failure {
        s.push_str(&format!("FAILED: {f}\n"));
    }
    s.push('\n');
    let w = info
        .joints
        .iter()
        .map(|j| j.len())
        .max()
        .unwrap_or(5)
        .max(5);
    s.push_str(&format!(
        "{:<w$}  {:>10}  {:>8}  {:>12}  {:>10}  {:>14}  {:>13}  {:>8}  {:>7}  {:>8}\n",
        "joint",
        "e_max",
        "at [s]",
        "ITAE",
        "RMS",
        "offside in ±",
        "mean |p−p_c|",
        "mode sw",
        "sat",
        "travel"
    ));
    for (k, (name, j)) in info.joints.iter().zip(&m.joints).enumerate() {
        let f = 1e3;
        let unit = if info.prismatic.get(k).copied().unwrap_or(false) {
            "mm"
        } else {
            "mrad"
        };
        let (within, dev) = match &j.offside {
            Some(o) => (
                format!("{:.1} %", 100.0 * o.within_band),
                format!("{:.3} MPa", o.mean_abs_deviation * 1e-6),
            ),
            None => ("-".into(), "-".into()),
        };
        s.push_str(&format!(
            "{name:<w$}  {:>10}  {:>8.3}  {:>12.5}  {:>10}  {within:>14}  {dev:>13}  {:>8}  {:>7}  {:>8.1}\n",
            format!("{:.3} {unit}", j.e_max * f),
            j.e_max_time,
            j.itae,
            format!("{:.3} {unit}", j.rms * f),
            j.chatter.mode_switches,
            format!("{:.1} %", 100.0 * j.chatter.saturated),
            j.chatter.valve_travel,
        ));
    }
    s.push_str(&format!(
        "\nITAE = ∫t·|e1|dt over T = {:.3} s (rad·s² or m·s²); errors are the true plant's, \
         e1 = q − q_d at the control instants. Chatter: mode sw = working-mode switches, \
         sat = share of time a spool is saturated (|x_v| ≥ 0.98), travel = total spool travel \
         of both valves in full openings.\n\n",
        m.duration
    ));
    s.push_str("energy                                 kJ\n");
    for (what, v) in [
        ("supply, ∫P_s·Q_s dt", m.supply_energy),
        ("ideal load-sensing pump", m.load_sensing_energy),
        ("throttling loss, Σ∫|Q·Δp| dt", m.throttling_loss),
        ("mechanical work, Σ∫τ·q̇ dt", m.mechanical_work),
    ] {
        s.push_str(&format!("{what:<32}{:>10.3}\n", v * 1e-3));
    }
    if info.end_stop_contacts > 0 {
        s.push_str(&format!(
            "\nend stops: {} integration steps ended on a stroke end\n",
            info.end_stop_contacts
        ));
    }
    s
}

/// The run's two figures as SVG text: the tracking error per joint (paper
/// Fig. 4) and the chamber pressures against `p_c` per cylinder (Fig. 5).
pub fn figures(
    info: &RunInfo<'_>,
    traces: &SeriesRecorder,
    p_c: f64,
) -> Result<(String, String), FigureError> {
    let title = format!("{} {} — {}", info.spec, info.experiment, info.controller);
    let errors: Vec<ErrorPanel<'_>> = info
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| ErrorPanel {
            joint: j,
            prismatic: info.prismatic.get(k).copied().unwrap_or(false),
            traces: vec![Series {
                label: info.controller,
                time: &traces.time,
                values: traces.error.get(k).map_or(&[][..], |v| v.as_slice()),
            }],
        })
        .collect();
    let pressures: Vec<PressurePanel<'_>> = info
        .joints
        .iter()
        .enumerate()
        .map(|(k, j)| PressurePanel {
            cylinder: j,
            time: &traces.time,
            p_head: traces.p_head.get(k).map_or(&[][..], |v| v.as_slice()),
            p_rod: traces.p_rod.get(k).map_or(&[][..], |v| v.as_slice()),
            p_c,
        })
        .collect();
    Ok((
        tracking_error_svg(
            &format!("{title}: tracking error"),
            &errors,
            ErrorScale::Milli,
        )?,
        pressures_svg(&format!("{title}: chamber pressures"), &pressures)?,
    ))
}
