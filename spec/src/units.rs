//! Physical units in spec values: `63 mm`, `10 MPa`, `40 L/min`, `1/300 s`.
//!
//! A quantity is a number followed by an optional unit expression. Unit
//! expressions are products and quotients of symbols with optional SI prefixes
//! and integer powers (`kg*m^2`, `m^3/(s*Pa)`, `N·m/rad`). Everything converts
//! to SI. Angles keep their own base dimension so `bore: 20 deg` is caught,
//! although radians are dimensionless in SI.

use core::fmt;

/// Exponents of the base dimensions kg, m, s, rad.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Dimension {
    /// Mass exponent.
    pub kg: i8,
    /// Length exponent.
    pub m: i8,
    /// Time exponent.
    pub s: i8,
    /// Plane-angle exponent.
    pub rad: i8,
}

impl Dimension {
    /// A pure number.
    pub const NONE: Dimension = Dimension::new(0, 0, 0, 0);
    /// Metre.
    pub const LENGTH: Dimension = Dimension::new(0, 1, 0, 0);
    /// Cubic metre.
    pub const VOLUME: Dimension = Dimension::new(0, 3, 0, 0);
    /// Kilogram.
    pub const MASS: Dimension = Dimension::new(1, 0, 0, 0);
    /// Second.
    pub const TIME: Dimension = Dimension::new(0, 0, 1, 0);
    /// Hertz (1/s).
    pub const FREQUENCY: Dimension = Dimension::new(0, 0, -1, 0);
    /// Pascal.
    pub const PRESSURE: Dimension = Dimension::new(1, -1, -2, 0);
    /// Radian.
    pub const ANGLE: Dimension = Dimension::new(0, 0, 0, 1);
    /// Newton.
    pub const FORCE: Dimension = Dimension::new(1, 1, -2, 0);
    /// Newton metre.
    pub const TORQUE: Dimension = Dimension::new(1, 2, -2, 0);
    /// Cubic metre per second.
    pub const FLOW: Dimension = Dimension::new(0, 3, -1, 0);
    /// Metre per second.
    pub const VELOCITY: Dimension = Dimension::new(0, 1, -1, 0);
    /// Metre per second squared.
    pub const ACCELERATION: Dimension = Dimension::new(0, 1, -2, 0);
    /// Radian per second.
    pub const ANGULAR_VELOCITY: Dimension = Dimension::new(0, 0, -1, 1);
    /// Radian per second squared.
    pub const ANGULAR_ACCELERATION: Dimension = Dimension::new(0, 0, -2, 1);
    /// Kilogram square metre.
    pub const INERTIA: Dimension = Dimension::new(1, 2, 0, 0);
    /// m³/(s·Pa), laminar leakage coefficient.
    pub const LEAKAGE: Dimension = Dimension::new(-1, 4, 1, 0);

    /// Builds a dimension from its exponents.
    pub const fn new(kg: i8, m: i8, s: i8, rad: i8) -> Self {
        Dimension { kg, m, s, rad }
    }

    fn mul(self, o: Dimension, power: i8) -> Dimension {
        Dimension {
            kg: self.kg + o.kg * power,
            m: self.m + o.m * power,
            s: self.s + o.s * power,
            rad: self.rad + o.rad * power,
        }
    }

    /// A human name for well-known dimensions ("length", "pressure"), else the
    /// exponent form.
    pub fn name(self) -> String {
        let known = [
            (Self::NONE, "dimensionless"),
            (Self::LENGTH, "length"),
            (Self::VOLUME, "volume"),
            (Self::MASS, "mass"),
            (Self::TIME, "time"),
            (Self::FREQUENCY, "frequency"),
            (Self::PRESSURE, "pressure"),
            (Self::ANGLE, "angle"),
            (Self::FORCE, "force"),
            (Self::TORQUE, "torque"),
            (Self::FLOW, "volume flow"),
            (Self::VELOCITY, "velocity"),
            (Self::ACCELERATION, "acceleration"),
            (Self::ANGULAR_VELOCITY, "angular velocity"),
            (Self::ANGULAR_ACCELERATION, "angular acceleration"),
            (Self::INERTIA, "moment of inertia"),
            (Self::LEAKAGE, "leakage coefficient"),
        ];
        match known.iter().find(|(d, _)| *d == self) {
            Some((_, n)) => (*n).to_string(),
            None => format!("{self:?}"),
        }
    }
}

impl fmt::Debug for Dimension {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut parts = Vec::new();
        for (sym, e) in [
            ("kg", self.kg),
            ("m", self.m),
            ("s", self.s),
            ("rad", self.rad),
        ] {
            match e {
                0 => {}
                1 => parts.push(sym.to_string()),
                _ => parts.push(format!("{sym}^{e}")),
            }
        }
        if parts.is_empty() {
            f.write_str("1")
        } else {
            f.write_str(&parts.join("·"))
        }
    }
}

/// Why a quantity string could not be read.
#[derive(Debug, Clone, PartialEq)]
pub enum UnitError {
    /// The leading number is missing or malformed.
    BadNumber(String),
    /// A unit symbol is not known.
    UnknownUnit {
        /// The symbol as written.
        symbol: String,
        /// The closest known symbol, if any is close.
        suggestion: Option<&'static str>,
    },
    /// The unit expression is malformed (unbalanced parentheses, dangling operator).
    BadExpression(String),
    /// The number is NaN or infinite (`.nan mm`, `inf bar`, `1e999 m`).
    NonFinite(String),
}

impl fmt::Display for UnitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UnitError::BadNumber(s) => write!(f, "`{}` does not start with a number", clip(s)),
            UnitError::UnknownUnit { symbol, .. } => write!(f, "unknown unit `{symbol}`"),
            UnitError::BadExpression(s) => write!(f, "malformed unit expression `{}`", clip(s)),
            UnitError::NonFinite(s) => write!(
                f,
                "`{}` is not finite: NaN and infinity are not quantities",
                clip(s)
            ),
        }
    }
}

/// A unit symbol: its SI factor and dimension.
struct Unit {
    symbol: &'static str,
    factor: f64,
    dim: Dimension,
}

const fn u(symbol: &'static str, factor: f64, dim: Dimension) -> Unit {
    Unit {
        symbol,
        factor,
        dim,
    }
}

const PI: f64 = core::f64::consts::PI;

/// Every accepted symbol, prefixes spelled out so that lookups are exact and
/// "did you mean" can compare against the full list.
const UNITS: &[Unit] = &[
    u("m", 1.0, Dimension::LENGTH),
    u("km", 1e3, Dimension::LENGTH),
    u("cm", 1e-2, Dimension::LENGTH),
    u("mm", 1e-3, Dimension::LENGTH),
    u("um", 1e-6, Dimension::LENGTH),
    u("µm", 1e-6, Dimension::LENGTH),
    u("in", 0.0254, Dimension::LENGTH),
    u("L", 1e-3, Dimension::VOLUME),
    u("l", 1e-3, Dimension::VOLUME),
    u("mL", 1e-6, Dimension::VOLUME),
    u("ml", 1e-6, Dimension::VOLUME),
    u("cc", 1e-6, Dimension::VOLUME),
    u("kg", 1.0, Dimension::MASS),
    u("g", 1e-3, Dimension::MASS),
    u("t", 1e3, Dimension::MASS),
    u("s", 1.0, Dimension::TIME),
    u("ms", 1e-3, Dimension::TIME),
    u("us", 1e-6, Dimension::TIME),
    u("µs", 1e-6, Dimension::TIME),
    u("min", 60.0, Dimension::TIME),
    u("h", 3600.0, Dimension::TIME),
    u("Hz", 1.0, Dimension::FREQUENCY),
    u("kHz", 1e3, Dimension::FREQUENCY),
    u("rpm", 2.0 * PI / 60.0, Dimension::ANGULAR_VELOCITY),
    u("Pa", 1.0, Dimension::PRESSURE),
    u("kPa", 1e3, Dimension::PRESSURE),
    u("MPa", 1e6, Dimension::PRESSURE),
    u("GPa", 1e9, Dimension::PRESSURE),
    u("bar", 1e5, Dimension::PRESSURE),
    u("mbar", 1e2, Dimension::PRESSURE),
    u("psi", 6894.757293168, Dimension::PRESSURE),
    u("rad", 1.0, Dimension::ANGLE),
    u("mrad", 1e-3, Dimension::ANGLE),
    u("deg", PI / 180.0, Dimension::ANGLE),
    u("°", PI / 180.0, Dimension::ANGLE),
    u("N", 1.0, Dimension::FORCE),
    u("kN", 1e3, Dimension::FORCE),
    u("MN", 1e6, Dimension::FORCE),
    u("Nm", 1.0, Dimension::TORQUE),
    u("kNm", 1e3, Dimension::TORQUE),
    u("J", 1.0, Dimension::TORQUE),
    u("kJ", 1e3, Dimension::TORQUE),
    u("W", 1.0, Dimension::new(1, 2, -3, 0)),
    u("kW", 1e3, Dimension::new(1, 2, -3, 0)),
];

fn lookup(symbol: &str) -> Result<&'static Unit, UnitError> {
    if let Some(unit) = UNITS.iter().find(|u| u.symbol == symbol) {
        return Ok(unit);
    }
    // Unit symbols are short; comparing a long word with all of them is waste.
    if symbol.chars().count() > 12 {
        return Err(UnitError::UnknownUnit {
            symbol: clip(symbol),
            suggestion: None,
        });
    }
    let suggestion = UNITS
        .iter()
        .map(|u| (strsim::jaro_winkler(symbol, u.symbol), u.symbol))
        .filter(|(score, _)| *score > 0.75)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, s)| s)
        .or_else(|| {
            // Case slips are the commonest typo: `mpa`, `hz`.
            UNITS
                .iter()
                .find(|u| u.symbol.eq_ignore_ascii_case(symbol))
                .map(|u| u.symbol)
        });
    Err(UnitError::UnknownUnit {
        symbol: symbol.to_string(),
        suggestion,
    })
}

/// Parses a unit expression into its SI factor and dimension.
pub fn parse_unit(expr: &str) -> Result<(f64, Dimension), UnitError> {
    let tokens = tokenize(expr)?;
    let mut parser = UnitParser {
        tokens,
        pos: 0,
        src: expr,
    };
    let result = parser.product()?;
    if parser.pos != parser.tokens.len() {
        return Err(UnitError::BadExpression(expr.to_string()));
    }
    Ok(result)
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Sym(String),
    Pow(i8),
    Mul,
    Div,
    Open,
    Close,
}

fn tokenize(expr: &str) -> Result<Vec<Tok>, UnitError> {
    let mut out = Vec::new();
    let mut chars = expr.chars().peekable();
    while let Some(&c) = chars.peek() {
        match c {
            ' ' | '\t' => {
                chars.next();
                // Juxtaposition with a space multiplies: `kg m^2`.
                if matches!(out.last(), Some(Tok::Sym(_) | Tok::Pow(_) | Tok::Close))
                    && chars
                        .peek()
                        .is_some_and(|n| n.is_alphabetic() || *n == '(' || *n == 'µ' || *n == '°')
                {
                    out.push(Tok::Mul);
                }
            }
            '*' | '·' | '.' => {
                chars.next();
                out.push(Tok::Mul);
            }
            '/' => {
                chars.next();
                out.push(Tok::Div);
            }
            '(' => {
                chars.next();
                out.push(Tok::Open);
            }
            ')' => {
                chars.next();
                out.push(Tok::Close);
            }
            '^' | '²' | '³' => {
                chars.next();
                let power = match c {
                    '²' => 2,
                    '³' => 3,
                    _ => {
                        let mut digits = String::new();
                        if chars.peek() == Some(&'-') {
                            digits.push('-');
                            chars.next();
                        }
                        while let Some(d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                            digits.push(*d);
                            chars.next();
                        }
                        digits
                            .parse::<i8>()
                            .ok()
                            .filter(|p| p.abs() <= 4)
                            .ok_or_else(|| UnitError::BadExpression(expr.to_string()))?
                    }
                };
                out.push(Tok::Pow(power));
            }
            c if c.is_alphabetic() || c == 'µ' || c == '°' => {
                let mut sym = String::new();
                while let Some(&d) = chars.peek() {
                    if d.is_alphabetic() || d == 'µ' || d == '°' {
                        sym.push(d);
                        chars.next();
                    } else {
                        break;
                    }
                }
                out.push(Tok::Sym(sym));
            }
            '1' if out.is_empty() => {
                // `1/s` style: a leading 1 is the unit of a pure reciprocal.
                chars.next();
                out.push(Tok::Sym("1".to_string()));
            }
            _ => return Err(UnitError::BadExpression(expr.to_string())),
        }
    }
    Ok(out)
}

struct UnitParser<'a> {
    tokens: Vec<Tok>,
    pos: usize,
    src: &'a str,
}

impl UnitParser<'_> {
    fn bad(&self) -> UnitError {
        UnitError::BadExpression(self.src.to_string())
    }

    /// product := factor (('*' | '/') factor)*
    fn product(&mut self) -> Result<(f64, Dimension), UnitError> {
        let (mut factor, mut dim) = self.factor()?;
        while let Some(tok) = self.tokens.get(self.pos).cloned() {
            let power = match tok {
                Tok::Mul => 1,
                Tok::Div => -1,
                _ => break,
            };
            self.pos += 1;
            let (f, d) = self.factor()?;
            factor *= f.powi(power.into());
            dim = dim.mul(d, power);
        }
        Ok((factor, dim))
    }

    /// factor := (symbol | '(' product ')') ('^' int)?
    fn factor(&mut self) -> Result<(f64, Dimension), UnitError> {
        let base = match self.tokens.get(self.pos).cloned() {
            Some(Tok::Sym(s)) if s == "1" => {
                self.pos += 1;
                (1.0, Dimension::NONE)
            }
            Some(Tok::Sym(s)) => {
                self.pos += 1;
                let unit = lookup(&s)?;
                (unit.factor, unit.dim)
            }
            Some(Tok::Open) => {
                self.pos += 1;
                let inner = self.product()?;
                if self.tokens.get(self.pos) != Some(&Tok::Close) {
                    return Err(self.bad());
                }
                self.pos += 1;
                inner
            }
            _ => return Err(self.bad()),
        };
        if let Some(Tok::Pow(p)) = self.tokens.get(self.pos).cloned() {
            self.pos += 1;
            return Ok((base.0.powi(p.into()), Dimension::NONE.mul(base.1, p)));
        }
        Ok(base)
    }
}

/// A parsed quantity: SI value and the dimension its unit carried (`None` for
/// a bare number, which is taken as SI of whatever dimension is expected).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parsed {
    /// The value in SI units.
    pub si: f64,
    /// The dimension of the written unit; `None` for a bare number.
    pub dim: Option<Dimension>,
}

/// Parses `"63 mm"`, `"1/300 s"`, `"-20 deg"`, `"1e-13 m^3/(s*Pa)"` or a bare
/// number string.
pub fn parse_quantity(text: &str) -> Result<Parsed, UnitError> {
    let text = text.trim();
    let word = text
        .trim_start_matches(['+', '-'])
        .trim_start_matches('.')
        .get(..3)
        .map(str::to_ascii_lowercase);
    if matches!(word.as_deref(), Some("nan" | "inf")) {
        return Err(UnitError::NonFinite(text.to_string()));
    }
    let split = number_prefix_len(text);
    if split == 0 {
        return Err(UnitError::BadNumber(text.to_string()));
    }
    let (num, rest) = text.split_at(split);
    let value = parse_number(num).ok_or_else(|| {
        if num.replace('_', "").parse::<f64>().is_ok() {
            // Parses, but overflows to infinity (`1e999`).
            UnitError::NonFinite(text.to_string())
        } else {
            UnitError::BadNumber(text.to_string())
        }
    })?;
    let rest = rest.trim();
    if rest.is_empty() {
        return Ok(Parsed {
            si: value,
            dim: None,
        });
    }
    let (factor, dim) = parse_unit(rest)?;
    Ok(Parsed {
        si: value * factor,
        dim: Some(dim),
    })
}

/// Length of the leading numeric part: a float, optionally `a/b`.
fn number_prefix_len(text: &str) -> usize {
    let bytes = text.as_bytes();
    let float_len = |start: usize| -> usize {
        let mut i = start;
        if i < bytes.len() && (bytes[i] == b'-' || bytes[i] == b'+') {
            i += 1;
        }
        let digits_start = i;
        while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.' || bytes[i] == b'_')
        {
            i += 1;
        }
        if i == digits_start {
            return start;
        }
        if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
            let mut j = i + 1;
            if j < bytes.len() && (bytes[j] == b'-' || bytes[j] == b'+') {
                j += 1;
            }
            let exp_start = j;
            while j < bytes.len() && bytes[j].is_ascii_digit() {
                j += 1;
            }
            if j > exp_start {
                i = j;
            }
        }
        i
    };
    let first = float_len(0);
    if first > 0 && first < bytes.len() && bytes[first] == b'/' {
        let second = float_len(first + 1);
        if second > first + 1 {
            return second;
        }
    }
    first
}

fn parse_number(num: &str) -> Option<f64> {
    let clean = num.replace('_', "");
    let value = match clean.split_once('/') {
        Some((a, b)) => a.parse::<f64>().ok()? / b.parse::<f64>().ok()?,
        None => clean.parse::<f64>().ok()?,
    };
    value.is_finite().then_some(value)
}

/// "a length", "an angle".
pub fn with_article(noun: &str) -> String {
    let vowel = noun.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {noun}", if vowel { "an" } else { "a" })
}

/// Ways to write a dimension, for hints: single symbols plus the usual
/// compound units ("rad/s, deg/s, rpm").
pub fn unit_examples(dim: Dimension) -> Vec<String> {
    let compound: &[(Dimension, &[&str])] = &[
        (Dimension::VELOCITY, &["m/s", "mm/s"]),
        (Dimension::ANGULAR_VELOCITY, &["rad/s", "deg/s"]),
        (Dimension::ACCELERATION, &["m/s^2", "mm/s^2"]),
        (Dimension::ANGULAR_ACCELERATION, &["rad/s^2", "deg/s^2"]),
        (Dimension::TORQUE, &["N*m"]),
        (Dimension::FLOW, &["L/min", "m^3/s"]),
        (Dimension::INERTIA, &["kg*m^2"]),
        (Dimension::LEAKAGE, &["m^3/(s*Pa)"]),
        (Dimension::new(1, 2, -2, -1), &["N*m/rad"]),
        (Dimension::new(1, 0, -2, 0), &["N/m"]),
        (Dimension::new(1, 2, -1, -1), &["N*m*s/rad"]),
        (Dimension::new(1, 0, -1, 0), &["N*s/m"]),
    ];
    let mut out: Vec<String> = compound
        .iter()
        .filter(|(d, _)| *d == dim)
        .flat_map(|(_, names)| names.iter().map(|n| n.to_string()))
        .collect();
    out.extend(symbols_for(dim).into_iter().map(str::to_string));
    out
}

/// Shortens a value quoted in a message so a pathological input cannot
/// produce a pathological message.
pub fn clip(text: &str) -> String {
    const MAX: usize = 40;
    match text.char_indices().nth(MAX) {
        Some((i, _)) => format!("{}…", &text[..i]),
        None => text.to_string(),
    }
}

/// The symbols accepted for a dimension, for hints ("use mm, m, in").
pub fn symbols_for(dim: Dimension) -> Vec<&'static str> {
    UNITS
        .iter()
        .filter(|u| u.dim == dim)
        .map(|u| u.symbol)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn si(text: &str) -> (f64, Option<Dimension>) {
        let p = parse_quantity(text).unwrap();
        (p.si, p.dim)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * b.abs().max(1e-300)
    }

    #[test]
    fn examples_from_the_design() {
        assert_eq!(si("63 mm"), (0.063, Some(Dimension::LENGTH)));
        assert_eq!(si("10 MPa"), (1e7, Some(Dimension::PRESSURE)));
        assert_eq!(si("210 bar"), (2.1e7, Some(Dimension::PRESSURE)));
        let (q, d) = si("40 L/min");
        assert!(close(q, 40e-3 / 60.0));
        assert_eq!(d, Some(Dimension::FLOW));
        let (a, d) = si("20 deg");
        assert!(close(a, 20.0 * PI / 180.0));
        assert_eq!(d, Some(Dimension::ANGLE));
        assert_eq!(si("0.9 GPa"), (0.9e9, Some(Dimension::PRESSURE)));
        let (t, d) = si("1/300 s");
        assert!(close(t, 1.0 / 300.0));
        assert_eq!(d, Some(Dimension::TIME));
        assert_eq!(si("300 Hz"), (300.0, Some(Dimension::FREQUENCY)));
        assert_eq!(si("1e-13"), (1e-13, None));
    }

    #[test]
    fn compound_units() {
        let (l, d) = si("1e-13 m^3/(s*Pa)");
        assert!(close(l, 1e-13));
        assert_eq!(d, Some(Dimension::LEAKAGE));
        let (i, d) = si("7.1 kg*m^2");
        assert!(close(i, 7.1));
        assert_eq!(d, Some(Dimension::INERTIA));
        let (i, d) = si("7.1 kg m²");
        assert!(close(i, 7.1));
        assert_eq!(d, Some(Dimension::INERTIA));
        let (w, d) = si("20 deg/s");
        assert!(close(w, 20.0 * PI / 180.0));
        assert_eq!(d, Some(Dimension::ANGULAR_VELOCITY));
        let (s, d) = si("250 N*m*s/rad");
        assert!(close(s, 250.0));
        assert_eq!(d, Some(Dimension::new(1, 2, -1, -1)));
        let (f, d) = si("2 1/s");
        assert!(close(f, 2.0));
        assert_eq!(d, Some(Dimension::FREQUENCY));
    }

    #[test]
    fn errors() {
        assert!(matches!(parse_quantity("mm"), Err(UnitError::BadNumber(_))));
        for text in [".nan mm", "-.inf bar", "inf", "NaN m", "1e999 m"] {
            assert!(
                matches!(parse_quantity(text), Err(UnitError::NonFinite(_))),
                "{text}"
            );
        }
        match parse_quantity("10 Mpa") {
            Err(UnitError::UnknownUnit { suggestion, .. }) => assert_eq!(suggestion, Some("MPa")),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            parse_quantity("10 m/(s"),
            Err(UnitError::BadExpression(_))
        ));
        // Overflows to infinity: said so, not "does not start with a number".
        assert!(matches!(
            parse_quantity("1e999 m"),
            Err(UnitError::NonFinite(_))
        ));
    }
}
