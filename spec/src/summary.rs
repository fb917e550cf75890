//! The engineering summary `hydrac check` prints for a valid spec: per joint,
//! cylinder areas, x(q) and J_h over the range, the largest force and torque
//! at supply pressure, the valve flow the experiments need against rating,
//! the worst-case gravity torque against what the cylinder can hold there,
//! the hydraulic natural frequency, and the gains of the law as the
//! controller uses them — designed by the rule (DESIGN §6.8,
//! [`hydrac_core::arc::design`]) or given in the spec — with the dead
//! times, stiffness, inertia range and motion bandwidth the rule read.

use hydrac_core::arc::ArcVariant;
use hydrac_core::arc::design::{DesignedJoint, integral_gain};
use hydrac_core::dynamics::{gravity, mass_matrix};
use hydrac_core::hydraulics::{
    chamber_stiffness, max_extend_force, max_retract_force, orifice_coefficient,
};
use hydrac_core::{MAX_DOF, Model, sweep};
use serde_json::{Value, json};

use crate::Checked;
use crate::controller_params::{
    GAIN_COUNT, GAIN_KEYS, GivenGain, K_INTEGRAL, arc_params, designed_gains, gain_values,
    given_gains,
};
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
    /// Worst-case gravity load over the joint ranges (None if the model
    /// could not be built).
    pub gravity: Option<GravityLoad>,
    /// Hydraulic natural frequency at mid-range (None if the model could
    /// not be built).
    pub hydraulic: Option<HydraulicFrequency>,
    /// The gains and where they came from (None if the model could not be
    /// built).
    pub gains: Option<GainSummary>,
}

/// One joint's gains as the controller uses them and the rule's design.
#[derive(Debug, Clone)]
pub struct GainSummary {
    /// What the rule designed and the quantities it came from.
    pub designed: DesignedJoint,
    /// The gains the controller uses, order of [`GAIN_KEYS`].
    pub used: [f64; GAIN_COUNT],
    /// The rule's gains, order of [`GAIN_KEYS`].
    pub rule: [f64; GAIN_COUNT],
    /// Where the spec gives a gain (it then replaces the rule's).
    pub given: [Option<GivenGain>; GAIN_COUNT],
}

/// How the joint ranges were sampled for the gravity check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GravitySampling {
    /// Every combination of `points` evenly spaced positions per joint
    /// (manipulators with at most [`GRID_MAX_DOF`] joints).
    Grid {
        /// Positions per joint, both limits included.
        points: usize,
    },
    /// Each joint swept over `points` positions with the others at
    /// mid-range, plus `random` quasi-random poses over all ranges.
    Sweep {
        /// Positions per sweep, both limits included.
        points: usize,
        /// Extra poses sampled over the whole joint box.
        random: usize,
    },
}

impl GravitySampling {
    /// Short description for the summary ("grid 21³", "sweep ...").
    pub fn describe(&self, dof: usize) -> String {
        match *self {
            GravitySampling::Grid { points } => format!("grid of {points}^{dof} poses"),
            GravitySampling::Sweep { points, random } => format!(
                "each joint swept over {points} points with the others at mid-range, plus {random} random poses"
            ),
        }
    }
}

/// Largest dof sampled on a full grid.
pub const GRID_MAX_DOF: usize = 3;
/// Grid points per joint.
pub const GRID_POINTS: usize = 21;
/// Sweep points per joint (larger manipulators).
pub const SWEEP_POINTS: usize = 181;
/// Extra random poses (larger manipulators).
pub const RANDOM_POSES: usize = 2000;

/// The gravity torque of one joint over the sampled poses.
#[derive(Debug, Clone, PartialEq)]
pub struct GravityLoad {
    /// Largest |G_k| found, N·m (or N).
    pub torque: f64,
    /// The pose where it occurs (all joints, SI).
    pub pose: Vec<f64>,
    /// Smallest ratio, over the samples, of the torque the cylinder can
    /// exert against gravity at that pose (|J_h|·push or pull capacity at
    /// supply pressure, whichever gravity needs) to |G_k|. `None` when
    /// gravity exerts no torque on the joint.
    pub margin: Option<f64>,
    /// The pose with the smallest margin.
    pub margin_pose: Vec<f64>,
    /// How the poses were sampled.
    pub sampling: GravitySampling,
}

/// Hydraulic natural frequency estimate of one joint at mid-range:
/// `ω_h = √(K_h/J_eff)`, `K_h = J_h²·β·(A_i²/V_i + A_o²/V_o)` at mid-stroke,
/// `J_eff = M_kk` with every joint at mid-range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HydraulicFrequency {
    /// Joint-space hydraulic stiffness K_h, N·m/rad (or N/m).
    pub stiffness: f64,
    /// Effective inertia J_eff = M_kk, kg·m² (or kg).
    pub inertia: f64,
    /// ω_h, rad/s.
    pub omega: f64,
}

/// Poses at which the gravity check samples `model` (see [`GravitySampling`]).
pub fn gravity_poses<const N: usize>(model: &Model<N>) -> (Vec<[f64; N]>, GravitySampling) {
    let n = model.dof();
    let joints = model.joints();
    let at =
        |i: usize, t: f64| joints[i].limits[0] + t * (joints[i].limits[1] - joints[i].limits[0]);
    let mut poses = Vec::new();
    if n <= GRID_MAX_DOF {
        let total = GRID_POINTS.pow(n as u32);
        for mut idx in 0..total {
            let mut q = [0.0; N];
            for (i, qi) in q.iter_mut().enumerate().take(n) {
                *qi = at(i, (idx % GRID_POINTS) as f64 / (GRID_POINTS - 1) as f64);
                idx /= GRID_POINTS;
            }
            poses.push(q);
        }
        return (
            poses,
            GravitySampling::Grid {
                points: GRID_POINTS,
            },
        );
    }
    let mid = model.mid_range();
    for k in 0..n {
        for s in 0..SWEEP_POINTS {
            let mut q = mid;
            q[k] = at(k, s as f64 / (SWEEP_POINTS - 1) as f64);
            poses.push(q);
        }
    }
    // Quasi-random (additive recurrence on irrational steps): deterministic.
    let mut state = [0.5_f64; N];
    for _ in 0..RANDOM_POSES {
        let mut q = [0.0; N];
        for i in 0..n {
            let step = (((i + 2) as f64).sqrt()).fract();
            state[i] = (state[i] + step).fract();
            q[i] = at(i, state[i]);
        }
        poses.push(q);
    }
    (
        poses,
        GravitySampling::Sweep {
            points: SWEEP_POINTS,
            random: RANDOM_POSES,
        },
    )
}

/// The worst-case gravity load of every actuated joint (`None` for passive
/// joints), with the margin of its cylinder at supply pressure.
pub fn gravity_loads<const N: usize>(model: &Model<N>) -> Vec<Option<GravityLoad>> {
    let n = model.dof();
    let (poses, sampling) = gravity_poses(model);
    let supply = model.hydraulics.supply.max_pressure();
    let tank = model.hydraulics.tank;
    let mut out: Vec<Option<GravityLoad>> = vec![None; n];
    for (k, j) in model.joints().iter().enumerate() {
        if j.actuator.is_some() {
            out[k] = Some(GravityLoad {
                torque: 0.0,
                pose: model.mid_range()[..n].to_vec(),
                margin: None,
                margin_pose: model.mid_range()[..n].to_vec(),
                sampling,
            });
        }
    }
    for q in &poses {
        let g = gravity(model, q);
        for (k, j) in model.joints().iter().enumerate() {
            let (Some(a), Some(load)) = (&j.actuator, out[k].as_mut()) else {
                continue;
            };
            let gk = g[k];
            if gk.abs() > load.torque {
                load.torque = gk.abs();
                load.pose = q[..n].to_vec();
            }
            // Holding needs τ = G_k = J_h·F, so F = G_k/J_h: push or pull.
            if gk.abs() <= 1e-9 * (1.0 + load.torque) {
                continue;
            }
            let jh: f64 = a.jacobian(q[k]);
            let push = jh * gk >= 0.0;
            let capacity = if push {
                max_extend_force(&a.geometry, supply, tank)
            } else {
                max_retract_force(&a.geometry, supply, tank)
            };
            let ratio = capacity * jh.abs() / gk.abs();
            if load.margin.is_none_or(|m| ratio < m) {
                load.margin = Some(ratio);
                load.margin_pose = q[..n].to_vec();
            }
        }
    }
    out
}

/// Hydraulic natural frequency of joint `k` (None for a passive joint).
pub fn hydraulic_frequency<const N: usize>(
    model: &Model<N>,
    k: usize,
) -> Option<HydraulicFrequency> {
    let j = model.joints().get(k)?;
    let a = j.actuator.as_ref()?;
    let q = model.mid_range();
    let jh: f64 = a.jacobian(q[k]);
    let kc = chamber_stiffness(
        &a.geometry,
        model.hydraulics.bulk_modulus,
        0.5 * a.geometry.stroke,
    );
    let stiffness = jh * jh * kc;
    let inertia = mass_matrix(model, &q)[k][k];
    Some(HydraulicFrequency {
        stiffness,
        inertia,
        omega: (stiffness / inertia).sqrt(),
    })
}

/// Computes the summary of every actuated joint.
pub fn summarize(checked: &Checked) -> Vec<JointSummary> {
    let spec = &checked.spec;
    let supply = resolve::supply_pressure(&spec.hydraulics);
    let tank = spec.hydraulics.tank.si;
    let model = crate::model::model_with_capacity::<MAX_DOF>(checked).ok();
    let loads = model.as_ref().map(gravity_loads);
    let designed = model.as_ref().map(|m| designed_gains(checked, m));
    let params = model
        .as_ref()
        .map(|m| arc_params(checked, m, ArcVariant::C1Lugre));
    let mut out = Vec::new();
    for (index, j) in checked.joints.iter().enumerate() {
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
            gravity: loads.as_ref().and_then(|l| l.get(index).cloned().flatten()),
            hydraulic: model.as_ref().and_then(|m| hydraulic_frequency(m, index)),
            gains: match (&designed, &params) {
                (Some(d), Some(p)) => d[index].map(|designed| {
                    let used = gain_values(&p.joints[index].gains);
                    let mut rule = gain_values(&designed.gains);
                    // The rule's K_I follows the K1 in use.
                    rule[K_INTEGRAL] = integral_gain(used[0]);
                    GainSummary {
                        designed,
                        used,
                        rule,
                        given: given_gains(checked, &j.name.value),
                    }
                }),
                _ => None,
            },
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
        if let Some(g) = &r.gravity {
            s.push_str(&render_gravity(checked, g, tu));
        }
        if let Some(h) = &r.hydraulic {
            let (ku, iu) = if rot {
                ("N·m/rad", "kg·m²")
            } else {
                ("N/m", "kg")
            };
            s.push_str(&format!(
                "  hydraulic    ω_h {:.0} rad/s ({:.1} Hz) from K_h {:.3e} {ku} at mid-stroke, J_eff {:.3} {iu} at mid-range\n",
                h.omega,
                h.omega / (2.0 * core::f64::consts::PI),
                h.stiffness,
                h.inertia
            ));
        }
        if let Some(g) = &r.gains {
            s.push_str(&render_gains(g, rot));
        }
    }
    if let Some(g) = rows.iter().find_map(|r| r.gravity.as_ref()) {
        s.push_str(&format!(
            "\ngravity check: {}; holding capacity at supply pressure, friction ignored\n",
            g.sampling.describe(checked.joints.len())
        ));
    }
    s
}

/// A number with three significant digits (exponent form outside
/// 1e-3 … 1e4).
pub fn sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor();
    if (-3.0..4.0).contains(&e) {
        format!("{:.*}", (2.0 - e).max(0.0) as usize, v)
    } else {
        format!("{v:.2e}")
    }
}

/// Display names and units (revolute, prismatic) of the gains, order of
/// [`GAIN_KEYS`].
const GAIN_UNITS: [(&str, &str, &str); GAIN_COUNT] = [
    ("K1", "1/s", "1/s"),
    ("K2", "N·m·s/rad", "N·s/m"),
    ("K2s", "N·m·s/rad", "N·s/m"),
    ("k_F", "1/s", "1/s"),
    ("k_p", "1/s", "1/s"),
    ("γ1", "", ""),
    ("γ2", "", ""),
    ("γ_F", "N·m/rad", "N/m"),
    ("γ_p", "1/s²", "1/s²"),
    ("γ_m", "1/s²", "1/s²"),
    ("w1/w2", "N/m", "N/m"),
    ("K_I", "1/s²", "1/s²"),
];

/// One gain as `k_F 240 1/s (spec; rule 57.4)` or `k_F 57.4 1/s (rule)`.
fn render_gain(g: &GainSummary, k: usize, rot: bool) -> String {
    let (name, ru, pu) = GAIN_UNITS[k];
    let unit = if rot { ru } else { pu };
    let unit = if unit.is_empty() {
        String::new()
    } else {
        format!(" {unit}")
    };
    match &g.given[k] {
        Some(_) => format!(
            "{name} {}{unit} (spec; rule {})",
            sig(g.used[k]),
            sig(g.rule[k])
        ),
        None => format!("{name} {}{unit} (rule)", sig(g.used[k])),
    }
}

fn render_gains(g: &GainSummary, rot: bool) -> String {
    let d = &g.designed;
    let p = &d.physics;
    let (iu, ku) = if rot {
        ("kg·m²", "N·m/rad")
    } else {
        ("kg", "N/m")
    };
    let line = |ks: &[usize]| {
        ks.iter()
            .map(|&k| render_gain(g, k, rot))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "  gain rule    D_F {:.1} ms, D_v {:.1} ms; ω_h,min {:.1} rad/s (K_h,min {} {ku}); inertia {} … {} {iu}; ω_m {:.1} rad/s\n\
         \x20 motion       {}\n\
         \x20 force        {}\n\
         \x20 integrators  {}\n",
        d.force_dead_time * 1e3,
        d.motion_dead_time * 1e3,
        p.omega_h,
        sig(p.stiffness_min),
        sig(p.inertia[0]),
        sig(p.inertia[1]),
        d.motion_bandwidth,
        line(&[0, K_INTEGRAL, 1, 2]),
        line(&[3, 4, 10]),
        line(&[7, 5, 6, 8, 9]),
    )
}

/// A pose as `[30.0°, 120.0 mm, ...]` (degrees for revolute joints, mm for
/// prismatic ones).
fn render_pose(checked: &Checked, q: &[f64]) -> String {
    let parts: Vec<String> = checked
        .joints
        .iter()
        .zip(q)
        .map(|(j, &v)| match j.kind.value {
            JointKind::Revolute => format!("{:.1}°", v.to_degrees()),
            JointKind::Prismatic => format!("{:.1} mm", v * 1e3),
        })
        .collect();
    format!("[{}]", parts.join(", "))
}

fn render_gravity(checked: &Checked, g: &GravityLoad, tu: &str) -> String {
    match g.margin {
        None => "  gravity      no gravity torque on this joint\n".to_string(),
        Some(m) => format!(
            "  gravity      |G| up to {:.0} {tu}; the cylinder holds {:.2}× gravity at the tightest pose {}{}\n",
            g.torque,
            m,
            render_pose(checked, &g.margin_pose),
            if m < 1.0 {
                " — it cannot hold the load there"
            } else {
                ""
            }
        ),
    }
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
                    "gravity": r.gravity.as_ref().map(|g| json!({
                        "torque_max": g.torque,
                        "pose": g.pose,
                        "margin": g.margin,
                        "margin_pose": g.margin_pose,
                        "sampling": match g.sampling {
                            GravitySampling::Grid { points } => json!({ "grid": points }),
                            GravitySampling::Sweep { points, random } => json!({ "sweep": points, "random": random }),
                        },
                    })),
                    "hydraulic_frequency": r.hydraulic.as_ref().map(|h| json!({
                        "stiffness": h.stiffness,
                        "inertia": h.inertia,
                        "omega_rad_s": h.omega,
                        "hz": h.omega / (2.0 * core::f64::consts::PI),
                    })),
                    "gains": r.gains.as_ref().map(gains_json),
                })
            })
            .collect(),
    )
}

fn gains_json(g: &GainSummary) -> Value {
    let d = &g.designed;
    let p = &d.physics;
    let gains: serde_json::Map<String, Value> = GAIN_KEYS
        .iter()
        .enumerate()
        .map(|(k, key)| {
            (
                key.to_string(),
                json!({
                    "value": g.used[k],
                    "source": if g.given[k].is_some() { "spec" } else { "rule" },
                    "path": g.given[k].as_ref().map(|x| x.path.clone()),
                    "rule": g.rule[k],
                }),
            )
        })
        .collect();
    json!({
        "rule": {
            "force_dead_time_s": d.force_dead_time,
            "motion_dead_time_s": d.motion_dead_time,
            "motion_bandwidth_rad_s": d.motion_bandwidth,
            "omega_h_min_rad_s": p.omega_h,
            "stiffness_min": p.stiffness_min,
            "head_stiffness_n_m": p.head_stiffness,
            "inertia": p.inertia,
            "sigma0": p.sigma0,
            "valve_omega_rad_s": p.valve_omega,
            "valve_damping": p.valve_damping,
        },
        "gains": gains,
    })
}
