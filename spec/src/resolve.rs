//! Conversions from spec types to the numbers hydrac-core computes with.
//! The physics itself (x(q), J_h, areas, volumes) lives in hydrac-core; this
//! module only fills in defaults and picks fields.

use hydrac_core::{CylinderGeometry, Mounting};

use crate::schema::{self, Cylinder, Hydraulics, Supply, Valve};

/// Laminar-region pressure drop used when a valve does not give one (0.5 bar).
pub const DEFAULT_LAMINAR_DROP: f64 = 0.5e5;

/// The core mounting for a spec mounting.
pub fn mounting(m: &schema::Mounting) -> Mounting {
    match m {
        schema::Mounting::Triangle(t) => Mounting::Triangle {
            a: t.a.si,
            b: t.b.si,
            phi: t.phi.si,
        },
        schema::Mounting::Linear(l) | schema::Mounting::RackPinion(l) => Mounting::Linear {
            radius: l.radius.si,
            x0: l.x0.map_or(0.0, |x| x.si),
        },
        schema::Mounting::Direct(d) => Mounting::Direct {
            x0: d.x0.map_or(0.0, |x| x.si),
        },
        schema::Mounting::FourBar(f) => Mounting::FourBar {
            cylinder_base: [f.cylinder_base[0].si, f.cylinder_base[1].si],
            rocker_pivot: [f.rocker_pivot[0].si, f.rocker_pivot[1].si],
            rocker: f.rocker.si,
            coupler: f.coupler.si,
            crank: f.crank.si,
            crank_phi: f.crank_phi.si,
            branch: f.branch.as_ref().map_or(1.0, |b| f64::from(b.value)),
        },
        schema::Mounting::Table(t) => {
            use hydrac_core::mounting::LengthTable;
            let si = |v: &crate::Located<Vec<crate::Q<crate::located::Length>>>| -> Vec<f64> {
                v.value.iter().map(|v| v.si).collect()
            };
            let q: Vec<f64> = t.q.value.iter().map(|v| v.si).collect();
            let table = match (&t.x, &t.jacobian) {
                (Some(x), _) => LengthTable::natural_spline(&q, &si(x)),
                (None, Some(j)) => {
                    LengthTable::from_jacobian(&q, &si(j), t.x0.map_or(0.0, |x| x.si))
                }
                (None, None) => None,
            };
            // A table the validator refused never reaches a model; a
            // constant length keeps this total.
            match table {
                Some(table) => Mounting::Table(table),
                None => Mounting::Direct { x0: 0.0 },
            }
        }
    }
}

/// The core cylinder geometry for a spec cylinder.
pub fn geometry(c: &Cylinder) -> CylinderGeometry {
    CylinderGeometry {
        bore: c.bore.si,
        rod: c.rod.si,
        stroke: c.stroke.si,
        dead_volume_head: c.dead_volume.head.si,
        dead_volume_rod: c.dead_volume.rod.si,
        retracted_length: c.retracted_length.map_or(0.0, |r| r.si),
    }
}

/// The valve data that applies to a cylinder (its own or the shared one).
pub fn valve<'a>(c: &'a Cylinder, h: &'a Hydraulics) -> &'a Valve {
    c.valves.as_ref().unwrap_or(&h.valves)
}

/// Highest supply pressure available.
pub fn supply_pressure(h: &Hydraulics) -> f64 {
    match &h.supply.value {
        Supply::ConstantPressure(p) => p.si,
        Supply::LoadSensing(ls) => ls.max_pressure.si,
    }
}

/// Rotation matrix from URDF roll-pitch-yaw: R = Rz(yaw)·Ry(pitch)·Rx(roll).
pub fn rpy_matrix(rpy: [f64; 3]) -> [[f64; 3]; 3] {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// Eigenvalues of a symmetric 3×3 matrix (ascending), closed form.
pub fn symmetric_eigenvalues(m: [[f64; 3]; 3]) -> [f64; 3] {
    let p1 = m[0][1].powi(2) + m[0][2].powi(2) + m[1][2].powi(2);
    if p1 == 0.0 {
        let mut d = [m[0][0], m[1][1], m[2][2]];
        d.sort_by(f64::total_cmp);
        return d;
    }
    let q = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let p2 = (m[0][0] - q).powi(2) + (m[1][1] - q).powi(2) + (m[2][2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let mut b = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            b[i][j] = (m[i][j] - if i == j { q } else { 0.0 }) / p;
        }
    }
    let det_b = b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1])
        - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0])
        + b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]);
    let r = (det_b / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * core::f64::consts::PI / 3.0).cos();
    let e2 = 3.0 * q - e1 - e3;
    let mut e = [e1, e2, e3];
    e.sort_by(f64::total_cmp);
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_known_matrices() {
        let e = symmetric_eigenvalues([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(e, [1.0, 2.0, 3.0]);
        // [[2,1,0],[1,2,0],[0,0,5]] has eigenvalues 1, 3, 5.
        let e = symmetric_eigenvalues([[2.0, 1.0, 0.0], [1.0, 2.0, 0.0], [0.0, 0.0, 5.0]]);
        for (got, want) in e.iter().zip([1.0, 3.0, 5.0]) {
            assert!((got - want).abs() < 1e-12, "{e:?}");
        }
    }

    #[test]
    fn rpy_yaw_quarter_turn_maps_x_to_y() {
        let r = rpy_matrix([0.0, 0.0, core::f64::consts::FRAC_PI_2]);
        assert!((r[1][0] - 1.0).abs() < 1e-15 && r[0][0].abs() < 1e-15);
    }
}
