//! Serde helpers of the shard files: numbers that read back bit for bit.
//!
//! A finite `f64` is a JSON number (serde_json writes the shortest text
//! that reads back to the same bits; with its `float_roundtrip` feature,
//! which this crate enables, it reads it back exactly); NaN and ±∞, which
//! JSON has no number for, are the strings `"NaN"`, `"inf"` and `"-inf"`.
//! A controller is its label.

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serializer};

use crate::controllers::{CONTENDERS, Contender, contender as by_label};

/// The text of a non-finite `f64`.
fn non_finite(v: f64) -> &'static str {
    if v.is_nan() {
        "NaN"
    } else if v > 0.0 {
        "inf"
    } else {
        "-inf"
    }
}

struct F64Visitor;

impl Visitor<'_> for F64Visitor {
    type Value = f64;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a number, \"NaN\", \"inf\" or \"-inf\"")
    }

    fn visit_f64<E: de::Error>(self, v: f64) -> Result<f64, E> {
        Ok(v)
    }

    fn visit_u64<E: de::Error>(self, v: u64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_i64<E: de::Error>(self, v: i64) -> Result<f64, E> {
        Ok(v as f64)
    }

    fn visit_str<E: de::Error>(self, v: &str) -> Result<f64, E> {
        match v {
            "NaN" => Ok(f64::NAN),
            "inf" => Ok(f64::INFINITY),
            "-inf" => Ok(f64::NEG_INFINITY),
            _ => Err(E::invalid_value(de::Unexpected::Str(v), &self)),
        }
    }
}

/// `#[serde(with = "exact::f64")]`: a finite value as a number, else its
/// text.
pub mod f64 {
    use super::*;

    /// Writes `v`.
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_str(non_finite(*v))
        }
    }

    /// Reads a value [`serialize`] wrote.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        d.deserialize_any(F64Visitor)
    }
}

/// `#[serde(with = "exact::opt_f64")]`: `None` as `null`, a value as
/// [`f64`](self::f64) writes it.
pub mod opt_f64 {
    use super::*;

    /// Writes `v`.
    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => super::f64::serialize(v, s),
            None => s.serialize_none(),
        }
    }

    struct OptVisitor;

    impl<'de> Visitor<'de> for OptVisitor {
        type Value = Option<f64>;

        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("null, a number, \"NaN\", \"inf\" or \"-inf\"")
        }

        fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }

        fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }

        fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
            super::f64::deserialize(d).map(Some)
        }
    }

    /// Reads a value [`serialize`] wrote.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        d.deserialize_option(OptVisitor)
    }
}

/// The contender of `label`, or an error listing the labels there are.
fn contender_of<E: de::Error>(label: &str) -> Result<Contender, E> {
    by_label(label).ok_or_else(|| {
        let all: Vec<&str> = CONTENDERS.iter().map(|c| c.label).collect();
        E::custom(format!(
            "no controller `{label}` (known: {})",
            all.join(", ")
        ))
    })
}

/// `#[serde(with = "exact::contender")]`: a contender as its label.
pub mod contender {
    use super::*;

    /// Writes the label.
    pub fn serialize<S: Serializer>(c: &Contender, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(c.label)
    }

    /// Reads a label [`serialize`] wrote.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Contender, D::Error> {
        let label = String::deserialize(d)?;
        contender_of(&label)
    }
}

/// `#[serde(with = "exact::contenders")]`: contenders as their labels.
pub mod contenders {
    use super::*;

    /// Writes the labels.
    pub fn serialize<S: Serializer>(cs: &[Contender], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(cs.iter().map(|c| c.label))
    }

    /// Reads labels [`serialize`] wrote.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Contender>, D::Error> {
        Vec::<String>::deserialize(d)?
            .iter()
            .map(|l| contender_of(l))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Serialize, Deserialize)]
    struct Both {
        #[serde(with = "super::f64")]
        v: f64,
        #[serde(with = "super::opt_f64")]
        o: Option<f64>,
    }

    /// The bits of `v`, every NaN as the one NaN (JSON keeps no payload).
    fn bits(v: f64) -> u64 {
        if v.is_nan() {
            f64::NAN.to_bits()
        } else {
            v.to_bits()
        }
    }

    /// Every value reads back with the same bits, ±0, ±∞ and subnormals
    /// included, NaN as NaN, and `None` stays `None`.
    #[test]
    fn values_read_back_bit_for_bit() {
        let mut values = vec![
            0.0,
            -0.0,
            0.1 + 0.2,
            1.0 / 3.0,
            5e-324,
            2.225_073_858_507_201e-308,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::EPSILON,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            123_456_789.0,
            9_007_199_254_740_993.0,
        ];
        // A fixed pseudo-random walk over bit patterns (xorshift).
        let mut x = 0x9e37_79b9_7f4a_7c15_u64;
        for _ in 0..20_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            values.push(f64::from_bits(x));
        }
        for v in values {
            for o in [None, Some(v)] {
                let text = serde_json::to_string(&Both { v, o }).expect("write");
                let back: Both = serde_json::from_str(&text).expect(&text);
                assert_eq!(bits(back.v), bits(v), "{text}");
                assert_eq!(back.o.map(bits), o.map(bits), "{text}");
                // Through a `Value` too (how shard files are read).
                let value: serde_json::Value = serde_json::from_str(&text).expect(&text);
                let back: Both = serde_json::from_value(value).expect(&text);
                assert_eq!(bits(back.v), bits(v), "{text}");
            }
        }
    }

    #[test]
    fn other_strings_are_refused() {
        let e = serde_json::from_str::<Both>(r#"{"v": "nan", "o": null}"#).unwrap_err();
        assert!(e.to_string().contains("\"NaN\""), "{e}");
    }
}
