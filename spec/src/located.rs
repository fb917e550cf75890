//! Values that remember where they were written, and physical quantities.

use core::fmt;
use core::marker::PhantomData;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::de::{self, Deserialize, Deserializer, Visitor};

use crate::units::{Dimension, parse_quantity};

/// A position in a source file (1-based line and column, byte range).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct Loc {
    /// 1-based line; 0 when unknown.
    pub line: u32,
    /// 1-based column (characters); 0 when unknown.
    pub col: u32,
    /// Byte offset of the start.
    pub offset: usize,
    /// Length in bytes (at least 1 when known, so a caret can be drawn).
    pub len: usize,
    /// Which source file (see [`crate::Sources`]); 0 is the spec itself.
    pub source: usize,
}

impl Loc {
    /// Converts a serde-saphyr location.
    pub fn from_saphyr(loc: &serde_saphyr::Location) -> Loc {
        let span = loc.span();
        Loc {
            line: loc.line() as u32,
            col: loc.column() as u32,
            offset: span.byte_offset().unwrap_or(span.offset()) as usize,
            len: span.byte_len().unwrap_or(span.len()).max(1) as usize,
            source: 0,
        }
    }

    /// The location of a 1-based line and character column in `text`, with
    /// the byte offset computed from them (clamped to the text).
    pub fn at_line_col(text: &str, line: usize, col: usize, source: usize) -> Loc {
        // Line starts under YAML's line breaks: `\n`, `\r\n` and a lone `\r`.
        let bytes = text.as_bytes();
        let mut start = 0;
        let mut current = 1;
        let mut i = 0;
        while current < line && i < bytes.len() {
            match bytes[i] {
                b'\n' => {
                    current += 1;
                    start = i + 1;
                }
                b'\r' if bytes.get(i + 1) != Some(&b'\n') => {
                    current += 1;
                    start = i + 1;
                }
                _ => {}
            }
            i += 1;
        }
        if current < line {
            start = text.len();
        }
        // A column past the end of the line stays on it (before the break).
        let end = text[start..]
            .find(['\n', '\r'])
            .map_or(text.len(), |e| start + e);
        let offset = text[start..end]
            .char_indices()
            .nth(col.saturating_sub(1))
            .map_or(end, |(i, _)| start + i);
        let len = text[offset..].chars().next().map_or(1, char::len_utf8);
        Loc {
            line: line as u32,
            col: col as u32,
            offset,
            len,
            source,
        }
    }

    /// The location of byte `offset` in `text` (clamped down to a character
    /// boundary), counting YAML's line breaks `\n`, `\r\n` and a lone `\r`.
    pub fn at_offset(text: &str, offset: usize, source: usize) -> Loc {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let (mut line, mut col) = (1u32, 1u32);
        let bytes = text.as_bytes();
        for (i, c) in text[..offset].char_indices() {
            match c {
                '\n' => (line, col) = (line + 1, 1),
                '\r' if bytes.get(i + 1) != Some(&b'\n') => (line, col) = (line + 1, 1),
                '\r' => {}
                _ => col += 1,
            }
        }
        let len = text[offset..].chars().next().map_or(1, char::len_utf8);
        Loc {
            line,
            col,
            offset,
            len,
            source,
        }
    }

    /// True when the position is known.
    pub fn is_known(&self) -> bool {
        self.line > 0
    }
}

/// A deserialized value with the location of its YAML node.
#[derive(Debug, Clone, PartialEq)]
pub struct Located<T> {
    /// The value.
    pub value: T,
    /// Where it was written.
    pub loc: Loc,
}

impl<T> core::ops::Deref for Located<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.value
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Located<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let spanned = serde_saphyr::Spanned::<T>::deserialize(d)?;
        Ok(Located {
            loc: Loc::from_saphyr(&spanned.referenced),
            value: spanned.value,
        })
    }
}

impl<T: JsonSchema> JsonSchema for Located<T> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        T::schema_name()
    }
    fn inline_schema() -> bool {
        T::inline_schema()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        T::json_schema(generator)
    }
}

/// What a quantity field accepts: a name for messages and the unit dimensions.
pub trait QuantityKind {
    /// Human name ("length", "pressure").
    const NAME: &'static str;
    /// The dimensions a written unit may have.
    const ACCEPTS: &'static [Dimension];
    /// An example for hints and the schema description.
    const EXAMPLE: &'static str;
}

macro_rules! quantity_kinds {
    ($($(#[$doc:meta])* $ty:ident = $name:literal, $example:literal, [$($dim:expr),+];)+) => {
        $(
            $(#[$doc])*
            #[derive(Debug, Clone, Copy, PartialEq, JsonSchema)]
            pub struct $ty;
            impl QuantityKind for $ty {
                const NAME: &'static str = $name;
                const ACCEPTS: &'static [Dimension] = &[$($dim),+];
                const EXAMPLE: &'static str = $example;
            }
        )+
    };
}

quantity_kinds! {
    /// Metres.
    Length = "length", "63 mm", [Dimension::LENGTH];
    /// Cubic metres.
    Volume = "volume", "0.12 L", [Dimension::VOLUME];
    /// Kilograms.
    Mass = "mass", "55 kg", [Dimension::MASS];
    /// Seconds.
    Time = "time", "20 s", [Dimension::TIME];
    /// Hertz; a period in seconds is not accepted, write `1/300 s` as `300 Hz`.
    Frequency = "frequency", "300 Hz", [Dimension::FREQUENCY];
    /// Pascals.
    Pressure = "pressure", "10 MPa", [Dimension::PRESSURE];
    /// Radians.
    Angle = "angle", "20 deg", [Dimension::ANGLE];
    /// m³/s.
    Flow = "volume flow", "40 L/min", [Dimension::FLOW];
    /// kg·m².
    Inertia = "moment of inertia", "7.1 kg*m^2", [Dimension::INERTIA];
    /// m³/(s·Pa).
    Leakage = "leakage coefficient", "1e-13 m^3/(s*Pa)", [Dimension::LEAKAGE];
    /// Dimensionless ratio.
    Ratio = "ratio", "0.7", [Dimension::NONE];
    /// m/s².
    Acceleration = "acceleration", "9.81 m/s^2", [Dimension::ACCELERATION];
    /// Joint position: rad for revolute joints, m for prismatic ones.
    JointPosition = "joint position (angle or length)", "20 deg", [Dimension::ANGLE, Dimension::LENGTH];
    /// Joint velocity: rad/s or m/s.
    JointVelocity = "joint velocity", "0.43 rad/s", [Dimension::ANGULAR_VELOCITY, Dimension::VELOCITY];
    /// Joint acceleration: rad/s² or m/s².
    JointAcceleration = "joint acceleration", "2 rad/s^2", [Dimension::ANGULAR_ACCELERATION, Dimension::ACCELERATION];
    /// Generalized joint force: N·m for revolute joints, N for prismatic ones.
    JointForce = "joint torque or force", "40 N*m", [Dimension::TORQUE, Dimension::FORCE];
    /// LuGre bristle stiffness σ0: N·m/rad or N/m.
    BristleStiffness = "bristle stiffness", "4e4 N*m/rad", [Dimension::new(1, 2, -2, -1), Dimension::new(1, 0, -2, 0)];
    /// Damping per joint velocity (σ1, σ2, viscous): N·m·s/rad or N·s/m.
    JointDamping = "joint damping", "60 N*m*s/rad", [Dimension::new(1, 2, -1, -1), Dimension::new(1, 0, -1, 0)];
    /// Feedback rate `1/s` (K1, k_p, k_F).
    Rate = "rate (1/s)", "20 1/s", [Dimension::FREQUENCY];
    /// Angular frequency of a sine, rad/s.
    AngularFrequency = "angular frequency", "1.5 rad/s", [Dimension::ANGULAR_VELOCITY];
    /// Force in newtons (cylinder force, hysteresis ΔF).
    Force = "force", "2 kN", [Dimension::FORCE];
    /// A gain in SI units written as a bare number.
    Gain = "gain (bare SI number)", "50", [Dimension::NONE];
}

/// A physical quantity in SI units with the location it was written at.
///
/// Written as a bare number (SI) or a string with a unit (`"63 mm"`).
#[derive(Clone, Copy, PartialEq)]
pub struct Q<K> {
    /// Value in SI units.
    pub si: f64,
    /// Dimension of the unit that was written; `None` for a bare number.
    pub written_dim: Option<Dimension>,
    /// Where it was written.
    pub loc: Loc,
    kind: PhantomData<K>,
}

impl<K> fmt::Debug for Q<K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.si)
    }
}

impl<K> Q<K> {
    /// A bare SI quantity read at `loc` (e.g. from a URDF attribute).
    pub fn new(si: f64, loc: Loc) -> Self {
        Q {
            si,
            written_dim: None,
            loc,
            kind: PhantomData,
        }
    }

    /// A quantity that was not written in the file (a default).
    pub fn default_si(si: f64) -> Self {
        Q {
            si,
            written_dim: None,
            loc: Loc::default(),
            kind: PhantomData,
        }
    }
}

/// The problem with a quantity as written, with a hint for fixing it.
#[derive(Debug, Clone, PartialEq)]
pub struct QuantityProblem {
    /// What is wrong.
    pub message: String,
    /// What to do.
    pub hint: String,
}

/// Reads a quantity string for a field that accepts `accepts`. Shared by the
/// structural pass (which reports every problem) and deserialization.
pub fn read_quantity(
    text: &str,
    name: &str,
    accepts: &[Dimension],
    example: &str,
) -> Result<(f64, Option<Dimension>), QuantityProblem> {
    let units_hint = || {
        let symbols: Vec<_> = accepts
            .iter()
            .flat_map(|d| crate::units::unit_examples(*d))
            .collect();
        if symbols.is_empty() {
            format!(
                "write {} like `{example}` or a bare SI number",
                crate::units::with_article(name)
            )
        } else {
            format!(
                "write {} like `{example}`; units: {}",
                crate::units::with_article(name),
                symbols.join(", ")
            )
        }
    };
    let parsed = parse_quantity(text).map_err(|e| {
        let hint = match &e {
            crate::units::UnitError::UnknownUnit {
                suggestion: Some(s),
                ..
            } => format!("did you mean `{s}`? {}", units_hint()),
            _ => units_hint(),
        };
        if let crate::units::UnitError::NonFinite(t) = &e {
            return QuantityProblem {
                message: format!(
                    "`{}` is not {}: NaN and infinity are not quantities",
                    crate::units::clip(t),
                    crate::units::with_article(name)
                ),
                hint: format!("write a finite value like `{example}`"),
            };
        }
        QuantityProblem {
            message: format!("{e} in {name} `{}`", crate::units::clip(text)),
            hint,
        }
    })?;
    if let Some(dim) = parsed.dim
        && !accepts.contains(&dim)
    {
        return Err(QuantityProblem {
            message: format!("`{text}` is a {}, but this field is a {name}", dim.name()),
            hint: units_hint(),
        });
    }
    Ok((parsed.si, parsed.dim))
}

/// Accepts a YAML number or string.
enum RawQuantity {
    Number(f64),
    Text(String),
}

impl<'de> Deserialize<'de> for RawQuantity {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = RawQuantity;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a number or a string with a unit")
            }
            fn visit_f64<E>(self, v: f64) -> Result<RawQuantity, E> {
                Ok(RawQuantity::Number(v))
            }
            fn visit_i64<E>(self, v: i64) -> Result<RawQuantity, E> {
                Ok(RawQuantity::Number(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> Result<RawQuantity, E> {
                Ok(RawQuantity::Number(v as f64))
            }
            fn visit_str<E>(self, v: &str) -> Result<RawQuantity, E> {
                Ok(RawQuantity::Text(v.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

impl<'de, K: QuantityKind> Deserialize<'de> for Q<K> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let raw = Located::<RawQuantity>::deserialize(d)?;
        let (si, written_dim) = match &raw.value {
            RawQuantity::Number(v) if v.is_finite() => (*v, None),
            RawQuantity::Number(_) => return Err(de::Error::custom("number is not finite")),
            RawQuantity::Text(t) => read_quantity(t, K::NAME, K::ACCEPTS, K::EXAMPLE)
                .map_err(|p| de::Error::custom(p.message))?,
        };
        Ok(Q {
            si,
            written_dim,
            loc: raw.loc,
            kind: PhantomData,
        })
    }
}

/// Schema extension key naming the accepted dimensions of a quantity; the
/// structural pass reads it so editor schema and checker never disagree.
pub const QUANTITY_EXTENSION: &str = "x-hydrac-quantity";

impl<K: QuantityKind> JsonSchema for Q<K> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("Quantity_{}", K::NAME.replace([' ', '(', ')', '/'], "_")).into()
    }
    fn inline_schema() -> bool {
        true
    }
    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        let dims: Vec<[i8; 4]> = K::ACCEPTS.iter().map(|d| [d.kg, d.m, d.s, d.rad]).collect();
        json_schema!({
            "description": format!("A {}: a bare number in SI units or a string with a unit, e.g. \"{}\".", K::NAME, K::EXAMPLE),
            "anyOf": [
                { "type": "number" },
                { "type": "string", "pattern": "^\\s*[-+]?[0-9._]+([eE][-+]?[0-9]+)?(/[0-9._]+)?\\s*.*$" }
            ],
            "x-hydrac-quantity": { "name": K::NAME, "example": K::EXAMPLE, "dimensions": dims },
        })
    }
}
