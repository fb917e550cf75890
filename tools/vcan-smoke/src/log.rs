//! The `candump -L` log format: one frame per line,
//! `(SECONDS.MICROS) IFACE FRAME`, e.g. `(1700000000.123456) vcan0 181#0102`.
//!
//! `FRAME` is can-utils' ASCII frame notation (`lib.c`, `sprint_canframe`):
//! a 3-digit hex id for an 11-bit (standard) frame or an 8-digit one for a
//! 29-bit (extended) frame, `#`, then the data bytes as hex pairs (none for
//! an empty frame); `R` instead of data for a remote frame, optionally
//! followed by its DLC digit; `##` and a flags digit for CAN FD. An 8-digit
//! id with the error flag (0x20000000) is an error frame. Classic frames with
//! a raw DLC above 8 (`_` suffix) are rejected as unsupported.

use std::fmt;

/// The error flag of a SocketCAN id word (`CAN_ERR_FLAG`).
const ERR_FLAG: u32 = 0x2000_0000;
/// Largest 11-bit id.
const SFF_MAX: u32 = 0x7FF;
/// Largest 29-bit id.
const EFF_MAX: u32 = 0x1FFF_FFFF;

/// What a frame is, beyond its id and data.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    /// A classic data frame (0–8 bytes).
    Data,
    /// A remote (RTR) frame asking for `dlc` bytes (0 when the log gave none).
    Remote {
        /// The requested data length code.
        dlc: u8,
    },
    /// A CAN FD frame with its flags nibble (BRS = 1, ESI = 2).
    Fd {
        /// The FD flags digit.
        flags: u8,
    },
    /// An error frame (id carries the error class bits).
    Error,
}

/// One CAN frame as a log shows it.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Frame {
    /// The 11- or 29-bit identifier, without flags.
    pub id: u32,
    /// Whether the id is 29-bit (written with 8 digits).
    pub extended: bool,
    /// Data, remote, FD or error frame.
    pub kind: Kind,
    /// The payload (empty for remote frames).
    pub data: Vec<u8>,
}

impl Frame {
    /// A classic data frame with a standard (`id <= 0x7FF`) or extended id.
    /// Returns `None` when the id or the length is out of range.
    pub fn data(id: u32, extended: bool, data: &[u8]) -> Option<Frame> {
        let max = if extended { EFF_MAX } else { SFF_MAX };
        (id <= max && data.len() <= 8).then(|| Frame {
            id,
            extended,
            kind: Kind::Data,
            data: data.to_vec(),
        })
    }

    /// A remote frame asking for `dlc` bytes.
    pub fn remote(id: u32, extended: bool, dlc: u8) -> Option<Frame> {
        let max = if extended { EFF_MAX } else { SFF_MAX };
        (id <= max && dlc <= 8).then_some(Frame {
            id,
            extended,
            kind: Kind::Remote { dlc },
            data: Vec::new(),
        })
    }

    /// The identity used to group frames: (extended, id).
    pub fn key(&self) -> FrameKey {
        FrameKey {
            extended: self.extended,
            id: self.id,
        }
    }

    /// Parses can-utils' ASCII notation (`181#0102`, `18DA00F1#`, `300#R4`).
    pub fn parse(text: &str) -> Result<Frame, String> {
        let (id_text, rest) = text
            .split_once('#')
            .ok_or_else(|| format!("`{text}`: no `#` between id and data"))?;
        let raw = u32::from_str_radix(id_text, 16)
            .map_err(|_| format!("`{text}`: id `{id_text}` is not hexadecimal"))?;
        let (id, extended, error) = match id_text.len() {
            3 if raw <= SFF_MAX => (raw, false, false),
            8 if raw & ERR_FLAG != 0 => (raw & !ERR_FLAG, true, true),
            8 if raw <= EFF_MAX => (raw, true, false),
            _ => {
                return Err(format!(
                    "`{text}`: id `{id_text}` must be 3 hex digits (≤ 7FF) or 8 (≤ 1FFFFFFF)"
                ));
            }
        };
        if let Some(fd) = rest.strip_prefix('#') {
            let mut chars = fd.chars();
            let flags = chars
                .next()
                .and_then(|c| c.to_digit(16))
                .ok_or_else(|| format!("`{text}`: CAN FD frame without a flags digit"))?;
            let data = parse_hex(chars.as_str(), 64).map_err(|e| format!("`{text}`: {e}"))?;
            return Ok(Frame {
                id,
                extended,
                // The digit is at most 15, so it fits a u8.
                kind: Kind::Fd { flags: flags as u8 },
                data,
            });
        }
        if let Some(dlc_text) = rest.strip_prefix('R') {
            let dlc = match dlc_text {
                "" => 0,
                d => d
                    .parse::<u8>()
                    .ok()
                    .filter(|d| *d <= 8)
                    .ok_or_else(|| format!("`{text}`: remote DLC `{d}` is not 0–8"))?,
            };
            return Ok(Frame {
                id,
                extended,
                kind: Kind::Remote { dlc },
                data: Vec::new(),
            });
        }
        if rest.contains('_') {
            return Err(format!(
                "`{text}`: raw DLC above 8 (`_` suffix) is not supported"
            ));
        }
        let data = parse_hex(rest, 8).map_err(|e| format!("`{text}`: {e}"))?;
        Ok(Frame {
            id,
            extended,
            kind: if error { Kind::Error } else { Kind::Data },
            data,
        })
    }
}

impl fmt::Display for Frame {
    /// can-utils' notation, uppercase, exactly as `candump -L` prints it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.extended, self.kind) {
            (_, Kind::Error) => write!(f, "{:08X}#", self.id | ERR_FLAG)?,
            (true, _) => write!(f, "{:08X}#", self.id)?,
            (false, _) => write!(f, "{:03X}#", self.id)?,
        }
        match self.kind {
            Kind::Remote { dlc: 0 } => f.write_str("R"),
            Kind::Remote { dlc } => write!(f, "R{dlc}"),
            Kind::Fd { flags } => {
                write!(f, "#{flags:X}")?;
                write_hex(f, &self.data)
            }
            Kind::Data | Kind::Error => write_hex(f, &self.data),
        }
    }
}

fn write_hex(f: &mut fmt::Formatter<'_>, data: &[u8]) -> fmt::Result {
    data.iter().try_for_each(|b| write!(f, "{b:02X}"))
}

fn parse_hex(text: &str, max_len: usize) -> Result<Vec<u8>, String> {
    if !text.len().is_multiple_of(2) {
        return Err(format!("data `{text}` has an odd number of hex digits"));
    }
    if text.len() / 2 > max_len {
        return Err(format!("data `{text}` is longer than {max_len} bytes"));
    }
    (0..text.len())
        .step_by(2)
        .map(|i| {
            text.get(i..i + 2)
                .and_then(|pair| u8::from_str_radix(pair, 16).ok())
                .ok_or_else(|| format!("data `{text}` is not hexadecimal"))
        })
        .collect()
}

/// The grouping key of a frame: on a CAN bus each id has one sender.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FrameKey {
    /// 29-bit id.
    pub extended: bool,
    /// The identifier.
    pub id: u32,
}

impl fmt::Display for FrameKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.extended {
            write!(f, "{:08X}", self.id)
        } else {
            write!(f, "{:03X}", self.id)
        }
    }
}

impl FrameKey {
    /// Parses `0x181`, `181` (3 digits: standard) or `18DA00F1` (8 digits or
    /// above 0x7FF: extended).
    pub fn parse(text: &str) -> Result<FrameKey, String> {
        let digits = text
            .strip_prefix("0x")
            .or_else(|| text.strip_prefix("0X"))
            .unwrap_or(text);
        let id = u32::from_str_radix(digits, 16)
            .map_err(|_| format!("CAN id `{text}` is not hexadecimal"))?;
        if id > EFF_MAX {
            return Err(format!("CAN id `{text}` is above 0x1FFFFFFF"));
        }
        Ok(FrameKey {
            extended: digits.len() == 8 || id > SFF_MAX,
            id,
        })
    }
}

/// One line of a `candump -L` log.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    /// Time stamp in microseconds since the Unix epoch.
    pub time_us: u64,
    /// The interface name, e.g. `vcan0`.
    pub iface: String,
    /// The frame.
    pub frame: Frame,
}

impl fmt::Display for Entry {
    /// The line as `candump -L` prints it (no newline).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "({:010}.{:06}) {} {}",
            self.time_us / 1_000_000,
            self.time_us % 1_000_000,
            self.iface,
            self.frame
        )
    }
}

/// A line of a log that is not in `candump -L` format.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ParseError {}

/// Parses one `candump -L` line (without its newline).
pub fn parse_entry(line: &str) -> Result<Entry, String> {
    let rest = line
        .strip_prefix('(')
        .ok_or_else(|| "expected `(SECONDS.MICROS) IFACE FRAME`".to_string())?;
    let (stamp, rest) = rest
        .split_once(')')
        .ok_or_else(|| "time stamp without `)`".to_string())?;
    let (secs, micros) = stamp
        .split_once('.')
        .ok_or_else(|| format!("time stamp `{stamp}` has no `.`"))?;
    let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !all_digits(secs) || micros.len() != 6 || !all_digits(micros) {
        return Err(format!(
            "time stamp `{stamp}` is not SECONDS.MICROS (6 digits)"
        ));
    }
    let time_us = secs
        .parse::<u64>()
        .ok()
        .and_then(|s| s.checked_mul(1_000_000))
        .and_then(|s| micros.parse::<u64>().ok().and_then(|m| s.checked_add(m)))
        .ok_or_else(|| format!("time stamp `{stamp}` is out of range"))?;
    let mut fields = rest.split_ascii_whitespace();
    let (Some(iface), Some(frame), None) = (fields.next(), fields.next(), fields.next()) else {
        return Err("expected exactly an interface and a frame after the time stamp".to_string());
    };
    Ok(Entry {
        time_us,
        iface: iface.to_string(),
        frame: Frame::parse(frame)?,
    })
}

/// Parses a whole `candump -L` log; blank lines are skipped, anything else
/// that is not a frame line is an error.
pub fn parse_log(text: &str) -> Result<Vec<Entry>, ParseError> {
    text.lines()
        .enumerate()
        .filter(|(_, line)| !line.trim().is_empty())
        .map(|(i, line)| {
            parse_entry(line.trim_end()).map_err(|message| ParseError {
                line: i + 1,
                message,
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_every_notation() {
        // Lines as can-utils 2020.11 `candump -L` prints them.
        let lines = [
            "(1700000000.000001) vcan0 181#0102030405060708",
            "(0000000005.123456) vcan0 050#",
            "(1700000000.999999) can1 18DA00F1#AABBCC",
            "(1700000000.100000) vcan0 300#R",
            "(1700000000.100000) vcan0 300#R4",
            "(1700000000.100000) vcan0 7FF#00",
            "(1700000000.100000) vcan0 00000123#11",
            "(1700000000.100000) vcan0 123##1DEADBEEF",
            "(1700000000.100000) vcan0 20000004#0000080000000000",
        ];
        for line in lines {
            let entry = parse_entry(line).unwrap_or_else(|e| panic!("{line}: {e}"));
            assert_eq!(entry.to_string(), line);
        }
    }

    #[test]
    fn decodes_fields() {
        let e = parse_entry("(1700000000.000042) vcan0 18DA00F1#AABBCC").unwrap();
        assert_eq!(e.time_us, 1_700_000_000_000_042);
        assert_eq!(e.iface, "vcan0");
        assert_eq!(
            e.frame,
            Frame::data(0x18DA_00F1, true, &[0xAA, 0xBB, 0xCC]).unwrap()
        );
        let small_ext = Frame::parse("00000123#").unwrap();
        assert!(small_ext.extended && small_ext.id == 0x123);
        assert_ne!(small_ext.key(), Frame::parse("123#").unwrap().key());
        assert_eq!(
            Frame::parse("300#R4").unwrap(),
            Frame::remote(0x300, false, 4).unwrap()
        );
        let err = Frame::parse("20000004#00").unwrap();
        assert_eq!((err.id, err.kind), (4, Kind::Error));
        // Lowercase hex is accepted and printed uppercase.
        assert_eq!(Frame::parse("1ab#0aff").unwrap().to_string(), "1AB#0AFF");
    }

    #[test]
    fn rejects_malformed_lines_with_line_numbers() {
        let bad = [
            ("vcan0 123#00", "expected"),
            ("(1.5) vcan0 123#00", "6 digits"),
            ("(1.000000 vcan0 123#00", "without `)`"),
            ("(1.000000) vcan0", "exactly"),
            ("(1.000000) vcan0 123#00 extra", "exactly"),
            ("(1.000000) vcan0 12300", "no `#`"),
            ("(1.000000) vcan0 800#00", "3 hex digits"),
            ("(1.000000) vcan0 1234#00", "3 hex digits"),
            ("(1.000000) vcan0 40000000#00", "3 hex digits"),
            ("(1.000000) vcan0 12G#00", "not hexadecimal"),
            ("(1.000000) vcan0 123#0", "odd number"),
            ("(1.000000) vcan0 123#0011223344556677889", "odd number"),
            ("(1.000000) vcan0 123#001122334455667788", "longer than 8"),
            ("(1.000000) vcan0 123#ZZ", "not hexadecimal"),
            ("(1.000000) vcan0 123#R9", "not 0–8"),
            ("(1.000000) vcan0 123##", "flags digit"),
            ("(1.000000) vcan0 123#1122334455667788_E", "not supported"),
            ("(99999999999999999999.000000) vcan0 123#", "out of range"),
        ];
        for (line, expect) in bad {
            let text = format!("(1.000000) vcan0 100#\n\n{line}\n");
            let err = parse_log(&text).expect_err(line);
            assert_eq!(err.line, 3, "{line}");
            assert!(err.message.contains(expect), "{line}: {}", err.message);
        }
    }

    #[test]
    fn parses_frame_keys() {
        let k = |s| FrameKey::parse(s).unwrap();
        assert_eq!(
            k("0x181"),
            FrameKey {
                extended: false,
                id: 0x181
            }
        );
        assert_eq!(
            k("181"),
            FrameKey {
                extended: false,
                id: 0x181
            }
        );
        assert_eq!(
            k("0x18DA00F1"),
            FrameKey {
                extended: true,
                id: 0x18DA_00F1
            }
        );
        assert_eq!(
            k("00000123"),
            FrameKey {
                extended: true,
                id: 0x123
            }
        );
        assert!(FrameKey::parse("0x2FFFFFFF").is_err());
        assert!(FrameKey::parse("xyz").is_err());
    }
}
