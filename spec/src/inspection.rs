//! What `hydrac inspect` reports for one pose: the rigid-body terms
//! (M, C·q̇, G, the inverse-dynamics torque) and, per cylinder, its length,
//! J_h and the force the torque needs.

use hydrac_core::dynamics::{gravity, mass_matrix};
use hydrac_core::{MAX_DOF, Model};
use serde_json::{Value, json};

use crate::Checked;
use crate::schema::JointKind;

/// Everything `hydrac inspect` reports for one pose.
#[derive(Debug, Clone)]
pub struct Inspection {
    /// Joint names, topological order.
    pub joints: Vec<String>,
    /// Joint kinds.
    pub kinds: Vec<JointKind>,
    /// q, q̇, q̈.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
    /// Joint accelerations.
    pub qdd: Vec<f64>,
    /// Per joint: the cylinder's length x, J_h, piston position y and
    /// chamber volumes (V_i, V_o); `None` for passive joints.
    pub cylinders: Vec<Option<CylinderAtPose>>,
    /// M(q).
    pub mass_matrix: Vec<Vec<f64>>,
    /// C(q, q̇) (Slotine–Li / Christoffel factorisation).
    pub coriolis_matrix: Vec<Vec<f64>>,
    /// C(q, q̇)·q̇.
    pub coriolis: Vec<f64>,
    /// G(q).
    pub gravity: Vec<f64>,
    /// RNEA τ = M·q̈ + C·q̇ + G.
    pub torque: Vec<f64>,
    /// Kinetic energy, J.
    pub kinetic_energy: f64,
    /// Potential energy, J.
    pub potential_energy: f64,
}

/// One cylinder at the inspected pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderAtPose {
    /// Pin-to-pin length x(q), m.
    pub length: f64,
    /// J_h = dx/dq.
    pub jacobian: f64,
    /// Piston position y, m.
    pub piston: f64,
    /// Head-chamber volume V_i, m³.
    pub volume_head: f64,
    /// Rod-chamber volume V_o, m³.
    pub volume_rod: f64,
}

/// Evaluates the model at one pose. The slices hold one value per joint
/// (missing entries are 0).
pub fn inspect(checked: &Checked, model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Inspection {
    use hydrac_core::dynamics::{
        coriolis_matrix, coriolis_torque, kinetic_energy, potential_energy, rnea,
    };
    let n = model.dof();
    let arr = |v: &[f64]| -> [f64; MAX_DOF] {
        let mut a = [0.0; MAX_DOF];
        for (ai, vi) in a.iter_mut().zip(v) {
            *ai = *vi;
        }
        a
    };
    let (q, qd, qdd) = (arr(q), arr(qd), arr(qdd));
    let mat = |m: [[f64; MAX_DOF]; MAX_DOF]| -> Vec<Vec<f64>> {
        m[..n].iter().map(|r| r[..n].to_vec()).collect()
    };
    let cylinders = model
        .joints()
        .iter()
        .zip(q)
        .map(|(j, qi)| {
            j.actuator.as_ref().map(|a| {
                let (vi, vo) = a.chamber_volumes(qi);
                CylinderAtPose {
                    length: a.length(qi),
                    jacobian: a.jacobian(qi),
                    piston: a.piston_position(qi),
                    volume_head: vi,
                    volume_rod: vo,
                }
            })
        })
        .collect();
    Inspection {
        joints: checked
            .joints
            .iter()
            .map(|j| j.name.value.clone())
            .collect(),
        kinds: checked.joints.iter().map(|j| j.kind.value).collect(),
        q: q[..n].to_vec(),
        qd: qd[..n].to_vec(),
        qdd: qdd[..n].to_vec(),
        cylinders,
        mass_matrix: mat(mass_matrix(model, &q)),
        coriolis_matrix: mat(coriolis_matrix(model, &q, &qd)),
        coriolis: coriolis_torque(model, &q, &qd)[..n].to_vec(),
        gravity: gravity(model, &q)[..n].to_vec(),
        torque: rnea(model, &q, &qd, &qdd)[..n].to_vec(),
        kinetic_energy: kinetic_energy(model, &q, &qd),
        potential_energy: potential_energy(model, &q),
    }
}

/// `hydrac inspect` as text: a per-joint table and M(q).
pub fn render_inspection(name: &str, r: &Inspection) -> String {
    let mut s = format!(
        "{name} at the given pose (SI; torques N·m for revolute, N for prismatic joints)\n\n"
    );
    s.push_str(&format!(
        "{:<14} {:>12} {:>10} {:>10} {:>9} {:>11} {:>9} {:>9} {:>11} {:>11} {:>11}\n",
        "joint", "q", "q̇", "q̈", "x [mm]", "J_h", "V_i [L]", "V_o [L]", "C·q̇", "G", "τ (RNEA)"
    ));
    for i in 0..r.joints.len() {
        let qtext = match r.kinds[i] {
            JointKind::Revolute => format!("{:.4} rad", r.q[i]),
            JointKind::Prismatic => format!("{:.4} m", r.q[i]),
        };
        let cyl = match &r.cylinders[i] {
            Some(c) => format!(
                "{:>9.2} {:>11.5} {:>9.4} {:>9.4}",
                c.length * 1e3,
                c.jacobian,
                c.volume_head * 1e3,
                c.volume_rod * 1e3
            ),
            None => format!("{:>9} {:>11} {:>9} {:>9}", "-", "-", "-", "-"),
        };
        s.push_str(&format!(
            "{:<14} {:>12} {:>10.4} {:>10.4} {cyl} {:>11.4} {:>11.4} {:>11.4}\n",
            r.joints[i], qtext, r.qd[i], r.qdd[i], r.coriolis[i], r.gravity[i], r.torque[i]
        ));
    }
    s.push_str("\nM(q) =\n");
    for row in &r.mass_matrix {
        let cells: Vec<String> = row.iter().map(|v| format!("{v:>12.5}")).collect();
        s.push_str(&format!("  [{} ]\n", cells.join(" ")));
    }
    s.push_str(&format!(
        "\nkinetic energy {:.6} J, potential energy {:.6} J\n",
        r.kinetic_energy, r.potential_energy
    ));
    s
}

/// `hydrac inspect --json`.
pub fn inspection_json(name: &str, r: &Inspection) -> Value {
    json!({
        "name": name,
        "joints": r.joints,
        "q": r.q,
        "qd": r.qd,
        "qdd": r.qdd,
        "cylinders": r.cylinders.iter().map(|c| c.map(|c| json!({
            "length_m": c.length,
            "jacobian": c.jacobian,
            "piston_m": c.piston,
            "volume_head_m3": c.volume_head,
            "volume_rod_m3": c.volume_rod,
        }))).collect::<Vec<_>>(),
        "mass_matrix": r.mass_matrix,
        "coriolis_matrix": r.coriolis_matrix,
        "coriolis_torque": r.coriolis,
        "gravity": r.gravity,
        "rnea_torque": r.torque,
        "kinetic_energy_j": r.kinetic_energy,
        "potential_energy_j": r.potential_energy,
    })
}
