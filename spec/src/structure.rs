//! The structural pass: walks the located YAML tree against the language's
//! JSON Schema and reports every unknown key (with "did you mean"), missing
//! key, wrong type, unknown variant and malformed or mis-dimensioned quantity
//! at once. Using the very schema that `hydrac schema` prints keeps the editor
//! and the checker in agreement; serde then only deserializes documents that
//! already passed.

use serde_json::{Map, Value};

use crate::diag::Diagnostic;
use crate::located::{Loc, read_quantity};
use crate::node::{Node, NodeKind};
use crate::units::Dimension;

/// The key of a YAML path: `bore` of `cylinders[0].bore`, `limits` of
/// `joints[1].limits[0]`.
fn last_key(path: &str) -> &str {
    let tail = path.rsplit('.').next().unwrap_or(path);
    tail.split('[').next().unwrap_or(tail)
}

/// A bare (SI) number that is off by orders of magnitude for its field,
/// as the SI unit and the unit the writer most likely meant: `bore: 100`
/// is 100 m (meant mm), `supply: 160` is 160 Pa (meant bar), `phi: 143.2`
/// is 143.2 rad (meant deg), `rated_flow: 25` is 25 m³/s (meant L/min).
/// Zero is never flagged (`tank: 0` is plausible); the bounds are far
/// outside any hydraulic manipulator, so a plausible SI value is never
/// refused.
fn implausible_bare(path: &str, quantity: &str, v: f64) -> Option<(&'static str, &'static str)> {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() {
        return None;
    }
    match quantity {
        // A cylinder's bore or rod of a metre or more; any other length
        // (stroke, mounting distances, origins) above 50 m.
        "length" => {
            let limit = if matches!(last_key(path), "bore" | "rod") {
                1.0
            } else {
                50.0
            };
            (a >= limit).then_some(("m", "mm"))
        }
        // Hydraulic pressures below 10 kPa (other than 0): bar for values
        // that look like bar, MPa for small ones (`tank: 0.2`).
        "pressure" => (a < 1e4).then_some(("Pa", if a >= 1.0 { "bar" } else { "MPa" })),
        // An angle beyond a full turn.
        "angle" => (a > std::f64::consts::TAU).then_some(("rad", "deg")),
        // Above 0.1 m³/s (6000 L/min).
        "volume flow" => (a > 0.1).then_some(("m^3/s", "L/min")),
        _ => None,
    }
}

/// How YAML spells a non-finite number (`.nan`, `.inf`, `-.inf`).
fn yaml_non_finite(v: f64) -> &'static str {
    if v.is_nan() {
        ".nan"
    } else if v > 0.0 {
        ".inf"
    } else {
        "-.inf"
    }
}

/// Checks `root` against `schema`, appending one diagnostic per problem.
pub fn check(root: &Node, schema: &Value, out: &mut Vec<Diagnostic>) {
    let empty = Map::new();
    let defs = schema
        .get("$defs")
        .and_then(Value::as_object)
        .unwrap_or(&empty);
    let mut walker = Walker { defs, out };
    walker.walk(root, schema, "");
}

/// Picks the closest candidate for a misspelt name.
pub fn did_you_mean<'a>(
    name: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| {
            (
                strsim::jaro_winkler(&name.to_lowercase(), &c.to_lowercase()),
                c,
            )
        })
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

struct Walker<'a> {
    defs: &'a Map<String, Value>,
    out: &'a mut Vec<Diagnostic>,
}

static EMPTY: std::sync::LazyLock<Map<String, Value>> = std::sync::LazyLock::new(Map::new);

impl<'a> Walker<'a> {
    fn defs_empty(&self) -> &'static Map<String, Value> {
        &EMPTY
    }

    fn resolve(&self, schema: &'a Value) -> &'a Value {
        let mut s = schema;
        for _ in 0..16 {
            match s.get("$ref").and_then(Value::as_str) {
                Some(r) => match r
                    .strip_prefix("#/$defs/")
                    .and_then(|name| self.defs.get(name))
                {
                    Some(target) => s = target,
                    None => return s,
                },
                None => return s,
            }
        }
        s
    }

    fn error(&mut self, path: &str, loc: Loc, message: String, hint: Option<String>) {
        let mut d = Diagnostic::error(path, loc, message);
        d.hint = hint;
        self.out.push(d);
    }

    fn walk(&mut self, node: &Node, schema: &'a Value, path: &str) {
        let schema = self.resolve(schema);
        if let Some(q) = schema.get(crate::located::QUANTITY_EXTENSION) {
            self.quantity(node, q, path);
            return;
        }
        if let Some(branches) = schema.get("oneOf").and_then(Value::as_array) {
            self.one_of(node, branches, path);
            return;
        }
        if let Some(branches) = schema.get("anyOf").and_then(Value::as_array) {
            self.any_of(node, branches, path);
            return;
        }
        if let Some(values) = schema.get("enum").and_then(Value::as_array) {
            self.string_enum(node, values, path);
            return;
        }
        if let Some(c) = schema.get("const").and_then(Value::as_str) {
            self.string_enum(node, &[Value::String(c.to_string())], path);
            return;
        }
        let types: Vec<&str> = match schema.get("type") {
            Some(Value::String(t)) => vec![t.as_str()],
            Some(Value::Array(ts)) => ts.iter().filter_map(Value::as_str).collect(),
            _ => return, // `true` schema: anything goes
        };
        if matches!(node.kind, NodeKind::Null) && types.contains(&"null") {
            return;
        }
        let accepted = |t: &str| types.contains(&t);
        match &node.kind {
            NodeKind::Map(_) if accepted("object") => self.object(node, schema, path),
            NodeKind::Seq(_) if accepted("array") => self.array(node, schema, path),
            NodeKind::Integer(i) if accepted("integer") || accepted("number") => {
                self.integer_range(*i, node.loc, schema, path)
            }
            NodeKind::Number(v)
                if !v.is_finite() && (accepted("number") || accepted("integer")) =>
            {
                self.error(
                    path,
                    node.loc,
                    format!(
                        "`{}` is not a usable number: NaN and infinity are not allowed in a spec",
                        yaml_non_finite(*v)
                    ),
                    Some("write a finite number".into()),
                )
            }
            NodeKind::Number(_) if accepted("number") => {}
            NodeKind::Number(v) if accepted("integer") => self.error(
                path,
                node.loc,
                format!("expected a whole number, found {v}"),
                None,
            ),
            NodeKind::Bool(_) if accepted("boolean") => {}
            // Scalars read as strings wherever text is expected (`name: 123`).
            NodeKind::Str(_) | NodeKind::Integer(_) | NodeKind::Number(_) | NodeKind::Bool(_)
                if accepted("string") => {}
            other => {
                let expected = types
                    .iter()
                    .filter(|t| **t != "null")
                    .map(|t| match *t {
                        "object" => "a mapping",
                        "array" => "a list",
                        "integer" => "a whole number",
                        "number" => "a number",
                        "boolean" => "true or false",
                        "string" => "a string",
                        _ => "a value",
                    })
                    .collect::<Vec<_>>()
                    .join(" or ");
                let hint = schema
                    .get("description")
                    .and_then(Value::as_str)
                    .map(str::to_string);
                self.error(
                    path,
                    node.loc,
                    format!("expected {expected}, found {}", other.type_name()),
                    hint,
                );
            }
        }
    }

    fn integer_range(&mut self, v: i64, loc: Loc, schema: &Value, path: &str) {
        let min = schema.get("minimum").and_then(Value::as_f64);
        let max = schema.get("maximum").and_then(Value::as_f64);
        let v = v as f64;
        if min.is_some_and(|m| v < m) || max.is_some_and(|m| v > m) {
            self.error(
                path,
                loc,
                format!(
                    "{v} is out of range [{}, {}]",
                    min.map_or("-inf".into(), |m| m.to_string()),
                    max.map_or("inf".into(), |m| m.to_string())
                ),
                None,
            );
        }
    }

    fn object(&mut self, node: &Node, schema: &'a Value, path: &str) {
        let NodeKind::Map(entries) = &node.kind else {
            return;
        };
        let props = schema.get("properties").and_then(Value::as_object);
        let props = props.unwrap_or(self.defs_empty());
        let additional = schema.get("additionalProperties");
        // A misspelt key is reported once, as unknown with its correction,
        // not a second time as the missing key it was meant to be.
        let mut suggested: Vec<&str> = Vec::new();
        for (key, value) in entries {
            let child = join(path, &key.name);
            if let Some(prop) = props.get(&key.name) {
                self.walk(value, prop, &child);
            } else if let Some(add) = additional.filter(|a| a.is_object()) {
                self.walk(value, add, &child);
            } else if additional == Some(&Value::Bool(false)) {
                let known: Vec<&str> = props.keys().map(String::as_str).collect();
                let suggestion = did_you_mean(&key.name, known.iter().copied());
                if let Some(s) = suggestion {
                    suggested.push(s);
                }
                let hint = match suggestion {
                    Some(s) => format!("did you mean `{s}`?"),
                    None => format!("known keys here: {}", known.join(", ")),
                };
                self.error(
                    &child,
                    key.loc,
                    format!("unknown key `{}`", key.name),
                    Some(hint),
                );
            }
        }
        if let Some(required) = schema.get("required").and_then(Value::as_array) {
            for name in required.iter().filter_map(Value::as_str) {
                if !entries.iter().any(|(k, _)| k.name == name) && !suggested.contains(&name) {
                    let description = props
                        .get(name)
                        .map(|p| self.resolve(p))
                        .and_then(|p| p.get("description"))
                        .and_then(Value::as_str)
                        .unwrap_or("");
                    self.error(
                        path,
                        node.loc,
                        format!("missing key `{name}`"),
                        Some(
                            format!("add `{name}:` here. {description}")
                                .trim()
                                .to_string(),
                        ),
                    );
                }
            }
        }
    }

    fn array(&mut self, node: &Node, schema: &'a Value, path: &str) {
        let NodeKind::Seq(items) = &node.kind else {
            return;
        };
        let min = schema.get("minItems").and_then(Value::as_u64);
        let max = schema.get("maxItems").and_then(Value::as_u64);
        let n = items.len() as u64;
        if min == max && min.is_some_and(|m| m != n) {
            self.error(
                path,
                node.loc,
                format!("expected exactly {} items, found {n}", min.unwrap_or(0)),
                schema
                    .get("description")
                    .and_then(Value::as_str)
                    .map(str::to_string),
            );
        } else if min.is_some_and(|m| n < m) || max.is_some_and(|m| n > m) {
            self.error(
                path,
                node.loc,
                format!("expected between {min:?} and {max:?} items, found {n}"),
                None,
            );
        }
        if let Some(item_schema) = schema.get("items") {
            for (i, item) in items.iter().enumerate() {
                self.walk(item, item_schema, &format!("{path}[{i}]"));
            }
        }
    }

    fn quantity(&mut self, node: &Node, q: &Value, path: &str) {
        let name = q.get("name").and_then(Value::as_str).unwrap_or("quantity");
        let example = q.get("example").and_then(Value::as_str).unwrap_or("");
        let dims: Vec<Dimension> = q
            .get("dimensions")
            .and_then(Value::as_array)
            .map(|ds| {
                ds.iter()
                    .filter_map(|d| {
                        let e: Vec<i8> = d
                            .as_array()?
                            .iter()
                            .filter_map(|x| x.as_i64().map(|v| v as i8))
                            .collect();
                        (e.len() == 4).then(|| Dimension::new(e[0], e[1], e[2], e[3]))
                    })
                    .collect()
            })
            .unwrap_or_default();
        match &node.kind {
            NodeKind::Number(v) if !v.is_finite() => self.error(
                path,
                node.loc,
                format!(
                    "`{}` is not {}: NaN and infinity are not quantities",
                    yaml_non_finite(*v),
                    crate::units::with_article(name)
                ),
                Some(format!("write a finite value like `{example}`")),
            ),
            NodeKind::Number(_) | NodeKind::Integer(_) => {
                let v = match node.kind {
                    NodeKind::Number(v) => v,
                    NodeKind::Integer(i) => i as f64,
                    _ => unreachable!(),
                };
                if let Some((si, meant)) = implausible_bare(path, name, v) {
                    let key = last_key(path);
                    self.error(
                        path,
                        node.loc,
                        format!(
                            "`{v}` has no unit, so it reads as {v} {si}, implausible for `{key}`; did you mean {v} {meant}?"
                        ),
                        Some(format!(
                            "bare numbers are SI ({si}); write the unit: `{key}: {v} {meant}`"
                        )),
                    );
                }
            }
            NodeKind::Str(text) => {
                if let Err(p) = read_quantity(text, name, &dims, example) {
                    self.error(path, node.loc, p.message, Some(p.hint));
                }
            }
            other => self.error(
                path,
                node.loc,
                format!("expected a {name}, found {}", other.type_name()),
                Some(format!(
                    "write a number in SI units or a string with a unit, like `{example}`"
                )),
            ),
        }
    }

    fn any_of(&mut self, node: &Node, branches: &'a [Value], path: &str) {
        let is_null =
            |b: &Value| self.resolve(b).get("type") == Some(&Value::String("null".into()));
        if matches!(node.kind, NodeKind::Null) && branches.iter().any(is_null) {
            return;
        }
        let candidates: Vec<&Value> = branches.iter().filter(|b| !is_null(b)).collect();
        let mut best: Option<Vec<Diagnostic>> = None;
        for branch in candidates {
            let mut found = Vec::new();
            Walker {
                defs: self.defs,
                out: &mut found,
            }
            .walk(node, branch, path);
            if found.is_empty() {
                return;
            }
            if best.as_ref().is_none_or(|b| found.len() < b.len()) {
                best = Some(found);
            }
        }
        self.out.extend(best.unwrap_or_default());
    }

    /// Externally tagged enums: a bare string for unit variants, or a mapping
    /// with exactly one key naming the variant.
    fn one_of(&mut self, node: &Node, branches: &'a [Value], path: &str) {
        let mut unit_names: Vec<String> = Vec::new();
        let mut data_variants: Vec<(String, &'a Value)> = Vec::new();
        for b in branches {
            let b = self.resolve(b);
            if let Some(vals) = b.get("enum").and_then(Value::as_array) {
                unit_names.extend(vals.iter().filter_map(Value::as_str).map(str::to_string));
            } else if let Some(c) = b.get("const").and_then(Value::as_str) {
                unit_names.push(c.to_string());
            } else if let Some(props) = b.get("properties").and_then(Value::as_object) {
                for (k, v) in props {
                    data_variants.push((k.clone(), v));
                }
            }
        }
        let all: Vec<&str> = unit_names
            .iter()
            .map(String::as_str)
            .chain(data_variants.iter().map(|(k, _)| k.as_str()))
            .collect();
        let listing = || {
            all.iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match &node.kind {
            NodeKind::Str(s) if unit_names.contains(s) => {}
            NodeKind::Str(s) if data_variants.iter().any(|(k, _)| k == s) => self.error(
                path,
                node.loc,
                format!("`{s}` needs parameters"),
                Some(format!("write `{s}: {{ ... }}` with its keys")),
            ),
            NodeKind::Map(entries) if entries.len() == 1 => {
                let (key, value) = &entries[0];
                match data_variants.iter().find(|(k, _)| *k == key.name) {
                    Some((_, schema)) => self.walk(value, schema, &join(path, &key.name)),
                    None => {
                        let hint = match did_you_mean(&key.name, all.iter().copied()) {
                            Some(s) => format!("did you mean `{s}`? expected one of {}", listing()),
                            None => format!("expected one of {}", listing()),
                        };
                        self.error(
                            &join(path, &key.name),
                            key.loc,
                            format!("unknown kind `{}`", key.name),
                            Some(hint),
                        );
                    }
                }
            }
            NodeKind::Map(entries) => self.error(
                path,
                node.loc,
                format!(
                    "expected exactly one of {}, found {} keys",
                    listing(),
                    entries.len()
                ),
                Some("choose one kind and put its parameters under it".into()),
            ),
            NodeKind::Str(s) => {
                let hint = match did_you_mean(s, all.iter().copied()) {
                    Some(c) => format!("did you mean `{c}`? expected one of {}", listing()),
                    None => format!("expected one of {}", listing()),
                };
                self.error(path, node.loc, format!("unknown kind `{s}`"), Some(hint));
            }
            other => self.error(
                path,
                node.loc,
                format!("expected one of {}, found {}", listing(), other.type_name()),
                None,
            ),
        }
    }

    fn string_enum(&mut self, node: &Node, values: &[Value], path: &str) {
        let names: Vec<&str> = values.iter().filter_map(Value::as_str).collect();
        let listing = names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ");
        match &node.kind {
            NodeKind::Str(s) if names.contains(&s.as_str()) => {}
            NodeKind::Str(s) => {
                let hint = match did_you_mean(s, names.iter().copied()) {
                    Some(c) => format!("did you mean `{c}`? expected one of {listing}"),
                    None => format!("expected one of {listing}"),
                };
                self.error(path, node.loc, format!("unknown value `{s}`"), Some(hint));
            }
            other => self.error(
                path,
                node.loc,
                format!("expected one of {listing}, found {}", other.type_name()),
                None,
            ),
        }
    }
}
