//! Friction models and sensor noise.

use super::*;

impl Validator {
    pub(super) fn friction(&mut self, spec: &Spec) {
        for (name, f) in spec.friction.iter() {
            let p = format!("friction.{}", name.value);
            let Some((_, kind)) = self.joint_ref(name, &p) else {
                continue;
            };
            match f {
                Friction::Lugre(l) => {
                    let lp = format!("{p}.lugre");
                    self.joint_unit(&l.sigma0, kind, &format!("{lp}.sigma0"));
                    self.joint_unit(&l.sigma1, kind, &format!("{lp}.sigma1"));
                    self.joint_unit(&l.sigma2, kind, &format!("{lp}.sigma2"));
                    self.joint_unit(&l.static_friction, kind, &format!("{lp}.static"));
                    self.joint_unit(&l.coulomb, kind, &format!("{lp}.coulomb"));
                    self.joint_unit(&l.stribeck, kind, &format!("{lp}.stribeck"));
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
                        self.joint_unit(vd, kind, &format!("{lp}.micro_damping_velocity"));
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
                    self.joint_unit(&cv.coulomb, kind, &format!("{cp}.coulomb"));
                    self.joint_unit(&cv.viscous, kind, &format!("{cp}.viscous"));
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
                        self.joint_unit(e, kind, &format!("{cp}.smoothing_velocity"));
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
