//! Reading the kinematic tree and link inertias from a URDF file.
//!
//! A spec may name a URDF (`urdf: { file: arm.urdf, passive: [...] }`) instead
//! of listing `joints`; this module turns the URDF into the same
//! [`schema::Joint`] list the YAML would give, with every value located in the
//! URDF (its own entry in [`Sources`]) so diagnostics point at the XML.
//! The XML is read with `roxmltree` rather than `urdf-rs`, because `urdf-rs`
//! discards source positions and every problem here must be located.
//!
//! What is read:
//!
//! - `<joint type="revolute|continuous|prismatic|fixed">` with `<parent link>`,
//!   `<child link>`, `<origin xyz rpy>`, `<axis xyz>` (default `1 0 0`) and
//!   `<limit lower upper velocity>`. Other joint children (`dynamics`,
//!   `mimic`, `safety_controller`, `calibration`) and top-level elements other
//!   than `<link>` and `<joint>` (`material`, `transmission`, `gazebo`, ...)
//!   are ignored.
//! - `<link>` with `<inertial><origin xyz rpy/><mass value/><inertia ixx ixy
//!   ixz iyy iyz izz/></inertial>`; visual and collision geometry is ignored.
//!
//! How it is converted:
//!
//! - Every non-fixed joint becomes one [`schema::Joint`], in depth-first order
//!   from the root link (parents before children). Its `parent` is the nearest
//!   non-fixed ancestor joint, or `None` when the chain reaches the root link.
//! - `continuous` joints become `revolute` joints with limits −π..π (located at
//!   the `type` attribute); a `<limit>` is then optional and only its
//!   `velocity` is used. `revolute` and `prismatic` joints need a `<limit>`
//!   with `lower` and `upper`.
//! - Fixed joints are folded away: a moving joint's `origin` is its own
//!   origin composed with the fixed joints between the parent moving joint's
//!   child link (or the root link) and it, and a moving joint's link carries
//!   the mass properties of its child link merged with every link attached to
//!   it through fixed joints (mass-weighted centre of mass, inertia tensors
//!   rotated into the link frame, I = R·I·Rᵀ, and moved to the combined centre
//!   of mass by the parallel-axis theorem). Links fixed to the root link are
//!   part of the base and contribute nothing.
//! - Rotations follow URDF: `rpy` is fixed-axis roll–pitch–yaw,
//!   R = Rz(yaw)·Ry(pitch)·Rx(roll). Values are bare SI numbers, so every
//!   [`Q`] built here has `written_dim: None`.
//! - `velocity_limit` comes from `<limit velocity>` when it is positive;
//!   `actuated` is false exactly for the joints named in `passive`.
//!
//! Range checks (lower < upper, positive mass, a physical inertia tensor) are
//! left to validation; this module reports what makes the file unreadable as
//! a kinematic tree, all at once, each with a hint.

use std::collections::HashMap;
use std::f64::consts::PI;

use roxmltree::{Attribute, Document, Node, ParsingOptions};

use crate::diag::Diagnostic;
use crate::located::{Loc, Located, Q};
use crate::schema::{self, Joint, JointKind, UrdfSource};
use crate::structure::did_you_mean;
use crate::{FileReader, Sources};

/// Reads the URDF named by `source`, adds it to `sources` (so diagnostics can
/// show its lines), and converts it to joints.
///
/// A file that cannot be read is reported at `source.file` in the spec;
/// `passive` entries that are not moving joints of the URDF are reported at
/// the entry in the spec.
pub fn load(
    source: &UrdfSource,
    sources: &mut Sources,
    files: &dyn FileReader,
) -> Result<Vec<Joint>, Vec<Diagnostic>> {
    let path = &source.file.value;
    let text = match files.read(path) {
        Ok(text) => text,
        Err(e) => {
            return Err(vec![
                Diagnostic::error(
                    "urdf.file",
                    source.file.loc,
                    format!("cannot read the URDF file `{path}`: {e}"),
                )
                .hint(format!(
                    "name a readable URDF file of at most {}; the path is relative to the spec file",
                    crate::files::human_bytes(crate::files::MAX_FILE_BYTES)
                )),
            ]);
        }
    };
    let index = sources.add(path.clone(), text);
    let mut passive: Vec<Passive> = source
        .passive
        .iter()
        .enumerate()
        .map(|(i, p)| Passive {
            name: &p.value,
            loc: p.loc,
            path: format!("urdf.passive[{i}]"),
        })
        .collect();
    passive.extend(
        source
            .joints
            .iter()
            .filter(|(_, j)| j.passive.as_ref().is_some_and(|p| p.value))
            .map(|(name, _)| Passive {
                name: &name.value,
                loc: name.loc,
                path: format!("urdf.joints.{}", name.value),
            }),
    );
    let mut joints = convert(&sources.files[index].1, index, &passive)?;
    narrow_limits(source, &mut joints)?;
    Ok(joints)
}

/// Applies `urdf.joints.<name>.limits`: each must name a moving joint of
/// the URDF (did-you-mean otherwise) and lie inside its URDF limits; the
/// joint then carries the spec's limits (located in the spec).
fn narrow_limits(source: &UrdfSource, joints: &mut [Joint]) -> Result<(), Vec<Diagnostic>> {
    let mut errors = Vec::new();
    for (name, settings) in source.joints.iter() {
        let path = format!("urdf.joints.{}", name.value);
        let Some(j) = joints.iter_mut().find(|j| j.name.value == name.value) else {
            // Passive entries were checked (with did-you-mean) by `convert`.
            if !settings.passive.as_ref().is_some_and(|p| p.value) {
                let mut hint =
                    "name a moving (revolute, continuous, prismatic) joint of the URDF".to_string();
                let names: Vec<String> = joints.iter().map(|j| j.name.value.clone()).collect();
                if let Some(s) = did_you_mean(&name.value, names.iter().map(String::as_str)) {
                    hint = format!("did you mean `{s}`? {hint}");
                }
                errors.push(
                    Diagnostic::error(
                        &path,
                        name.loc,
                        format!("the URDF has no moving joint `{}`", name.value),
                    )
                    .hint(hint),
                );
            }
            continue;
        };
        let Some(limits) = &settings.limits else {
            continue;
        };
        let [lo, hi] = [j.limits.value[0].si, j.limits.value[1].si];
        let [new_lo, new_hi] = [limits.value[0].si, limits.value[1].si];
        let tol = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
        if new_lo < lo - tol || new_hi > hi + tol {
            let show = |x: f64| match j.kind.value {
                JointKind::Revolute => format!("{:.1} deg", x.to_degrees()),
                JointKind::Prismatic => format!("{:.1} mm", x * 1e3),
            };
            errors.push(
                Diagnostic::error(
                    format!("{path}.limits"),
                    limits.loc,
                    format!(
                        "[{}, {}] is outside the URDF's limits of `{}` [{}, {}]",
                        show(new_lo),
                        show(new_hi),
                        name.value,
                        show(lo),
                        show(hi)
                    ),
                )
                .hint("`limits` here can only narrow the URDF joint's range; widen the URDF's `<limit>` instead"),
            );
            continue;
        }
        j.limits = limits.clone();
    }
    if errors.is_empty() {
        Ok(())
    } else {
        Err(errors)
    }
}

/// The same from URDF text already registered as sources index
/// `source_index` (used by tests).
///
/// `passive` names joints without a cylinder; names that are not moving
/// joints of the URDF are reported without a location.
pub fn joints_from_urdf(
    text: &str,
    source_index: usize,
    passive: &[String],
) -> Result<Vec<Joint>, Vec<Diagnostic>> {
    let passive: Vec<Passive> = passive
        .iter()
        .enumerate()
        .map(|(i, p)| Passive {
            name: p,
            loc: Loc::default(),
            path: format!("urdf.passive[{i}]"),
        })
        .collect();
    convert(text, source_index, &passive)
}

/// A `passive` entry with where it was written in the spec.
struct Passive<'a> {
    name: &'a str,
    loc: Loc,
    path: String,
}

// ---------------------------------------------------------------------------
// Raw URDF data, with locations.

/// Numbers of one attribute, each with the location of its token.
#[derive(Clone, Copy)]
struct Nums<const N: usize> {
    v: [f64; N],
    locs: [Loc; N],
    /// The whole attribute value.
    loc: Loc,
}

/// An `<origin>` element (or its absence).
#[derive(Clone, Copy, Default)]
struct Pose {
    xyz: Option<Nums<3>>,
    rpy: Option<Nums<3>>,
    /// The `<origin>` element, when written.
    loc: Option<Loc>,
}

impl Pose {
    fn tf(&self) -> Tf {
        let p = self.xyz.map_or([0.0; 3], |n| n.v);
        let rpy = self.rpy.map_or([0.0; 3], |n| n.v);
        Tf {
            r: rpy_to_matrix(rpy),
            p,
        }
    }

    fn has_rotation(&self) -> bool {
        self.rpy.is_some_and(|n| n.v.iter().any(|a| *a != 0.0))
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

struct RawLimit {
    lower: Option<(f64, Loc)>,
    upper: Option<(f64, Loc)>,
    velocity: Option<(f64, Loc)>,
    loc: Loc,
}

struct RawJoint {
    name: String,
    name_loc: Loc,
    loc: Loc,
    path: String,
    kind: Kind,
    type_loc: Loc,
    parent: usize,
    parent_loc: Loc,
    child: usize,
    child_loc: Loc,
    origin: Pose,
    axis: Option<Nums<3>>,
    limit: Option<RawLimit>,
}

struct RawInertial {
    mass: f64,
    mass_loc: Loc,
    origin: Pose,
    /// ixx, ixy, ixz, iyy, iyz, izz.
    inertia: [f64; 6],
    inertia_locs: [Loc; 6],
    inertia_loc: Loc,
    loc: Loc,
}

struct RawLink {
    name: String,
    loc: Loc,
    path: String,
    inertial: Option<RawInertial>,
    /// The `<inertial>` was malformed (already reported).
    inertial_error: bool,
}

const INERTIA_ATTRS: [&str; 6] = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];

// ---------------------------------------------------------------------------
// Reading.

/// Turns byte positions into [`Loc`]s and collects diagnostics.
struct Reader<'t> {
    text: &'t str,
    source: usize,
    line_starts: Vec<usize>,
    diags: Vec<Diagnostic>,
}

impl<'t> Reader<'t> {
    fn new(text: &'t str, source: usize) -> Self {
        let line_starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Reader {
            text,
            source,
            line_starts,
            diags: Vec::new(),
        }
    }

    /// The location of bytes `offset..offset + len`.
    fn loc(&self, offset: usize, len: usize) -> Loc {
        let offset = offset.min(self.text.len());
        let line = self.line_starts.partition_point(|s| *s <= offset);
        let start = self.line_starts[line - 1];
        let col = self
            .text
            .get(start..offset)
            .map_or(offset - start, |s| s.chars().count())
            + 1;
        Loc {
            line: line as u32,
            col: col as u32,
            offset,
            len: len.max(1),
            source: self.source,
        }
    }

    /// The location of a 1-based line and character column (XML errors).
    fn loc_at(&self, line: u32, col: u32) -> Loc {
        let Some(start) = (line as usize)
            .checked_sub(1)
            .and_then(|i| self.line_starts.get(i))
            .copied()
        else {
            return self.loc(self.text.len(), 1);
        };
        let rest = &self.text[start..];
        let offset = start
            + rest
                .char_indices()
                .nth((col as usize).saturating_sub(1))
                .map_or(rest.len(), |(i, _)| i);
        let len = self.text[offset..].chars().next().map_or(1, char::len_utf8);
        self.loc(offset, len)
    }

    /// The location of an element's start tag name (`<joint`).
    fn elem(&self, node: Node) -> Loc {
        let start = node.range().start;
        let len = self.text[start..]
            .char_indices()
            .skip(1)
            .find(|(_, c)| c.is_whitespace() || *c == '>' || *c == '/')
            .map_or(1, |(i, _)| i);
        self.loc(start, len)
    }

    /// The location of an attribute's value (inside the quotes).
    fn attr(&self, attr: &Attribute) -> Loc {
        let r = attr.range_value();
        self.loc(r.start, r.end - r.start)
    }

    fn error(&mut self, path: &str, loc: Loc, message: String, hint: String) {
        self.diags
            .push(Diagnostic::error(path, loc, message).hint(hint));
    }

    /// An attribute's value and location.
    fn attr_str<'a>(&self, node: Node<'a, '_>, name: &str) -> Option<(&'a str, Loc)> {
        node.attribute_node(name)
            .map(|a| (a.value(), self.attr(&a)))
    }

    /// Reads `N` whitespace-separated numbers from attribute `name`; `None`
    /// when the attribute is missing or malformed (reported).
    fn nums<const N: usize>(&mut self, node: Node, name: &str, path: &str) -> Option<Nums<N>> {
        let attr = node.attribute_node(name)?;
        let loc = self.attr(&attr);
        let value = attr.value();
        let path = format!("{path}.{name}");
        let range = attr.range_value();
        // Token positions are exact unless entity references changed the text.
        let raw = self.text.get(range.clone()).unwrap_or("");
        let exact = raw == value;
        let tokens: Vec<(&str, Loc)> = tokens(value)
            .map(|(i, tok)| {
                let tok_loc = if exact {
                    self.loc(range.start + i, tok.len())
                } else {
                    loc
                };
                (tok, tok_loc)
            })
            .collect();
        if tokens.len() != N {
            let what = if N == 1 {
                "one number".to_string()
            } else {
                format!("{N} numbers")
            };
            let example = match (N, name) {
                (3, "rpy") => format!("{name}=\"0 0 1.5708\""),
                (3, _) => format!("{name}=\"0 0 0.5\""),
                _ => format!("{name}=\"1.5\""),
            };
            self.error(
                &path,
                loc,
                format!("`{name}` needs {what}, found {} in `{value}`", tokens.len()),
                format!("write {what} separated by spaces, e.g. {example}"),
            );
            return None;
        }
        let mut out = Nums {
            v: [0.0; N],
            locs: [loc; N],
            loc,
        };
        let mut ok = true;
        for (k, (tok, tok_loc)) in tokens.into_iter().enumerate() {
            match tok.parse::<f64>() {
                Ok(v) if v.is_finite() => {
                    out.v[k] = v;
                    out.locs[k] = tok_loc;
                }
                _ => {
                    let hint = if value.contains("${") || value.contains("$(") {
                        "this looks like an unexpanded xacro expression; run `xacro` on the file and name its output".to_string()
                    } else {
                        "write a finite decimal number such as `0.25` or `-1e-3` (SI units)"
                            .to_string()
                    };
                    self.error(
                        &path,
                        tok_loc,
                        format!("`{tok}` in `{name}` is not a number"),
                        hint,
                    );
                    ok = false;
                }
            }
        }
        ok.then_some(out)
    }

    /// One number from attribute `name`.
    fn num(&mut self, node: Node, name: &str, path: &str) -> Option<(f64, Loc)> {
        self.nums::<1>(node, name, path)
            .map(|n| (n.v[0], n.locs[0]))
    }

    fn pose(&mut self, origin: Option<Node>, path: &str) -> Pose {
        let Some(origin) = origin else {
            return Pose::default();
        };
        let path = format!("{path}.origin");
        Pose {
            xyz: self.nums::<3>(origin, "xyz", &path),
            rpy: self.nums::<3>(origin, "rpy", &path),
            loc: Some(self.elem(origin)),
        }
    }

    fn inertial(&mut self, node: Node, path: &str) -> Option<RawInertial> {
        let loc = self.elem(node);
        let path = format!("{path}.inertial");
        let origin = self.pose(child(node, "origin"), &path);
        let mass = match child(node, "mass") {
            None => {
                self.error(
                    &path,
                    loc,
                    "`<inertial>` has no `<mass>`".into(),
                    "add `<mass value=\"...\"/>` (kg) inside `<inertial>`".into(),
                );
                None
            }
            Some(m) => {
                let mass_path = format!("{path}.mass");
                if m.has_attribute("value") {
                    self.num(m, "value", &mass_path)
                } else {
                    let mloc = self.elem(m);
                    self.error(
                        &mass_path,
                        mloc,
                        "`<mass>` has no `value`".into(),
                        "write the mass in kg, e.g. `<mass value=\"12\"/>`".into(),
                    );
                    None
                }
            }
        };
        let inertia = match child(node, "inertia") {
            None => {
                self.error(
                    &path,
                    loc,
                    "`<inertial>` has no `<inertia>`".into(),
                    "add `<inertia ixx=\"..\" ixy=\"0\" ixz=\"0\" iyy=\"..\" iyz=\"0\" izz=\"..\"/>` (kg·m², about the centre of mass)".into(),
                );
                None
            }
            Some(i) => {
                let ipath = format!("{path}.inertia");
                let iloc = self.elem(i);
                let mut values = [0.0; 6];
                let mut locs = [iloc; 6];
                let mut ok = true;
                for (k, name) in INERTIA_ATTRS.iter().enumerate() {
                    if !i.has_attribute(*name) {
                        self.error(
                            &ipath,
                            iloc,
                            format!("`<inertia>` has no `{name}`"),
                            format!("URDF requires all six of ixx, ixy, ixz, iyy, iyz, izz; write `{name}=\"0\"` if it is zero"),
                        );
                        ok = false;
                    } else if let Some((v, l)) = self.num(i, name, &ipath) {
                        values[k] = v;
                        locs[k] = l;
                    } else {
                        ok = false;
                    }
                }
                ok.then_some((values, locs, iloc))
            }
        };
        let (mass, mass_loc) = mass?;
        let (inertia, inertia_locs, inertia_loc) = inertia?;
        Some(RawInertial {
            mass,
            mass_loc,
            origin,
            inertia,
            inertia_locs,
            inertia_loc,
            loc,
        })
    }
}

/// Whitespace-separated tokens with their byte offsets.
fn tokens(s: &str) -> impl Iterator<Item = (usize, &str)> {
    s.split(|c: char| c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(move |t| (t.as_ptr() as usize - s.as_ptr() as usize, t))
}

/// The first child element called `name`.
fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

// ---------------------------------------------------------------------------
// Conversion.

fn convert(text: &str, source: usize, passive: &[Passive]) -> Result<Vec<Joint>, Vec<Diagnostic>> {
    let mut r = Reader::new(text, source);
    let options = ParsingOptions {
        allow_dtd: true,
        ..ParsingOptions::default()
    };
    let doc = match Document::parse_with_options(text, options) {
        Ok(doc) => doc,
        Err(e) => {
            let pos = e.pos();
            let loc = r.loc_at(pos.row, pos.col);
            r.error(
                "",
                loc,
                format!("XML syntax error: {e}"),
                "a URDF must be well-formed XML; fix the markup at this position".into(),
            );
            return Err(r.diags);
        }
    };
    let robot = doc.root_element();
    if robot.tag_name().name() != "robot" {
        let loc = r.elem(robot);
        r.error(
            "",
            loc,
            format!(
                "the root element is `<{}>`, but a URDF's root element is `<robot>`",
                robot.tag_name().name()
            ),
            "name a URDF file here (SDF, MJCF and xacro files must be converted to URDF first)"
                .into(),
        );
        return Err(r.diags);
    }
    if let Some(x) = robot.descendants().find(|n| {
        n.is_element()
            && n.tag_name()
                .namespace()
                .is_some_and(|ns| ns.contains("xacro"))
    }) {
        let loc = r.elem(x);
        r.error(
            "",
            loc,
            "the file contains xacro macros, which hydrac does not expand".into(),
            "run `xacro file.urdf.xacro > file.urdf` and name the expanded URDF".into(),
        );
        return Err(r.diags);
    }

    // Links.
    let mut links: Vec<RawLink> = Vec::new();
    let mut link_index: HashMap<String, usize> = HashMap::new();
    for (k, node) in robot
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "link")
        .enumerate()
    {
        let loc = r.elem(node);
        let Some((name, name_loc)) = r.attr_str(node, "name") else {
            r.error(
                &format!("link[#{}]", k + 1),
                loc,
                "`<link>` has no `name`".into(),
                "give every link a unique name, e.g. `<link name=\"forearm\">`".into(),
            );
            continue;
        };
        let path = format!("link[{name}]");
        if link_index.contains_key(name) {
            r.error(
                &path,
                name_loc,
                format!("link `{name}` is declared twice"),
                "link names must be unique; rename or remove one of them".into(),
            );
            continue;
        }
        let inertial_node = child(node, "inertial");
        let inertial = inertial_node.and_then(|i| r.inertial(i, &path));
        link_index.insert(name.to_string(), links.len());
        links.push(RawLink {
            name: name.to_string(),
            loc,
            path,
            inertial_error: inertial_node.is_some() && inertial.is_none(),
            inertial,
        });
    }
    let link_names: Vec<&str> = links.iter().map(|l| l.name.as_str()).collect();

    // Joints.
    let mut joints: Vec<RawJoint> = Vec::new();
    let mut joint_names: HashMap<String, Kind> = HashMap::new();
    let mut broken = false;
    for (k, node) in robot
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "joint")
        .enumerate()
    {
        let loc = r.elem(node);
        let (name, name_loc) = match r.attr_str(node, "name") {
            Some((n, l)) => (n.to_string(), l),
            None => {
                r.error(
                    &format!("joint[#{}]", k + 1),
                    loc,
                    "`<joint>` has no `name`".into(),
                    "give every joint a unique name, e.g. `<joint name=\"elbow\" type=\"revolute\">`; the spec refers to joints by name".into(),
                );
                broken = true;
                continue;
            }
        };
        let path = format!("joint[{name}]");
        let mut ok = true;
        if joint_names.contains_key(&name) {
            r.error(
                &path,
                name_loc,
                format!("joint `{name}` is declared twice"),
                "joint names must be unique; rename or remove one of them".into(),
            );
            ok = false;
        }
        let kind = match r.attr_str(node, "type") {
            None => {
                r.error(
                    &path,
                    loc,
                    format!("joint `{name}` has no `type`"),
                    "add `type=\"revolute\"`, `\"continuous\"`, `\"prismatic\"` or `\"fixed\"`"
                        .into(),
                );
                None
            }
            Some((t, tloc)) => match t {
                "revolute" => Some((Kind::Revolute, tloc)),
                "continuous" => Some((Kind::Continuous, tloc)),
                "prismatic" => Some((Kind::Prismatic, tloc)),
                "fixed" => Some((Kind::Fixed, tloc)),
                "floating" | "planar" => {
                    r.error(
                        &format!("{path}.type"),
                        tloc,
                        format!("`{t}` joints are not supported (joint `{name}`)"),
                        "hydrac handles revolute, continuous, prismatic and fixed joints; model the motion as a chain of revolute/prismatic joints, or make the joint fixed".into(),
                    );
                    None
                }
                _ => {
                    let mut hint = "use one of revolute, continuous, prismatic, fixed".to_string();
                    if let Some(s) =
                        did_you_mean(t, ["revolute", "continuous", "prismatic", "fixed"])
                    {
                        hint = format!("did you mean `{s}`? {hint}");
                    }
                    r.error(
                        &format!("{path}.type"),
                        tloc,
                        format!("unknown joint type `{t}`"),
                        hint,
                    );
                    None
                }
            },
        };
        let end = |r: &mut Reader, which: &str| -> Option<(usize, Loc)> {
            let Some(e) = child(node, which) else {
                r.error(
                    &path,
                    loc,
                    format!("joint `{name}` has no `<{which}>`"),
                    format!("add `<{which} link=\"...\"/>` naming the joint's {which} link"),
                );
                return None;
            };
            let Some((link, lloc)) = r.attr_str(e, "link") else {
                let eloc = r.elem(e);
                r.error(
                    &format!("{path}.{which}"),
                    eloc,
                    format!("`<{which}>` of joint `{name}` has no `link`"),
                    format!("write `<{which} link=\"...\"/>` with the name of a declared link"),
                );
                return None;
            };
            match link_index.get(link) {
                Some(i) => Some((*i, lloc)),
                None => {
                    let mut hint =
                        "declare it with `<link name=\"...\">` or name a declared link".to_string();
                    if let Some(s) = did_you_mean(link, link_names.iter().copied()) {
                        hint = format!("did you mean `{s}`? {hint}");
                    }
                    r.error(
                        &format!("{path}.{which}"),
                        lloc,
                        format!("{which} link `{link}` of joint `{name}` is not declared"),
                        hint,
                    );
                    None
                }
            }
        };
        let parent = end(&mut r, "parent");
        let child_link = end(&mut r, "child");
        let origin = r.pose(child(node, "origin"), &path);
        let axis = child(node, "axis").and_then(|a| r.nums::<3>(a, "xyz", &format!("{path}.axis")));
        let limit = child(node, "limit").map(|l| {
            let lpath = format!("{path}.limit");
            RawLimit {
                lower: r.num(l, "lower", &lpath),
                upper: r.num(l, "upper", &lpath),
                velocity: r.num(l, "velocity", &lpath),
                loc: r.elem(l),
            }
        });
        if let Some((kind @ (Kind::Revolute | Kind::Prismatic), _)) = kind {
            let word = if kind == Kind::Revolute {
                "revolute"
            } else {
                "prismatic"
            };
            let unit = if kind == Kind::Revolute { "rad" } else { "m" };
            match &limit {
                None => r.error(
                    &path,
                    loc,
                    format!("{word} joint `{name}` has no `<limit>`"),
                    format!("add `<limit lower=\"..\" upper=\"..\" effort=\"..\" velocity=\"..\"/>` ({unit}); hydrac needs the joint's range (use type=\"continuous\" for an unlimited revolute joint)"),
                ),
                Some(l) => {
                    for (bound, v) in [("lower", &l.lower), ("upper", &l.upper)] {
                        if v.is_none() && child(node, "limit").is_some_and(|n| !n.has_attribute(bound)) {
                            r.error(
                                &format!("{path}.limit"),
                                l.loc,
                                format!("`<limit>` of {word} joint `{name}` has no `{bound}`"),
                                format!("write `{bound}=\"..\"` ({unit}); hydrac needs the joint's range"),
                            );
                        }
                    }
                }
            }
        }
        let (Some((kind, type_loc)), Some((parent, parent_loc)), Some((child, child_loc)), true) =
            (kind, parent, child_link, ok)
        else {
            broken = true;
            continue;
        };
        joint_names.insert(name.clone(), kind);
        joints.push(RawJoint {
            name,
            name_loc,
            loc,
            path,
            kind,
            type_loc,
            parent,
            parent_loc,
            child,
            child_loc,
            origin,
            axis,
            limit,
        });
    }

    // Passive joints must be moving joints of this file.
    for p in passive {
        match joint_names.get(p.name) {
            Some(Kind::Fixed) => r.error(
                &p.path,
                p.loc,
                format!("`{}` is a fixed joint in the URDF", p.name),
                "only moving (revolute, continuous, prismatic) joints can be passive; remove it from `passive`".into(),
            ),
            Some(_) => {}
            None if broken => {}
            None => {
                let moving = joints
                    .iter()
                    .filter(|j| j.kind != Kind::Fixed)
                    .map(|j| j.name.as_str());
                let mut hint = "list names of moving joints of the URDF".to_string();
                if let Some(s) = did_you_mean(p.name, moving) {
                    hint = format!("did you mean `{s}`? {hint}");
                }
                r.error(
                    &p.path,
                    p.loc,
                    format!("the URDF has no joint `{}`", p.name),
                    hint,
                );
            }
        }
    }

    // The tree: every link has at most one parent joint and there is one root.
    let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (j, joint) in joints.iter().enumerate() {
        match parent_joint[joint.child] {
            Some(first) => {
                broken = true;
                let link = &links[joint.child].name;
                r.error(
                    &format!("{}.child", joint.path),
                    joint.child_loc,
                    format!(
                        "link `{link}` has two parent joints, `{}` and `{}`",
                        joints[first].name, joint.name
                    ),
                    "a URDF is a tree: each link is the child of exactly one joint; closed chains are not supported".into(),
                );
            }
            None => {
                parent_joint[joint.child] = Some(j);
                children[joint.parent].push(j);
            }
        }
    }
    let mut result = Vec::new();
    // Only a complete graph is walked, so that one mistake is reported once.
    if !broken
        && let Some(root) = find_root(&mut r, &links, &joints, &parent_joint, &children, robot)
    {
        result = walk(&mut r, &links, &joints, &children, root, passive);
    }
    if r.diags.is_empty() {
        Ok(result)
    } else {
        Err(r.diags)
    }
}

/// Picks the root link (the parentless link with the largest subtree) and
/// reports the other parentless links.
fn find_root(
    r: &mut Reader,
    links: &[RawLink],
    joints: &[RawJoint],
    parent_joint: &[Option<usize>],
    children: &[Vec<usize>],
    robot: Node,
) -> Option<usize> {
    let robot_loc = r.elem(robot);
    if links.is_empty() {
        r.error(
            "",
            robot_loc,
            "the URDF declares no links".into(),
            "declare the base link and the links of the arm with `<link name=\"...\">`".into(),
        );
        return None;
    }
    let roots: Vec<usize> = (0..links.len())
        .filter(|l| parent_joint[*l].is_none())
        .collect();
    if roots.is_empty() {
        r.error(
            "",
            robot_loc,
            "every link is the child of a joint, so the joints form a loop and there is no root link".into(),
            "the base link must not be the child of any joint; break the loop".into(),
        );
        return None;
    }
    // Subtree sizes; a link is counted once even if a loop leads back to it.
    let size = |root: usize| {
        let mut seen = vec![false; links.len()];
        let mut stack = vec![root];
        let mut n = 0;
        while let Some(l) = stack.pop() {
            if std::mem::replace(&mut seen[l], true) {
                continue;
            }
            n += 1;
            stack.extend(children[l].iter().map(|&j| joints[j].child));
        }
        n
    };
    let mut best = roots[0];
    let mut best_size = 0;
    for &root in &roots {
        let s = size(root);
        if s > best_size {
            best = root;
            best_size = s;
        }
    }
    for &other in roots.iter().filter(|l| **l != best) {
        let link = &links[other];
        r.error(
            &link.path,
            link.loc,
            format!(
                "link `{}` is not connected to the tree rooted at `{}`: the URDF has more than one root link",
                link.name, links[best].name
            ),
            format!(
                "attach `{}` to the tree with a `<joint>` (type=\"fixed\" if it does not move), or remove it",
                link.name
            ),
        );
    }
    (roots.len() == 1).then_some(best)
}

/// A joint waiting to be visited, with the transform from the frame of its
/// nearest moving ancestor's child link (or the root link) to its parent link.
struct Pending {
    joint: usize,
    parent: Option<usize>,
    tf: Tf,
    composed: bool,
}

/// Visits the tree depth-first from `root`, folding fixed joints away.
fn walk(
    r: &mut Reader,
    links: &[RawLink],
    joints: &[RawJoint],
    children: &[Vec<usize>],
    root: usize,
    passive: &[Passive],
) -> Vec<Joint> {
    let mut out = Vec::new();
    let mut visited = vec![false; joints.len()];
    let pending = |link: usize, parent: Option<usize>, tf: Tf, composed: bool| {
        children[link].iter().rev().map(move |&joint| Pending {
            joint,
            parent,
            tf,
            composed,
        })
    };
    let mut stack: Vec<Pending> = pending(root, None, Tf::IDENTITY, false).collect();
    while let Some(p) = stack.pop() {
        if std::mem::replace(&mut visited[p.joint], true) {
            continue;
        }
        let joint = &joints[p.joint];
        if joint.kind == Kind::Fixed {
            let tf = p.tf.then(&joint.origin.tf());
            stack.extend(pending(joint.child, p.parent, tf, true));
        } else {
            if let Some(j) = moving_joint(r, links, joints, children, &p, passive) {
                out.push(j);
            }
            stack.extend(pending(joint.child, Some(p.joint), Tf::IDENTITY, false));
        }
    }
    for (joint, _) in joints.iter().zip(&visited).filter(|(_, v)| !**v) {
        r.error(
            &joint.path,
            joint.loc,
            format!(
                "joint `{}` is part of a loop of joints that is not connected to the root link `{}`",
                joint.name, links[root].name
            ),
            "a URDF is a tree; make sure following the parent links from every joint reaches the root link".into(),
        );
    }
    out
}

/// Converts one moving joint.
fn moving_joint(
    r: &mut Reader,
    links: &[RawLink],
    joints: &[RawJoint],
    children: &[Vec<usize>],
    p: &Pending,
    passive: &[Passive],
) -> Option<Joint> {
    let joint = &joints[p.joint];
    let origin = if p.composed {
        let tf = p.tf.then(&joint.origin.tf());
        let fallback = joint.origin.loc.unwrap_or(joint.loc);
        let xyz_loc = joint.origin.xyz.map_or(fallback, |n| n.loc);
        let rpy_loc = joint.origin.rpy.map_or(fallback, |n| n.loc);
        schema::Origin {
            xyz: Some(tf.p.map(|v| Q::new(snap(v), xyz_loc))),
            rpy: Some(matrix_to_rpy(&tf.r).map(|v| Q::new(snap(v), rpy_loc))),
        }
    } else {
        schema::Origin {
            xyz: joint.origin.xyz.map(quantities),
            rpy: joint.origin.rpy.map(quantities),
        }
    };
    let (kind, limits) = match joint.kind {
        Kind::Continuous => (
            JointKind::Revolute,
            Located {
                value: [Q::new(-PI, joint.type_loc), Q::new(PI, joint.type_loc)],
                loc: joint.type_loc,
            },
        ),
        Kind::Revolute | Kind::Prismatic => {
            let limit = joint.limit.as_ref()?;
            let (lower, lower_loc) = limit.lower?;
            let (upper, upper_loc) = limit.upper?;
            let kind = if joint.kind == Kind::Revolute {
                JointKind::Revolute
            } else {
                JointKind::Prismatic
            };
            (
                kind,
                Located {
                    value: [Q::new(lower, lower_loc), Q::new(upper, upper_loc)],
                    loc: limit.loc,
                },
            )
        }
        Kind::Fixed => return None,
    };
    let velocity_limit = joint
        .limit
        .as_ref()
        .and_then(|l| l.velocity)
        .filter(|(v, _)| *v > 0.0)
        .map(|(v, loc)| Q::new(v, loc));
    let link = merged_link(r, links, joints, children, joint)?;
    Some(Joint {
        name: Located {
            value: joint.name.clone(),
            loc: joint.name_loc,
        },
        parent: p.parent.map(|pj| Located {
            value: joints[pj].name.clone(),
            loc: joint.parent_loc,
        }),
        kind: Located {
            value: kind,
            loc: joint.type_loc,
        },
        axis: joint.axis.map_or(
            Located {
                value: [1.0, 0.0, 0.0],
                loc: joint.loc,
            },
            |a| Located {
                value: a.v,
                loc: a.loc,
            },
        ),
        origin,
        limits,
        velocity_limit,
        actuated: !passive.iter().any(|p| p.name == joint.name),
        link,
    })
}

/// The mass properties of `joint`'s child link with every link fixed to it
/// merged in, in the child link's frame.
fn merged_link(
    r: &mut Reader,
    links: &[RawLink],
    joints: &[RawJoint],
    children: &[Vec<usize>],
    joint: &RawJoint,
) -> Option<schema::Link> {
    let own = &links[joint.child];
    // Every link rigidly attached to the child link, with its pose.
    let mut parts: Vec<(&RawInertial, Tf)> = Vec::new();
    let mut stack = vec![(joint.child, Tf::IDENTITY)];
    let mut seen = vec![false; links.len()];
    while let Some((l, tf)) = stack.pop() {
        if std::mem::replace(&mut seen[l], true) {
            continue;
        }
        if links[l].inertial_error {
            return None;
        }
        if let Some(inertial) = &links[l].inertial {
            parts.push((inertial, tf));
        }
        for &k in &children[l] {
            if joints[k].kind == Kind::Fixed {
                stack.push((joints[k].child, tf.then(&joints[k].origin.tf())));
            }
        }
    }
    let total: f64 = parts.iter().map(|(i, _)| i.mass).sum();
    if parts.is_empty() || total == 0.0 {
        r.error(
            &own.path,
            own.loc,
            format!(
                "link `{}`, moved by joint `{}`, has no mass",
                own.name, joint.name
            ),
            format!(
                "add an `<inertial>` with a positive `<mass>` and an `<inertia>` to `{}` or to a link fixed to it; the dynamics need the mass of every moving link",
                own.name
            ),
        );
        return None;
    }
    let own_inertial = own.inertial.as_ref();
    let mass_loc = own_inertial.map_or(own.loc, |i| i.mass_loc);
    let com_loc = own_inertial.map_or(own.loc, |i| {
        i.origin
            .xyz
            .map_or(i.origin.loc.unwrap_or(i.loc), |n| n.loc)
    });
    let inertia_loc = own_inertial.map_or(own.loc, |i| i.inertia_loc);

    // The child link alone: keep the numbers (and their locations) as written.
    if let ([(only, _)], Some(own_i)) = (parts.as_slice(), own_inertial)
        && std::ptr::eq(*only, own_i)
    {
        let com = match own_i.origin.xyz {
            Some(n) => quantities(n),
            None => [0.0; 3].map(|v| Q::new(v, com_loc)),
        };
        let inertia = if own_i.origin.has_rotation() {
            let rot = rpy_to_matrix(own_i.origin.rpy.map_or([0.0; 3], |n| n.v));
            inertia_entries(rotate(&rot, &tensor(&own_i.inertia)), inertia_loc)
        } else {
            let q = |k: usize| Q::new(own_i.inertia[k], own_i.inertia_locs[k]);
            schema::Inertia {
                ixx: q(0),
                ixy: Some(q(1)),
                ixz: Some(q(2)),
                iyy: q(3),
                iyz: Some(q(4)),
                izz: q(5),
            }
        };
        return Some(schema::Link {
            mass: Q::new(own_i.mass, own_i.mass_loc),
            com: Located {
                value: com,
                loc: com_loc,
            },
            inertia: Located {
                value: inertia,
                loc: inertia_loc,
            },
        });
    }

    // Several parts: mass-weighted centre of mass, then parallel axes.
    let coms: Vec<[f64; 3]> = parts
        .iter()
        .map(|(i, tf)| tf.apply(i.origin.xyz.map_or([0.0; 3], |n| n.v)))
        .collect();
    let mut com = [0.0; 3];
    for ((i, _), c) in parts.iter().zip(&coms) {
        for k in 0..3 {
            com[k] += i.mass * c[k] / total;
        }
    }
    let mut sum = [[0.0; 3]; 3];
    for ((i, tf), c) in parts.iter().zip(&coms) {
        let rot = mul(
            &tf.r,
            &rpy_to_matrix(i.origin.rpy.map_or([0.0; 3], |n| n.v)),
        );
        let about_com = rotate(&rot, &tensor(&i.inertia));
        let d = [c[0] - com[0], c[1] - com[1], c[2] - com[2]];
        let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        for a in 0..3 {
            for b in 0..3 {
                let delta = if a == b { 1.0 } else { 0.0 };
                sum[a][b] += about_com[a][b] + i.mass * (d2 * delta - d[a] * d[b]);
            }
        }
    }
    Some(schema::Link {
        mass: Q::new(total, mass_loc),
        com: Located {
            value: com.map(|v| Q::new(snap(v), com_loc)),
            loc: com_loc,
        },
        inertia: Located {
            value: inertia_entries(sum, inertia_loc),
            loc: inertia_loc,
        },
    })
}

/// Quantities for numbers read from one attribute, each at its token.
fn quantities<K, const N: usize>(n: Nums<N>) -> [Q<K>; N] {
    std::array::from_fn(|k| Q::new(n.v[k], n.locs[k]))
}

/// Schema inertia entries from a symmetric tensor; round-off products far
/// below the diagonal are set to zero.
fn inertia_entries(t: M3, loc: Loc) -> schema::Inertia {
    let scale = t[0][0].abs().max(t[1][1].abs()).max(t[2][2].abs());
    let clean = |v: f64| if v.abs() <= 1e-12 * scale { 0.0 } else { v };
    let q = |v: f64| Q::new(clean(v), loc);
    schema::Inertia {
        ixx: q(t[0][0]),
        ixy: Some(q(0.5 * (t[0][1] + t[1][0]))),
        ixz: Some(q(0.5 * (t[0][2] + t[2][0]))),
        iyy: q(t[1][1]),
        iyz: Some(q(0.5 * (t[1][2] + t[2][1]))),
        izz: q(t[2][2]),
    }
}

/// Sets round-off residue of lengths and angles (e.g. cos(π/2)) to zero.
fn snap(v: f64) -> f64 {
    if v.abs() < 1e-14 { 0.0 } else { v }
}

// ---------------------------------------------------------------------------
// Rigid transforms.

type M3 = [[f64; 3]; 3];

/// A rigid transform: x_parent = r·x_child + p.
#[derive(Clone, Copy, Debug)]
struct Tf {
    r: M3,
    p: [f64; 3],
}

impl Tf {
    const IDENTITY: Tf = Tf {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        p: [0.0; 3],
    };

    /// `self` followed by `next` (next is expressed in self's child frame).
    fn then(&self, next: &Tf) -> Tf {
        Tf {
            r: mul(&self.r, &next.r),
            p: self.apply(next.p),
        }
    }

    fn apply(&self, x: [f64; 3]) -> [f64; 3] {
        let rx = mul_vec(&self.r, x);
        [rx[0] + self.p[0], rx[1] + self.p[1], rx[2] + self.p[2]]
    }
}

fn mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn mul_vec(a: &M3, x: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| a[i][k] * x[k]).sum())
}

fn transpose(a: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| a[j][i]))
}

/// R·I·Rᵀ.
fn rotate(r: &M3, i: &M3) -> M3 {
    mul(&mul(r, i), &transpose(r))
}

/// The tensor of URDF entries ixx, ixy, ixz, iyy, iyz, izz.
fn tensor(e: &[f64; 6]) -> M3 {
    [[e[0], e[1], e[2]], [e[1], e[3], e[4]], [e[2], e[4], e[5]]]
}

/// URDF roll–pitch–yaw: R = Rz(yaw)·Ry(pitch)·Rx(roll).
fn rpy_to_matrix([roll, pitch, yaw]: [f64; 3]) -> M3 {
    let (sr, cr) = roll.sin_cos();
    let (sp, cp) = pitch.sin_cos();
    let (sy, cy) = yaw.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// The inverse of [`rpy_to_matrix`]; at pitch ±π/2 the roll is taken as 0.
fn matrix_to_rpy(r: &M3) -> [f64; 3] {
    let cp = (r[0][0] * r[0][0] + r[1][0] * r[1][0]).sqrt();
    let pitch = (-r[2][0]).atan2(cp);
    if cp > 1e-10 {
        [r[2][1].atan2(r[2][2]), pitch, r[1][0].atan2(r[0][0])]
    } else {
        [0.0, pitch, (-r[0][1]).atan2(r[1][1])]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLANAR2: &str = include_str!("../tests/fixtures/urdf/planar2.urdf");

    fn ok(text: &str) -> Vec<Joint> {
        match joints_from_urdf(text, 1, &[]) {
            Ok(j) => j,
            Err(d) => panic!("unexpected diagnostics: {d:#?}"),
        }
    }

    fn errs(text: &str) -> Vec<Diagnostic> {
        joints_from_urdf(text, 1, &[]).expect_err("expected diagnostics")
    }

    /// The one diagnostic whose message contains `needle`, checked for line,
    /// column, source and a hint.
    fn at(diags: &[Diagnostic], needle: &str, line: u32, col: u32) -> Diagnostic {
        let found: Vec<_> = diags
            .iter()
            .filter(|d| d.message.contains(needle))
            .collect();
        assert_eq!(
            found.len(),
            1,
            "one diagnostic with `{needle}` in {diags:#?}"
        );
        let d = found[0].clone();
        assert_eq!((d.loc.line, d.loc.col), (line, col), "position of {d:#?}");
        assert!(d.hint.is_some(), "hint missing: {d:#?}");
        d
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} != {b}");
    }

    fn si<K>(q: &Option<Q<K>>) -> f64 {
        q.as_ref().expect("value").si
    }

    #[test]
    #[allow(clippy::approx_constant)] // the fixture's limits are ±1.5708 rad as written
    fn planar_two_link_with_tool_merged() {
        let joints = ok(PLANAR2);
        assert_eq!(joints.len(), 2);
        let (shoulder, elbow) = (&joints[0], &joints[1]);

        assert_eq!(shoulder.name.value, "shoulder");
        assert!(shoulder.parent.is_none());
        assert_eq!(shoulder.kind.value, JointKind::Revolute);
        assert_eq!(shoulder.axis.value, [0.0, 1.0, 0.0]);
        let xyz = shoulder.origin.xyz.as_ref().unwrap();
        assert_eq!(xyz.map(|q| q.si), [0.0, 0.0, 0.5]);
        assert_eq!(shoulder.limits.value.map(|q| q.si), [-1.5708, 1.5708]);
        assert_eq!(shoulder.velocity_limit.unwrap().si, 1.0);
        assert!(shoulder.actuated);
        assert_eq!(shoulder.link.mass.si, 20.0);
        assert_eq!(shoulder.link.com.value.map(|q| q.si), [0.5, 0.0, 0.0]);
        assert_eq!(shoulder.link.inertia.value.iyy.si, 1.6667);
        // Values keep the location of their token in the URDF.
        let mass = shoulder.link.mass.loc;
        assert_eq!((mass.line, mass.col, mass.source), (21, 20, 1));
        let z = xyz[2].loc;
        assert_eq!((z.line, z.col, z.len), (13, 22, 3));
        assert!(xyz.iter().all(|q| q.written_dim.is_none()));

        assert_eq!(elbow.name.value, "elbow");
        assert_eq!(elbow.parent.as_ref().unwrap().value, "shoulder");
        assert_eq!(elbow.origin.xyz.unwrap().map(|q| q.si), [1.0, 0.0, 0.0]);
        assert_eq!(elbow.velocity_limit.unwrap().si, 1.2);

        // Forearm (12 kg, COM 0.4 m) + tool (2 kg at 0.8 + 0.05 m).
        let link = &elbow.link;
        close(link.mass.si, 14.0);
        let c = (12.0 * 0.4 + 2.0 * 0.85) / 14.0;
        let com = link.com.value.map(|q| q.si);
        close(com[0], c);
        close(com[1], 0.0);
        close(com[2], 0.0);
        let i = &link.inertia.value;
        let transfer = 12.0 * (0.4 - c).powi(2) + 2.0 * (0.85 - c).powi(2);
        close(i.ixx.si, 0.02 + 0.002);
        close(i.iyy.si, 0.64 + 0.003 + transfer);
        close(i.izz.si, 0.64 + 0.003 + transfer);
        close(si(&i.ixy), 0.0);
        close(si(&i.ixz), 0.0);
        close(si(&i.iyz), 0.0);
        // Merged values are located at the forearm's own inertial.
        assert_eq!(link.mass.loc.line, 37);
    }

    const ROTATED: &str = r#"<robot name="r">
  <link name="base"/>
  <joint name="a" type="continuous">
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <link name="l1">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="f" type="fixed">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="1 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 1.5707963267948966 0"/>
      <mass value="3"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/>
    </inertial>
  </link>
  <joint name="b" type="prismatic">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.5 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.3" effort="100" velocity="0"/>
  </joint>
  <link name="l3">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>"#;

    #[test]
    fn continuous_joint_and_rotated_fixed_frames() {
        let joints = ok(ROTATED);
        assert_eq!(joints.len(), 2);
        let (a, b) = (&joints[0], &joints[1]);

        // Continuous → revolute with ±π, no velocity limit.
        assert_eq!(a.kind.value, JointKind::Revolute);
        assert_eq!(a.limits.value.map(|q| q.si), [-PI, PI]);
        assert_eq!((a.limits.loc.line, a.limits.loc.col), (3, 25));
        assert!(a.velocity_limit.is_none());
        assert!(a.origin.xyz.is_none() && a.origin.rpy.is_none());

        // l2 (3 kg, COM (0.5, 0, 0) in l2 = (1, 0.5, 0) in l1; inertia frame
        // pitched 90° then the link yawed 90°: diag(1, 2, 3) → diag(2, 3, 1)).
        let link = &a.link;
        close(link.mass.si, 4.0);
        let com = link.com.value.map(|q| q.si);
        close(com[0], 0.75);
        close(com[1], 0.375);
        close(com[2], 0.0);
        let i = &link.inertia.value;
        close(i.ixx.si, 0.1 + 2.0 + 0.140625 + 0.046875);
        close(i.iyy.si, 0.1 + 3.0 + 0.5625 + 0.1875);
        close(i.izz.si, 0.1 + 1.0 + 0.703125 + 0.234375);
        close(si(&i.ixy), -0.375);
        close(si(&i.ixz), 0.0);
        close(si(&i.iyz), 0.0);

        // b's origin in l1: the fixed joint composed with b's own origin.
        assert_eq!(b.kind.value, JointKind::Prismatic);
        assert_eq!(b.parent.as_ref().unwrap().value, "a");
        let xyz = b.origin.xyz.unwrap().map(|q| q.si);
        close(xyz[0], 1.0);
        close(xyz[1], 0.5);
        close(xyz[2], 0.0);
        let rpy = b.origin.rpy.unwrap().map(|q| q.si);
        close(rpy[0], 0.0);
        close(rpy[1], 0.0);
        close(rpy[2], PI / 2.0);
        assert!(b.velocity_limit.is_none(), "velocity 0 means none");
        assert_eq!(b.limits.value.map(|q| q.si), [0.0, 0.3]);
        close(b.link.mass.si, 1.0);
    }

    #[test]
    fn rpy_round_trip() {
        for rpy in [
            [0.1, -0.7, 2.5],
            [-3.0, 1.2, -0.4],
            [0.0, PI / 2.0, 0.3],
            [0.0, -PI / 2.0, -1.0],
        ] {
            let back = matrix_to_rpy(&rpy_to_matrix(rpy));
            let (a, b) = (rpy_to_matrix(rpy), rpy_to_matrix(back));
            for i in 0..3 {
                for j in 0..3 {
                    assert!((a[i][j] - b[i][j]).abs() < 1e-9, "{rpy:?} -> {back:?}");
                }
            }
        }
        // Yaw 90° turns x into y (URDF convention).
        let r = rpy_to_matrix([0.0, 0.0, PI / 2.0]);
        let x = mul_vec(&r, [1.0, 0.0, 0.0]);
        close(x[0], 0.0);
        close(x[1], 1.0);
    }

    #[test]
    fn passive_joints_are_not_actuated() {
        let joints = joints_from_urdf(PLANAR2, 1, &["elbow".to_string()]).unwrap();
        assert!(joints[0].actuated);
        assert!(!joints[1].actuated);
    }

    #[test]
    fn xml_syntax_error() {
        let d = errs("<robot name=\"r\">\n  <link name=\"a\">\n</robot>\n");
        assert_eq!(d.len(), 1);
        at(&d, "XML syntax error", 3, 1);
        assert_eq!(d[0].source, 1);
    }

    #[test]
    fn root_must_be_robot() {
        let d = errs("<?xml version=\"1.0\"?>\n<sdf version=\"1.6\">\n</sdf>\n");
        at(&d, "root element is `<sdf>`", 2, 1);
        assert_eq!(d[0].loc.len, 4);
    }

    /// A valid one-joint URDF with `joint` spliced in as line 3.
    fn with_joint(joint: &str) -> String {
        format!(
            "<robot name=\"r\">\n  <link name=\"base\"/>\n{joint}\n  <link name=\"arm\">\n    <inertial>\n      <mass value=\"1\"/>\n      <inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/>\n    </inertial>\n  </link>\n</robot>\n"
        )
    }

    const LIMIT: &str = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";

    #[test]
    fn joint_missing_name_type_parent_child() {
        let d = errs(&with_joint(&format!(
            "  <joint type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>{LIMIT}</joint>"
        )));
        at(&d, "has no `name`", 3, 3);

        let d = errs(&with_joint(
            "  <joint name=\"j\"><parent link=\"base\"/><child link=\"arm\"/></joint>",
        ));
        at(&d, "has no `type`", 3, 3);

        let d = errs(&with_joint(&format!(
            "  <joint name=\"j\" type=\"revolute\"><child link=\"arm\"/>{LIMIT}</joint>"
        )));
        at(&d, "has no `<parent>`", 3, 3);

        let d = errs(&with_joint(&format!(
            "  <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/>{LIMIT}</joint>"
        )));
        at(&d, "has no `<child>`", 3, 3);

        let d = errs(&with_joint(&format!(
            "  <joint name=\"j\" type=\"revolute\"><parent/><child link=\"arm\"/>{LIMIT}</joint>"
        )));
        at(&d, "`<parent>` of joint `j` has no `link`", 3, 35);
    }

    #[test]
    fn unknown_and_unsupported_joint_types() {
        let d = errs(&with_joint(
            "  <joint name=\"j\" type=\"revolut\"><parent link=\"base\"/><child link=\"arm\"/></joint>",
        ));
        let e = at(&d, "unknown joint type `revolut`", 3, 25);
        assert!(e.hint.unwrap().contains("did you mean `revolute`"));

        let d = errs(&with_joint(
            "  <joint name=\"j\" type=\"floating\"><parent link=\"base\"/><child link=\"arm\"/></joint>",
        ));
        let e = at(&d, "`floating` joints are not supported", 3, 25);
        assert!(
            e.hint
                .unwrap()
                .contains("revolute, continuous, prismatic and fixed")
        );
    }

    #[test]
    fn undeclared_links() {
        let d = errs(&with_joint(&format!(
            "  <joint name=\"j\" type=\"revolute\"><parent link=\"bas\"/><child link=\"forearm\"/>{LIMIT}</joint>"
        )));
        let e = at(&d, "parent link `bas` of joint `j` is not declared", 3, 49);
        assert!(e.hint.unwrap().contains("did you mean `base`"));
        at(
            &d,
            "child link `forearm` of joint `j` is not declared",
            3,
            68,
        );
    }

    #[test]
    fn missing_limit_on_revolute() {
        let d = errs(&with_joint(
            "  <joint name=\"j\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/></joint>",
        ));
        at(&d, "revolute joint `j` has no `<limit>`", 3, 3);

        let d = errs(&with_joint(
            "  <joint name=\"j\" type=\"prismatic\"><parent link=\"base\"/><child link=\"arm\"/><limit upper=\"1\"/></joint>",
        ));
        at(&d, "has no `lower`", 3, 76);
    }

    const TREE_HEAD: &str = "<robot name=\"r\">\n  <link name=\"base\"/>\n  <link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n";

    #[test]
    fn link_with_two_parents() {
        let text = format!(
            "{TREE_HEAD}  <link name=\"b\"/>\n  <joint name=\"j1\" type=\"fixed\"><parent link=\"base\"/><child link=\"b\"/></joint>\n  <joint name=\"j2\" type=\"continuous\"><parent link=\"base\"/><child link=\"a\"/></joint>\n  <joint name=\"j3\" type=\"continuous\"><parent link=\"b\"/><child link=\"a\"/></joint>\n</robot>\n"
        );
        let d = errs(&text);
        at(&d, "link `a` has two parent joints, `j2` and `j3`", 7, 69);
    }

    #[test]
    fn more_than_one_root() {
        let text = format!(
            "{TREE_HEAD}  <link name=\"stray\"/>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"a\"/></joint>\n</robot>\n"
        );
        let d = errs(&text);
        let e = at(
            &d,
            "link `stray` is not connected to the tree rooted at `base`",
            4,
            3,
        );
        assert_eq!(e.path, "link[stray]");
    }

    #[test]
    fn joint_loop() {
        let text = format!(
            "{TREE_HEAD}  <link name=\"b\"/>\n  <joint name=\"j1\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n  <joint name=\"j2\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>\n</robot>\n"
        );
        let d = errs(&text);
        at(&d, "`j1` is part of a loop", 5, 3);
        at(&d, "`j2` is part of a loop", 6, 3);
    }

    #[test]
    fn malformed_numbers() {
        let d = errs(&with_joint(&format!(
            "  <joint name=\"j\" type=\"revolute\"><origin xyz=\"0 0\" rpy=\"0 x 0\"/><axis xyz=\"0 1 0 0\"/><parent link=\"base\"/><child link=\"arm\"/>{LIMIT}</joint>"
        )));
        at(&d, "`xyz` needs 3 numbers, found 2 in `0 0`", 3, 48);
        at(&d, "`x` in `rpy` is not a number", 3, 60);
        at(&d, "found 4 in `0 1 0 0`", 3, 77);

        let text = "<robot name=\"r\">\n  <link name=\"arm\">\n    <inertial>\n      <mass value=\"heavy\"/>\n      <inertia ixx=\"1,0\" ixy=\"0\" ixz=\"0\" iyy=\"${i}\" iyz=\"0\" izz=\"1\"/>\n    </inertial>\n  </link>\n</robot>\n";
        let d = errs(text);
        at(&d, "`heavy` in `value` is not a number", 4, 20);
        at(&d, "`1,0` in `ixx` is not a number", 5, 21);
        let e = at(&d, "`${i}` in `iyy` is not a number", 5, 47);
        assert!(e.hint.unwrap().contains("xacro"));
        assert_eq!(d.len(), 3);
    }

    #[test]
    fn all_problems_are_reported_together() {
        let text = "<robot name=\"r\">\n  <link name=\"base\"/>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/><origin xyz=\"0 0 q\"/></joint>\n  <link name=\"arm\"><inertial><mass value=\"-\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n  <link name=\"hand\"/>\n  <joint name=\"k\" type=\"continuous\"><parent link=\"arm\"/><child link=\"hand\"/></joint>\n</robot>\n";
        let d = errs(text);
        at(&d, "`q` in `xyz`", 3, 94);
        at(&d, "`-` in `value`", 4, 43);
        at(&d, "link `hand`, moved by joint `k`, has no mass", 5, 3);
        assert_eq!(d.len(), 3, "no follow-up error for `arm`: {d:#?}");
    }

    #[test]
    fn missing_inertia_attribute() {
        let text = "<robot name=\"r\">\n  <link name=\"arm\">\n    <inertial>\n      <mass value=\"1\"/>\n      <inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/>\n    </inertial>\n  </link>\n</robot>\n";
        let d = errs(text);
        at(&d, "has no `ixy`", 5, 7);
        assert_eq!(d.len(), 3);
    }

    #[test]
    fn moving_link_without_mass() {
        let text = "<robot name=\"r\">\n  <link name=\"base\"/>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/></joint>\n  <link name=\"arm\"/>\n</robot>\n";
        let d = errs(text);
        at(&d, "link `arm`, moved by joint `j`, has no mass", 4, 3);
    }

    #[test]
    fn fixed_joints_to_the_root_are_composed() {
        let text = "<robot name=\"r\">\n  <link name=\"world\"/>\n  <link name=\"base\"/>\n  <joint name=\"mount\" type=\"fixed\"><parent link=\"world\"/><child link=\"base\"/><origin xyz=\"0 0 1\"/></joint>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"arm\"/><origin xyz=\"0.5 0 0\"/></joint>\n  <link name=\"arm\"><inertial><mass value=\"2\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n</robot>\n";
        let joints = ok(text);
        assert_eq!(joints.len(), 1);
        assert!(joints[0].parent.is_none());
        assert_eq!(joints[0].origin.xyz.unwrap().map(|q| q.si), [0.5, 0.0, 1.0]);
        assert_eq!(joints[0].axis.value, [1.0, 0.0, 0.0]);
        assert_eq!(joints[0].link.com.value.map(|q| q.si), [0.0; 3]);
    }

    struct Files(&'static str, Result<String, String>);

    impl FileReader for Files {
        fn read(&self, path: &str) -> Result<String, String> {
            assert_eq!(path, self.0);
            self.1.clone()
        }
    }

    fn yaml_loc(line: u32, col: u32) -> Loc {
        Loc {
            line,
            col,
            offset: 0,
            len: 1,
            source: 0,
        }
    }

    fn urdf_source(passive: &[(&str, Loc)]) -> UrdfSource {
        UrdfSource {
            file: Located {
                value: "arm.urdf".into(),
                loc: yaml_loc(4, 9),
            },
            passive: passive
                .iter()
                .map(|(n, l)| Located {
                    value: n.to_string(),
                    loc: *l,
                })
                .collect(),
            joints: Default::default(),
        }
    }

    #[test]
    fn load_registers_the_source() {
        let mut sources = Sources::new("spec.yaml", "name: x\n");
        let files = Files("arm.urdf", Ok(PLANAR2.to_string()));
        let joints = load(&urdf_source(&[]), &mut sources, &files).unwrap();
        assert_eq!(sources.files.len(), 2);
        assert_eq!(sources.files[1].0, "arm.urdf");
        assert_eq!(joints[0].name.loc.source, 1);
        assert_eq!(joints.len(), 2);
    }

    #[test]
    fn passive_names_must_be_moving_joints() {
        let mut sources = Sources::new("spec.yaml", "name: x\n");
        let files = Files("arm.urdf", Ok(PLANAR2.to_string()));
        let source = urdf_source(&[
            ("elbow", yaml_loc(5, 14)),
            ("elbo", yaml_loc(5, 21)),
            ("tool_mount", yaml_loc(5, 27)),
        ]);
        let d = load(&source, &mut sources, &files).unwrap_err();
        assert_eq!(d.len(), 2);
        let e = at(&d, "the URDF has no joint `elbo`", 5, 21);
        assert_eq!((e.source, e.path.as_str()), (0, "urdf.passive[1]"));
        assert!(e.hint.unwrap().contains("did you mean `elbow`"));
        let e = at(&d, "`tool_mount` is a fixed joint", 5, 27);
        assert_eq!(e.source, 0);
    }

    #[test]
    fn unreadable_file() {
        let mut sources = Sources::new("spec.yaml", "name: x\n");
        let files = Files("arm.urdf", Err("No such file or directory".into()));
        let d = load(&urdf_source(&[]), &mut sources, &files).unwrap_err();
        let e = at(&d, "cannot read the URDF file `arm.urdf`", 4, 9);
        assert_eq!(e.source, 0);
        assert!(e.hint.unwrap().contains("relative to the spec file"));
        assert_eq!(sources.files.len(), 1);
    }

    #[test]
    fn errors_in_the_urdf_are_located_in_its_source() {
        let mut sources = Sources::new("spec.yaml", "name: x\n");
        let files = Files("arm.urdf", Ok("<robot>\n<joint/>\n</robot>".into()));
        let d = load(&urdf_source(&[]), &mut sources, &files).unwrap_err();
        assert!(d.iter().all(|d| d.source == 1 && d.loc.source == 1));
        at(&d, "has no `name`", 2, 1);
    }

    #[test]
    fn xacro_is_refused() {
        let text = "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n  <xacro:property name=\"l\" value=\"1\"/>\n</robot>\n";
        let d = errs(text);
        at(&d, "xacro macros", 2, 3);
    }

    #[test]
    fn duplicate_names() {
        let text = format!(
            "{TREE_HEAD}  <link name=\"a\"/>\n  <joint name=\"j\" type=\"continuous\"><parent link=\"base\"/><child link=\"a\"/></joint>\n</robot>\n"
        );
        let d = errs(&text);
        at(&d, "link `a` is declared twice", 4, 15);
    }
}
