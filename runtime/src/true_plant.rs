//! The simulated plant's *true* parameters: the nominal model of the spec
//! modified by `uncertainty.plant` (DESIGN §5). The controller is built from
//! the nominal model only; the simulator integrates this one.
//!
//! The deviations, applied in this order:
//!
//! - `mass_scale` s: every link's mass and inertia tensor × s (centres of
//!   mass unchanged).
//! - `payload` (mass m_p at `com` in the named joint's link frame): a point
//!   mass added to that link. Mass `m + m_p`, centre of mass
//!   `c' = (m·c + m_p·c_p)/(m + m_p)`, inertia about `c'` by the parallel-axis
//!   theorem, `I' = I + m·(|d|²·1 − d·dᵀ) + m_p·(|d_p|²·1 − d_p·d_pᵀ)` with
//!   `d = c − c'`, `d_p = c_p − c'`.
//! - `bulk_modulus_scale`: the fluid's β × s.
//! - `friction_scale` s: LuGre σ0, σ1, σ2 and the static and Coulomb torques
//!   × s, so the bristle deflections α_s, α_c and the Stribeck and
//!   micro-damping velocities are unchanged; Coulomb+viscous: both
//!   coefficients × s.
//! - `extra_leakage`: added to every cylinder's internal leakage.
//! - `disturbance`: a constant joint torque (or force) per named joint, which
//!   is not a model parameter but a plant input ([`true_disturbance`]).

use hydrac_core::friction::Friction;
use hydrac_core::{LinkInertia, Model};
use hydrac_spec::Checked;
use hydrac_spec::model::{FromSpecError, model_with_capacity};

/// The true plant model of a checked spec, with capacity `N`.
pub fn true_model<const N: usize>(checked: &Checked) -> Result<Model<N>, FromSpecError> {
    Ok(true_model_from(
        &model_with_capacity::<N>(checked)?,
        checked,
    ))
}

/// The true plant: the spec's nominal model with `uncertainty.plant`'s
/// deviations applied.
pub fn true_model_from<const N: usize>(nominal: &Model<N>, checked: &Checked) -> Model<N> {
    let mut m = nominal.clone();
    let dev = &checked.spec.uncertainty.plant;
    let mass_scale = dev.mass_scale.map_or(1.0, |s| s.si);
    let beta_scale = dev.bulk_modulus_scale.map_or(1.0, |s| s.si);
    let friction_scale = dev.friction_scale.map_or(1.0, |s| s.si);
    let extra_leakage = dev.extra_leakage.map_or(0.0, |l| l.si);
    m.hydraulics.bulk_modulus *= beta_scale;
    for (i, j) in m.joints_mut().iter_mut().enumerate() {
        j.link.mass *= mass_scale;
        for row in &mut j.link.inertia {
            for v in row {
                *v *= mass_scale;
            }
        }
        if let Some(p) = &dev.payload
            && checked.joints[i].name.value == p.joint.value
        {
            j.link = add_point_mass(&j.link, p.mass.si, p.com.map(|c| c.si));
        }
        j.friction = scale_friction(j.friction, friction_scale);
        if let Some(a) = &mut j.actuator {
            a.leakage += extra_leakage;
        }
    }
    m.refresh();
    m
}

/// The constant external joint disturbance of the true plant, per model
/// joint (N·m or N); zero where `uncertainty.plant.disturbance` names none.
pub fn true_disturbance<const N: usize>(checked: &Checked) -> [f64; N] {
    let mut d = [0.0; N];
    for (i, j) in checked.joints.iter().enumerate().take(N) {
        if let Some(v) = checked
            .spec
            .uncertainty
            .plant
            .disturbance
            .get(&j.name.value)
        {
            d[i] = v.si;
        }
    }
    d
}

/// The true plant's link mass scale (`uncertainty.plant.mass_scale`, 1
/// when not given).
pub fn true_mass_scale(checked: &Checked) -> f64 {
    checked
        .spec
        .uncertainty
        .plant
        .mass_scale
        .map_or(1.0, |s| s.si)
}

/// The true plant's payload mass, kg (0 without a payload).
pub fn true_payload_mass(checked: &Checked) -> f64 {
    checked
        .spec
        .uncertainty
        .plant
        .payload
        .as_ref()
        .map_or(0.0, |p| p.mass.si)
}

/// A link with a point mass `mass` at `com` (link frame) added.
pub fn add_point_mass(link: &LinkInertia, mass: f64, com: [f64; 3]) -> LinkInertia {
    let total = link.mass + mass;
    if total <= 0.0 {
        return *link;
    }
    let c: [f64; 3] = core::array::from_fn(|k| (link.mass * link.com[k] + mass * com[k]) / total);
    let mut inertia = link.inertia;
    for (m, p) in [(link.mass, link.com), (mass, com)] {
        let d: [f64; 3] = core::array::from_fn(|k| p[k] - c[k]);
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for (r, row) in inertia.iter_mut().enumerate() {
            for (s, v) in row.iter_mut().enumerate() {
                let delta = if r == s { d2 } else { 0.0 };
                *v += m * (delta - d[r] * d[s]);
            }
        }
    }
    LinkInertia {
        mass: total,
        com: c,
        inertia,
    }
}

/// Friction with every force-like parameter × `s` (see the [module docs](self)).
pub fn scale_friction(f: Friction, s: f64) -> Friction {
    match f {
        Friction::None => Friction::None,
        Friction::Lugre(mut l) => {
            l.sigma0 *= s;
            l.sigma1 *= s;
            l.sigma2 *= s;
            Friction::Lugre(l)
        }
        Friction::CoulombViscous(mut c) => {
            c.coulomb *= s;
            c.viscous *= s;
            Friction::CoulombViscous(c)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_mass_follows_the_parallel_axis_theorem() {
        let link = LinkInertia {
            mass: 2.0,
            com: [1.0, 0.0, 0.0],
            inertia: [[0.1, 0.0, 0.0], [0.0, 0.2, 0.0], [0.0, 0.0, 0.3]],
        };
        let l = add_point_mass(&link, 2.0, [3.0, 0.0, 0.0]);
        assert_eq!(l.mass, 4.0);
        assert_eq!(l.com, [2.0, 0.0, 0.0]);
        // Each mass is 1 m from the new COM along x: +2·1² on yy and zz.
        assert_eq!(l.inertia[0][0], 0.1);
        assert!((l.inertia[1][1] - 4.2).abs() < 1e-15);
        assert!((l.inertia[2][2] - 4.3).abs() < 1e-15);
        // Off-diagonal terms for an offset in x and z.
        let l = add_point_mass(&link, 1.0, [1.0, 0.0, 3.0]);
        assert!((l.com[2] - 1.0).abs() < 1e-15);
        // d = (0,0,−1) for the link, (0,0,2) for the point: xz products vanish,
        // xx gains 2·1 + 1·4 = 6.
        assert!((l.inertia[0][0] - 6.1).abs() < 1e-12);
        assert_eq!(l.inertia[0][2], 0.0);
    }
}
