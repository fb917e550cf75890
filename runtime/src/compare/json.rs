//! The comparison as JSON.

use std::path::PathBuf;

use serde_json::{Value, json};

use super::study::*;
use crate::controllers::{C1, C1_NO_ADAPTATION, C2, COUPLED};
use crate::metrics::{JointMetrics, Metrics};

fn finite(v: f64) -> Value {
    if v.is_finite() { json!(v) } else { Value::Null }
}

fn improvement_json(i: &Improvement) -> Value {
    json!({ "e_max": finite(i.e_max), "itae": finite(i.itae), "rms": finite(i.rms) })
}

fn joint_json(j: &JointMetrics) -> Value {
    json!({
        "e_max": finite(j.e_max),
        "e_max_time": j.e_max_time,
        "itae": finite(j.itae),
        "rms": finite(j.rms),
        "offside": j.offside.map(|o| json!({
            "samples": o.samples,
            "within_band": o.within_band,
            "mean_abs_deviation": o.mean_abs_deviation,
            "max_abs_deviation": o.max_abs_deviation,
            "mean_deviation": o.mean_deviation,
        })),
        "work": j.work,
        "throttling_loss": j.throttling_loss,
        "non_finite": j.non_finite,
        "chatter": crate::report::chatter_json(j),
    })
}

fn energy_json(m: &Metrics) -> Value {
    json!({
        "supply": m.supply_energy,
        "load_sensing": m.load_sensing_energy,
        "throttling_loss": m.throttling_loss,
        "mechanical_work": m.mechanical_work,
    })
}

fn per_joint(joints: &[String], imp: Option<Vec<Improvement>>) -> Value {
    match imp {
        Some(v) => Value::Object(
            joints
                .iter()
                .zip(&v)
                .map(|(j, i)| (j.clone(), improvement_json(i)))
                .collect(),
        ),
        None => Value::Null,
    }
}

/// The comparison as JSON:
///
/// ```text
/// { "spec", "status": "ok" | "diverged" | "unhealthy", "wall_time",
///   "table1": { experiment: { "joint", "c1": {"e_max","itae","rms"}, "c2": {...},
///               "improvement": {"e_max","itae","rms"} (%), "paper": {...} | null } },
///   "experiments": { experiment: {
///       "duration", "control_rate", "joints": [..], "focus_joint",
///       "offside": {"setpoint","band","start"},
///       "runs": { label: { "controller", "adaptation", "status", "failure", "seed",
///                          "end_stop_contacts", "wall_time",
///                          "joints": { joint: {e_max, e_max_time, itae, rms, offside,
///                                              work, throttling_loss, non_finite} },
///                          "energy": {supply, load_sensing, throttling_loss, mechanical_work} } },
///       "c1_over_c2": { joint: {e_max, itae, rms} },
///       "adaptation_gain": { joint: {...} },           // c1 over c1_noadapt
///       "energy_saving": {supply, load_sensing, throttling_loss} } },   // c1 over coupled
///   "files": [..] }
/// ```
///
/// Energies in J, errors in rad or m, ITAE in rad·s² or m·s², improvements in
/// %. Non-finite numbers are `null`.
pub fn to_json(c: &Comparison, files: &[PathBuf]) -> Value {
    let mut table1 = serde_json::Map::new();
    let mut experiments = serde_json::Map::new();
    for e in &c.experiments {
        if let Some(r) = e.table1() {
            let paper = paper_row(&c.spec, &e.name).map(|p| {
                json!({
                    "c1_e_max": p.c1_e_max, "c2_e_max": p.c2_e_max,
                    "c1_itae": p.c1_itae, "c2_itae": p.c2_itae,
                    "e_max_improvement": p.e_max_improvement,
                    "itae_improvement": p.itae_improvement,
                })
            });
            table1.insert(
                e.name.clone(),
                json!({
                    "joint": r.joint,
                    "c1": { "e_max": finite(r.c1.e_max), "itae": finite(r.c1.itae), "rms": finite(r.c1.rms) },
                    "c2": { "e_max": finite(r.c2.e_max), "itae": finite(r.c2.itae), "rms": finite(r.c2.rms) },
                    "improvement": improvement_json(&r.improvement),
                    "paper": paper,
                }),
            );
        }
        let mut runs = serde_json::Map::new();
        for r in &e.runs {
            let joints: serde_json::Map<String, Value> = e
                .joints
                .iter()
                .zip(&r.metrics.joints)
                .map(|(n, j)| (n.clone(), joint_json(j)))
                .collect();
            runs.insert(
                r.contender.label.to_string(),
                json!({
                    "controller": r.contender.controller,
                    "adaptation": r.contender.adaptation,
                    "status": if r.failure.is_some() { "diverged" } else { "ok" },
                    "failure": r.failure,
                    "seed": r.seed,
                    "step": r.step,
                    "end_stop_contacts": r.end_stop_contacts,
                    "wall_time": r.wall_time,
                    "joints": joints,
                    "energy": energy_json(&r.metrics),
                }),
            );
        }
        let saving = e.energy_saving(C1.label, COUPLED.label).map(|s| {
            json!({
                "supply": finite(s.supply),
                "load_sensing": finite(s.load_sensing),
                "throttling_loss": finite(s.throttling_loss),
            })
        });
        experiments.insert(
            e.name.clone(),
            json!({
                "duration": e.duration,
                "control_rate": e.control_rate,
                "latency": e.latency,
                "joints": e.joints,
                "focus_joint": e.joints.get(e.focus),
                "offside": {
                    "setpoint": e.offside_setpoint,
                    "band": e.offside_band,
                    "start": e.offside_start,
                },
                "runs": runs,
                "c1_over_c2": per_joint(&e.joints, e.improvement(C1.label, C2.label)),
                "adaptation_gain": per_joint(&e.joints, e.improvement(C1.label, C1_NO_ADAPTATION.label)),
                "energy_saving": saving,
            }),
        );
    }
    let status = if c.diverged() {
        "diverged"
    } else if c.unhealthy().is_empty() {
        "ok"
    } else {
        "unhealthy"
    };
    json!({
        "spec": c.spec,
        "status": status,
        "substeps": c.sim.substeps,
        "wall_time": c.wall_time,
        "table1": table1,
        "experiments": experiments,
        "files": files.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    })
}
