//! A sweep's report: text and JSON.

use serde_json::{Value, json};

use super::*;

fn e_max(j: &JointOutcome) -> f64 {
    j.e_max
}

fn itae(j: &JointOutcome) -> f64 {
    j.itae
}

/// Share of the offside pressure's samples within the band (NaN without a
/// cylinder).
fn offside_within(j: &JointOutcome) -> f64 {
    j.offside_within_band.unwrap_or(f64::NAN)
}

fn cells(d: &Distribution, scale: f64, prec: usize) -> String {
    let f = |v: f64| {
        if v.is_finite() {
            format!("{:>9.prec$}", v * scale)
        } else {
            format!("{:>9}", "-")
        }
    };
    format!("{} {} {} {}", f(d.min), f(d.median), f(d.p90), f(d.max))
}

/// The sweep as text: the drawn ranges, per experiment the focus joint's
/// e_max and ITAE distributions per controller, a summary of every joint
/// (median / p90 / max e_max per controller), how often C1 beats C2, and
/// the flagged runs.
pub fn render_text(s: &Sweep) -> String {
    let mut out = String::new();
    let sims = s.runs.len();
    out.push_str(&format!(
        "{} · hydrac sweep: {} plants (run seeds {}…{}), {} experiment(s) × {} controller(s) = \
         {sims} simulations, {:.1} s wall\n",
        s.spec,
        s.draws.len(),
        s.seed,
        run_seed(s.seed, s.draws.len().saturating_sub(1)),
        s.experiments.len(),
        s.contenders.len(),
        s.wall_time
    ));
    if let Some(d) = Distribution::of(s.draws.iter().filter_map(|d| d.bulk_modulus)).into_finite() {
        out.push_str(&format!(
            "drawn β: {:.2} … {:.2} GPa; friction and disturbance uniformly in each joint's box\n",
            d.min * 1e-9,
            d.max * 1e-9
        ));
    }
    out.push('\n');
    let cw = s
        .contenders
        .iter()
        .map(|c| c.label.len())
        .max()
        .unwrap_or(8)
        .max(10);
    for (e, ex) in s.experiments.iter().enumerate() {
        let k = ex.focus;
        let joint = ex.joints.get(k).map_or("?", String::as_str);
        let unit = if ex.prismatic.get(k).copied().unwrap_or(false) {
            "mm"
        } else {
            "mrad"
        };
        out.push_str(&format!(
            "{} — {joint}: e_max [{unit}] and ITAE [rad·s² or m·s²] over {} plants\n",
            ex.name,
            s.draws.len()
        ));
        out.push_str(&format!(
            "{:<cw$}  {:>9} {:>9} {:>9} {:>9}  {:>9} {:>9} {:>9} {:>9}\n",
            "controller", "min", "median", "p90", "max", "min", "median", "p90", "max"
        ));
        for c in &s.contenders {
            out.push_str(&format!(
                "{:<cw$}  {}  {}\n",
                c.label,
                cells(&s.distribution(e, c.label, k, e_max), 1e3, 3),
                cells(&s.distribution(e, c.label, k, itae), 1.0, 5)
            ));
        }
        let has = |l: &str| s.contenders.iter().any(|c| c.label == l);
        if has(C1.label) && has(C2.label) {
            let (we, n) = s.wins(e, C1.label, C2.label, k, e_max);
            let (wi, _) = s.wins(e, C1.label, C2.label, k, itae);
            out.push_str(&format!(
                "C1 beats C2 on {joint}: e_max in {we}/{n} plants, ITAE in {wi}/{n}\n"
            ));
        }
        let shown = |v: f64, scale: f64, digits: usize| {
            if v.is_finite() {
                format!("{:.digits$}", v * scale)
            } else {
                "-".into()
            }
        };
        joint_table(
            &mut out,
            s,
            e,
            cw,
            &format!("all joints — e_max [{unit}] median / p90 / max"),
            e_max,
            |d| {
                let f = |v| shown(v, 1e3, 2);
                format!("{} / {} / {}", f(d.median), f(d.p90), f(d.max))
            },
        );
        joint_table(
            &mut out,
            s,
            e,
            cw,
            "offside in band, worst run [%]",
            offside_within,
            |d| shown(d.min, 100.0, 1),
        );
        out.push('\n');
    }
    let flags = s.flags();
    if flags.is_empty() {
        out.push_str("no run diverged, hit an end stop or produced a non-finite error\n");
    } else {
        out.push_str(&format!("{} flagged simulations:\n", flags.len()));
        for f in &flags {
            out.push_str(&format!(
                "  run {} (seed {}) {} {}: {}\n",
                f.run, f.seed, f.experiment, f.controller, f.what
            ));
        }
        out.push_str("reproduce one with `hydrac sweep <spec> --runs 1 --seed <seed>`\n");
    }
    out
}

/// One row per controller, one column per joint of experiment `e`: `cell`
/// of the distribution of `metric`, under `title`.
fn joint_table(
    out: &mut String,
    s: &Sweep,
    e: usize,
    cw: usize,
    title: &str,
    metric: fn(&JointOutcome) -> f64,
    cell: impl Fn(&Distribution) -> String,
) {
    let ex = &s.experiments[e];
    out.push_str(&format!("{title}\n{:<cw$}", "controller"));
    for j in &ex.joints {
        out.push_str(&format!("  {j:>24}"));
    }
    out.push('\n');
    for c in &s.contenders {
        out.push_str(&format!("{:<cw$}", c.label));
        for k in 0..ex.joints.len() {
            out.push_str(&format!(
                "  {:>24}",
                cell(&s.distribution(e, c.label, k, metric))
            ));
        }
        out.push('\n');
    }
}

impl Distribution {
    /// `Some(self)` when it has at least one value.
    fn into_finite(self) -> Option<Self> {
        (self.n > 0).then_some(self)
    }
}

fn dist_json(d: &Distribution) -> Value {
    let f = |v: f64| if v.is_finite() { json!(v) } else { Value::Null };
    json!({ "n": d.n, "min": f(d.min), "median": f(d.median), "p90": f(d.p90), "max": f(d.max) })
}

/// The sweep as JSON:
///
/// ```text
/// { "spec", "status": "ok" | "flagged" | "diverged", "seed", "runs", "simulations", "wall_time",
///   "experiments": { experiment: { "focus_joint", "joints": [..],
///       "controllers": { label: { joint: { "e_max": {n,min,median,p90,max},
///                                          "itae": {...}, "offside_within_band": {...} } } },
///       "c1_beats_c2": { "e_max": wins, "itae": wins, "of": n } } },
///   "flags": [ {run, seed, experiment, controller, what} ],
///   "plants": [ {run, seed, bulk_modulus, joints: {joint: {sigma0, sigma1, sigma2,
///                                                  coulomb, viscous, disturbance}}} ] }
/// ```
pub fn to_json(s: &Sweep) -> Value {
    let mut experiments = serde_json::Map::new();
    for (e, ex) in s.experiments.iter().enumerate() {
        let mut ctl = serde_json::Map::new();
        for c in &s.contenders {
            let joints: serde_json::Map<String, Value> = ex
                .joints
                .iter()
                .enumerate()
                .map(|(k, j)| {
                    (
                        j.clone(),
                        json!({
                            "e_max": dist_json(&s.distribution(e, c.label, k, e_max)),
                            "itae": dist_json(&s.distribution(e, c.label, k, itae)),
                            "offside_within_band": dist_json(&s.distribution(e, c.label, k, offside_within)),
                        }),
                    )
                })
                .collect();
            ctl.insert(c.label.to_string(), Value::Object(joints));
        }
        let k = ex.focus;
        let (we, n) = s.wins(e, C1.label, C2.label, k, e_max);
        let (wi, _) = s.wins(e, C1.label, C2.label, k, itae);
        experiments.insert(
            ex.name.clone(),
            json!({
                "focus_joint": ex.joints.get(k),
                "joints": ex.joints,
                "controllers": ctl,
                "c1_beats_c2": { "e_max": we, "itae": wi, "of": n },
            }),
        );
    }
    let flags: Vec<Value> = s
        .flags()
        .iter()
        .map(|f| {
            json!({
                "run": f.run, "seed": f.seed, "experiment": f.experiment,
                "controller": f.controller, "what": f.what,
            })
        })
        .collect();
    let plants: Vec<Value> = s
        .draws
        .iter()
        .map(|d| {
            let joints: serde_json::Map<String, Value> = d
                .joints
                .iter()
                .map(|j| {
                    (
                        j.joint.clone(),
                        json!({
                            "sigma0": j.sigma0, "sigma1": j.sigma1, "sigma2": j.sigma2,
                            "coulomb": j.coulomb, "viscous": j.viscous,
                            "disturbance": j.disturbance,
                        }),
                    )
                })
                .collect();
            json!({ "run": d.run, "seed": d.seed, "bulk_modulus": d.bulk_modulus, "joints": joints })
        })
        .collect();
    let status = if s.diverged() {
        "diverged"
    } else if flags.is_empty() {
        "ok"
    } else {
        "flagged"
    };
    json!({
        "spec": s.spec,
        "status": status,
        "seed": s.seed,
        "runs": s.draws.len(),
        "simulations": s.runs.len(),
        "wall_time": s.wall_time,
        "experiments": experiments,
        "flags": flags,
        "plants": plants,
    })
}
