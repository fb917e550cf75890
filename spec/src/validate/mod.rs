//! Engineering validation: every rule an engineer could get wrong, all
//! findings at once, each located and with a hint.
//!
//! The rules run on the typed [`Spec`] after the structural pass. Physics
//! (cylinder length, J_h, areas) comes from hydrac-core; nothing here
//! re-derives kinematics.

use std::collections::HashMap;

use hydrac_core::friction::FrictionSite;
use hydrac_core::{Mounting, sweep};

use crate::can_map::{Binding, parse_binding, signal_bits};
use crate::diag::{Diagnostic, Diagnostics, Sources};
use crate::located::{JointVelocity, Loc, Located, Q, QuantityKind};
use crate::resolve;
use crate::schema::*;
use crate::structure::did_you_mean;
use crate::units::Dimension;
use crate::{Checked, FileReader};

mod controller;
mod cylinders;
mod experiments;
mod friction;
mod hydraulics;
mod joints;
mod rig;
mod rules;
mod uncertainty;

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
    validate_with(spec, sources, files, Validator::default())
}

/// [`validate`] for designing mounts (`hydrac mount`): a mount that misses
/// the stroke is a warning, not an error, so the spec whose mount is to be
/// redesigned can be read.
pub fn validate_for_mount_design(
    spec: Spec,
    sources: &mut Sources,
    files: &dyn FileReader,
) -> Result<Checked, Diagnostics> {
    let v = Validator {
        stroke_reach_warns: true,
        ..Validator::default()
    };
    validate_with(spec, sources, files, v)
}

fn validate_with(
    spec: Spec,
    sources: &mut Sources,
    files: &dyn FileReader,
    mut v: Validator,
) -> Result<Checked, Diagnostics> {
    let tree = TreeSource {
        joints: spec.joints.as_ref(),
        urdf: spec.urdf.as_ref(),
        name_loc: spec.name.loc,
    };
    let joints = v.resolve_joints(tree, sources, files);
    if let Some(joints) = &joints {
        v.index_joints(joints);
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

/// Where a spec's kinematic tree comes from: `joints` or `urdf` (one of
/// them), and where to report that neither is given.
#[derive(Clone, Copy)]
pub(crate) struct TreeSource<'a> {
    pub(crate) joints: Option<&'a Located<Vec<Joint>>>,
    pub(crate) urdf: Option<&'a UrdfSource>,
    pub(crate) name_loc: Loc,
}

/// Validates a spec of the dynamics alone: its name, the kinematic tree
/// (`joints` or a URDF, in topological order) and every joint and link
/// rule of a full spec; returns the resolved joints and the warnings.
pub fn validate_dynamics(
    spec: &DynamicsSpec,
    sources: &mut Sources,
    files: &dyn FileReader,
) -> Result<(Vec<Joint>, Diagnostics), Diagnostics> {
    let mut v = Validator::default();
    let tree = TreeSource {
        joints: spec.joints.as_ref(),
        urdf: spec.urdf.as_ref(),
        name_loc: spec.name.loc,
    };
    let joints = v.resolve_joints(tree, sources, files);
    if let Some(joints) = &joints {
        v.index_joints(joints);
        v.name(&spec.name);
        v.source_names = sources.files.iter().map(|f| f.0.clone()).collect();
        for (i, j) in joints.iter().enumerate() {
            v.joint(i, j);
        }
    }
    let mut diags = Diagnostics { items: v.out };
    diags.sort();
    match joints {
        Some(joints) if !diags.has_errors() => Ok((joints, diags)),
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
    /// A mount that misses the stroke warns instead of failing (mount design).
    stroke_reach_warns: bool,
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
    /// Indexes the resolved joints by name (topological index, kind).
    fn index_joints(&mut self, joints: &[Joint]) {
        self.index = joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.value.clone(), (i, j.kind.value)))
            .collect();
    }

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

    /// A mount that misses the stroke: an error, or a warning while
    /// designing mounts.
    fn stroke_reach(
        &mut self,
        path: impl Into<String>,
        loc: Loc,
        msg: impl Into<String>,
        hint: impl Into<String>,
    ) {
        if self.stroke_reach_warns {
            self.warn(path, loc, msg, hint);
        } else {
            self.err(path, loc, msg, hint);
        }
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
        self.element_unit(q, Element::Joint(kind), path);
    }

    /// The unit of a quantity that is per joint or per cylinder (friction):
    /// angular for a revolute joint, linear for a prismatic joint or a
    /// cylinder.
    fn element_unit<K: QuantityKind>(&mut self, q: &Q<K>, element: Element, path: &str) {
        let Some(dim) = q.written_dim else { return };
        let (want, what) = match element {
            Element::Joint(JointKind::Revolute) => (K::ACCEPTS[0], "a revolute joint"),
            Element::Joint(JointKind::Prismatic) => {
                (K::ACCEPTS[K::ACCEPTS.len() - 1], "a prismatic joint")
            }
            Element::Cylinder => (K::ACCEPTS[K::ACCEPTS.len() - 1], "friction at a cylinder"),
        };
        if dim != want {
            self.err(
                path,
                q.loc,
                format!(
                    "{what} needs {} here, but the unit is {}",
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

/// What a per-joint quantity belongs to, which sets its accepted units.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Element {
    /// The joint itself.
    Joint(JointKind),
    /// The joint's cylinder (friction given per cylinder).
    Cylinder,
}

impl From<JointKind> for Element {
    fn from(kind: JointKind) -> Self {
        Element::Joint(kind)
    }
}
