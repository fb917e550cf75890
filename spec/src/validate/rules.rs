//! The rule passes' entry, control and latency, one joint's limits and units.

use super::*;

impl Validator {
    pub(super) fn rules(
        &mut self,
        spec: &Spec,
        joints: &[Joint],
        sources: &mut Sources,
        files: &dyn FileReader,
    ) {
        self.name(&spec.name);
        self.source_names = sources.files.iter().map(|f| f.0.clone()).collect();
        self.control(spec);
        for (i, j) in joints.iter().enumerate() {
            self.joint(i, j);
        }
        self.cylinders(spec, joints);
        self.hydraulics(spec);
        self.friction(spec);
        self.latency(spec);
        self.sensors(spec, joints);
        self.uncertainty(spec);
        self.controller(spec, joints);
        self.experiments(spec, joints, files);
        if let Some(rig) = &spec.rig {
            self.rig(spec, rig, joints, sources, files);
        }
    }

    /// `name`: it names a crate.
    pub(super) fn name(&mut self, name: &Located<String>) {
        if !valid_name(&name.value) {
            self.err(
                "name",
                name.loc,
                format!("`{}` cannot name a crate", name.value),
                "use letters, digits, `_` and `-`, starting with a letter",
            );
        }
    }

    /// `control.latency`: zero up to the controller's command queue.
    pub(super) fn latency(&mut self, spec: &Spec) {
        let Some(l) = &spec.control.latency else {
            return;
        };
        if !self.positive(l, "control.latency", "latency", true) {
            return;
        }
        let rate = spec.control.rate.si;
        if rate > 0.0 {
            let periods = l.si * rate;
            let max = crate::controller_params::MAX_LATENCY_PERIODS;
            if periods > max + 1e-9 {
                self.err(
                    "control.latency",
                    l.loc,
                    format!(
                        "latency {:.3} ms is {periods:.2} control periods; the controller holds at most {max} in flight",
                        l.si * 1e3
                    ),
                    format!("a sensor-to-valve delay of more than {max} periods leaves no room for a force loop; check the unit (ms) or raise control.rate"),
                );
            }
        }
    }

    pub(super) fn control(&mut self, spec: &Spec) {
        let rate = &spec.control.rate;
        if self.positive(rate, "control.rate", "control rate", false) {
            if rate.si < 50.0 {
                self.warn("control.rate", rate.loc, format!("control rate {} Hz is low for hydraulic motion control", rate.si), "the paper runs at 300 Hz; below ~100 Hz the valve and pressure loops are hard to close");
            } else if rate.si > MAX_CONTROL_RATE {
                self.err(
                    "control.rate",
                    rate.loc,
                    format!(
                        "control rate {} is beyond what a hydraulic rig can follow (at most {})",
                        frequency(rate.si),
                        frequency(MAX_CONTROL_RATE)
                    ),
                    "valves respond within milliseconds (bandwidths up to a few hundred Hz) and a \
                     1 Mbit/s CAN bus carries about 8 000 frames/s, so a faster loop gains nothing; \
                     it only makes simulation slow (every run steps at this rate). Use a few hundred \
                     Hz, e.g. `300 Hz` (was `kHz` meant as `Hz`?)",
                );
            } else if rate.si > 5_000.0 {
                self.warn(
                    "control.rate",
                    rate.loc,
                    format!("control rate {} is unusually high", frequency(rate.si)),
                    "CAN bus load and sensor update rates rarely allow more than a few kHz",
                );
            }
        }
        if let Some(g) = &spec.gravity {
            let norm = g.value.iter().map(|q| q.si * q.si).sum::<f64>().sqrt();
            if norm > 0.0 && !(9.7..=9.9).contains(&norm) {
                self.warn("gravity", g.loc, format!("gravity has magnitude {norm:.3} m/s²"), "on Earth |g| ≈ 9.81 m/s²; subsea buoyancy belongs in the link masses, not in gravity");
            }
        }
    }

    pub(super) fn joint(&mut self, i: usize, j: &Joint) {
        let p = format!("joints[{i}]");
        let kind = j.kind.value;
        let axis = j.axis.value;
        let norm = axis.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm.is_nan() || norm <= 1e-9 {
            self.err(
                format!("{p}.axis"),
                j.axis.loc,
                "joint axis is zero",
                "give a direction, e.g. [0, 0, 1]",
            );
        } else if (norm - 1.0).abs() > 1e-6 {
            self.warn(
                format!("{p}.axis"),
                j.axis.loc,
                format!("axis has length {norm:.4}; it is normalized"),
                "write a unit vector to make the intent clear",
            );
        }
        let [lo, hi] = &j.limits.value;
        self.joint_unit(lo, kind, &format!("{p}.limits[0]"));
        self.joint_unit(hi, kind, &format!("{p}.limits[1]"));
        let bare_lo = self.bare_joint_position(lo, kind, &format!("{p}.limits[0]"));
        let bare_hi = self.bare_joint_position(hi, kind, &format!("{p}.limits[1]"));
        if bare_lo || bare_hi {
            // Said at the value; the range checks would only repeat it.
            self.bad_limits.insert(j.name.value.clone());
        } else if lo.si >= hi.si {
            self.bad_limits.insert(j.name.value.clone());
            self.err(
                format!("{p}.limits"),
                j.limits.loc,
                format!(
                    "lower limit {} ≥ upper limit {}",
                    joint_position(lo.si, kind),
                    joint_position(hi.si, kind)
                ),
                "write limits as [min, max]",
            );
        } else if kind == JointKind::Revolute && hi.si - lo.si > 2.0 * std::f64::consts::PI {
            self.warn(
                format!("{p}.limits"),
                j.limits.loc,
                "revolute range exceeds one turn",
                if j.limits.loc.source == 0 {
                    "a cylinder-driven joint rarely turns more than ~180°; check for a missing `deg`".to_string()
                } else {
                    format!(
                        "a cylinder-driven joint rarely turns more than ~180°; narrow the URDF's range in the spec: `urdf: {{ joints: {{ {}: {{ limits: [-90 deg, 90 deg] }} }} }}`",
                        j.name.value
                    )
                },
            );
        }
        if let Some(v) = &j.velocity_limit {
            self.joint_unit(v, kind, &format!("{p}.velocity_limit"));
            self.positive(v, &format!("{p}.velocity_limit"), "velocity limit", false);
        }
        let link = &j.link;
        self.positive(&link.mass, &format!("{p}.link.mass"), "link mass", false);
        let inertia = &link.inertia.value;
        let get = |q: &Option<Q<crate::located::Inertia>>| q.map_or(0.0, |q| q.si);
        let (ixx, iyy, izz) = (inertia.ixx.si, inertia.iyy.si, inertia.izz.si);
        let (ixy, ixz, iyz) = (get(&inertia.ixy), get(&inertia.ixz), get(&inertia.iyz));
        let m = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        let e = resolve::symmetric_eigenvalues(m);
        let scale = e[2].abs().max(1e-12);
        let path = format!("{p}.link.inertia");
        if e[0] <= 1e-12 * scale {
            self.err(&path, link.inertia.loc, format!("inertia tensor is not positive definite (principal moments {:.4}, {:.4}, {:.4} kg·m²)", e[0], e[1], e[2]), "every principal moment must be positive; check signs of the products of inertia (URDF convention: ixy = −∫xy dm)");
        } else if e[2] > e[0] + e[1] + 1e-9 * scale {
            self.err(&path, link.inertia.loc, format!("principal moments {:.4}, {:.4}, {:.4} kg·m² violate the triangle inequality", e[0], e[1], e[2]), "no rigid body has I_max > I_a + I_b; one moment is probably in the wrong unit or axis");
        }
    }
}
