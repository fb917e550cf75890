//! The engineering summary `hydrac check` prints for a valid spec: per joint,
//! cylinder areas, x(q) and J_h over the range, the largest force and torque
//! at supply pressure, and the valve flow the experiments need against rating.

use hydrac_core::hydraulics::{max_extend_force, max_retract_force, orifice_coefficient};
use hydrac_core::sweep;
use serde_json::{Value, json};

use crate::Checked;
use crate::resolve;
use crate::schema::{JointKind, Segment, Trajectory};
use crate::validate::RANGE_SAMPLES;

/// One joint's summary line.
#[derive(Debug, Clone)]
pub struct JointSummary {
    /// Joint name.
    pub joint: String,
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Joint limits (SI).
    pub limits: [f64; 2],
    /// Head area A_i, m².
    pub head_area: f64,
    /// Rod-side annulus A_o, m².
    pub rod_area: f64,
    /// Cylinder length range over the joint range, m.
    pub length: [f64; 2],
    /// Piston position range over the joint range, m, and the stroke.
    pub piston: [f64; 2],
    /// Stroke, m.
    pub stroke: f64,
    /// J_h range, m/rad (or m/m).
    pub jacobian: [f64; 2],
    /// Largest pushing and pulling cylinder force at supply pressure, N.
    pub force: [f64; 2],
    /// Largest joint torque (or force) magnitude in each direction over the range.
    pub torque: [f64; 2],
    /// Highest peak velocity in any experiment and the experiment's name.
    pub peak_velocity: Option<(f64, String)>,
    /// Flow needed at that peak velocity, m³/s.
    pub flow_needed: Option<f64>,
    /// Flow the valve delivers with half the supply drop across one edge, m³/s.
    pub flow_available: f64,
    /// Rated flow of the valve, m³/s.
    pub flow_rated: f64,
}

/// Computes the summary of every actuated joint.
pub fn summarize(checked: &Checked) -> Vec<JointSummary> {
    let spec = &checked.spec;
    let supply = resolve::supply_pressure(&spec.hydraulics);
    let tank = spec.hydraulics.tank.si;
    let mut out = Vec::new();
    for j in &checked.joints {
        let Some(c) = spec
            .cylinders
            .value
            .iter()
            .find(|c| c.joint.value == j.name.value)
        else {
            continue;
        };
        let g = resolve::geometry(c);
        let m = resolve::mounting(&c.mounting.value);
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        let s = sweep(&m, lo, hi, RANGE_SAMPLES);
        let push = max_extend_force(&g, supply, tank);
        let pull = max_retract_force(&g, supply, tank);
        // Torque = J_h·F; the extreme magnitudes come at the extreme |J_h|.
        let jabs = s.jacobian_min.abs().max(s.jacobian_max.abs());
        let torque = [push * jabs, pull * jabs];
        let mut peak: Option<(f64, String)> = None;
        for (ename, e) in spec.experiments.iter() {
            if let Some(t) = e.joints.get(&j.name.value)
                && let Some(v) = peak_velocity(t)
                && peak.as_ref().is_none_or(|(p, _)| v > *p)
            {
                peak = Some((v, ename.value.clone()));
            }
        }
        let valve = resolve::valve(c, &spec.hydraulics);
        let k = orifice_coefficient(valve.rated_flow.si, valve.rated_drop.si);
        let sat = valve.saturation.map_or(1.0, |s| s.si);
        out.push(JointSummary {
            joint: j.name.value.clone(),
            kind: j.kind.value,
            limits: [lo, hi],
            head_area: g.head_area(),
            rod_area: g.rod_side_area(),
            length: [s.min_length, s.max_length],
            piston: [
                s.min_length - g.retracted_length,
                s.max_length - g.retracted_length,
            ],
            stroke: g.stroke,
            jacobian: [s.jacobian_min, s.jacobian_max],
            force: [push, pull],
            torque,
            flow_needed: peak.as_ref().map(|(v, _)| g.head_area() * jabs * v),
            peak_velocity: peak,
            flow_available: sat * k * ((supply - tank).max(0.0) / 2.0).sqrt(),
            flow_rated: valve.rated_flow.si,
        });
    }
    out
}

/// The largest |q̇| a trajectory commands (analytic bound).
pub fn peak_velocity(t: &Trajectory) -> Option<f64> {
    match t {
        Trajectory::Hold(_) | Trajectory::Csv(_) => None,
        Trajectory::PointToPoint(p) => Some(p.v_max.si),
        Trajectory::Sine(s) => Some(s.amplitude.si.abs() * s.omega.si),
        Trajectory::Segments(s) => s
            .steps
            .iter()
            .filter_map(|st| match &st.value {
                Segment::Move(m) => Some(m.v_max.si),
                Segment::Dwell(_) => None,
            })
            .reduce(f64::max),
    }
}

fn lpm(q: f64) -> f64 {
    q * 60_000.0
}

/// Human-readable table.
pub fn render(checked: &Checked, rows: &[JointSummary]) -> String {
    let spec = &checked.spec;
    let mut s = String::new();
    let supply = resolve::supply_pressure(&spec.hydraulics);
    s.push_str(&format!(
        "{}: {} joints, {} cylinders, supply {:.1} MPa, control {} Hz\n\n",
        spec.name.value,
        checked.joints.len(),
        spec.cylinders.value.len(),
        supply / 1e6,
        spec.control.rate.si
    ));
    for r in rows {
        let rot = r.kind == JointKind::Revolute;
        let (qu, ju, tu) = if rot {
            ("deg", "mm/rad", "N·m")
        } else {
            ("mm", "mm/mm", "N")
        };
        let qs = |q: f64| if rot { q.to_degrees() } else { q * 1e3 };
        s.push_str(&format!(
            "joint {} ({})\n",
            r.joint,
            if rot { "revolute" } else { "prismatic" }
        ));
        s.push_str(&format!(
            "  range        {:8.1} … {:.1} {qu}\n",
            qs(r.limits[0]),
            qs(r.limits[1])
        ));
        s.push_str(&format!(
            "  areas        A_i {:.1} cm², A_o {:.1} cm² (ratio {:.2})\n",
            r.head_area * 1e4,
            r.rod_area * 1e4,
            r.rod_area / r.head_area
        ));
        s.push_str(&format!(
            "  length x(q)  {:8.1} … {:.1} mm; piston {:.1} … {:.1} of {:.1} mm stroke\n",
            r.length[0] * 1e3,
            r.length[1] * 1e3,
            r.piston[0] * 1e3,
            r.piston[1] * 1e3,
            r.stroke * 1e3
        ));
        s.push_str(&format!(
            "  J_h          {:8.1} … {:.1} {ju}\n",
            r.jacobian[0] * 1e3,
            r.jacobian[1] * 1e3
        ));
        s.push_str(&format!(
            "  force        push {:.1} kN, pull {:.1} kN at supply\n",
            r.force[0] / 1e3,
            r.force[1] / 1e3
        ));
        s.push_str(&format!(
            "  joint torque up to {:.0} / {:.0} {tu} (push / pull, at max |J_h|)\n",
            r.torque[0], r.torque[1]
        ));
        match (&r.peak_velocity, r.flow_needed) {
            (Some((v, e)), Some(q)) => s.push_str(&format!(
                "  valve flow   {:.1} L/min needed at {:.3} {}/s ({e}); {:.1} L/min available at half supply drop, rated {:.1} L/min\n",
                lpm(q), v, if rot { "rad" } else { "m" }, lpm(r.flow_available), lpm(r.flow_rated)
            )),
            _ => s.push_str(&format!("  valve flow   no experiment moves this joint; rated {:.1} L/min\n", lpm(r.flow_rated))),
        }
    }
    s
}

/// The same as JSON.
pub fn to_json(rows: &[JointSummary]) -> Value {
    Value::Array(
        rows.iter()
            .map(|r| {
                json!({
                    "joint": r.joint,
                    "kind": if r.kind == JointKind::Revolute { "revolute" } else { "prismatic" },
                    "limits": r.limits,
                    "head_area_m2": r.head_area,
                    "rod_area_m2": r.rod_area,
                    "length_m": r.length,
                    "piston_m": r.piston,
                    "stroke_m": r.stroke,
                    "jacobian_m_per_unit": r.jacobian,
                    "force_n": { "push": r.force[0], "pull": r.force[1] },
                    "torque_max": { "push": r.torque[0], "pull": r.torque[1] },
                    "peak_velocity": r.peak_velocity.as_ref().map(|(v, e)| json!({"value": v, "experiment": e})),
                    "flow_needed_m3_s": r.flow_needed,
                    "flow_available_m3_s": r.flow_available,
                    "flow_rated_m3_s": r.flow_rated,
                })
            })
            .collect(),
    )
}
