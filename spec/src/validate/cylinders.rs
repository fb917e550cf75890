//! Cylinders: geometry, mounts, stroke reach, J_h sign and range.

use super::*;

impl Validator {
    pub(super) fn cylinders(&mut self, spec: &Spec, joints: &[Joint]) {
        let cyls = &spec.cylinders.value;
        let mut per_joint: HashMap<usize, Vec<usize>> = HashMap::new();
        let mut names: HashMap<String, usize> = HashMap::new();
        for (ci, c) in cyls.iter().enumerate() {
            let p = format!("cylinders[{ci}]");
            let name = c
                .name
                .as_ref()
                .map_or(c.joint.value.clone(), |n| n.value.clone());
            let name_loc = c.name.as_ref().map_or(c.joint.loc, |n| n.loc);
            if let Some(first) = names.insert(name.clone(), ci) {
                self.err(
                    format!("{p}.name"),
                    name_loc,
                    format!("duplicate cylinder name `{name}`"),
                    format!("cylinder {first} already uses it; give each cylinder its own name"),
                );
            }
            let Some((ji, kind)) = self.joint_ref(&c.joint, &format!("{p}.joint")) else {
                continue;
            };
            per_joint.entry(ji).or_default().push(ci);
            self.cylinder(spec, &p, c, &joints[ji], kind);
        }
        for (ji, j) in joints.iter().enumerate() {
            let count = per_joint.get(&ji).map_or(0, Vec::len);
            if j.actuated && count == 0 {
                self.err(
                    "cylinders",
                    j.name.loc,
                    format!("actuated joint `{}` has no cylinder", j.name.value),
                    format!(
                        "add a cylinder with `joint: {}`, or set `actuated: false` on the joint",
                        j.name.value
                    ),
                );
            }
            if count > 1 {
                let ci = per_joint[&ji][1];
                self.err(format!("cylinders[{ci}].joint"), cyls[ci].joint.loc, format!("joint `{}` has {count} cylinders", j.name.value), "hydrac models exactly one cylinder per actuated joint; lump parallel cylinders into one with the summed areas");
            }
            if !j.actuated && count > 0 {
                let ci = per_joint[&ji][0];
                self.err(
                    format!("cylinders[{ci}].joint"),
                    cyls[ci].joint.loc,
                    format!(
                        "joint `{}` is marked `actuated: false` but has a cylinder",
                        j.name.value
                    ),
                    "remove the cylinder or the `actuated: false`",
                );
            }
        }
    }

    pub(super) fn cylinder(
        &mut self,
        spec: &Spec,
        p: &str,
        c: &Cylinder,
        j: &Joint,
        kind: JointKind,
    ) {
        let mut ok = self.positive(&c.bore, &format!("{p}.bore"), "bore", false);
        ok &= self.positive(&c.rod, &format!("{p}.rod"), "rod diameter", false);
        ok &= self.positive(&c.stroke, &format!("{p}.stroke"), "stroke", false);
        ok &= self.positive(
            &c.dead_volume.head,
            &format!("{p}.dead_volume.head"),
            "head dead volume",
            false,
        );
        ok &= self.positive(
            &c.dead_volume.rod,
            &format!("{p}.dead_volume.rod"),
            "rod dead volume",
            false,
        );
        self.opt_positive(
            &c.leakage,
            &format!("{p}.leakage"),
            "leakage coefficient",
            true,
        );
        if c.rod.si >= c.bore.si && c.bore.si > 0.0 {
            self.err(
                format!("{p}.rod"),
                c.rod.loc,
                format!(
                    "rod diameter {:.1} mm is not smaller than the bore {:.1} mm",
                    c.rod.si * 1e3,
                    c.bore.si * 1e3
                ),
                "the rod-side annulus would have no area; swap the values or check the units",
            );
            ok = false;
        } else if c.bore.si > 0.0 && c.rod.si > 0.85 * c.bore.si {
            self.warn(
                format!("{p}.rod"),
                c.rod.loc,
                "rod is more than 85 % of the bore",
                "a very thin annulus makes the rod side weak and its pressure hard to control",
            );
        }
        if let Some(v) = &c.valves {
            self.valve(v, &format!("{p}.valves"));
        }
        let m = &c.mounting.value;
        let mp = format!("{p}.mounting");
        let needs_retracted = matches!(
            m,
            crate::schema::Mounting::Triangle(_)
                | crate::schema::Mounting::FourBar(_)
                | crate::schema::Mounting::Table(_)
        );
        match (&c.retracted_length, needs_retracted) {
            (None, true) => {
                self.err(
                    p,
                    c.mounting.loc,
                    "`retracted_length` is required for this mounting",
                    "give the pin-to-pin length at full retraction from the cylinder datasheet",
                );
                ok = false;
            }
            (Some(r), _) => {
                ok &= self.positive(
                    r,
                    &format!("{p}.retracted_length"),
                    "retracted length",
                    !needs_retracted,
                )
            }
            _ => {}
        }
        match (m, kind) {
            (crate::schema::Mounting::Direct(_), JointKind::Revolute) => {
                self.err(&mp, c.mounting.loc, format!("`direct` mounting on revolute joint `{}`", j.name.value), "`direct` drives a prismatic joint; use `triangle`, `linear`, `rack_pinion` or `four_bar` for a revolute joint");
                ok = false;
            }
            (
                crate::schema::Mounting::Triangle(_)
                | crate::schema::Mounting::FourBar(_)
                | crate::schema::Mounting::RackPinion(_),
                JointKind::Prismatic,
            ) => {
                self.err(
                    &mp,
                    c.mounting.loc,
                    format!("rotary mounting on prismatic joint `{}`", j.name.value),
                    "use `direct` (or `linear`) for a prismatic joint",
                );
                ok = false;
            }
            _ => {}
        }
        match m {
            crate::schema::Mounting::Triangle(t) => {
                ok &= self.positive(&t.a, &format!("{mp}.triangle.a"), "pivot distance a", false);
                ok &= self.positive(&t.b, &format!("{mp}.triangle.b"), "pivot distance b", false);
            }
            crate::schema::Mounting::Linear(l) | crate::schema::Mounting::RackPinion(l) => {
                if l.radius.si == 0.0 {
                    self.err(
                        format!("{mp}.radius"),
                        l.radius.loc,
                        "transmission radius is zero",
                        "the cylinder would not move the joint; give the lever or pitch radius",
                    );
                    ok = false;
                }
            }
            crate::schema::Mounting::Table(t) => {
                ok &= self.length_table(
                    t,
                    &format!("{mp}.table"),
                    kind,
                    [j.limits.value[0].si, j.limits.value[1].si],
                    &j.name.value,
                );
            }
            crate::schema::Mounting::FourBar(f) => {
                let fp = format!("{mp}.four_bar");
                ok &= self.positive(&f.rocker, &format!("{fp}.rocker"), "rocker length", false);
                ok &= self.positive(
                    &f.coupler,
                    &format!("{fp}.coupler"),
                    "coupler length",
                    false,
                );
                ok &= self.positive(&f.crank, &format!("{fp}.crank"), "crank radius", false);
                if let Some(b) = &f.branch
                    && b.value != 1
                    && b.value != -1
                {
                    self.err(
                        format!("{fp}.branch"),
                        b.loc,
                        format!("branch is {}", b.value),
                        "write 1 or -1",
                    );
                    ok = false;
                }
            }
            crate::schema::Mounting::Direct(_) => {}
        }
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        if !ok || lo >= hi || self.bad_limits.contains(&j.name.value) {
            return;
        }
        let mounting = resolve::mounting(m);
        if let Mounting::FourBar { .. } = mounting {
            let n = RANGE_SAMPLES;
            if let Some(q) = (0..n)
                .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
                .find(|q| !mounting.four_bar_assembles(*q))
            {
                self.err(&mp, c.mounting.loc, format!("the four-bar linkage cannot be assembled at q = {:.1}° (rocker and coupler do not meet)", deg(q)), "check the link lengths and pivots, or narrow the joint limits");
                return;
            }
        }
        let geometry = resolve::geometry(c);
        let s = sweep(&mounting, lo, hi, RANGE_SAMPLES);
        let unit = |q: f64| {
            if kind == JointKind::Revolute {
                format!("{:.1}°", deg(q))
            } else {
                format!("{:.1} mm", q * 1e3)
            }
        };
        let retracted = geometry.retracted_length;
        let extended = retracted + geometry.stroke;
        let limit_loc = j.limits.loc;
        if s.min_length < retracted - STROKE_TOLERANCE {
            self.stroke_reach(&mp, c.mounting.loc, format!("at q = {} the cylinder must be {:.1} mm long, shorter than its retracted length {:.1} mm", unit(s.q_at_min_length), s.min_length * 1e3, retracted * 1e3), match x0_of(m) {
                Some(x0) => format!("x = x0 + r·q: set `x0` (the cylinder length at q = 0, now {:.1} mm) to at least {:.1} mm, or narrow the limits of `{}` ({}{})", x0 * 1e3, (x0 + retracted - s.min_length) * 1e3, j.name.value, self.at_line(limit_loc), narrow_with(j)),
                None => match pivot_fix(&mounting, &geometry, [lo, hi]) {
                    Some(fix) => format!("{fix}, or narrow the limits of `{}` ({})", j.name.value, self.at_line(limit_loc)),
                    None => format!("the joint range ({} {}) is not reachable: move a pivot, shorten `retracted_length`, or narrow the limits", j.name.value, self.at_line(limit_loc)),
                },
            });
        }
        if s.max_length > extended + STROKE_TOLERANCE {
            self.stroke_reach(&mp, c.mounting.loc, format!("at q = {} the cylinder must be {:.1} mm long, beyond full extension {:.1} mm (retracted {:.1} + stroke {:.1})", unit(s.q_at_max_length), s.max_length * 1e3, extended * 1e3, retracted * 1e3, geometry.stroke * 1e3), match x0_of(m) {
                Some(x0) => format!("x = x0 + r·q: lower `x0` (now {:.1} mm) to at most {:.1} mm, use a longer stroke, or narrow the limits of `{}` ({}{})", x0 * 1e3, (x0 - (s.max_length - extended)) * 1e3, j.name.value, self.at_line(limit_loc), narrow_with(j)),
                None => match pivot_fix(&mounting, &geometry, [lo, hi]) {
                    Some(fix) => format!("{fix}, use a longer stroke, or narrow the limits of `{}` ({})", j.name.value, self.at_line(limit_loc)),
                    None => format!("the joint range ({} {}) needs a longer stroke or a different mounting", j.name.value, self.at_line(limit_loc)),
                },
            });
        }
        if s.jacobian_sign_changes {
            self.err(&mp, c.mounting.loc, format!("J_h = dx/dq changes sign or vanishes inside the joint range ({:.4} … {:.4} m/rad)", s.jacobian_min, s.jacobian_max), "the cylinder passes a dead point where it cannot move the joint; change phi or the pivots so q + φ stays inside (0°, 180°)");
        } else {
            let used = (s.max_length - s.min_length) / geometry.stroke.max(1e-12);
            let margin_lo = s.min_length - retracted;
            let margin_hi = extended - s.max_length;
            if (margin_lo.min(margin_hi) < 0.002)
                && s.min_length >= retracted - STROKE_TOLERANCE
                && s.max_length <= extended + STROKE_TOLERANCE
            {
                self.warn(
                    &mp,
                    c.mounting.loc,
                    format!(
                        "the joint limits bring the piston within {:.1} mm of an end stop",
                        margin_lo.min(margin_hi) * 1e3
                    ),
                    "leave a few millimetres so the end cushions are not hit at the joint limits",
                );
            }
            let jmin = s.jacobian_min.abs().min(s.jacobian_max.abs());
            let jmax = s.jacobian_min.abs().max(s.jacobian_max.abs());
            if jmin < 0.2 * jmax {
                self.warn(&mp, c.mounting.loc, format!("leverage |J_h| varies from {:.4} to {:.4} m/rad over the range", jmin, jmax), "near a dead point the joint is weak and the control gain large; consider a different mounting angle");
            }
            let _ = used;
        }
        let supply = resolve::supply_pressure(&spec.hydraulics);
        let _ = supply;
    }
    /// A `table` mounting: `x` or `jacobian` (with `x0`), 4–32 points, one
    /// value per `q`, `q` strictly increasing and covering the joint limits,
    /// `x` strictly monotone and positive or J_h of one sign. True when it
    /// is usable.
    fn length_table(
        &mut self,
        t: &crate::schema::TableMount,
        path: &str,
        kind: JointKind,
        limits: [f64; 2],
        joint: &str,
    ) -> bool {
        let (values, of_jacobian, values_path) = match (&t.x, &t.jacobian) {
            (Some(x), None) => (x, false, format!("{path}.x")),
            (None, Some(j)) => (j, true, format!("{path}.jacobian")),
            (Some(x), Some(_)) => {
                self.err(
                    format!("{path}.jacobian"),
                    x.loc,
                    "both `x` and `jacobian` are given",
                    "give the lengths `x` or the Jacobian `jacobian` (with `x0`), not both",
                );
                return false;
            }
            (None, None) => {
                self.err(
                    path,
                    t.q.loc,
                    "the table gives neither `x` nor `jacobian`",
                    "give the cylinder length `x` at each `q`, or `jacobian` (J_h at each `q`) and `x0`",
                );
                return false;
            }
        };
        let (q, x) = (&t.q.value, &values.value);
        let max = hydrac_core::mounting::TABLE_POINTS;
        if q.len() < 4 || q.len() > max {
            self.err(
                format!("{path}.q"),
                t.q.loc,
                format!("{} points; a table needs 4 to {max}", q.len()),
                "give x at enough joint positions to follow the curvature of x(q) (a point every 5–10° is plenty)",
            );
            return false;
        }
        if x.len() != q.len() {
            self.err(
                values_path.clone(),
                values.loc,
                format!("{} values for {} positions", x.len(), q.len()),
                "give one value per joint position in `q`",
            );
            return false;
        }
        let mut ok = true;
        for (k, v) in q.iter().enumerate() {
            self.joint_unit(v, kind, &format!("{path}.q[{k}]"));
        }
        if of_jacobian {
            let Some(x0) = &t.x0 else {
                self.err(
                    path,
                    values.loc,
                    "a `jacobian` table needs `x0`",
                    "give `x0`, the cylinder length at the first point q[0] (e.g. from the drawing)",
                );
                return false;
            };
            ok &= self.positive(x0, &format!("{path}.x0"), "cylinder length x0", false);
            let positive = x[0].si > 0.0;
            if let Some(k) = (0..x.len()).find(|&k| x[k].si == 0.0 || (x[k].si > 0.0) != positive) {
                self.err(
                    format!("{values_path}[{k}]"),
                    x[k].loc,
                    format!(
                        "J_h changes sign or vanishes here ({:.1} mm/rad after {:.1} mm/rad)",
                        x[k].si * 1e3,
                        x[k.saturating_sub(1)].si * 1e3
                    ),
                    "the cylinder would pass a dead point; J_h must keep one sign over the table",
                );
                return false;
            }
        } else {
            for (k, v) in x.iter().enumerate() {
                ok &= self.positive(v, &format!("{path}.x[{k}]"), "cylinder length", false);
            }
        }
        if let Some(k) = (1..q.len())
            .find(|&k| q[k].si.partial_cmp(&q[k - 1].si) != Some(std::cmp::Ordering::Greater))
        {
            self.err(
                format!("{path}.q[{k}]"),
                q[k].loc,
                format!(
                    "q does not increase here ({} after {})",
                    joint_position(q[k].si, kind),
                    joint_position(q[k - 1].si, kind)
                ),
                "list the points in increasing joint position, each once",
            );
            return false;
        }
        let rising = x[1].si > x[0].si;
        if let Some(k) = (1..x.len())
            .filter(|_| !of_jacobian)
            .find(|&k| (x[k].si > x[k - 1].si) != rising || x[k].si == x[k - 1].si)
        {
            self.err(
                format!("{path}.x[{k}]"),
                x[k].loc,
                format!("x turns back here ({:.1} mm after {:.1} mm): J_h = dx/dq changes sign", x[k].si * 1e3, x[k - 1].si * 1e3),
                "the cylinder would pass a dead point; the lengths must grow (or shrink) steadily with q",
            );
            return false;
        }
        let (first, last) = (q[0].si, q[q.len() - 1].si);
        if first > limits[0] + 1e-12 || last < limits[1] - 1e-12 {
            self.err(
                format!("{path}.q"),
                t.q.loc,
                format!(
                    "the table spans {} … {}, the limits of `{joint}` {} … {}",
                    joint_position(first, kind),
                    joint_position(last, kind),
                    joint_position(limits[0], kind),
                    joint_position(limits[1], kind)
                ),
                "extend the table to both joint limits (beyond them x(q) would be extrapolated)",
            );
            return false;
        }
        ok
    }
}

/// For a triangle mount that misses the stroke: the one pivot change that
/// makes the range fit it (`hydrac mount` proposes whole mounts).
fn pivot_fix(
    mounting: &hydrac_core::mounting::Mounting,
    geometry: &hydrac_core::CylinderGeometry,
    range: [f64; 2],
) -> Option<String> {
    let req = crate::mount::requirement_of(geometry, range, mounting, 0.0);
    let fix = hydrac_core::mount_design::triangle_fix(mounting, &req)?;
    Some(crate::mount::describe_fix(mounting, fix))
}
