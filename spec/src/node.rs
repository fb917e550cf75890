//! The YAML front end: one place that calls serde-saphyr, with resource
//! limits, producing either a located tree (for the structural pass) or the
//! typed [`crate::Spec`].

use std::fmt;

use serde::Deserialize;
use serde::de::{DeserializeOwned, Deserializer, MapAccess, SeqAccess, Visitor};
use serde_saphyr::{Budget, Options, Spanned};

use crate::diag::Diagnostic;
use crate::located::Loc;

/// Largest spec file accepted. A manipulator spec is a few kB; anything near
/// this is a mistake (or hostile) and is refused before parsing.
pub const MAX_INPUT_BYTES: usize = 4 * 1024 * 1024;

/// Deepest nesting accepted; the language itself needs fewer than 10 levels.
pub const MAX_DEPTH: usize = 64;

/// A YAML node with its location.
#[derive(Debug, Clone)]
pub struct Node {
    /// What the node holds.
    pub kind: NodeKind,
    /// Where it starts.
    pub loc: Loc,
}

/// The value of a YAML node.
#[derive(Debug, Clone)]
pub enum NodeKind {
    /// `~`, `null` or an empty value.
    Null,
    /// `true` / `false`.
    Bool(bool),
    /// A number.
    Number(f64),
    /// An integer that also records exactness.
    Integer(i64),
    /// A string scalar.
    Str(String),
    /// A sequence.
    Seq(Vec<Node>),
    /// A mapping, keys in file order.
    Map(Vec<(Key, Node)>),
}

/// A mapping key with its location.
#[derive(Debug, Clone)]
pub struct Key {
    /// The key text.
    pub name: String,
    /// Where it is.
    pub loc: Loc,
}

impl NodeKind {
    /// A short name of the node's type for messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            NodeKind::Null => "null",
            NodeKind::Bool(_) => "a boolean",
            NodeKind::Number(_) | NodeKind::Integer(_) => "a number",
            NodeKind::Str(_) => "a string",
            NodeKind::Seq(_) => "a list",
            NodeKind::Map(_) => "a mapping",
        }
    }
}

struct RawNode(NodeKind);

impl<'de> Deserialize<'de> for RawNode {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawNode;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("any YAML value")
            }
            fn visit_bool<E>(self, v: bool) -> Result<RawNode, E> {
                Ok(RawNode(NodeKind::Bool(v)))
            }
            fn visit_i64<E>(self, v: i64) -> Result<RawNode, E> {
                Ok(RawNode(NodeKind::Integer(v)))
            }
            fn visit_u64<E>(self, v: u64) -> Result<RawNode, E> {
                Ok(RawNode(match i64::try_from(v) {
                    Ok(i) => NodeKind::Integer(i),
                    Err(_) => NodeKind::Number(v as f64),
                }))
            }
            fn visit_f64<E>(self, v: f64) -> Result<RawNode, E> {
                Ok(RawNode(NodeKind::Number(v)))
            }
            fn visit_str<E>(self, v: &str) -> Result<RawNode, E> {
                Ok(RawNode(NodeKind::Str(v.to_string())))
            }
            fn visit_unit<E>(self) -> Result<RawNode, E> {
                Ok(RawNode(NodeKind::Null))
            }
            fn visit_none<E>(self) -> Result<RawNode, E> {
                Ok(RawNode(NodeKind::Null))
            }
            fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<RawNode, D::Error> {
                RawNode::deserialize(d)
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<RawNode, A::Error> {
                let mut items = Vec::new();
                while let Some(item) = seq.next_element::<Spanned<RawNode>>()? {
                    items.push(to_node(item));
                }
                Ok(RawNode(NodeKind::Seq(items)))
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<RawNode, A::Error> {
                let mut entries = Vec::new();
                while let Some(key) = map.next_key::<Spanned<String>>()? {
                    let value = map.next_value::<Spanned<RawNode>>()?;
                    entries.push((
                        Key {
                            name: key.value,
                            loc: Loc::from_saphyr(&key.referenced),
                        },
                        to_node(value),
                    ));
                }
                Ok(RawNode(NodeKind::Map(entries)))
            }
        }
        d.deserialize_any(V)
    }
}

fn to_node(s: Spanned<RawNode>) -> Node {
    Node {
        kind: s.value.0,
        loc: Loc::from_saphyr(&s.referenced),
    }
}

fn options() -> Options {
    let mut budget = Budget::default();
    // A spec has a few hundred nodes; these bounds stop alias bombs and
    // pathological documents long before they cost noticeable time or memory.
    budget.max_events = 1_000_000;
    budget.max_aliases = 1_000;
    budget.max_anchors = 1_000;
    budget.max_depth = MAX_DEPTH;
    budget.max_nodes = 250_000;
    budget.max_total_scalar_bytes = MAX_INPUT_BYTES;
    budget.max_documents = 1;
    let mut options = Options::default();
    options.budget = Some(budget);
    options.alias_limits.max_total_replayed_events = 100_000;
    // YAML 1.1 booleans (`y`, `no`, `on`) silently turn names into booleans.
    options.strict_booleans = true;
    // hydrac renders its own excerpts; keep serde-saphyr's message plain.
    options.with_snippet = false;
    options
}

fn size_check(text: &str, file: &str) -> Result<(), Diagnostic> {
    if text.len() > MAX_INPUT_BYTES {
        return Err(Diagnostic::error(
            "",
            Loc::default(),
            format!(
                "{file} is {} bytes; a manipulator spec must be at most {} bytes",
                text.len(),
                MAX_INPUT_BYTES
            ),
        )
        .hint("check that the path names the spec and not a log or data file"));
    }
    Ok(())
}

/// Turns a serde-saphyr error into a located diagnostic.
pub fn yaml_error(e: &serde_saphyr::Error, text: &str) -> Diagnostic {
    let loc = e
        .location()
        .map(|l| Loc::from_saphyr(&l))
        .unwrap_or_default();
    let loc = Loc {
        len: loc.len.min(text.len().saturating_sub(loc.offset)).max(1),
        ..loc
    };
    // serde-saphyr's Display renders its own snippet; keep the first line only.
    let full = e.to_string();
    let first = full.lines().next().unwrap_or("invalid YAML").trim();
    let first = first.strip_prefix("error: ").unwrap_or(first).to_string();
    let hint = if first.contains("budget") || first.contains("limit") || first.contains("depth") {
        "the document exceeds hydrac's size, depth or alias limits; a spec needs none of that"
    } else {
        "fix the YAML syntax; indentation must use spaces and be consistent"
    };
    Diagnostic::error("", loc, first).hint(hint)
}

/// Parses YAML text into a located tree.
pub fn parse_tree(text: &str, file: &str) -> Result<Node, Diagnostic> {
    size_check(text, file)?;
    let root: Spanned<RawNode> =
        serde_saphyr::from_str_with_options(text, options()).map_err(|e| yaml_error(&e, text))?;
    let node = to_node(root);
    if depth(&node) > MAX_DEPTH {
        return Err(
            Diagnostic::error("", node.loc, "the document is nested too deeply").hint(format!(
                "a spec needs at most {MAX_DEPTH} levels of nesting"
            )),
        );
    }
    Ok(node)
}

fn depth(node: &Node) -> usize {
    1 + match &node.kind {
        NodeKind::Seq(items) => items.iter().map(depth).max().unwrap_or(0),
        NodeKind::Map(entries) => entries.iter().map(|(_, v)| depth(v)).max().unwrap_or(0),
        _ => 0,
    }
}

/// Parses YAML text into a typed value with the same limits.
pub fn parse_typed<T: DeserializeOwned>(text: &str, file: &str) -> Result<T, Diagnostic> {
    size_check(text, file)?;
    serde_saphyr::from_str_with_options(text, options()).map_err(|e| yaml_error(&e, text))
}
