//! The CAN map's vocabulary, shared by the validator and the rig's codec:
//! what a bound signal carries ([`Binding`], [`parse_binding`]) and which
//! bits of a frame a signal occupies ([`signal_bits`], DBC conventions).

use crate::schema::{ByteOrder, Direction};

/// A rig quantity a CAN signal carries.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Binding {
    /// The joint, for per-joint quantities.
    pub joint: Option<String>,
    /// `position`, `head_pressure`, `rod_pressure`, `head_valve`, `rod_valve`, `stop`,
    /// `heartbeat`, `sample_counter`.
    pub quantity: &'static str,
}

impl Binding {
    /// Which way the quantity travels.
    pub fn direction(&self) -> Direction {
        match self.quantity {
            "head_valve" | "rod_valve" | "heartbeat" => Direction::Tx,
            _ => Direction::Rx,
        }
    }
}

impl std::fmt::Display for Binding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.joint {
            Some(j) => write!(f, "{j}.{}", self.quantity),
            None if self.quantity == "stop" => f.write_str("operator.stop"),
            None => write!(f, "rig.{}", self.quantity),
        }
    }
}

/// Parses `<joint>.<quantity>`, `operator.stop`, `rig.heartbeat` or
/// `rig.sample_counter`.
pub fn parse_binding(s: &str) -> Option<Binding> {
    match s {
        "rig.sample_counter" => {
            return Some(Binding {
                joint: None,
                quantity: "sample_counter",
            });
        }
        "operator.stop" => {
            return Some(Binding {
                joint: None,
                quantity: "stop",
            });
        }
        "rig.heartbeat" => {
            return Some(Binding {
                joint: None,
                quantity: "heartbeat",
            });
        }
        _ => {}
    }
    let (joint, q) = s.split_once('.')?;
    let quantity = [
        "position",
        "head_pressure",
        "rod_pressure",
        "head_valve",
        "rod_valve",
    ]
    .into_iter()
    .find(|k| *k == q)?;
    Some(Binding {
        joint: Some(joint.to_string()),
        quantity,
    })
}

/// Bit positions (0 = LSB of byte 0) a signal occupies, DBC conventions:
/// little-endian start bit is the LSB; big-endian start bit is the MSB in
/// the sawtooth numbering.
pub fn signal_bits(start: u16, length: u16, order: ByteOrder, dlc: u8) -> Result<Vec<u16>, String> {
    let size = u16::from(dlc) * 8;
    let mut bits = Vec::with_capacity(length as usize);
    match order {
        ByteOrder::LittleEndian => {
            let end = u32::from(start) + u32::from(length);
            if end > u32::from(size) {
                return Err(format!("bits {start}..{} exceed {size}", end - 1));
            }
            bits.extend(start..start + length);
        }
        ByteOrder::BigEndian => {
            let mut pos = i32::from(start);
            for _ in 0..length {
                if pos < 0 || pos >= i32::from(size) {
                    return Err(format!(
                        "big-endian signal from bit {start} runs past byte {}",
                        dlc.max(1) - 1
                    ));
                }
                bits.push(pos as u16);
                pos = if pos % 8 == 0 { pos + 15 } else { pos - 1 };
            }
        }
    }
    Ok(bits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn big_endian_bits_follow_dbc_sawtooth() {
        // A 16-bit Motorola signal starting at bit 7 covers byte 0 then byte 1.
        let bits = signal_bits(7, 16, ByteOrder::BigEndian, 8).unwrap();
        assert_eq!(&bits[..8], &[7, 6, 5, 4, 3, 2, 1, 0]);
        assert_eq!(&bits[8..], &[15, 14, 13, 12, 11, 10, 9, 8]);
        assert!(signal_bits(7, 16, ByteOrder::BigEndian, 1).is_err());
        assert!(signal_bits(56, 8, ByteOrder::LittleEndian, 8).is_ok());
        assert!(signal_bits(57, 8, ByteOrder::LittleEndian, 8).is_err());
    }

    #[test]
    fn bindings_parse() {
        assert_eq!(
            parse_binding("boom.head_pressure").unwrap().direction(),
            Direction::Rx
        );
        assert_eq!(
            parse_binding("boom.rod_valve").unwrap().direction(),
            Direction::Tx
        );
        assert!(parse_binding("boom.speed").is_none());
        assert_eq!(
            parse_binding("operator.stop").unwrap().to_string(),
            "operator.stop"
        );
    }
}
