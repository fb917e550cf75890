//! Uncertainty boxes and the true plant's deviations.

use super::*;

impl Validator {
    pub(super) fn bound<K: QuantityKind>(
        &mut self,
        b: &Option<Bound<K>>,
        model: Option<f64>,
        p: &str,
        what: &str,
        element: impl Into<Element>,
        nonneg: bool,
    ) {
        let Some(b) = b else { return };
        let element = element.into();
        for q in [Some(&b.min), b.nominal.as_ref(), Some(&b.max)]
            .into_iter()
            .flatten()
        {
            if K::ACCEPTS.len() == 2 {
                self.element_unit(q, element, p);
            }
        }
        if b.min.si > b.max.si {
            self.err(
                format!("{p}.min"),
                b.min.loc,
                format!("{what}: min {} > max {}", b.min.si, b.max.si),
                "write the box as min ≤ nominal ≤ max",
            );
            return;
        }
        if nonneg && b.min.si < 0.0 {
            self.err(format!("{p}.min"), b.min.loc, format!("{what}: min {} is negative", b.min.si), "this parameter is physically non-negative; projection would allow impossible estimates");
        }
        let (nominal, loc, source) = match (&b.nominal, model) {
            (Some(n), _) => (n.si, n.loc, "nominal"),
            (None, Some(m)) => (m, b.min.loc, "model value"),
            (None, None) => (0.0, b.min.loc, "default nominal"),
        };
        if nominal < b.min.si {
            self.err(
                format!("{p}.min"),
                loc,
                format!("{what}: min {} > {source} {}", b.min.si, nominal),
                "the nominal value must lie inside [min, max]",
            );
        } else if nominal > b.max.si {
            self.err(
                format!("{p}.max"),
                b.max.loc,
                format!("{what}: {source} {} > max {}", nominal, b.max.si),
                "the nominal value must lie inside [min, max]",
            );
        }
    }

    pub(super) fn uncertainty(&mut self, spec: &Spec) {
        let u = &spec.uncertainty;
        let beta = spec.hydraulics.bulk_modulus.si;
        for (name, b) in u.joints.iter() {
            let p = format!("uncertainty.joints.{}", name.value);
            let Some((_, kind)) = self.joint_ref(name, &p) else {
                continue;
            };
            // Friction boxes are in the units of where the friction sits.
            let friction = crate::model::joint_friction(spec, &name.value);
            let fe = match friction {
                Some((_, FrictionSite::Cylinder)) => Element::Cylinder,
                _ => Element::Joint(kind),
            };
            let lugre = match friction {
                Some((Friction::Lugre(l), _)) => Some(l),
                _ => None,
            };
            let cv = match friction {
                Some((Friction::CoulombViscous(c), _)) => Some(c),
                _ => None,
            };
            self.bound(
                &b.sigma0,
                lugre.map(|l| l.sigma0.si),
                &format!("{p}.sigma0"),
                "σ0",
                fe,
                true,
            );
            self.bound(
                &b.sigma1,
                lugre.map(|l| l.sigma1.si),
                &format!("{p}.sigma1"),
                "σ1",
                fe,
                true,
            );
            self.bound(
                &b.sigma2,
                lugre.map(|l| l.sigma2.si),
                &format!("{p}.sigma2"),
                "σ2",
                fe,
                true,
            );
            self.bound(
                &b.coulomb,
                cv.map(|c| c.coulomb.si).or(lugre.map(|l| l.coulomb.si)),
                &format!("{p}.coulomb"),
                "Coulomb coefficient",
                fe,
                true,
            );
            self.bound(
                &b.viscous,
                cv.map(|c| c.viscous.si).or(lugre.map(|l| l.sigma2.si)),
                &format!("{p}.viscous"),
                "viscous coefficient",
                fe,
                true,
            );
            self.bound(
                &b.disturbance,
                None,
                &format!("{p}.disturbance"),
                "joint disturbance",
                kind,
                false,
            );
            self.bound(
                &b.bulk_modulus_head,
                Some(beta),
                &format!("{p}.bulk_modulus_head"),
                "head bulk modulus",
                kind,
                true,
            );
            self.bound(
                &b.bulk_modulus_rod,
                Some(beta),
                &format!("{p}.bulk_modulus_rod"),
                "rod bulk modulus",
                kind,
                true,
            );
            for (bm, key) in [
                (&b.bulk_modulus_head, "bulk_modulus_head"),
                (&b.bulk_modulus_rod, "bulk_modulus_rod"),
            ] {
                if let Some(bm) = bm
                    && bm.min.si <= 0.0
                {
                    self.err(
                        format!("{p}.{key}.min"),
                        bm.min.loc,
                        "bulk modulus bound must be positive",
                        "the estimator adapts 1/β, which needs β_min > 0",
                    );
                }
            }
            self.bound(
                &b.flow_disturbance_head,
                None,
                &format!("{p}.flow_disturbance_head"),
                "head flow disturbance",
                kind,
                false,
            );
            self.bound(
                &b.flow_disturbance_rod,
                None,
                &format!("{p}.flow_disturbance_rod"),
                "rod flow disturbance",
                kind,
                false,
            );
            if let Some(d) = &b.delta_force {
                self.joint_unit(d, kind, &format!("{p}.delta_force"));
                self.positive(d, &format!("{p}.delta_force"), "disturbance bound δ", true);
            }
            self.opt_positive(
                &b.delta_flow,
                &format!("{p}.delta_flow"),
                "flow disturbance bound",
                true,
            );
        }
        let plant = &u.plant;
        if let Some(pl) = &plant.payload {
            self.joint_ref(&pl.joint, "uncertainty.plant.payload.joint");
            self.positive(
                &pl.mass,
                "uncertainty.plant.payload.mass",
                "payload mass",
                false,
            );
        }
        for (q, key) in [
            (&plant.bulk_modulus_scale, "bulk_modulus_scale"),
            (&plant.friction_scale, "friction_scale"),
            (&plant.mass_scale, "mass_scale"),
        ] {
            if let Some(q) = q
                && self.positive(
                    q,
                    &format!("uncertainty.plant.{key}"),
                    key,
                    key == "friction_scale",
                )
                && !(0.2..=5.0).contains(&q.si)
            {
                self.warn(format!("uncertainty.plant.{key}"), q.loc, format!("{key} {} is far from 1", q.si), "plant deviations are factors on the nominal value; 0.5–2 is already a large deviation");
            }
        }
        self.opt_positive(
            &plant.extra_leakage,
            "uncertainty.plant.extra_leakage",
            "extra leakage",
            true,
        );
        for (name, q) in plant.disturbance.iter() {
            let p = format!("uncertainty.plant.disturbance.{}", name.value);
            if let Some((_, kind)) = self.joint_ref(name, &p) {
                self.joint_unit(q, kind, &p);
            }
        }
    }
}
