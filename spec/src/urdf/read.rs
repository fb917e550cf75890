//! Reading the URDF's XML into raw joints and links, every number with
//! its location in the file.

use roxmltree::{Attribute, Node};

use super::frames::{Tf, rpy_to_matrix};
use crate::diag::Diagnostic;
use crate::located::Loc;

/// A `passive` entry with where it was written in the spec.
pub(super) struct Passive<'a> {
    pub(super) name: &'a str,
    pub(super) loc: Loc,
    pub(super) path: String,
}

// ---------------------------------------------------------------------------
// Raw URDF data, with locations.

/// Numbers of one attribute, each with the location of its token.
#[derive(Clone, Copy)]
pub(super) struct Nums<const N: usize> {
    pub(super) v: [f64; N],
    pub(super) locs: [Loc; N],
    /// The whole attribute value.
    pub(super) loc: Loc,
}

/// An `<origin>` element (or its absence).
#[derive(Clone, Copy, Default)]
pub(super) struct Pose {
    pub(super) xyz: Option<Nums<3>>,
    pub(super) rpy: Option<Nums<3>>,
    /// The `<origin>` element, when written.
    pub(super) loc: Option<Loc>,
}

impl Pose {
    pub(super) fn tf(&self) -> Tf {
        let p = self.xyz.map_or([0.0; 3], |n| n.v);
        let rpy = self.rpy.map_or([0.0; 3], |n| n.v);
        Tf {
            r: rpy_to_matrix(rpy),
            p,
        }
    }

    pub(super) fn has_rotation(&self) -> bool {
        self.rpy.is_some_and(|n| n.v.iter().any(|a| *a != 0.0))
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
}

pub(super) struct RawLimit {
    pub(super) lower: Option<(f64, Loc)>,
    pub(super) upper: Option<(f64, Loc)>,
    pub(super) velocity: Option<(f64, Loc)>,
    pub(super) loc: Loc,
}

pub(super) struct RawJoint {
    pub(super) name: String,
    pub(super) name_loc: Loc,
    pub(super) loc: Loc,
    pub(super) path: String,
    pub(super) kind: Kind,
    pub(super) type_loc: Loc,
    pub(super) parent: usize,
    pub(super) parent_loc: Loc,
    pub(super) child: usize,
    pub(super) child_loc: Loc,
    pub(super) origin: Pose,
    pub(super) axis: Option<Nums<3>>,
    pub(super) limit: Option<RawLimit>,
}

pub(super) struct RawInertial {
    pub(super) mass: f64,
    pub(super) mass_loc: Loc,
    pub(super) origin: Pose,
    /// ixx, ixy, ixz, iyy, iyz, izz.
    pub(super) inertia: [f64; 6],
    pub(super) inertia_locs: [Loc; 6],
    pub(super) inertia_loc: Loc,
    pub(super) loc: Loc,
}

pub(super) struct RawLink {
    pub(super) name: String,
    pub(super) loc: Loc,
    pub(super) path: String,
    pub(super) inertial: Option<RawInertial>,
    /// The `<inertial>` was malformed (already reported).
    pub(super) inertial_error: bool,
}

pub(super) const INERTIA_ATTRS: [&str; 6] = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];

// ---------------------------------------------------------------------------
// Reading.

/// Turns byte positions into [`Loc`]s and collects diagnostics.
pub(super) struct Reader<'t> {
    pub(super) text: &'t str,
    pub(super) source: usize,
    pub(super) line_starts: Vec<usize>,
    pub(super) diags: Vec<Diagnostic>,
}

impl<'t> Reader<'t> {
    pub(super) fn new(text: &'t str, source: usize) -> Self {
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
    pub(super) fn loc(&self, offset: usize, len: usize) -> Loc {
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
    pub(super) fn loc_at(&self, line: u32, col: u32) -> Loc {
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
    pub(super) fn elem(&self, node: Node) -> Loc {
        let start = node.range().start;
        let len = self.text[start..]
            .char_indices()
            .skip(1)
            .find(|(_, c)| c.is_whitespace() || *c == '>' || *c == '/')
            .map_or(1, |(i, _)| i);
        self.loc(start, len)
    }

    /// The location of an attribute's value (inside the quotes).
    pub(super) fn attr(&self, attr: &Attribute) -> Loc {
        let r = attr.range_value();
        self.loc(r.start, r.end - r.start)
    }

    pub(super) fn error(&mut self, path: &str, loc: Loc, message: String, hint: String) {
        self.diags
            .push(Diagnostic::error(path, loc, message).hint(hint));
    }

    /// An attribute's value and location.
    pub(super) fn attr_str<'a>(&self, node: Node<'a, '_>, name: &str) -> Option<(&'a str, Loc)> {
        node.attribute_node(name)
            .map(|a| (a.value(), self.attr(&a)))
    }

    /// Reads `N` whitespace-separated numbers from attribute `name`; `None`
    /// when the attribute is missing or malformed (reported).
    pub(super) fn nums<const N: usize>(
        &mut self,
        node: Node,
        name: &str,
        path: &str,
    ) -> Option<Nums<N>> {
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
    pub(super) fn num(&mut self, node: Node, name: &str, path: &str) -> Option<(f64, Loc)> {
        self.nums::<1>(node, name, path)
            .map(|n| (n.v[0], n.locs[0]))
    }

    pub(super) fn pose(&mut self, origin: Option<Node>, path: &str) -> Pose {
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

    pub(super) fn inertial(&mut self, node: Node, path: &str) -> Option<RawInertial> {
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
pub(super) fn tokens(s: &str) -> impl Iterator<Item = (usize, &str)> {
    s.split(|c: char| c.is_whitespace())
        .filter(|t| !t.is_empty())
        .map(move |t| (t.as_ptr() as usize - s.as_ptr() as usize, t))
}

/// The first child element called `name`.
pub(super) fn child<'a, 'i>(node: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}
