//! Engineering validation: every rule an engineer could get wrong, all
//! findings at once, each located and with a hint.
//!
//! The rules run on the typed [`Spec`] after the structural pass. Physics
//! (cylinder length, J_h, areas) comes from hydrac-core; nothing here
//! re-derives kinematics.

use std::collections::HashMap;

use hydrac_core::{Mounting, sweep};

use crate::diag::{Diagnostic, Diagnostics, Sources};
use crate::located::{JointVelocity, Loc, Q, QuantityKind};
use crate::resolve;
use crate::schema::*;
use crate::structure::did_you_mean;
use crate::units::Dimension;
use crate::{Checked, FileReader};

/// Samples used to sweep x(q) and J_h over a joint range.
pub const RANGE_SAMPLES: usize = 721;

/// Slack on stroke reachability: 0.1 mm of rounding in a datasheet is not an error.
const STROKE_TOLERANCE: f64 = 1e-4;

/// Validates a parsed spec; on success returns it with its resolved joints.
pub fn validate(
    spec: Spec,
    sources: &mut Sources,
    files: &dyn FileReader,
) -> Result<Checked, Diagnostics> {
    let mut v = Validator::default();
    let joints = v.resolve_joints(&spec, sources, files);
    if let Some(joints) = &joints {
        v.index = joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.value.clone(), (i, j.kind.value)))
            .collect();
        v.rules(&spec, joints, sources, files);
    }
    let mut diags = Diagnostics { items: v.out };
    diags.sort();
    match joints {
        Some(joints) if !diags.has_errors() => {
            let mut checked = Checked {
                spec,
                joints,
                warnings: diags,
                dir: std::path::PathBuf::from("."),
            };
            let found = gain_rule_warnings(&checked);
            checked.warnings.items.extend(found);
            checked.warnings.sort();
            Ok(checked)
        }
        _ => Err(diags),
    }
}

/// A given `k_force` whose `k_F·D_F` exceeds this phase (rad) is warned
/// about: an integrator loop with dead time keeps `π/2 − k·D` of phase
/// margin, about 33° here.
pub const FORCE_PHASE_LIMIT: f64 = 1.0;
/// The same limit for `k_pressure`: twice the rule's
/// [`hydrac_core::arc::design::PRESSURE_PHASE`].
pub const PRESSURE_PHASE_LIMIT: f64 = 2.0 * hydrac_core::arc::design::PRESSURE_PHASE;
/// A given `K2 + K2s` more than this factor above or below the rule's is
/// warned about.
pub const DAMPING_GAIN_FACTOR: f64 = 4.0;

/// Gains the spec gives outside what the gain rule (DESIGN §6.8,
/// [`hydrac_core::arc::design`]) allows for its joints: a `k_force` or
/// `k_pressure` whose phase at the dead time `D_F` (hold, latency, spool)
/// exceeds [`FORCE_PHASE_LIMIT`] / [`PRESSURE_PHASE_LIMIT`], a `K2 + K2s`
/// more than [`DAMPING_GAIN_FACTOR`]× above or below the rule's. One
/// warning per given value, at that value, naming every joint it applies
/// to out of bounds. Runs on a spec that passed the rules (it needs the
/// model); nothing when the model cannot be built.
pub fn gain_rule_warnings(c: &Checked) -> Vec<Diagnostic> {
    use crate::controller_params::{
        GivenGain, K_FORCE, K_PRESSURE, K2, K2S, designed_gains, gain_values, given_gains,
    };
    use crate::summary::sig;
    let Ok(model) = crate::model::model_with_capacity::<{ hydrac_core::MAX_DOF }>(c) else {
        return Vec::new();
    };
    let designed = designed_gains(c, &model);
    // Per given value (path), its location and the joints it breaks.
    let mut found: Vec<(GivenGain, usize, Vec<String>)> = Vec::new();
    let mut note = |g: &GivenGain, kind: usize, text: String| match found
        .iter_mut()
        .find(|(f, k, _)| f.path == g.path && *k == kind)
    {
        Some((_, _, joints)) => joints.push(text),
        None => found.push((g.clone(), kind, vec![text])),
    };
    for (i, j) in c.joints.iter().enumerate() {
        let Some(d) = designed.get(i).copied().flatten() else {
            continue;
        };
        let name = &j.name.value;
        let given = given_gains(c, name);
        let rule = gain_values(&d.gains);
        for (k, limit) in [
            (K_FORCE, FORCE_PHASE_LIMIT),
            (K_PRESSURE, PRESSURE_PHASE_LIMIT),
        ] {
            if let Some(g) = &given[k]
                && g.value * d.force_dead_time > limit
            {
                note(
                    g,
                    k,
                    format!(
                        "`{name}` ({:.2} rad at D_F = {:.1} ms; rule {} 1/s)",
                        g.value * d.force_dead_time,
                        d.force_dead_time * 1e3,
                        sig(rule[k]),
                    ),
                );
            }
        }
        let Some(g) = given[K2].as_ref().or(given[K2S].as_ref()) else {
            continue;
        };
        let k2 = given[K2].as_ref().map_or(rule[K2], |g| g.value);
        let k2s = given[K2S].as_ref().map_or(rule[K2S], |g| g.value);
        let (used, want) = (k2 + k2s, rule[K2] + rule[K2S]);
        let unit = match j.kind.value {
            JointKind::Revolute => ("N·m·s/rad", "kg·m²"),
            JointKind::Prismatic => ("N·s/m", "kg"),
        };
        let ratio = used / want;
        if !(1.0 / DAMPING_GAIN_FACTOR..=DAMPING_GAIN_FACTOR).contains(&ratio) {
            note(
                g,
                K2,
                format!(
                    "`{name}` (K2 + K2s = {} {}, {}× the rule's {} = M_max {} {} × ω_m {:.1} rad/s)",
                    sig(used),
                    unit.0,
                    sig(ratio),
                    sig(want),
                    sig(d.physics.inertia[1]),
                    unit.1,
                    d.motion_bandwidth
                ),
            );
        }
    }
    found
        .into_iter()
        .map(|(g, k, joints)| {
            let on = joints.join(", ");
            let (msg, hint) = match k {
                K_FORCE => (
                    format!(
                        "force loop k_force = {} 1/s is faster than the latency and valve permit: k_F·D_F above {FORCE_PHASE_LIMIT} rad on {on}",
                        sig(g.value)
                    ),
                    format!(
                        "the rule gives k_F = {}/D_F (at most ω_v/3), D_F = T/2 + latency + spool lag;                      a force loop much faster than that oscillates or goes unstable with the rig's latency.                      Leave k_force out to use the rule",
                        hydrac_core::arc::design::FORCE_PHASE
                    ),
                ),
                K_PRESSURE => (
                    format!(
                        "offside pressure loop k_pressure = {} 1/s is faster than the latency and valve permit: k_p·D_F above {PRESSURE_PHASE_LIMIT} rad on {on}",
                        sig(g.value)
                    ),
                    format!(
                        "the rule gives k_p = {}/D_F (at most ω_v/3), D_F = T/2 + latency + spool lag;                      leave k_pressure out to use the rule",
                        hydrac_core::arc::design::PRESSURE_PHASE
                    ),
                ),
                _ => (
                    format!(
                        "motion gain K2 + K2s leaves {DAMPING_GAIN_FACTOR}× of the gain rule's on {on}"
                    ),
                    "the rule sizes K2 + K2s = M_max·ω_m with ω_m from the motion loop's dead time and at most 0.4·ω_h,min;                      far above it the loop amplifies velocity noise and chatters, far below it the joint is softer than a flow-controlled cylinder.                      Leave k2/k2s out to use the rule"
                        .to_string(),
                ),
            };
            Diagnostic::warning(g.path, g.loc, msg).hint(hint)
        })
        .collect()
}

#[derive(Default)]
struct Validator {
    out: Vec<Diagnostic>,
    /// joint name → (index in topological order, kind)
    index: HashMap<String, (usize, JointKind)>,
    /// Joints whose limits are already reported (a bare number read as
    /// radians, inverted): rules that use the range skip them, so one
    /// mistake is not repeated by the geometry and trajectory checks.
    bad_limits: std::collections::HashSet<String>,
    /// Display names of the sources (index 0 the spec, then URDF, DBC).
    source_names: Vec<String>,
}

/// For a joint read from a URDF: where the spec narrows its limits.
fn narrow_with(j: &Joint) -> String {
    if j.limits.loc.source == 0 {
        String::new()
    } else {
        format!("; in the spec: `urdf.joints.{}.limits`", j.name.value)
    }
}

/// `x0` (SI, default 0) of a mounting whose law is x = x0 + r·q.
fn x0_of(m: &crate::schema::Mounting) -> Option<f64> {
    match m {
        crate::schema::Mounting::Linear(l) | crate::schema::Mounting::RackPinion(l) => {
            Some(l.x0.map_or(0.0, |q| q.si))
        }
        crate::schema::Mounting::Direct(d) => Some(d.x0.map_or(0.0, |q| q.si)),
        _ => None,
    }
}

fn deg(rad: f64) -> f64 {
    rad.to_degrees()
}

impl Validator {
    /// "line 12" in the spec, "planar2.urdf line 4" in another file.
    fn at_line(&self, loc: Loc) -> String {
        match self.source_names.get(loc.source) {
            Some(name) if loc.source != 0 => format!("{name} line {}", loc.line),
            _ => format!("line {}", loc.line),
        }
    }

    fn err(
        &mut self,
        path: impl Into<String>,
        loc: Loc,
        msg: impl Into<String>,
        hint: impl Into<String>,
    ) {
        self.out.push(Diagnostic::error(path, loc, msg).hint(hint));
    }

    fn warn(
        &mut self,
        path: impl Into<String>,
        loc: Loc,
        msg: impl Into<String>,
        hint: impl Into<String>,
    ) {
        self.out
            .push(Diagnostic::warning(path, loc, msg).hint(hint));
    }

    /// value > 0 (or ≥ 0 with `allow_zero`).
    fn positive<K: QuantityKind>(
        &mut self,
        q: &Q<K>,
        path: &str,
        what: &str,
        allow_zero: bool,
    ) -> bool {
        let ok = if allow_zero { q.si >= 0.0 } else { q.si > 0.0 };
        if !ok {
            let rel = if allow_zero {
                "negative"
            } else {
                "not positive"
            };
            self.err(
                path,
                q.loc,
                format!("{what} is {rel} ({})", q.si),
                format!(
                    "a {what} must be {}; check the sign and the unit",
                    if allow_zero {
                        "zero or positive"
                    } else {
                        "positive"
                    }
                ),
            );
        }
        ok
    }

    fn opt_positive<K: QuantityKind>(
        &mut self,
        q: &Option<Q<K>>,
        path: &str,
        what: &str,
        allow_zero: bool,
    ) {
        if let Some(q) = q {
            self.positive(q, path, what, allow_zero);
        }
    }

    /// Rotational vs translational unit for joint quantities: kinds whose
    /// ACCEPTS list is [rotational, translational].
    /// A bare joint position off by orders of magnitude (a revolute limit
    /// beyond a full turn, meant in degrees; a prismatic one beyond 50 m,
    /// meant in mm): an error at the value. True when reported.
    fn bare_joint_position<K: QuantityKind>(
        &mut self,
        q: &Q<K>,
        kind: JointKind,
        path: &str,
    ) -> bool {
        if q.written_dim.is_some() || !q.si.is_finite() {
            return false;
        }
        let (si, meant, limit) = match kind {
            JointKind::Revolute => ("rad", "deg", std::f64::consts::TAU),
            JointKind::Prismatic => ("m", "mm", 50.0),
        };
        if q.si.abs() <= limit {
            return false;
        }
        let v = q.si;
        self.err(
            path,
            q.loc,
            format!(
                "`{v}` has no unit, so it reads as {v} {si}, implausible for a {} joint's limit; did you mean {v} {meant}?",
                match kind {
                    JointKind::Revolute => "revolute",
                    JointKind::Prismatic => "prismatic",
                }
            ),
            format!("bare numbers are SI ({si}); write the unit: `{v} {meant}`"),
        );
        true
    }

    fn joint_unit<K: QuantityKind>(&mut self, q: &Q<K>, kind: JointKind, path: &str) {
        let Some(dim) = q.written_dim else { return };
        let want = match kind {
            JointKind::Revolute => K::ACCEPTS[0],
            JointKind::Prismatic => K::ACCEPTS[K::ACCEPTS.len() - 1],
        };
        if dim != want {
            self.err(
                path,
                q.loc,
                format!(
                    "a {} joint needs {} here, but the unit is {}",
                    match kind {
                        JointKind::Revolute => "revolute",
                        JointKind::Prismatic => "prismatic",
                    },
                    crate::units::with_article(&want.name()),
                    crate::units::with_article(&dim.name())
                ),
                format!(
                    "use units of {}",
                    crate::units::unit_examples(want).join(", ")
                ),
            );
        }
    }

    fn joint_ref(
        &mut self,
        name: &crate::Located<String>,
        path: &str,
    ) -> Option<(usize, JointKind)> {
        if let Some(&entry) = self.index.get(&name.value) {
            return Some(entry);
        }
        let names: Vec<String> = self.index.keys().cloned().collect();
        let hint = match did_you_mean(&name.value, names.iter().map(String::as_str)) {
            Some(s) => format!("did you mean `{s}`?"),
            None => {
                let mut sorted = names.clone();
                sorted.sort();
                format!("joints are: {}", sorted.join(", "))
            }
        };
        self.err(
            path,
            name.loc,
            format!("no joint named `{}`", name.value),
            hint,
        );
        None
    }

    // ---------------------------------------------------------------- joints

    fn resolve_joints(
        &mut self,
        spec: &Spec,
        sources: &mut Sources,
        files: &dyn FileReader,
    ) -> Option<Vec<Joint>> {
        let joints: Vec<Joint> = match (&spec.joints, &spec.urdf) {
            (Some(j), None) => j.value.clone(),
            (None, Some(u)) => match crate::urdf::load(u, sources, files) {
                Ok(j) => j,
                Err(errors) => {
                    self.out.extend(errors);
                    return None;
                }
            },
            (Some(j), Some(u)) => {
                self.err(
                    "urdf",
                    u.file.loc,
                    "both `joints` and `urdf` are given",
                    format!(
                        "keep one: the URDF or the `joints` entries starting at line {}",
                        j.loc.line
                    ),
                );
                return None;
            }
            (None, None) => {
                self.err(
                    "",
                    spec.name.loc,
                    "the spec has neither `joints` nor `urdf`",
                    "describe the kinematic tree with `joints:` or name a URDF file with `urdf: { file: ... }`",
                );
                return None;
            }
        };
        if joints.is_empty() {
            let loc = spec.joints.as_ref().map(|j| j.loc).unwrap_or_default();
            self.err(
                "joints",
                loc,
                "no joints",
                "a manipulator needs at least one joint",
            );
            return None;
        }
        if joints.len() > 12 {
            self.err(
                "joints",
                joints[12].name.loc,
                format!("{} joints; hydrac supports at most 12", joints.len()),
                "split the machine or lock joints that do not move",
            );
            return None;
        }
        self.tree_order(joints)
    }

    /// Checks names and parents and returns the joints parents-first.
    fn tree_order(&mut self, joints: Vec<Joint>) -> Option<Vec<Joint>> {
        let mut ok = true;
        let mut seen: HashMap<&str, usize> = HashMap::new();
        for (i, j) in joints.iter().enumerate() {
            let path = format!("joints[{i}].name");
            if !valid_identifier(&j.name.value) {
                self.err(
                    &path,
                    j.name.loc,
                    format!(
                        "joint name `{}` is not an ASCII identifier{}",
                        j.name.value,
                        match j.name.value.chars().find(|c| !c.is_ascii()) {
                            Some(c) => format!(" (`{c}` is not ASCII)"),
                            None => String::new(),
                        }
                    ),
                    "use ASCII letters `a`–`z`, `A`–`Z`, digits and `_`, starting with a letter \
                     (e.g. `ae` for `ä`); the name is matched in CSV columns, CAN/DBC bindings and generated code",
                );
                ok = false;
            }
            if j.name.value == "base" {
                self.err(
                    &path,
                    j.name.loc,
                    "`base` is reserved for the fixed base",
                    "rename the joint",
                );
                ok = false;
            }
            if let Some(&first) = seen.get(j.name.value.as_str()) {
                self.err(
                    &path,
                    j.name.loc,
                    format!("duplicate joint name `{}`", j.name.value),
                    format!(
                        "joint names must be unique; the first is at line {}",
                        joints[first].name.loc.line
                    ),
                );
                ok = false;
            } else {
                seen.insert(&j.name.value, i);
            }
        }
        let parent_of = |j: &Joint| -> Option<usize> {
            j.parent
                .as_ref()
                .filter(|p| p.value != "base")
                .and_then(|p| seen.get(p.value.as_str()).copied())
        };
        for (i, j) in joints.iter().enumerate() {
            let Some(p) = j.parent.as_ref().filter(|p| p.value != "base") else {
                continue;
            };
            let path = format!("joints[{i}].parent");
            if p.value == j.name.value {
                self.err(
                    &path,
                    p.loc,
                    format!("joint `{}` is its own parent", p.value),
                    "name the joint it is mounted on, or omit `parent` for the base",
                );
                ok = false;
            } else if !seen.contains_key(p.value.as_str()) {
                let hint = match did_you_mean(&p.value, seen.keys().copied()) {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => {
                        "name an existing joint, or omit `parent` for a joint on the base".into()
                    }
                };
                self.err(
                    &path,
                    p.loc,
                    format!("parent `{}` is not a joint", p.value),
                    hint,
                );
                ok = false;
            }
        }
        if !ok {
            return None;
        }
        // Cycles: follow parents; a chain longer than n revisits a joint.
        let n = joints.len();
        for (i, j) in joints.iter().enumerate() {
            let mut cur = Some(i);
            let mut steps = 0;
            while let Some(c) = cur {
                cur = parent_of(&joints[c]);
                steps += 1;
                if steps > n {
                    let p = j.parent.as_ref().map(|p| p.loc).unwrap_or(j.name.loc);
                    self.err(
                        format!("joints[{i}].parent"),
                        p,
                        format!(
                            "joint `{}` is part of a parent cycle; the joints do not form a tree",
                            j.name.value
                        ),
                        "every chain of parents must end at the base",
                    );
                    return None;
                }
            }
        }
        // Topological order, stable: a joint after its parent.
        let mut placed = vec![false; n];
        let mut order = Vec::with_capacity(n);
        while order.len() < n {
            for i in 0..n {
                if !placed[i] && parent_of(&joints[i]).is_none_or(|p| placed[p]) {
                    placed[i] = true;
                    order.push(i);
                }
            }
        }
        Some(order.into_iter().map(|i| joints[i].clone()).collect())
    }

    // ----------------------------------------------------------------- rules

    fn rules(
        &mut self,
        spec: &Spec,
        joints: &[Joint],
        sources: &mut Sources,
        files: &dyn FileReader,
    ) {
        if !valid_name(&spec.name.value) {
            self.err(
                "name",
                spec.name.loc,
                format!("`{}` cannot name a crate", spec.name.value),
                "use letters, digits, `_` and `-`, starting with a letter",
            );
        }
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

    /// `control.latency`: zero up to the controller's command queue.
    fn latency(&mut self, spec: &Spec) {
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

    fn control(&mut self, spec: &Spec) {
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

    fn joint(&mut self, i: usize, j: &Joint) {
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

    // ------------------------------------------------------------- cylinders

    fn cylinders(&mut self, spec: &Spec, joints: &[Joint]) {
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

    fn cylinder(&mut self, spec: &Spec, p: &str, c: &Cylinder, j: &Joint, kind: JointKind) {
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
            crate::schema::Mounting::Triangle(_) | crate::schema::Mounting::FourBar(_)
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
            self.err(&mp, c.mounting.loc, format!("at q = {} the cylinder must be {:.1} mm long, shorter than its retracted length {:.1} mm", unit(s.q_at_min_length), s.min_length * 1e3, retracted * 1e3), match x0_of(m) {
                Some(x0) => format!("x = x0 + r·q: set `x0` (the cylinder length at q = 0, now {:.1} mm) to at least {:.1} mm, or narrow the limits of `{}` ({}{})", x0 * 1e3, (x0 + retracted - s.min_length) * 1e3, j.name.value, self.at_line(limit_loc), narrow_with(j)),
                None => format!("the joint range ({} {}) is not reachable: move a pivot, shorten `retracted_length`, or narrow the limits", j.name.value, self.at_line(limit_loc)),
            });
        }
        if s.max_length > extended + STROKE_TOLERANCE {
            self.err(&mp, c.mounting.loc, format!("at q = {} the cylinder must be {:.1} mm long, beyond full extension {:.1} mm (retracted {:.1} + stroke {:.1})", unit(s.q_at_max_length), s.max_length * 1e3, extended * 1e3, retracted * 1e3, geometry.stroke * 1e3), match x0_of(m) {
                Some(x0) => format!("x = x0 + r·q: lower `x0` (now {:.1} mm) to at most {:.1} mm, use a longer stroke, or narrow the limits of `{}` ({}{})", x0 * 1e3, (x0 - (s.max_length - extended)) * 1e3, j.name.value, self.at_line(limit_loc), narrow_with(j)),
                None => format!("the joint range ({} {}) needs a longer stroke or a different mounting", j.name.value, self.at_line(limit_loc)),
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

    // ------------------------------------------------------------- hydraulics

    fn valve(&mut self, v: &Valve, p: &str) {
        self.positive(
            &v.rated_flow,
            &format!("{p}.rated_flow"),
            "rated flow",
            false,
        );
        self.positive(
            &v.rated_drop,
            &format!("{p}.rated_drop"),
            "rated pressure drop",
            false,
        );
        self.positive(
            &v.bandwidth,
            &format!("{p}.bandwidth"),
            "spool bandwidth",
            false,
        );
        if self.positive(&v.damping, &format!("{p}.damping"), "spool damping", false)
            && v.damping.si > 2.0
        {
            self.warn(
                format!("{p}.damping"),
                v.damping.loc,
                format!("spool damping {} is unusually high", v.damping.si),
                "proportional valve spools have ζ ≈ 0.5–1.0",
            );
        }
        if let Some(s) = &v.saturation
            && !(s.si > 0.0 && s.si <= 1.0)
        {
            self.err(
                format!("{p}.saturation"),
                s.loc,
                format!("saturation {} is outside (0, 1]", s.si),
                "saturation is the largest spool opening as a fraction of full stroke",
            );
        }
        if let Some(d) = &v.deadband
            && !(0.0..0.5).contains(&d.si)
        {
            self.err(
                format!("{p}.deadband"),
                d.loc,
                format!("deadband {} is outside [0, 0.5)", d.si),
                "deadband is the spool overlap as a fraction of full stroke",
            );
        }
        self.opt_positive(
            &v.laminar_drop,
            &format!("{p}.laminar_drop"),
            "laminar pressure drop",
            false,
        );
        if v.rated_drop.si > 0.0 && (v.rated_drop.si < 1e5 || v.rated_drop.si > 1e7) {
            self.warn(
                format!("{p}.rated_drop"),
                v.rated_drop.loc,
                format!("rated drop {:.1} bar is unusual", v.rated_drop.si / 1e5),
                "valves are rated at 5 bar per edge, 35 bar or 70 bar; check the unit",
            );
        }
    }

    fn hydraulics(&mut self, spec: &Spec) {
        let h = &spec.hydraulics;
        let tank = &h.tank;
        self.positive(tank, "hydraulics.tank", "tank pressure", true);
        match &h.supply.value {
            Supply::ConstantPressure(p) => {
                if self.positive(
                    p,
                    "hydraulics.supply.constant_pressure",
                    "supply pressure",
                    false,
                ) && p.si <= tank.si
                {
                    self.err(
                        "hydraulics.supply.constant_pressure",
                        p.loc,
                        format!(
                            "supply {:.2} MPa is not above tank {:.2} MPa",
                            p.si / 1e6,
                            tank.si / 1e6
                        ),
                        "the supply must exceed the tank pressure for oil to flow",
                    );
                }
                if p.si > 45e6 {
                    self.warn(
                        "hydraulics.supply.constant_pressure",
                        p.loc,
                        format!(
                            "supply {:.0} bar exceeds common component ratings",
                            p.si / 1e5
                        ),
                        "check the unit (bar vs MPa)",
                    );
                }
            }
            Supply::LoadSensing(ls) => {
                self.positive(
                    &ls.margin,
                    "hydraulics.supply.load_sensing.margin",
                    "load-sensing margin",
                    false,
                );
                if self.positive(
                    &ls.max_pressure,
                    "hydraulics.supply.load_sensing.max_pressure",
                    "maximum pressure",
                    false,
                ) && ls.max_pressure.si <= tank.si + ls.margin.si
                {
                    self.err(
                        "hydraulics.supply.load_sensing.max_pressure",
                        ls.max_pressure.loc,
                        "maximum pressure is not above tank + margin",
                        "the relief setting must exceed tank pressure plus the margin",
                    );
                }
            }
        }
        if self.positive(
            &h.bulk_modulus,
            "hydraulics.bulk_modulus",
            "bulk modulus",
            false,
        ) && !(0.2e9..=2.2e9).contains(&h.bulk_modulus.si)
        {
            self.warn(
                "hydraulics.bulk_modulus",
                h.bulk_modulus.loc,
                format!(
                    "bulk modulus {:.2} GPa is outside 0.2–2.2 GPa",
                    h.bulk_modulus.si / 1e9
                ),
                "effective β of mineral oil with hoses is about 0.7–1.4 GPa; check the unit",
            );
        }
        self.valve(&h.valves, "hydraulics.valves");
    }

    // --------------------------------------------------------------- friction

    fn friction(&mut self, spec: &Spec) {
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

    fn sensors(&mut self, spec: &Spec, joints: &[Joint]) {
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

    // ------------------------------------------------------------ uncertainty

    fn bound<K: QuantityKind>(
        &mut self,
        b: &Option<Bound<K>>,
        model: Option<f64>,
        p: &str,
        what: &str,
        kind: JointKind,
        nonneg: bool,
    ) {
        let Some(b) = b else { return };
        for q in [Some(&b.min), b.nominal.as_ref(), Some(&b.max)]
            .into_iter()
            .flatten()
        {
            if K::ACCEPTS.len() == 2 {
                self.joint_unit(q, kind, p);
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

    fn uncertainty(&mut self, spec: &Spec) {
        let u = &spec.uncertainty;
        let beta = spec.hydraulics.bulk_modulus.si;
        for (name, b) in u.joints.iter() {
            let p = format!("uncertainty.joints.{}", name.value);
            let Some((_, kind)) = self.joint_ref(name, &p) else {
                continue;
            };
            let friction = spec.friction.get(&name.value);
            let lugre = match friction {
                Some(Friction::Lugre(l)) => Some(l),
                _ => None,
            };
            let cv = match friction {
                Some(Friction::CoulombViscous(c)) => Some(c),
                _ => None,
            };
            self.bound(
                &b.sigma0,
                lugre.map(|l| l.sigma0.si),
                &format!("{p}.sigma0"),
                "σ0",
                kind,
                true,
            );
            self.bound(
                &b.sigma1,
                lugre.map(|l| l.sigma1.si),
                &format!("{p}.sigma1"),
                "σ1",
                kind,
                true,
            );
            self.bound(
                &b.sigma2,
                lugre.map(|l| l.sigma2.si),
                &format!("{p}.sigma2"),
                "σ2",
                kind,
                true,
            );
            self.bound(
                &b.coulomb,
                cv.map(|c| c.coulomb.si).or(lugre.map(|l| l.coulomb.si)),
                &format!("{p}.coulomb"),
                "Coulomb coefficient",
                kind,
                true,
            );
            self.bound(
                &b.viscous,
                cv.map(|c| c.viscous.si).or(lugre.map(|l| l.sigma2.si)),
                &format!("{p}.viscous"),
                "viscous coefficient",
                kind,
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

    // ------------------------------------------------------------- controller

    fn controller(&mut self, spec: &Spec, joints: &[Joint]) {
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
                if !matches!(spec.friction.get(&j.name.value), Some(Friction::Lugre(_))) {
                    self.warn("controller.variant", c.variant.loc, format!("c1_lugre compensates LuGre friction, but joint `{}` has no LuGre model", j.name.value), format!("add `friction.{}.lugre`, or the controller treats the joint as frictionless", j.name.value));
                }
            }
        }
        if let Some(a) = &c.adaptation {
            self.adaptation(spec, a, joints, rate);
        }
    }

    fn gain_sign<K: QuantityKind>(&mut self, q: &Q<K>, path: &str, key: &str, allow_zero: bool) {
        let bad = if allow_zero { q.si < 0.0 } else { q.si <= 0.0 };
        if bad {
            self.err(path, q.loc, format!("gain {key} = {} has the wrong sign", q.si), if allow_zero { "this gain must be ≥ 0 (0 disables the term); stability needs non-negative gains" } else { "this gain must be > 0 for the closed loop to be stable" });
        }
    }

    fn adaptation(&mut self, spec: &Spec, a: &Adaptation, joints: &[Joint], rate: f64) {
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

    // ------------------------------------------------------------ experiments

    fn experiments(&mut self, spec: &Spec, joints: &[Joint], files: &dyn FileReader) {
        for (ename, e) in spec.experiments.iter() {
            let ep = format!("experiments.{}", ename.value);
            self.positive(&e.duration, &format!("{ep}.duration"), "duration", false);
            for (jname, t) in e.joints.iter() {
                let tp = format!("{ep}.joints.{}", jname.value);
                let Some((ji, kind)) = self.joint_ref(jname, &tp) else {
                    continue;
                };
                let j = &joints[ji];
                if self.bad_limits.contains(&j.name.value) {
                    continue;
                }
                let peak = self.trajectory(t, j, kind, &tp, files);
                if let Some((v, loc)) = peak {
                    self.valve_capacity(spec, j, v, loc, &tp, kind);
                }
            }
        }
    }

    fn in_limits<K: QuantityKind>(
        &mut self,
        q: &Q<K>,
        j: &Joint,
        kind: JointKind,
        path: &str,
        what: &str,
    ) {
        self.joint_unit(q, kind, path);
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        if q.si < lo - 1e-12 || q.si > hi + 1e-12 {
            let show = |x: f64| {
                if kind == JointKind::Revolute {
                    format!("{x:.4} rad ({:.1}°)", deg(x))
                } else {
                    format!("{:.1} mm", x * 1e3)
                }
            };
            self.err(
                path,
                q.loc,
                format!(
                    "{what} {} leaves the limits of `{}` [{} … {}]",
                    show(q.si),
                    j.name.value,
                    show(lo),
                    show(hi)
                ),
                format!(
                    "keep the trajectory inside the joint limits ({})",
                    self.at_line(j.limits.loc)
                ),
            );
        }
    }

    /// Checks one trajectory; returns its peak velocity and where it was set.
    fn trajectory(
        &mut self,
        t: &Trajectory,
        j: &Joint,
        kind: JointKind,
        p: &str,
        files: &dyn FileReader,
    ) -> Option<(f64, Loc)> {
        match t {
            Trajectory::Hold(h) => {
                self.in_limits(
                    &h.position,
                    j,
                    kind,
                    &format!("{p}.hold.position"),
                    "hold position",
                );
                None
            }
            Trajectory::PointToPoint(pp) => {
                let b = format!("{p}.point_to_point");
                self.in_limits(&pp.from, j, kind, &format!("{b}.from"), "start");
                self.in_limits(&pp.to, j, kind, &format!("{b}.to"), "target");
                self.joint_unit(&pp.v_max, kind, &format!("{b}.v_max"));
                self.joint_unit(&pp.a_max, kind, &format!("{b}.a_max"));
                let v_ok = self.positive(&pp.v_max, &format!("{b}.v_max"), "v_max", false);
                self.positive(&pp.a_max, &format!("{b}.a_max"), "a_max", false);
                self.opt_positive(&pp.dwell, &format!("{b}.dwell"), "dwell", true);
                self.velocity_limit(&pp.v_max, j, &format!("{b}.v_max"));
                v_ok.then_some((pp.v_max.si, pp.v_max.loc))
            }
            Trajectory::Sine(s) => {
                let b = format!("{p}.sine");
                self.joint_unit(&s.center, kind, &format!("{b}.center"));
                self.joint_unit(&s.amplitude, kind, &format!("{b}.amplitude"));
                self.positive(&s.amplitude, &format!("{b}.amplitude"), "amplitude", true);
                let w_ok =
                    self.positive(&s.omega, &format!("{b}.omega"), "angular frequency", false);
                self.opt_positive(&s.ramp_in, &format!("{b}.ramp_in"), "ramp-in time", true);
                let a = s.amplitude.si.abs();
                let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
                if s.center.si - a < lo - 1e-12 || s.center.si + a > hi + 1e-12 {
                    let show = |x: f64| {
                        if kind == JointKind::Revolute {
                            format!("{:.1}°", deg(x))
                        } else {
                            format!("{:.1} mm", x * 1e3)
                        }
                    };
                    self.err(
                        format!("{b}.amplitude"),
                        s.amplitude.loc,
                        format!(
                            "the sine spans {} … {}, outside the limits of `{}` [{} … {}]",
                            show(s.center.si - a),
                            show(s.center.si + a),
                            j.name.value,
                            show(lo),
                            show(hi)
                        ),
                        "reduce the amplitude or move the centre",
                    );
                }
                let v = a * s.omega.si;
                if let Some(vl) = &j.velocity_limit
                    && v > vl.si
                {
                    self.err(format!("{b}.omega"), s.omega.loc, format!("peak velocity amplitude·ω = {v:.3} exceeds the velocity limit {:.3} of `{}`", vl.si, j.name.value), "lower the amplitude or the frequency");
                }
                w_ok.then_some((v, s.omega.loc))
            }
            Trajectory::Segments(seg) => {
                let b = format!("{p}.segments");
                self.in_limits(&seg.start, j, kind, &format!("{b}.start"), "start");
                let mut peak: Option<(f64, Loc)> = None;
                for (i, step) in seg.steps.iter().enumerate() {
                    let sp = format!("{b}.steps[{i}]");
                    match &step.value {
                        Segment::Move(m) => {
                            self.in_limits(&m.to, j, kind, &format!("{sp}.move.to"), "target");
                            self.joint_unit(&m.v_max, kind, &format!("{sp}.move.v_max"));
                            self.joint_unit(&m.a_max, kind, &format!("{sp}.move.a_max"));
                            if self.positive(&m.v_max, &format!("{sp}.move.v_max"), "v_max", false)
                                && peak.is_none_or(|(v, _)| m.v_max.si > v)
                            {
                                peak = Some((m.v_max.si, m.v_max.loc));
                            }
                            self.positive(&m.a_max, &format!("{sp}.move.a_max"), "a_max", false);
                            self.velocity_limit(&m.v_max, j, &format!("{sp}.move.v_max"));
                        }
                        Segment::Dwell(d) => {
                            self.positive(d, &format!("{sp}.dwell"), "dwell", true);
                        }
                    }
                }
                if seg.steps.is_empty() {
                    self.err(
                        &b,
                        seg.start.loc,
                        "no segments",
                        "add `steps:` with `move` and `dwell` entries",
                    );
                }
                peak
            }
            Trajectory::Csv(c) => self.csv_trajectory(c, j, kind, &format!("{p}.csv"), files),
        }
    }

    fn velocity_limit(&mut self, v: &Q<JointVelocity>, j: &Joint, path: &str) {
        if let Some(vl) = &j.velocity_limit
            && v.si > vl.si
        {
            self.err(
                path,
                v.loc,
                format!(
                    "v_max {} exceeds the velocity limit {} of `{}`",
                    speed(v.si, j.kind.value),
                    speed(vl.si, j.kind.value),
                    j.name.value
                ),
                "lower v_max or raise the joint's velocity_limit",
            );
        }
    }

    fn csv_trajectory(
        &mut self,
        c: &CsvTrajectory,
        j: &Joint,
        kind: JointKind,
        p: &str,
        files: &dyn FileReader,
    ) -> Option<(f64, Loc)> {
        let text = match files.read(&c.file.value) {
            Ok(t) => t,
            Err(e) => {
                self.err(
                    format!("{p}.file"),
                    c.file.loc,
                    format!("cannot read the CSV trajectory `{}`: {e}", c.file.value),
                    format!(
                        "name a readable CSV file of at most {}; the path is relative to the spec file",
                        crate::files::human_bytes(crate::files::MAX_FILE_BYTES)
                    ),
                );
                return None;
            }
        };
        let mut lines = text
            .lines()
            .filter(|l| !l.trim().is_empty() && !l.starts_with('#'));
        let header: Vec<&str> = lines
            .next()
            .unwrap_or("")
            .split(',')
            .map(str::trim)
            .collect();
        let tcol_name = c.time_column.as_deref().unwrap_or("t");
        let find = |name: &str| header.iter().position(|h| *h == name);
        let (Some(tcol), Some(qcol)) = (find(tcol_name), find(&c.column.value)) else {
            let missing = if find(tcol_name).is_none() {
                tcol_name
            } else {
                c.column.value.as_str()
            };
            self.err(
                format!("{p}.column"),
                c.column.loc,
                format!("column `{missing}` is not in `{}`", c.file.value),
                format!("the header has: {}", header.join(", ")),
            );
            return None;
        };
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        let mut prev: Option<(f64, f64)> = None;
        let mut peak = 0.0f64;
        for (n, line) in lines.enumerate() {
            let cells: Vec<&str> = line.split(',').map(str::trim).collect();
            let parse = |i: usize| {
                cells
                    .get(i)
                    .and_then(|s| s.parse::<f64>().ok())
                    .filter(|v| v.is_finite())
            };
            let (Some(t), Some(q)) = (parse(tcol), parse(qcol)) else {
                self.err(
                    format!("{p}.file"),
                    c.file.loc,
                    format!(
                        "row {} of `{}` has no numeric `{tcol_name}` and `{}`",
                        n + 2,
                        c.file.value,
                        c.column.value
                    ),
                    "every data row needs numbers in both columns",
                );
                return None;
            };
            if q < lo || q > hi {
                self.err(
                    format!("{p}.file"),
                    c.file.loc,
                    format!(
                        "row {} of `{}` has {} = {q}, outside the limits of `{}` [{lo}, {hi}]",
                        n + 2,
                        c.file.value,
                        c.column.value,
                        j.name.value
                    ),
                    "keep the trajectory inside the joint limits",
                );
                return None;
            }
            if let Some((t0, q0)) = prev {
                if t <= t0 {
                    self.err(
                        format!("{p}.file"),
                        c.file.loc,
                        format!(
                            "time does not increase at row {} of `{}`",
                            n + 2,
                            c.file.value
                        ),
                        "sort the samples by time; duplicate times are not allowed",
                    );
                    return None;
                }
                peak = peak.max(((q - q0) / (t - t0)).abs());
            }
            prev = Some((t, q));
        }
        let _ = kind;
        (peak > 0.0).then_some((peak, c.file.loc))
    }

    /// The flow a trajectory's peak velocity needs against what the valve can
    /// deliver at full opening.
    fn valve_capacity(
        &mut self,
        spec: &Spec,
        j: &Joint,
        v_peak: f64,
        loc: Loc,
        p: &str,
        kind: JointKind,
    ) {
        let Some(c) = spec
            .cylinders
            .value
            .iter()
            .find(|c| c.joint.value == j.name.value)
        else {
            return;
        };
        let geometry = resolve::geometry(c);
        let valve = resolve::valve(c, &spec.hydraulics);
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        if lo >= hi || valve.rated_drop.si <= 0.0 || geometry.bore <= 0.0 {
            return;
        }
        let mounting = resolve::mounting(&c.mounting.value);
        let s = sweep(&mounting, lo, hi, RANGE_SAMPLES);
        let j_max = s.jacobian_min.abs().max(s.jacobian_max.abs());
        let assembles = (0..RANGE_SAMPLES).all(|k| {
            mounting.four_bar_assembles(lo + (hi - lo) * k as f64 / (RANGE_SAMPLES - 1) as f64)
        });
        // A mounting that is already reported broken gives no meaningful flow.
        if !assembles || !j_max.is_finite() {
            return;
        }
        let needed = geometry.head_area() * j_max * v_peak;
        let supply = resolve::supply_pressure(&spec.hydraulics);
        let drop = (supply - spec.hydraulics.tank.si).max(0.0);
        let k =
            hydrac_core::hydraulics::orifice_coefficient(valve.rated_flow.si, valve.rated_drop.si);
        let saturation = valve.saturation.map_or(1.0, |s| s.si);
        let best = saturation * k * drop.sqrt();
        let typical = saturation * k * (drop / 2.0).sqrt();
        let lpm = |q: f64| q * 60_000.0;
        let unit = if kind == JointKind::Revolute {
            "rad/s"
        } else {
            "m/s"
        };
        if needed > best {
            self.err(p, loc, format!("`{}` needs {:.1} L/min at {v_peak:.3} {unit}, but its valve delivers at most {:.1} L/min with the whole supply drop across one edge", j.name.value, lpm(needed), lpm(best)), format!("lower the trajectory's peak velocity below {:.3} {unit}, or choose a larger valve (rated {:.1} L/min at {:.0} bar now)", v_peak * best / needed, lpm(valve.rated_flow.si), valve.rated_drop.si / 1e5));
        } else if needed > typical {
            self.warn(p, loc, format!("`{}` needs {:.1} L/min at {v_peak:.3} {unit}; with half the supply drop across the metering edge the valve delivers {:.1} L/min", j.name.value, lpm(needed), lpm(typical)), "the valve will saturate under load; tracking errors grow at peak velocity");
        }
    }

    // -------------------------------------------------------------------- rig

    fn rig(
        &mut self,
        spec: &Spec,
        rig: &Rig,
        joints: &[Joint],
        sources: &mut Sources,
        files: &dyn FileReader,
    ) {
        let iface = &rig.interface;
        if iface.value.is_empty() || iface.value.len() > 15 || iface.value.contains(['/', ' ']) {
            self.err(
                "rig.interface",
                iface.loc,
                format!("`{}` is not a valid network interface name", iface.value),
                "Linux interface names have 1–15 characters without `/` or spaces, e.g. can0",
            );
        }
        let period = 1.0 / spec.control.rate.si.max(1e-9);
        if self.positive(
            &rig.sensor_timeout,
            "rig.sensor_timeout",
            "sensor timeout",
            false,
        ) && rig.sensor_timeout.si < period
        {
            self.err(
                "rig.sensor_timeout",
                rig.sensor_timeout.loc,
                format!(
                    "sensor timeout {:.2} ms is shorter than one control period {:.2} ms",
                    rig.sensor_timeout.si * 1e3,
                    period * 1e3
                ),
                "every period would see stale sensors; use 2–5 periods",
            );
        }
        let supply = resolve::supply_pressure(&spec.hydraulics);
        if self.positive(
            &rig.limits.max_pressure,
            "rig.limits.max_pressure",
            "pressure limit",
            false,
        ) && rig.limits.max_pressure.si < supply
        {
            self.warn(
                "rig.limits.max_pressure",
                rig.limits.max_pressure.loc,
                format!(
                    "pressure limit {:.1} MPa is below the supply {:.1} MPa",
                    rig.limits.max_pressure.si / 1e6,
                    supply / 1e6
                ),
                "a chamber can reach supply pressure in normal operation; the rig would trip",
            );
        }
        if let Some(m) = &rig.limits.joint_margin {
            self.positive(m, "rig.limits.joint_margin", "joint margin", true);
        }
        match (&rig.frames, &rig.dbc) {
            (Some(frames), None) => self.frames(frames, joints),
            (None, Some(dbc)) => self.dbc(dbc, joints, sources, files),
            (Some(_), Some(dbc)) => self.err(
                "rig.dbc",
                dbc.file.loc,
                "both `frames` and `dbc` are given",
                "describe the CAN map once: inline `frames` or a DBC file",
            ),
            (None, None) => self.err(
                "rig",
                iface.loc,
                "the rig has no CAN map",
                "add `frames:` or `dbc: { file: ..., bindings: ... }`",
            ),
        }
    }

    fn binding(
        &mut self,
        b: &crate::Located<String>,
        path: &str,
        direction: Option<Direction>,
    ) -> Option<Binding> {
        let parsed = parse_binding(&b.value);
        let Some(binding) = parsed else {
            self.err(path, b.loc, format!("`{}` is not a rig quantity", b.value), "write `<joint>.position`, `<joint>.head_pressure`, `<joint>.rod_pressure`, `<joint>.head_valve`, `<joint>.rod_valve`, `operator.stop` or `rig.heartbeat`");
            return None;
        };
        if let Some(joint) = &binding.joint {
            let name = crate::Located {
                value: joint.clone(),
                loc: b.loc,
            };
            self.joint_ref(&name, path)?;
        }
        if let Some(d) = direction
            && d != binding.direction()
        {
            let (want, got) = match binding.direction() {
                Direction::Rx => ("an `rx` (sensor) frame", "tx"),
                Direction::Tx => ("a `tx` (command) frame", "rx"),
            };
            self.err(
                path,
                b.loc,
                format!("`{}` belongs in {want}, but this frame is `{got}`", b.value),
                "sensors come from the rig (rx); valve commands go to it (tx)",
            );
        }
        Some(binding)
    }

    fn required_bindings(&mut self, bound: &[Binding], joints: &[Joint], loc: Loc, path: &str) {
        for j in joints.iter().filter(|j| j.actuated) {
            for q in [
                "position",
                "head_pressure",
                "rod_pressure",
                "head_valve",
                "rod_valve",
            ] {
                if !bound
                    .iter()
                    .any(|b| b.joint.as_deref() == Some(&j.name.value) && b.quantity == q)
                {
                    self.err(path, loc, format!("no signal carries `{}.{q}`", j.name.value), "the controller needs every joint's position and pressures and commands both valves");
                }
            }
        }
    }

    fn frames(&mut self, frames: &[Frame], joints: &[Joint]) {
        let mut names: HashMap<&str, usize> = HashMap::new();
        let mut ids: HashMap<(u32, bool), usize> = HashMap::new();
        let mut bound: Vec<Binding> = Vec::new();
        let mut bound_at: HashMap<String, u32> = HashMap::new();
        for (fi, f) in frames.iter().enumerate() {
            let fp = format!("rig.frames[{fi}]");
            if let Some(first) = names.insert(&f.name.value, fi) {
                self.err(
                    format!("{fp}.name"),
                    f.name.loc,
                    format!("duplicate frame name `{}`", f.name.value),
                    format!("frame {first} already uses it"),
                );
            }
            let max_id = if f.extended { 0x1FFF_FFFF } else { 0x7FF };
            if f.id.value > max_id {
                self.err(
                    format!("{fp}.id"),
                    f.id.loc,
                    format!(
                        "id {:#X} does not fit {} bits",
                        f.id.value,
                        if f.extended { 29 } else { 11 }
                    ),
                    if f.extended {
                        "extended ids are at most 0x1FFFFFFF".to_string()
                    } else {
                        "standard ids are at most 0x7FF; set `extended: true` for 29-bit ids"
                            .to_string()
                    },
                );
            } else if let Some(first) = ids.insert((f.id.value, f.extended), fi) {
                self.err(
                    format!("{fp}.id"),
                    f.id.loc,
                    format!(
                        "id {:#X} is used by frame `{}` too",
                        f.id.value, frames[first].name.value
                    ),
                    "every frame needs its own identifier",
                );
            }
            let dlc = f.dlc.as_ref().map_or(8, |d| d.value);
            if dlc > 8 {
                if let Some(d) = &f.dlc {
                    self.err(
                        format!("{fp}.dlc"),
                        d.loc,
                        format!("DLC {dlc} exceeds 8 bytes"),
                        "classic CAN frames carry 0–8 bytes",
                    );
                }
                continue;
            }
            let mut used = [false; 64];
            for (si, s) in f.signals.iter().enumerate() {
                let sp = format!("{fp}.signals[{si}]");
                if let Some(b) = self.binding(&s.binds, &format!("{sp}.binds"), Some(f.direction)) {
                    let key = b.to_string();
                    if let Some(line) = bound_at.insert(key.clone(), s.binds.loc.line) {
                        self.err(
                            format!("{sp}.binds"),
                            s.binds.loc,
                            format!("`{key}` is already carried by a signal at line {line}"),
                            "bind each quantity to one signal",
                        );
                    }
                    bound.push(b);
                }
                if s.scale == Some(0.0) {
                    self.err(
                        format!("{sp}.scale"),
                        s.binds.loc,
                        "scale is zero",
                        "physical = raw·scale + offset; a zero scale loses the value",
                    );
                }
                let len = s.length.value;
                if len == 0 || len > 64 {
                    self.err(
                        format!("{sp}.length"),
                        s.length.loc,
                        format!("signal length {len} bits is outside 1..=64"),
                        "give the signal's width in bits",
                    );
                    continue;
                }
                let (scale, offset) = (s.scale.unwrap_or(1.0), s.offset.unwrap_or(0.0));
                if !integer_survives_f64(len, scale, offset) {
                    self.warn(
                        format!("{sp}.length"),
                        s.length.loc,
                        format!(
                            "a {len}-bit integer signal with scale {scale:?} and offset {offset:?} \
                             does not survive the f64 round trip exactly: raw counts above 2^50 \
                             can come back one count off"
                        ),
                        "use at most 50 bits, or scale 1 and offset 0 with at most 53 bits",
                    );
                }
                let order = s.byte_order.unwrap_or(ByteOrder::LittleEndian);
                match signal_bits(s.start_bit.value, len, order, dlc) {
                    Err(why) => self.err(format!("{sp}.start_bit"), s.start_bit.loc, format!("signal does not fit the {dlc}-byte frame: {why}"), "check start_bit, length and byte_order (DBC convention: big-endian start bit is the MSB)"),
                    Ok(bits) => {
                        if let Some(b) = bits.iter().find(|b| used[**b as usize]) {
                            self.err(format!("{sp}.start_bit"), s.start_bit.loc, format!("signal overlaps another signal at bit {b}"), "signals of one frame must not share bits");
                        }
                        for b in bits {
                            used[b as usize] = true;
                        }
                    }
                }
            }
        }
        let loc = frames.first().map(|f| f.name.loc).unwrap_or_default();
        self.required_bindings(&bound, joints, loc, "rig.frames");
    }

    fn dbc(
        &mut self,
        dbc: &DbcMap,
        joints: &[Joint],
        sources: &mut Sources,
        files: &dyn FileReader,
    ) {
        let text = match files.read(&dbc.file.value) {
            Ok(t) => t,
            Err(e) => {
                self.err(
                    "rig.dbc.file",
                    dbc.file.loc,
                    format!("cannot read the DBC file `{}`: {e}", dbc.file.value),
                    format!(
                        "name a readable DBC file of at most {}; the path is relative to the spec file",
                        crate::files::human_bytes(crate::files::MAX_FILE_BYTES)
                    ),
                );
                return;
            }
        };
        let source = sources.add(dbc.file.value.clone(), text.clone());
        let parsed = match can_dbc::Dbc::try_from(text.as_str()) {
            Ok(d) => d,
            Err(e) => {
                let loc = match &e {
                    can_dbc::DbcError::Pest(p) => {
                        let (line, col) = match p.line_col {
                            pest_position::Pos(pos) | pest_position::Span(pos, _) => pos,
                        };
                        Loc::at_line_col(&text, line, col, source)
                    }
                    _ => Loc {
                        source,
                        ..dbc.file.loc
                    },
                };
                let first = match &e {
                    can_dbc::DbcError::Pest(p) => p.variant.message().to_string(),
                    other => other.to_string(),
                };
                self.err("rig.dbc.file", loc, format!("`{}` is not a valid DBC file: {first}", dbc.file.value), "fix the DBC syntax (BO_ <id> <name>: <size> <node>, SG_ <name> : <start>|<len>@<order><sign> (<factor>,<offset>) ...)");
                return;
            }
        };
        let mut ids: HashMap<u32, &str> = HashMap::new();
        for m in &parsed.messages {
            if let Some(first) = ids.insert(m.id.raw(), &m.name) {
                self.err(
                    "rig.dbc.file",
                    Loc {
                        source,
                        ..dbc.file.loc
                    },
                    format!(
                        "messages `{first}` and `{}` share id {:#X}",
                        m.name,
                        m.id.raw() & 0x1FFF_FFFF
                    ),
                    "every frame needs its own identifier",
                );
            }
        }
        let mut bound = Vec::new();
        for (q, target) in dbc.bindings.iter() {
            let p = format!("rig.dbc.bindings.{}", q.value);
            if let Some(b) = self.binding(q, &p, None) {
                bound.push(b);
            }
            let found = target.value.split_once('.').and_then(|(m, s)| {
                let msg = parsed.messages.iter().find(|x| x.name == m)?;
                Some((msg, msg.signals.iter().find(|x| x.name == s)?))
            });
            match found {
                Some((msg, sig)) => {
                    let order = match sig.byte_order {
                        can_dbc::ByteOrder::LittleEndian => ByteOrder::LittleEndian,
                        can_dbc::ByteOrder::BigEndian => ByteOrder::BigEndian,
                    };
                    let fits = u16::try_from(sig.start_bit)
                        .ok()
                        .zip(u16::try_from(sig.size).ok())
                        .zip(u8::try_from(msg.size).ok().filter(|s| *s <= 8));
                    let result = match fits {
                        Some(((start, len), dlc)) if (1..=64).contains(&len) => {
                            signal_bits(start, len, order, dlc).map(|_| ())
                        }
                        _ => Err(format!(
                            "start {} length {} in a {}-byte message",
                            sig.start_bit, sig.size, msg.size
                        )),
                    };
                    if let Err(why) = result {
                        self.err(
                            &p,
                            target.loc,
                            format!(
                                "DBC signal `{}` does not fit message `{}`: {why}",
                                sig.name, msg.name
                            ),
                            "fix the signal layout in the DBC file",
                        );
                    }
                }
                None => {
                    let all: Vec<String> = parsed
                        .messages
                        .iter()
                        .flat_map(|m| {
                            m.signals
                                .iter()
                                .map(move |s| format!("{}.{}", m.name, s.name))
                        })
                        .collect();
                    let hint = match did_you_mean(&target.value, all.iter().map(String::as_str)) {
                        Some(s) => format!("did you mean `{s}`?"),
                        None => format!("write `Message.Signal` as named in `{}`", dbc.file.value),
                    };
                    self.err(
                        &p,
                        target.loc,
                        format!("`{}` is not a signal of `{}`", target.value, dbc.file.value),
                        hint,
                    );
                }
            }
        }
        self.required_bindings(&bound, joints, dbc.file.loc, "rig.dbc.bindings");
    }
}

/// A rig quantity a CAN signal carries.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Binding {
    /// The joint, for per-joint quantities.
    pub joint: Option<String>,
    /// `position`, `head_pressure`, `rod_pressure`, `head_valve`, `rod_valve`, `stop`, `heartbeat`.
    pub quantity: &'static str,
}

impl Binding {
    /// Which way the quantity travels.
    pub fn direction(&self) -> Direction {
        match self.quantity {
            "head_valve" | "rod_valve" | "heartbeat" => Direction::Tx,
            _ => Direction::Rx,
        }
    }
}

impl std::fmt::Display for Binding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.joint {
            Some(j) => write!(f, "{j}.{}", self.quantity),
            None if self.quantity == "stop" => f.write_str("operator.stop"),
            None => f.write_str("rig.heartbeat"),
        }
    }
}

/// Parses `<joint>.<quantity>`, `operator.stop` or `rig.heartbeat`.
pub fn parse_binding(s: &str) -> Option<Binding> {
    match s {
        "operator.stop" => {
            return Some(Binding {
                joint: None,
                quantity: "stop",
            });
        }
        "rig.heartbeat" => {
            return Some(Binding {
                joint: None,
                quantity: "heartbeat",
            });
        }
        _ => {}
    }
    let (joint, q) = s.split_once('.')?;
    let quantity = [
        "position",
        "head_pressure",
        "rod_pressure",
        "head_valve",
        "rod_valve",
    ]
    .into_iter()
    .find(|k| *k == q)?;
    Some(Binding {
        joint: Some(joint.to_string()),
        quantity,
    })
}

/// Bit positions (0 = LSB of byte 0) a signal occupies, DBC conventions:
/// little-endian start bit is the LSB; big-endian start bit is the MSB in
/// the sawtooth numbering.
pub fn signal_bits(start: u16, length: u16, order: ByteOrder, dlc: u8) -> Result<Vec<u16>, String> {
    let size = u16::from(dlc) * 8;
    let mut bits = Vec::with_capacity(length as usize);
    match order {
        ByteOrder::LittleEndian => {
            let end = u32::from(start) + u32::from(length);
            if end > u32::from(size) {
                return Err(format!("bits {start}..{} exceed {size}", end - 1));
            }
            bits.extend(start..start + length);
        }
        ByteOrder::BigEndian => {
            let mut pos = i32::from(start);
            for _ in 0..length {
                if pos < 0 || pos >= i32::from(size) {
                    return Err(format!(
                        "big-endian signal from bit {start} runs past byte {}",
                        dlc.max(1) - 1
                    ));
                }
                bits.push(pos as u16);
                pos = if pos % 8 == 0 { pos + 15 } else { pos - 1 };
            }
        }
    }
    Ok(bits)
}

/// Highest control rate accepted (Hz): no valve or CAN bus follows a
/// faster loop, and simulations step at this rate.
pub const MAX_CONTROL_RATE: f64 = 20_000.0;

/// A joint position with few digits in the unit people write: degrees for
/// a revolute joint, mm for a prismatic one.
fn joint_position(si: f64, kind: JointKind) -> String {
    match kind {
        JointKind::Revolute => format!("{} deg", round_sig(si.to_degrees())),
        JointKind::Prismatic => format!("{} mm", round_sig(si * 1000.0)),
    }
}

/// A frequency with few digits in Hz or kHz: `300 Hz`, `1000 kHz`.
fn frequency(hz: f64) -> String {
    if hz >= 1000.0 {
        format!("{} kHz", round_sig(hz / 1000.0))
    } else {
        format!("{} Hz", round_sig(hz))
    }
}

/// `v` with at most 4 significant digits, without trailing zeros.
fn round_sig(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (4 - 1 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn valid_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn valid_name(s: &str) -> bool {
    let mut chars = s.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// A joint velocity with its unit.
fn speed(v: f64, kind: JointKind) -> String {
    match kind {
        JointKind::Revolute => format!("{v:.3} rad/s ({:.1}°/s)", v.to_degrees()),
        JointKind::Prismatic => format!("{:.1} mm/s", v * 1e3),
    }
}

/// The spec spelling of a variant.
pub fn variant_name(v: Variant) -> &'static str {
    match v {
        Variant::C1Lugre => "c1_lugre",
        Variant::C2CoulombViscous => "c2_coulomb_viscous",
        Variant::CoupledValve => "coupled_valve",
        Variant::Pid => "pid",
    }
}

#[allow(dead_code)]
fn dimension_is(q: Option<Dimension>, d: Dimension) -> bool {
    q == Some(d)
}

use pest::error::LineColLocation as pest_position;

/// Whether every raw count of a `len`-bit integer signal decodes to an f64
/// (`raw·scale + offset`) that encodes back (`round((v − offset)/scale)`)
/// to the same count. The two roundings err by about
/// (3·|raw| + |offset/scale|)·2⁻⁵³, below ½ for |raw| < 2⁵⁰; with scale 1
/// and offset 0 every count up to 2⁵³ is exact.
fn integer_survives_f64(len: u16, scale: f64, offset: f64) -> bool {
    len <= 50 || (scale == 1.0 && offset == 0.0 && len <= 53)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_endian_bits_follow_dbc_sawtooth() {
        // A 16-bit Motorola signal starting at bit 7 covers byte 0 then byte 1.
        let bits = signal_bits(7, 16, ByteOrder::BigEndian, 8).unwrap();
        assert_eq!(&bits[..8], &[7, 6, 5, 4, 3, 2, 1, 0]);
        assert_eq!(&bits[8..], &[15, 14, 13, 12, 11, 10, 9, 8]);
        assert!(signal_bits(7, 16, ByteOrder::BigEndian, 1).is_err());
        assert!(signal_bits(56, 8, ByteOrder::LittleEndian, 8).is_ok());
        assert!(signal_bits(57, 8, ByteOrder::LittleEndian, 8).is_err());
    }

    #[test]
    fn bindings_parse() {
        assert_eq!(
            parse_binding("boom.head_pressure").unwrap().direction(),
            Direction::Rx
        );
        assert_eq!(
            parse_binding("boom.rod_valve").unwrap().direction(),
            Direction::Tx
        );
        assert!(parse_binding("boom.speed").is_none());
        assert_eq!(
            parse_binding("operator.stop").unwrap().to_string(),
            "operator.stop"
        );
    }
}
