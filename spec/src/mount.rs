//! `hydrac mount`: for every cylinder on a revolute joint with a triangle
//! or four-bar mount (a linear transmission has no pivots), how its mount
//! uses the stroke over the joint range, and a triangle mount proposed from
//! the stroke, the retracted length, the joint range and a wanted margin
//! ([`hydrac_core::mount_design`]), each with J_h and the joint torque at
//! supply pressure over the range. A mount that does not fit the stroke
//! gets the one pivot change that makes it fit (the validator's message
//! names the same change).

use hydrac_core::hydraulics::{max_extend_force, max_retract_force};
use hydrac_core::mount_design::{
    MountDesignError, MountRequirement, Pivot, TriangleProposal, propose_triangle, triangle_fix,
};
use hydrac_core::mounting::{Mounting, sweep};
use serde_json::{Value, json};

use crate::Checked;
use crate::resolve;
use crate::schema::{Cylinder, JointKind};

/// The margin to the end stops `hydrac mount` asks for unless told, m.
pub const DEFAULT_MARGIN: f64 = 0.005;

/// Rows of a mount table (joint positions evenly spread over the range).
pub const TABLE_ROWS: usize = 7;

/// One pose of a mount table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MountRow {
    /// Joint position, rad.
    pub q: f64,
    /// Cylinder length, m.
    pub length: f64,
    /// Piston position y = x − retracted length, m.
    pub piston: f64,
    /// J_h = dx/dq, m/rad.
    pub jacobian: f64,
    /// Joint torque of the cylinder extending at supply pressure, N·m.
    pub torque_extending: f64,
    /// Joint torque of the cylinder retracting at supply pressure, N·m.
    pub torque_retracting: f64,
}

/// A mount over the joint range.
#[derive(Debug, Clone, PartialEq)]
pub struct MountTable {
    /// The mount.
    pub mounting: Mounting,
    /// Whether the range stays `margin` inside the stroke with J_h of one sign.
    pub fits: bool,
    /// Clearance to the nearer end stop over the range, m (negative: beyond it).
    pub clearance: f64,
    /// Least and largest |J_h| over the range, m/rad.
    pub leverage: [f64; 2],
    /// The table.
    pub rows: Vec<MountRow>,
}

/// What `hydrac mount` says about one cylinder.
#[derive(Debug, Clone, PartialEq)]
pub struct MountReport {
    /// Cylinder name.
    pub cylinder: String,
    /// The joint it drives.
    pub joint: String,
    /// The requirement the proposal meets.
    pub requirement: MountRequirement,
    /// The spec's mount.
    pub current: MountTable,
    /// The proposed triangle mount, or why there is none.
    pub proposal: Result<MountTable, MountDesignError>,
    /// For a triangle mount that does not fit: the one pivot to change.
    pub fix: Option<(Pivot, f64)>,
    /// Cylinder force extending at supply pressure (rod side at tank), N.
    pub force_extending: f64,
    /// Cylinder force retracting at supply pressure, N.
    pub force_retracting: f64,
}

fn table(
    mounting: Mounting,
    req: &MountRequirement,
    geometry: &hydrac_core::CylinderGeometry,
    push: f64,
    pull: f64,
) -> MountTable {
    let [lo, hi] = req.range;
    let r = sweep(&mounting, lo, hi, hydrac_core::mount_design::DESIGN_SAMPLES);
    let clearance =
        (r.min_length - req.retracted_length).min(req.retracted_length + req.stroke - r.max_length);
    let fits = req.fits(&r);
    let rows = (0..TABLE_ROWS)
        .map(|k| {
            let q = lo + (hi - lo) * k as f64 / (TABLE_ROWS - 1) as f64;
            let x = mounting.length(q);
            let jh = mounting.jacobian(q);
            MountRow {
                q,
                length: x,
                piston: x - geometry.retracted_length,
                jacobian: jh,
                torque_extending: jh * push,
                torque_retracting: -jh * pull,
            }
        })
        .collect();
    let (a, b) = (r.jacobian_min.abs(), r.jacobian_max.abs());
    MountTable {
        mounting,
        fits,
        clearance,
        leverage: if r.jacobian_sign_changes {
            [0.0, a.max(b)]
        } else {
            [a.min(b), a.max(b)]
        },
        rows,
    }
}

/// The requirement a cylinder's mount must meet: its stroke and retracted
/// length, its joint's range, `margin`, and the spec mount's direction.
pub fn requirement(
    c: &Cylinder,
    range: [f64; 2],
    mounting: &Mounting,
    margin: f64,
) -> MountRequirement {
    requirement_of(&resolve::geometry(c), range, mounting, margin)
}

/// [`requirement`] for a cylinder's resolved geometry.
pub fn requirement_of(
    geometry: &hydrac_core::CylinderGeometry,
    range: [f64; 2],
    mounting: &Mounting,
    margin: f64,
) -> MountRequirement {
    let mid = 0.5 * (range[0] + range[1]);
    MountRequirement {
        retracted_length: geometry.retracted_length,
        stroke: geometry.stroke,
        range,
        margin,
        extend_raises: mounting.jacobian(mid) >= 0.0,
    }
}

/// One report per triangle- or four-bar-mounted cylinder on a revolute
/// joint, in cylinder order.
pub fn mount_reports(checked: &Checked, margin: f64) -> Vec<MountReport> {
    let spec = &checked.spec;
    let supply = resolve::supply_pressure(&spec.hydraulics);
    let tank = spec.hydraulics.tank.si;
    let mut out = Vec::new();
    for c in &spec.cylinders.value {
        let Some(j) = checked
            .joints
            .iter()
            .find(|j| j.name.value == c.joint.value)
        else {
            continue;
        };
        if j.kind.value != JointKind::Revolute {
            continue;
        }
        let range = [j.limits.value[0].si, j.limits.value[1].si];
        let mounting = resolve::mounting(&c.mounting.value);
        // A linear transmission has no pivots to choose (x is the piston
        // position itself); triangle and four-bar mounts do.
        if !matches!(
            mounting,
            Mounting::Triangle { .. } | Mounting::FourBar { .. }
        ) {
            continue;
        }
        let geometry = resolve::geometry(c);
        let req = requirement(c, range, &mounting, margin);
        let push = max_extend_force(&geometry, supply, tank);
        let pull = max_retract_force(&geometry, supply, tank);
        let current = table(mounting, &req, &geometry, push, pull);
        let proposal = propose_triangle(&req)
            .map(|p: TriangleProposal| table(p.mounting, &req, &geometry, push, pull));
        let fix = if current.fits {
            None
        } else {
            triangle_fix(&mounting, &req)
        };
        out.push(MountReport {
            cylinder: c
                .name
                .as_ref()
                .map_or_else(|| c.joint.value.clone(), |n| n.value.clone()),
            joint: j.name.value.clone(),
            requirement: req,
            current,
            proposal,
            fix,
            force_extending: push,
            force_retracting: pull,
        });
    }
    out
}

/// How a pivot change reads: `b = 0.412 m (now 0.380 m, +32.0 mm)`.
pub fn describe_fix(mounting: &Mounting, fix: (Pivot, f64)) -> String {
    let Mounting::Triangle { a, b, phi } = *mounting else {
        return String::new();
    };
    // Printed rounded away from the current value, so the printed value
    // still fits (the fix is the nearest value that does).
    let away = |new: f64, now: f64, step: f64| {
        let d = (new - now) / step;
        now + step * if d >= 0.0 { d.ceil() } else { d.floor() }
    };
    let fix = match fix {
        (Pivot::Base, v) => (Pivot::Base, away(v, a, 1e-4)),
        (Pivot::RodEnd, v) => (Pivot::RodEnd, away(v, b, 1e-4)),
        (Pivot::Angle, v) => (Pivot::Angle, away(v, phi, 0.01f64.to_radians())),
    };
    match fix {
        (Pivot::Base, v) => format!(
            "move the base pivot: a = {:.4} m (now {:.4} m, {:+.1} mm)",
            v,
            a,
            (v - a) * 1e3
        ),
        (Pivot::RodEnd, v) => format!(
            "move the rod-end pivot: b = {:.4} m (now {:.4} m, {:+.1} mm)",
            v,
            b,
            (v - b) * 1e3
        ),
        (Pivot::Angle, v) => format!(
            "turn the arms: phi = {:.2}° (now {:.2}°, {:+.2}°)",
            v.to_degrees(),
            phi.to_degrees(),
            (v - phi).to_degrees()
        ),
    }
}

fn mount_text(m: &Mounting) -> String {
    match *m {
        Mounting::Triangle { a, b, phi } => {
            format!(
                "triangle {{ a: {:.4} m, b: {:.4} m, phi: {:.2} deg }}",
                a,
                b,
                phi.to_degrees()
            )
        }
        Mounting::Linear { radius, x0 } => {
            format!("linear {{ radius: {radius:.4} m, x0: {x0:.4} m }}")
        }
        Mounting::Direct { x0 } => format!("direct {{ x0: {x0:.4} m }}"),
        Mounting::FourBar { .. } => "four_bar".to_string(),
        Mounting::Table(t) => format!("table of {} points", t.len),
    }
}

fn render_table(out: &mut String, t: &MountTable) {
    out.push_str(
        "      q [deg]   x [mm]   y [mm]   J_h [mm/rad]   τ extend [kN·m]   τ retract [kN·m]\n",
    );
    for r in &t.rows {
        out.push_str(&format!(
            "    {:>9.1} {:>8.1} {:>8.1} {:>14.1} {:>17.2} {:>18.2}\n",
            r.q.to_degrees(),
            r.length * 1e3,
            r.piston * 1e3,
            r.jacobian * 1e3,
            r.torque_extending * 1e-3,
            r.torque_retracting * 1e-3
        ));
    }
}

/// The reports as text.
pub fn render_mounts(checked: &Checked, margin: f64, reports: &[MountReport]) -> String {
    let mut out = format!(
        "{} · hydrac mount: triangle mounts keeping the piston {:.1} mm from both end stops\n",
        checked.spec.name.value,
        margin * 1e3
    );
    if reports.is_empty() {
        out.push_str(
            "\nno cylinder drives a revolute joint through a triangle or four-bar mount\n",
        );
    }
    for r in reports {
        let q = &r.requirement;
        out.push_str(&format!(
            "\n{} (joint {}): stroke {:.1} mm, retracted {:.1} mm, range {:.1}° … {:.1}°, \
             force at supply {:.1} kN extending / {:.1} kN retracting\n",
            r.cylinder,
            r.joint,
            q.stroke * 1e3,
            q.retracted_length * 1e3,
            q.range[0].to_degrees(),
            q.range[1].to_degrees(),
            r.force_extending * 1e-3,
            r.force_retracting * 1e-3
        ));
        let c = &r.current;
        out.push_str(&format!(
            "  spec:     {} — {}, end-stop clearance {:.1} mm, |J_h| {:.1} … {:.1} mm/rad\n",
            mount_text(&c.mounting),
            if c.fits { "fits" } else { "does not fit" },
            c.clearance * 1e3,
            c.leverage[0] * 1e3,
            c.leverage[1] * 1e3
        ));
        if let Some(fix) = r.fix {
            out.push_str(&format!(
                "            to fit: {}\n",
                describe_fix(&c.mounting, fix)
            ));
        }
        render_table(&mut out, c);
        match &r.proposal {
            Ok(p) => {
                out.push_str(&format!(
                    "  proposed: {} — end-stop clearance {:.1} mm, |J_h| {:.1} … {:.1} mm/rad\n",
                    mount_text(&p.mounting),
                    p.clearance * 1e3,
                    p.leverage[0] * 1e3,
                    p.leverage[1] * 1e3
                ));
                render_table(&mut out, p);
            }
            Err(e) => out.push_str(&format!("  proposed: none — {}\n", design_error_text(*e))),
        }
    }
    out
}

/// Why no mount was proposed, for people.
pub fn design_error_text(e: MountDesignError) -> &'static str {
    match e {
        MountDesignError::NoUsableStroke => {
            "the stroke leaves no length after the margins: ask for a smaller --margin or use a longer stroke"
        }
        MountDesignError::RangeTooWide => {
            "a triangle mount turns a joint through less than 160°: narrow the joint range or use a four-bar linkage"
        }
        MountDesignError::Infeasible => {
            "no pivot arms give this stroke over this range: use a longer stroke or narrow the range"
        }
    }
}

fn table_json(t: &MountTable) -> Value {
    let mount = match t.mounting {
        Mounting::Triangle { a, b, phi } => json!({"kind": "triangle", "a": a, "b": b, "phi": phi}),
        Mounting::Linear { radius, x0 } => json!({"kind": "linear", "radius": radius, "x0": x0}),
        Mounting::Direct { x0 } => json!({"kind": "direct", "x0": x0}),
        Mounting::FourBar { .. } => json!({"kind": "four_bar"}),
        Mounting::Table(t) => json!({"kind": "table", "points": t.len}),
    };
    json!({
        "mounting": mount,
        "fits": t.fits,
        "clearance": t.clearance,
        "leverage": t.leverage,
        "rows": t.rows.iter().map(|r| json!({
            "q": r.q, "length": r.length, "piston": r.piston, "jacobian": r.jacobian,
            "torque_extending": r.torque_extending, "torque_retracting": r.torque_retracting,
        })).collect::<Vec<_>>(),
    })
}

/// The reports as JSON (SI units: m, rad, N·m).
pub fn mount_json(checked: &Checked, margin: f64, reports: &[MountReport]) -> Value {
    json!({
        "spec": checked.spec.name.value,
        "margin": margin,
        "cylinders": reports.iter().map(|r| json!({
            "cylinder": r.cylinder,
            "joint": r.joint,
            "stroke": r.requirement.stroke,
            "retracted_length": r.requirement.retracted_length,
            "range": r.requirement.range,
            "force_extending": r.force_extending,
            "force_retracting": r.force_retracting,
            "current": table_json(&r.current),
            "fix": r.fix.map(|f| describe_fix(&r.current.mounting, f)),
            "proposal": match &r.proposal {
                Ok(p) => table_json(p),
                Err(e) => json!({"error": design_error_text(*e)}),
            },
        })).collect::<Vec<_>>(),
    })
}
