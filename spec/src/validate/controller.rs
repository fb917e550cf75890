//! The controller section: variant, gains, set-points, estimator, adaptation.

use super::*;

impl Validator {
    pub(super) fn controller(&mut self, spec: &Spec, joints: &[Joint]) {
        let c = &spec.controller;
        let g = &c.gains;
        let overrides = std::iter::once(("controller.gains".to_string(), g)).chain(
            c.joint_gains.iter().map(|(name, o)| {
                let p = format!("controller.joint_gains.{}", name.value);
                self.joint_ref(name, &p);
                (p, o)
            }),
        );
        let overrides: Vec<_> = overrides.collect();
        for (p, o) in overrides {
            for (q, key, zero) in [
                (&o.k1, "k1", false),
                (&o.k_force, "k_force", false),
                (&o.k_pressure, "k_pressure", false),
            ] {
                if let Some(q) = q {
                    self.gain_sign(q, &format!("{p}.{key}"), key, zero);
                }
            }
            for (q, key, zero) in [(&o.k2, "k2", false), (&o.k2s, "k2s", true)] {
                if let Some(q) = q {
                    self.gain_sign(q, &format!("{p}.{key}"), key, zero);
                }
            }
            for (q, key) in [
                (&o.gamma1, "gamma1"),
                (&o.gamma2, "gamma2"),
                (&o.gamma_force, "gamma_force"),
                (&o.gamma_pressure, "gamma_pressure"),
                (&o.gamma_mismatch, "gamma_mismatch"),
                (&o.coupling_weight, "coupling_weight"),
                (&o.k_integral, "k_integral"),
            ] {
                if let Some(q) = q {
                    self.gain_sign(q, &format!("{p}.{key}"), key, true);
                }
            }
        }
        let rate = spec.control.rate.si;
        if let Some(k1) = &g.k1
            && rate > 0.0
            && k1.si > 0.0
            && k1.si > rate / 5.0
        {
            self.warn("controller.gains.k1", k1.loc, format!("K1 = {} 1/s is close to the control rate {rate} Hz", k1.si), "a position loop faster than ~1/10 of the sampling rate will not be stable in discrete time");
        }
        // p_c strictly between tank and supply.
        let tank = spec.hydraulics.tank.si;
        let supply = resolve::supply_pressure(&spec.hydraulics);
        let pc = &c.offside_pressure;
        if !(pc.si > tank && pc.si < supply) {
            self.err(
                "controller.offside_pressure",
                pc.loc,
                format!(
                    "p_c = {:.2} MPa is not between tank {:.2} MPa and supply {:.2} MPa",
                    pc.si / 1e6,
                    tank / 1e6,
                    supply / 1e6
                ),
                "the offside chamber is regulated between tank and supply; typical p_c is 1–2 MPa",
            );
        } else if pc.si > 0.5 * supply {
            self.warn("controller.offside_pressure", pc.loc, format!("p_c = {:.2} MPa is more than half the supply", pc.si / 1e6), "a high offside pressure wastes the energy independent metering saves and costs force");
        }
        if let Some(h) = &c.mode_hysteresis {
            if h.si < 0.0 {
                self.err(
                    "controller.mode_hysteresis",
                    h.loc,
                    format!("mode hysteresis is negative ({} N)", h.si),
                    "ΔF is a band width on the desired load force; it must be ≥ 0",
                );
            } else if h.si == 0.0 {
                self.warn(
                "controller.mode_hysteresis",
                h.loc,
                "mode hysteresis is zero",
                "without hysteresis the working mode can chatter when F_Ld is near (A_i − A_o)·p_c",
            );
            }
        }
        self.opt_positive(
            &c.mode_dwell,
            "controller.mode_dwell",
            "mode dwell time",
            true,
        );
        self.opt_positive(
            &c.min_pressure_drop,
            "controller.min_pressure_drop",
            "minimum pressure drop",
            false,
        );
        if let Some(ve) = &c.velocity_estimator {
            if self.positive(
                &ve.bandwidth,
                "controller.velocity_estimator.bandwidth",
                "estimator bandwidth",
                false,
            ) && rate > 0.0
            {
                if ve.bandwidth.si >= rate / 2.0 {
                    self.err(
                        "controller.velocity_estimator.bandwidth",
                        ve.bandwidth.loc,
                        format!(
                            "estimator bandwidth {} Hz is not below the Nyquist frequency {} Hz",
                            ve.bandwidth.si,
                            rate / 2.0
                        ),
                        "choose a bandwidth well below half the control rate",
                    );
                } else if ve.bandwidth.si > rate / 6.0 {
                    self.warn(
                    "controller.velocity_estimator.bandwidth",
                    ve.bandwidth.loc,
                    format!("estimator bandwidth {} Hz is above rate/6", ve.bandwidth.si),
                    "encoder noise is amplified by ω²; the paper-style rig uses 20–40 Hz at 300 Hz",
                );
                }
            }
            self.opt_positive(
                &ve.damping,
                "controller.velocity_estimator.damping",
                "estimator damping",
                false,
            );
        }
        let variant = c.variant.value;
        if variant == Variant::C1Lugre {
            for j in joints.iter().filter(|j| j.actuated) {
                if !matches!(
                    crate::model::joint_friction(spec, &j.name.value),
                    Some((Friction::Lugre(_), _))
                ) {
                    self.warn("controller.variant", c.variant.loc, format!("c1_lugre compensates LuGre friction, but joint `{}` has no LuGre model", j.name.value), format!("add `friction.{}.lugre`, or the controller treats the joint as frictionless", j.name.value));
                }
            }
        }
        if let Some(a) = &c.adaptation {
            self.adaptation(spec, a, joints, rate);
        }
    }

    pub(super) fn gain_sign<K: QuantityKind>(
        &mut self,
        q: &Q<K>,
        path: &str,
        key: &str,
        allow_zero: bool,
    ) {
        let bad = if allow_zero { q.si < 0.0 } else { q.si <= 0.0 };
        if bad {
            self.err(path, q.loc, format!("gain {key} = {} has the wrong sign", q.si), if allow_zero { "this gain must be ≥ 0 (0 disables the term); stability needs non-negative gains" } else { "this gain must be > 0 for the closed loop to be stable" });
        }
    }

    pub(super) fn adaptation(&mut self, spec: &Spec, a: &Adaptation, joints: &[Joint], rate: f64) {
        let p = "controller.adaptation";
        self.positive(
            &a.initial_covariance,
            &format!("{p}.initial_covariance"),
            "initial covariance",
            false,
        );
        if !(a.forgetting.si > 0.0 && a.forgetting.si <= 1.0) {
            self.err(
                format!("{p}.forgetting"),
                a.forgetting.loc,
                format!("forgetting factor {} is outside (0, 1]", a.forgetting.si),
                "λ = 1 means no forgetting; typical values are 0.99–0.999",
            );
        } else if a.forgetting.si < 0.9 {
            self.warn(
                format!("{p}.forgetting"),
                a.forgetting.loc,
                format!(
                    "forgetting factor {} forgets within {:.0} samples",
                    a.forgetting.si,
                    1.0 / (1.0 - a.forgetting.si)
                ),
                "such fast forgetting makes the estimates noisy; typical values are 0.99–0.999",
            );
        }
        if a.covariance_bound.si <= a.initial_covariance.si {
            self.err(
                format!("{p}.covariance_bound"),
                a.covariance_bound.loc,
                format!(
                    "covariance bound ρ_M = {} does not exceed Γ0 = {}",
                    a.covariance_bound.si, a.initial_covariance.si
                ),
                "adaptation would freeze at once; choose ρ_M > initial_covariance",
            );
        }
        if self.positive(
            &a.regressor_filter,
            &format!("{p}.regressor_filter"),
            "regressor filter bandwidth",
            false,
        ) && rate > 0.0
            && a.regressor_filter.si >= rate / 2.0
        {
            self.err(
                format!("{p}.regressor_filter"),
                a.regressor_filter.loc,
                format!(
                    "regressor filter {} Hz is not below Nyquist {} Hz",
                    a.regressor_filter.si,
                    rate / 2.0
                ),
                "choose ω_f well below half the control rate",
            );
        }
        let mut seen = Vec::new();
        for (i, param) in a.parameters.iter().enumerate() {
            let pp = format!("{p}.parameters[{i}]");
            if seen.contains(&param.value) {
                self.err(
                    &pp,
                    param.loc,
                    format!("`{}` is listed twice", param.value.key()),
                    "list each adapted parameter once",
                );
                continue;
            }
            seen.push(param.value);
            let lugre_param = matches!(
                param.value,
                AdaptedParameter::Sigma0 | AdaptedParameter::Sigma1 | AdaptedParameter::Sigma2
            );
            let cv_param = matches!(
                param.value,
                AdaptedParameter::Coulomb | AdaptedParameter::Viscous
            );
            let variant = spec.controller.variant.value;
            if (lugre_param && variant != Variant::C1Lugre)
                || (cv_param && variant != Variant::C2CoulombViscous)
            {
                self.warn(&pp, param.loc, format!("`{}` is not a parameter of the `{}` controller", param.value.key(), variant_name(variant)), "it is ignored by this variant (other variants generated from the same spec use it)");
            }
            for j in joints.iter().filter(|j| j.actuated) {
                let bounds = spec.uncertainty.joints.get(&j.name.value);
                let has = bounds.is_some_and(|b| match param.value {
                    AdaptedParameter::Sigma0 => b.sigma0.is_some(),
                    AdaptedParameter::Sigma1 => b.sigma1.is_some(),
                    AdaptedParameter::Sigma2 => b.sigma2.is_some(),
                    AdaptedParameter::Coulomb => b.coulomb.is_some(),
                    AdaptedParameter::Viscous => b.viscous.is_some(),
                    AdaptedParameter::Disturbance => b.disturbance.is_some(),
                    AdaptedParameter::BulkModulusHead => b.bulk_modulus_head.is_some(),
                    AdaptedParameter::BulkModulusRod => b.bulk_modulus_rod.is_some(),
                    AdaptedParameter::FlowDisturbanceHead => b.flow_disturbance_head.is_some(),
                    AdaptedParameter::FlowDisturbanceRod => b.flow_disturbance_rod.is_some(),
                });
                if !has {
                    self.err(&pp, param.loc, format!("`{}` adapts, but joint `{}` has no bounds for it", param.value.key(), j.name.value), format!("add `uncertainty.joints.{}.{}: {{ min: ..., max: ... }}`; projection needs the box", j.name.value, param.value.key()));
                }
            }
        }
    }
}
