//! How a signal's bits turn into a physical value and back ([`Layout`]).
//!
//! DBC conventions: bit `b` of a frame is bit `b % 8` (0 = LSB) of byte
//! `b / 8`.
//!
//! - **little-endian (Intel)**: the start bit is the signal's LSB; the value
//!   occupies bits `start .. start + length` of the frame read as one
//!   little-endian 64-bit word.
//! - **big-endian (Motorola)**: the start bit is the signal's MSB; the
//!   following bits run down to bit 0 of that byte and continue at bit 7 of
//!   the next byte (the DBC "sawtooth"); equivalently the value is a run of
//!   `length` consecutive bits of the frame read as one big-endian 64-bit
//!   word, starting at word bit `(7 − start/8)·8 + start%8` (its MSB).
//!
//! Integers are unsigned or two's complement (sign bit = the signal's MSB),
//! 1–64 bits; DBC `SIG_VALTYPE_` 1/2 signals are IEEE float32/float64
//! (length 32/64). Physical value = raw·scale + offset.
//!
//! Encoding rounds to the nearest raw value and saturates at the raw range
//! and at the DBC `[min|max]` (when min < max); it reports when it did.

use hydrac_spec::schema::ByteOrder;

/// How the raw bits are interpreted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueKind {
    /// An integer, two's complement when `signed`.
    Integer {
        /// Signed two's complement.
        signed: bool,
    },
    /// IEEE 754 single precision (32 bits).
    Float32,
    /// IEEE 754 double precision (64 bits).
    Float64,
}

/// Where a signal sits in the 8 data bytes and how its raw value maps to the
/// physical one (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// Start bit, DBC convention (LSB for little-endian, MSB for big-endian).
    pub start_bit: u16,
    /// Length in bits, 1..=64.
    pub length: u16,
    /// Byte order.
    pub order: ByteOrder,
    /// Integer or float.
    pub kind: ValueKind,
    /// Physical = raw·scale + offset.
    pub scale: f64,
    /// Physical = raw·scale + offset.
    pub offset: f64,
    /// Physical range `[min, max]` (DBC), if given.
    pub range: Option<(f64, f64)>,
    /// Shift of the raw value in the 64-bit word (little- or big-endian).
    shift: u32,
}

/// Why a layout is not usable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LayoutError(pub String);

impl std::fmt::Display for LayoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for LayoutError {}

/// The result of encoding a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoded {
    /// Written as the nearest raw value.
    Exact,
    /// Outside the signal's range: the nearest end was written.
    Saturated,
    /// Not a number (or infinite for an integer signal): the raw value of
    /// the physical 0 (or of the range end nearest to 0) was written.
    NonFinite,
}

fn mask(length: u16) -> u64 {
    if length >= 64 {
        u64::MAX
    } else {
        (1u64 << length) - 1
    }
}

impl Layout {
    /// A layout in a frame of `dlc` bytes; checks that it fits.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        start_bit: u16,
        length: u16,
        order: ByteOrder,
        kind: ValueKind,
        scale: f64,
        offset: f64,
        range: Option<(f64, f64)>,
        dlc: u8,
    ) -> Result<Self, LayoutError> {
        let err = |s: String| Err(LayoutError(s));
        if !(1..=64).contains(&length) {
            return err(format!("length {length} is outside 1..=64"));
        }
        match kind {
            ValueKind::Float32 if length != 32 => {
                return err(format!("a float32 signal has 32 bits, not {length}"));
            }
            ValueKind::Float64 if length != 64 => {
                return err(format!("a float64 signal has 64 bits, not {length}"));
            }
            _ => {}
        }
        if !(scale.is_finite() && scale != 0.0 && offset.is_finite()) {
            return err(format!(
                "scale {scale} and offset {offset} must be finite, scale non-zero"
            ));
        }
        if dlc > 8 {
            return err(format!("DLC {dlc} exceeds 8"));
        }
        let size = u32::from(dlc) * 8;
        let (start, len) = (u32::from(start_bit), u32::from(length));
        let shift = match order {
            ByteOrder::LittleEndian => {
                if start + len > size {
                    return err(format!(
                        "little-endian bits {start}..={} exceed the {dlc}-byte frame",
                        start + len - 1
                    ));
                }
                start
            }
            ByteOrder::BigEndian => {
                if start >= size {
                    return err(format!(
                        "big-endian start bit {start} is outside the {dlc}-byte frame"
                    ));
                }
                let msb = (7 - start / 8) * 8 + start % 8;
                let Some(lsb) = (msb + 1).checked_sub(len) else {
                    return err(format!(
                        "big-endian signal of {len} bits from bit {start} runs past byte 7"
                    ));
                };
                // The byte holding the LSB must be inside the DLC.
                if 7 - lsb / 8 >= u32::from(dlc) {
                    return err(format!(
                        "big-endian signal of {len} bits from bit {start} runs past byte {}",
                        dlc.max(1) - 1
                    ));
                }
                lsb
            }
        };
        let range = range.filter(|(lo, hi)| lo < hi);
        Ok(Layout {
            start_bit,
            length,
            order,
            kind,
            scale,
            offset,
            range,
            shift,
        })
    }

    /// An unsigned little-endian integer with scale 1 (tests, heartbeat).
    pub fn plain(start_bit: u16, length: u16, dlc: u8) -> Result<Self, LayoutError> {
        Self::new(
            start_bit,
            length,
            ByteOrder::LittleEndian,
            ValueKind::Integer { signed: false },
            1.0,
            0.0,
            None,
            dlc,
        )
    }

    fn word(&self, data: &[u8; 8]) -> u64 {
        match self.order {
            ByteOrder::LittleEndian => u64::from_le_bytes(*data),
            ByteOrder::BigEndian => u64::from_be_bytes(*data),
        }
    }

    /// The frame bit numbers (DBC: bit `b % 8` of byte `b / 8`) the signal
    /// occupies, from its LSB to its MSB.
    pub fn bits(&self) -> Vec<u16> {
        (0..u32::from(self.length))
            .map(|i| {
                let p = self.shift + i;
                match self.order {
                    ByteOrder::LittleEndian => p as u16,
                    ByteOrder::BigEndian => ((7 - p / 8) * 8 + p % 8) as u16,
                }
            })
            .collect()
    }

    /// The raw bits (right-aligned).
    pub fn raw(&self, data: &[u8; 8]) -> u64 {
        (self.word(data) >> self.shift) & mask(self.length)
    }

    /// Writes the raw bits (the low `length` bits of `raw`), leaving the
    /// other bits of `data` as they are.
    pub fn put_raw(&self, data: &mut [u8; 8], raw: u64) {
        let m = mask(self.length) << self.shift;
        let w = (self.word(data) & !m) | ((raw << self.shift) & m);
        *data = match self.order {
            ByteOrder::LittleEndian => w.to_le_bytes(),
            ByteOrder::BigEndian => w.to_be_bytes(),
        };
    }

    /// The raw value as a number (sign-extended for signed integers; the
    /// float for float signals).
    pub fn raw_value(&self, data: &[u8; 8]) -> f64 {
        let raw = self.raw(data);
        match self.kind {
            ValueKind::Integer { signed: false } => raw as f64,
            ValueKind::Integer { signed: true } => {
                let sh = 64 - u32::from(self.length);
                (((raw << sh) as i64) >> sh) as f64
            }
            ValueKind::Float32 => f64::from(f32::from_bits(raw as u32)),
            ValueKind::Float64 => f64::from_bits(raw),
        }
    }

    /// The physical value.
    pub fn decode(&self, data: &[u8; 8]) -> f64 {
        self.raw_value(data) * self.scale + self.offset
    }

    /// The smallest and largest raw integer (−∞/∞ for floats).
    pub fn raw_limits(&self) -> (f64, f64) {
        match self.kind {
            ValueKind::Integer { signed: false } => (0.0, mask(self.length) as f64),
            ValueKind::Integer { signed: true } => {
                let half = 2f64.powi(i32::from(self.length) - 1);
                (-half, half - 1.0)
            }
            ValueKind::Float32 => (-f64::from(f32::MAX), f64::from(f32::MAX)),
            ValueKind::Float64 => (f64::MIN, f64::MAX),
        }
    }

    /// The physical values the signal can carry, `[lo, hi]`: the raw range
    /// mapped through scale and offset, intersected with the DBC range.
    pub fn physical_limits(&self) -> (f64, f64) {
        let (r0, r1) = self.raw_limits();
        let (a, b) = (r0 * self.scale + self.offset, r1 * self.scale + self.offset);
        let (mut lo, mut hi) = if a <= b { (a, b) } else { (b, a) };
        if let Some((rlo, rhi)) = self.range {
            lo = lo.max(rlo);
            hi = hi.min(rhi);
        }
        (lo, hi)
    }

    /// Writes `value` into `data` (see [`Encoded`]).
    pub fn encode(&self, value: f64, data: &mut [u8; 8]) -> Encoded {
        let (plo, phi) = self.physical_limits();
        let (v, mut how) = if value.is_nan() {
            (0.0f64.clamp(plo, phi), Encoded::NonFinite)
        } else if value < plo {
            (plo, Encoded::Saturated)
        } else if value > phi {
            (phi, Encoded::Saturated)
        } else {
            (value, Encoded::Exact)
        };
        let r = (v - self.offset) / self.scale;
        let raw = match self.kind {
            ValueKind::Integer { signed } => {
                let (lo, hi) = self.raw_limits();
                let mut n = r.round();
                // Rounding can step over an end of the range.
                if n < lo || n > hi {
                    n = n.clamp(lo, hi);
                    if how == Encoded::Exact {
                        how = Encoded::Saturated;
                    }
                }
                if signed { (n as i64) as u64 } else { n as u64 }
            }
            ValueKind::Float32 => u64::from((r as f32).to_bits()),
            ValueKind::Float64 => r.to_bits(),
        };
        self.put_raw(data, raw);
        how
    }
}
