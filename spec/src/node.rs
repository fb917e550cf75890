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
    let mut options = typed_options();
    // The located tree keeps `.nan` and `.inf` as numbers, so the structural
    // pass reports each at its value with what it is (a quantity, a number);
    // the typed pass, which runs only on a clean tree, still rejects them.
    options.non_finite_float_policy = serde_saphyr::NonFiniteFloatPolicy::PassThrough;
    options
}

fn typed_options() -> Options {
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
                "{file} is too large for a manipulator spec: it is {}; the limit is {}",
                crate::files::human_bytes(text.len() as u64),
                crate::files::human_bytes(MAX_INPUT_BYTES as u64)
            ),
        )
        .hint(
            "a spec is a few kB; check that the path names the spec and not a log or data file",
        ));
    }
    Ok(())
}

/// Turns a serde-saphyr error into a located diagnostic. The position is
/// recomputed from line and column, because parser errors carry character
/// offsets, not byte offsets.
pub fn yaml_error(e: &serde_saphyr::Error, text: &str) -> Diagnostic {
    let loc = e
        .location()
        .map(|l| Loc::at_line_col(text, l.line() as usize, l.column() as usize, 0))
        .unwrap_or_default();
    // serde-saphyr's Display may render a snippet; keep the first line only.
    let full = e.to_string();
    let first = full.lines().next().unwrap_or("invalid YAML").trim();
    let first = first.strip_prefix("error: ").unwrap_or(first);
    let (message, hint) = explain_yaml_error(first);
    let syntax = hint.starts_with("check ");
    if let Some(open) = unclosed_flow(text, loc.offset).filter(|_| syntax) {
        let (opener, close) = if text[open.offset..].starts_with('[') {
            ('[', ']')
        } else {
            ('{', '}')
        };
        return Diagnostic::error("", open, format!("this `{opener}` is never closed")).hint(
            format!(
                "add the closing `{close}`; the parser gave up at line {}: {message}",
                loc.line
            ),
        );
    }
    Diagnostic::error("", loc, message).hint(hint)
}

/// The innermost `[` or `{` opened before `before` and not closed by then,
/// ignoring quoted text and comments. Parser errors from an unclosed flow
/// collection surface far from it; this finds the real culprit.
fn unclosed_flow(text: &str, before: usize) -> Option<Loc> {
    let mut stack: Vec<usize> = Vec::new();
    let mut quote: Option<char> = None;
    let mut prev = ' ';
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if i >= before {
            break;
        }
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None => match c {
                '\'' | '"' if prev.is_whitespace() || "[{,:".contains(prev) => quote = Some(c),
                '#' if prev.is_whitespace() => {
                    while chars.peek().is_some_and(|(_, n)| *n != '\n' && *n != '\r') {
                        chars.next();
                    }
                }
                '[' | '{' => stack.push(i),
                ']' | '}' => {
                    stack.pop();
                }
                _ => {}
            },
        }
        prev = c;
    }
    let open = *stack.last()?;
    Some(Loc::at_offset(text, open, 0))
}

/// Rewrites parser messages into hydrac's voice: no internal type names, no
/// repeated position, a hint that fits the problem.
fn explain_yaml_error(raw: &str) -> (String, String) {
    // The position is shown by the diagnostic itself.
    let msg = match raw.rfind(" at line ") {
        Some(i) => &raw[..i],
        None => raw,
    };
    let msg = msg.trim_end_matches(',').trim();
    if let Some(rest) = msg.strip_prefix("duplicate mapping key: ") {
        let key = rest.split(',').next().unwrap_or(rest).trim();
        return (
            format!("duplicate key `{key}`"),
            "each key may appear once in a mapping; delete or merge the repeated entry".into(),
        );
    }
    if msg.contains("budget breached") || msg.contains("limit") {
        let what = if msg.contains("Documents") {
            "the file holds more than one YAML document"
        } else if msg.contains("Depth") {
            "the document is nested too deeply"
        } else if msg.contains("Alias") || msg.contains("alias") || msg.contains("Anchor") {
            "the document uses too many anchors or aliases"
        } else {
            "the document is too large"
        };
        return (
            what.to_string(),
            format!(
                "a manipulator spec is one document of at most {MAX_DEPTH} levels with few aliases; hydrac refuses larger input"
            ),
        );
    }
    if let Some(rest) = msg.strip_prefix("non-finite float `") {
        let value = rest.split('`').next().unwrap_or(".nan");
        return (
            format!(
                "`{value}` is not a usable value: NaN and infinity are not quantities or numbers"
            ),
            "write a finite number, with its unit where the field has one (e.g. `50 mm`)".into(),
        );
    }
    if msg.contains("null into string") {
        return (
            "a key is empty or null".into(),
            "every mapping key needs a name".into(),
        );
    }
    if msg.contains("tabs disallowed") {
        return (
            "a tab is used for indentation".into(),
            "YAML indents with spaces only; replace the tab".into(),
        );
    }
    let hint = if msg.contains("flow") || msg.contains("':'") {
        "check for an unclosed `[` or `{` above this point, or a missing space after `:`"
    } else {
        "check the indentation above this point: nested keys need more spaces than their parent, siblings the same"
    };
    (msg.to_string(), hint.into())
}

/// The first tab in the indentation of any line: YAML forbids it, and the
/// parser reports it one token late.
fn tab_indentation(text: &str) -> Option<Diagnostic> {
    // Lines under YAML's breaks (`\n`, `\r\n`, lone `\r`).
    let mut start = 0;
    while start < text.len() {
        let end = text[start..]
            .find(['\n', '\r'])
            .map_or(text.len(), |e| start + e);
        let line = &text[start..end];
        let indent = line.len() - line.trim_start_matches([' ', '\t']).len();
        if let Some(col) = line[..indent].find('\t') {
            let rest = line[indent..].trim_end();
            // Blank or comment lines do not indent anything.
            if !rest.is_empty() && !rest.starts_with('#') {
                return Some(
                    Diagnostic::error(
                        "",
                        Loc::at_offset(text, start + col, 0),
                        "a tab is used for indentation",
                    )
                    .hint("YAML indents with spaces only; replace the tab"),
                );
            }
        }
        start = end + 1;
    }
    None
}

/// Parses YAML text into a located tree.
pub fn parse_tree(text: &str, file: &str) -> Result<Node, Diagnostic> {
    size_check(text, file)?;
    if let Some(d) = tab_indentation(text) {
        return Err(d);
    }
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
    serde_saphyr::from_str_with_options(text, typed_options()).map_err(|e| yaml_error(&e, text))
}
