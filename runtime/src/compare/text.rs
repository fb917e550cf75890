//! The comparison as text (the CLI's report).

use super::study::*;
use crate::controllers::{C1, C1_NO_ADAPTATION, C2, COUPLED};
use crate::metrics::JointMetrics;

fn unit(prismatic: bool) -> &'static str {
    if prismatic { "mm" } else { "mrad" }
}

fn pct(v: f64) -> String {
    if v.is_finite() {
        format!("{v:+.1} %")
    } else {
        "-".into()
    }
}

/// The comparison as plain text: Table 1 for the focus joint (with the
/// paper's numbers beside it), then per experiment all joints (e_max, ITAE,
/// RMS per controller, C1 over C2, adaptation gain), offside statistics and
/// energies, and any unhealthy run.
pub fn render_text(c: &Comparison) -> String {
    let mut s = String::new();
    let runs: usize = c.experiments.iter().map(|e| e.runs.len()).sum();
    s.push_str(&format!(
        "{} · hydrac compare: {runs} closed-loop runs against the true plant, {} integration \
         steps per control period, {:.2} s wall\n",
        c.spec, c.sim.substeps, c.wall_time
    ));
    s.push_str(
        "improvement of A over B = 100·(B − A)/B: positive means A has the smaller error\n\n",
    );
    // Table 1.
    let rows: Vec<Table1Row<'_>> = c.experiments.iter().filter_map(|e| e.table1()).collect();
    if !rows.is_empty() {
        s.push_str(&format!(
            "Table 1 — {} joint, C1 (LuGre) against C2 (Coulomb–viscous); paper: the paper's rig\n",
            rows[0].joint
        ));
        s.push_str(&format!(
            "{:<10}  {:<13}  {:>10}  {:>10}  {:>11}  {:>10}  {:>11}\n",
            "experiment", "metric", "C1", "C2", "C1 over C2", "paper C1", "paper impr."
        ));
        for r in &rows {
            let (pe, pei, pi, pii) = match paper_row(&c.spec, r.experiment) {
                Some(p) => (
                    format!("{:.4}", p.c1_e_max),
                    format!("{:.2} %", p.e_max_improvement),
                    format!("{:.4}", p.c1_itae),
                    format!("{:.2} %", p.itae_improvement),
                ),
                None => ("-".into(), "-".into(), "-".into(), "-".into()),
            };
            s.push_str(&format!(
                "{:<10}  {:<13}  {:>10.5}  {:>10.5}  {:>11}  {pe:>10}  {pei:>11}\n",
                r.experiment,
                "e_max [rad]",
                r.c1.e_max,
                r.c2.e_max,
                pct(r.improvement.e_max),
            ));
            s.push_str(&format!(
                "{:<10}  {:<13}  {:>10.5}  {:>10.5}  {:>11}  {pi:>10}  {pii:>11}\n",
                "",
                "ITAE [rad·s²]",
                r.c1.itae,
                r.c2.itae,
                pct(r.improvement.itae),
            ));
        }
        s.push_str(
            "ITAE = ∫t·|e1|dt over the whole run (T below); the paper states its unit as rad·s \
             and gives no T.\n\n",
        );
    }
    for e in &c.experiments {
        s.push_str(&render_experiment(e));
    }
    let bad = c.unhealthy();
    if !bad.is_empty() {
        s.push_str("UNHEALTHY RUNS\n");
        for (exp, r) in bad {
            s.push_str(&format!(
                "  {exp} {}: {}{} (seed {})\n",
                r.contender.label,
                r.failure.as_deref().unwrap_or("completed"),
                if r.end_stop_contacts > 0 {
                    format!(", {} end-stop steps", r.end_stop_contacts)
                } else {
                    String::new()
                },
                r.seed
            ));
        }
    }
    s
}

fn render_experiment(e: &ExperimentResult) -> String {
    let mut s = String::new();
    let w = e.joints.iter().map(|j| j.len()).max().unwrap_or(5).max(6);
    let labels: Vec<&str> = e.runs.iter().map(|r| r.contender.label).collect();
    let cw = labels.iter().map(|l| l.len()).max().unwrap_or(8).max(10);
    s.push_str(&format!(
        "{} — all joints, T = {:.3} s at {} Hz, sensor-to-valve latency {:.3} ms\n",
        e.name,
        e.duration,
        e.control_rate,
        e.latency * 1e3
    ));
    let c1c2 = e.improvement(C1.label, C2.label);
    let adapt = e.improvement(C1.label, C1_NO_ADAPTATION.label);
    type Pick = fn(&JointMetrics) -> f64;
    type PickImp = fn(&Improvement) -> f64;
    let tables: [(&str, bool, Pick, PickImp); 3] = [
        ("e_max", true, |j| j.e_max, |i| i.e_max),
        ("ITAE [rad·s²]", false, |j| j.itae, |i| i.itae),
        ("RMS", true, |j| j.rms, |i| i.rms),
    ];
    for (title, milli, pick, pick_imp) in tables {
        s.push_str(&format!("{}\n{:<w$}", title_cell(title, milli, e), "joint"));
        for l in &labels {
            s.push_str(&format!("  {l:>cw$}"));
        }
        s.push_str(&format!("  {:>11}  {:>11}\n", "C1 over C2", "adaptation"));
        for (k, joint) in e.joints.iter().enumerate() {
            s.push_str(&format!("{joint:<w$}"));
            for r in &e.runs {
                let v = r.metrics.joints.get(k).map_or(f64::NAN, pick);
                if milli {
                    s.push_str(&format!("  {:>cw$.3}", v * 1e3));
                } else {
                    s.push_str(&format!("  {v:>cw$.5}"));
                }
            }
            let imp = |i: &Option<Vec<Improvement>>| {
                i.as_ref()
                    .and_then(|v| v.get(k))
                    .map_or("-".to_string(), |i| pct(pick_imp(i)))
            };
            s.push_str(&format!("  {:>11}  {:>11}\n", imp(&c1c2), imp(&adapt)));
        }
    }
    s.push_str(&format!(
        "(e_max and RMS in {}; adaptation = c1 over c1_noadapt)\n\n",
        if e.prismatic.iter().any(|&p| p) {
            "mrad or mm"
        } else {
            "mrad"
        }
    ));
    // Offside pressure.
    let with_offside: Vec<&RunResult> = e
        .runs
        .iter()
        .filter(|r| r.metrics.joints.iter().any(|j| j.offside.is_some()))
        .collect();
    if !with_offside.is_empty() {
        s.push_str(&format!(
            "offside chamber within ±{:.2} MPa of its set-point (the law's, raised from p_c = {:.2} MPa where a metering-out valve needs the drop; p_c for the PID; the band: ±{:.0} % of p_c, at least {:.2} MPa) after {:.1} s (mean |p − set-point| in MPa)\n",
            e.offside_band * 1e-6,
            e.offside_setpoint * 1e-6,
            100.0 * crate::sim::OFFSIDE_BAND_FRACTION,
            crate::sim::OFFSIDE_BAND_MIN * 1e-6,
            e.offside_start
        ));
        s.push_str(&format!("{:<w$}", "cylinder"));
        for r in &with_offside {
            s.push_str(&format!("  {:>16}", r.contender.label));
        }
        s.push('\n');
        for (k, joint) in e.joints.iter().enumerate() {
            s.push_str(&format!("{joint:<w$}"));
            for r in &with_offside {
                let cell = match r.metrics.joints.get(k).and_then(|j| j.offside) {
                    Some(o) => format!(
                        "{:.1} % ({:.3})",
                        100.0 * o.within_band,
                        o.mean_abs_deviation * 1e-6
                    ),
                    None => "-".into(),
                };
                s.push_str(&format!("  {cell:>16}"));
            }
            s.push('\n');
        }
        s.push('\n');
    }
    // Chatter.
    s.push_str(
        "chatter per cylinder: mode switches / share of time a spool is saturated / \
         spool travel in full openings\n",
    );
    s.push_str(&format!("{:<w$}", "cylinder"));
    for l in &labels {
        s.push_str(&format!("  {l:>20}"));
    }
    s.push('\n');
    for (k, joint) in e.joints.iter().enumerate() {
        s.push_str(&format!("{joint:<w$}"));
        for r in &e.runs {
            let cell = r.metrics.joints.get(k).map_or("-".into(), |j| {
                let c = &j.chatter;
                format!(
                    "{} / {:.1} % / {:.0}",
                    c.mode_switches,
                    100.0 * c.saturated,
                    c.valve_travel
                )
            });
            s.push_str(&format!("  {cell:>20}"));
        }
        s.push('\n');
    }
    s.push('\n');
    // Energy.
    s.push_str(&format!(
        "{:<cw$}  {:>12}  {:>14}  {:>14}  {:>12}\n",
        "energy [kJ]", "supply", "load-sensing", "throttling", "mechanical"
    ));
    for r in &e.runs {
        let m = &r.metrics;
        s.push_str(&format!(
            "{:<cw$}  {:>12.3}  {:>14.3}  {:>14.3}  {:>12.3}\n",
            r.contender.label,
            m.supply_energy * 1e-3,
            m.load_sensing_energy * 1e-3,
            m.throttling_loss * 1e-3,
            m.mechanical_work * 1e-3
        ));
    }
    if let Some(sv) = e.energy_saving(C1.label, COUPLED.label) {
        s.push_str(&format!(
            "independent metering (c1) against the coupled valve (c1 − coupled)/coupled: \
             load-sensing pump {}, throttling {}, supply {}\n",
            pct(-sv.load_sensing),
            pct(-sv.throttling_loss),
            pct(-sv.supply)
        ));
    }
    s.push('\n');
    s
}

fn title_cell(title: &str, milli: bool, e: &ExperimentResult) -> String {
    if milli {
        format!(
            "{title} [{}]",
            if e.prismatic.iter().all(|&p| p) {
                unit(true)
            } else {
                unit(false)
            }
        )
    } else {
        title.to_string()
    }
}
