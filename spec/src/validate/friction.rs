//! Friction models and sensor noise.

use super::*;

impl Validator {
    pub(super) fn friction(&mut self, spec: &Spec) {
        for (name, f) in spec.friction.iter() {
            let p = format!("friction.{}", name.value);
            let Some((_, kind)) = self.joint_ref(name, &p) else {
                continue;
            };
            self.friction_model(f, Element::Joint(kind), &p);
        }
        for (ci, c) in spec.cylinders.value.iter().enumerate() {
            let Some(f) = &c.friction else { continue };
            let p = format!("cylinders[{ci}].friction");
            self.friction_model(&f.value, Element::Cylinder, &p);
            if spec.friction.get(&c.joint.value).is_some() {
                self.err(
                    &p,
                    f.loc,
                    format!(
                        "joint `{}` has friction both here and under `friction.{}`",
                        c.joint.value, c.joint.value
                    ),
                    "give the joint's friction once: at the cylinder (cylinder units, mapped through J_h) or at the joint",
                );
            }
        }
    }

    /// One friction model's parameters, in the units of the joint or
    /// cylinder it belongs to.
    fn friction_model(&mut self, f: &Friction, element: Element, p: &str) {
        match f {
            Friction::Lugre(l) => {
                let lp = format!("{p}.lugre");
                self.element_unit(&l.sigma0, element, &format!("{lp}.sigma0"));
                self.element_unit(&l.sigma1, element, &format!("{lp}.sigma1"));
                self.element_unit(&l.sigma2, element, &format!("{lp}.sigma2"));
                self.element_unit(&l.static_friction, element, &format!("{lp}.static"));
                self.element_unit(&l.coulomb, element, &format!("{lp}.coulomb"));
                self.element_unit(&l.stribeck, element, &format!("{lp}.stribeck"));
                self.positive(
                    &l.sigma0,
                    &format!("{lp}.sigma0"),
                    "bristle stiffness σ0",
                    false,
                );
                self.positive(
                    &l.sigma1,
                    &format!("{lp}.sigma1"),
                    "bristle damping σ1",
                    true,
                );
                self.positive(
                    &l.sigma2,
                    &format!("{lp}.sigma2"),
                    "viscous coefficient σ2",
                    true,
                );
                let s_ok = self.positive(
                    &l.static_friction,
                    &format!("{lp}.static"),
                    "static friction",
                    false,
                );
                let c_ok = self.positive(
                    &l.coulomb,
                    &format!("{lp}.coulomb"),
                    "Coulomb friction",
                    false,
                );
                if s_ok && c_ok && l.coulomb.si > l.static_friction.si {
                    self.err(format!("{lp}.coulomb"), l.coulomb.loc, format!("Coulomb friction {} exceeds static friction {}", l.coulomb.si, l.static_friction.si), "the Stribeck curve falls from static to Coulomb friction: static ≥ coulomb");
                }
                self.positive(
                    &l.stribeck,
                    &format!("{lp}.stribeck"),
                    "Stribeck velocity",
                    false,
                );
                if let Some(vd) = &l.micro_damping_velocity {
                    self.element_unit(vd, element, &format!("{lp}.micro_damping_velocity"));
                    self.positive(
                        vd,
                        &format!("{lp}.micro_damping_velocity"),
                        "micro-damping velocity",
                        false,
                    );
                }
            }
            Friction::CoulombViscous(cv) => {
                let cp = format!("{p}.coulomb_viscous");
                self.element_unit(&cv.coulomb, element, &format!("{cp}.coulomb"));
                self.element_unit(&cv.viscous, element, &format!("{cp}.viscous"));
                self.positive(
                    &cv.coulomb,
                    &format!("{cp}.coulomb"),
                    "Coulomb friction",
                    true,
                );
                self.positive(
                    &cv.viscous,
                    &format!("{cp}.viscous"),
                    "viscous coefficient",
                    true,
                );
                if let Some(e) = &cv.smoothing_velocity {
                    self.element_unit(e, element, &format!("{cp}.smoothing_velocity"));
                    self.positive(
                        e,
                        &format!("{cp}.smoothing_velocity"),
                        "smoothing velocity",
                        false,
                    );
                }
            }
        }
    }

    pub(super) fn sensors(&mut self, spec: &Spec, joints: &[Joint]) {
        let s = &spec.sensors;
        self.opt_positive(
            &s.encoder_noise,
            "sensors.encoder_noise",
            "encoder noise",
            true,
        );
        self.opt_positive(
            &s.encoder_resolution,
            "sensors.encoder_resolution",
            "encoder resolution",
            false,
        );
        self.opt_positive(
            &s.pressure_noise,
            "sensors.pressure_noise",
            "pressure noise",
            true,
        );
        if let Some(n) = &s.encoder_noise
            && n.si > 0.01
            && joints.iter().any(|j| j.kind.value == JointKind::Revolute)
        {
            self.warn(
                "sensors.encoder_noise",
                n.loc,
                format!("encoder noise {} rad is large", n.si),
                "the paper's rig has 1e-4 rad; check the unit",
            );
        }
    }
}
