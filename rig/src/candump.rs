//! The bus log in `candump -L` format, one frame per line, exactly as
//! can-utils writes it (`lib.c`, `sprint_canframe`):
//!
//! ```text
//! (1699999999.123456) vcan0 181#0011223344556677
//! (1699999999.123789) vcan0 12345678#DEAD
//! (1699999999.124000) vcan0 050#R1
//! (1699999999.125000) vcan0 20000040#0000000000000000
//! ```
//!
//! Timestamp in seconds with exactly six decimals, the interface, then the
//! identifier — three upper-case hex digits for 11-bit ids, eight for 29-bit
//! ids and for error frames (whose id word carries `CAN_ERR_FLAG`
//! 0x20000000 and the error class; always 8 data bytes) — `#` and the data as
//! upper-case hex without separators (`R` plus a non-zero DLC digit for a
//! remote frame). `canplayer`, `log2asc` and socketcan's `dump::Reader` read
//! it; [`parse_line`] reads it back (used by the tests and by anyone
//! comparing the driver's log with an independent `candump -L`).

use std::fmt::Write as _;
use std::io::{self, Write};
use std::time::Duration;

use super::bus::{CanFrame, ERR_FLAG, ErrorFrame};

const HEX: &[u8; 16] = b"0123456789ABCDEF";

fn push_hex(out: &mut String, byte: u8) {
    out.push(char::from(HEX[usize::from(byte >> 4)]));
    out.push(char::from(HEX[usize::from(byte & 15)]));
}

fn push_stamp(out: &mut String, stamp: Duration, iface: &str) {
    let _ = write!(
        out,
        "({}.{:06}) {iface} ",
        stamp.as_secs(),
        stamp.subsec_micros()
    );
}

/// Appends the candump line (with its newline) of a data or remote frame.
pub fn push_frame(out: &mut String, stamp: Duration, iface: &str, frame: &CanFrame) {
    push_stamp(out, stamp, iface);
    if frame.is_extended() {
        let _ = write!(out, "{:08X}#", frame.id());
    } else {
        let _ = write!(out, "{:03X}#", frame.id());
    }
    if frame.is_remote() {
        out.push('R');
        if !frame.is_empty() {
            out.push(char::from(HEX[usize::from(frame.len())]));
        }
    } else {
        for b in frame.data() {
            push_hex(out, *b);
        }
    }
    out.push('\n');
}

/// Appends the candump line of an error frame.
pub fn push_error(out: &mut String, stamp: Duration, iface: &str, frame: &ErrorFrame) {
    push_stamp(out, stamp, iface);
    let _ = write!(out, "{:08X}#", (frame.class & 0x1FFF_FFFF) | ERR_FLAG);
    for b in frame.data {
        push_hex(out, b);
    }
    out.push('\n');
}

/// The candump line of a frame, without the newline.
pub fn frame_line(stamp: Duration, iface: &str, frame: &CanFrame) -> String {
    let mut s = String::with_capacity(48);
    push_frame(&mut s, stamp, iface, frame);
    s.pop();
    s
}

/// What a candump line holds.
#[derive(Clone, Debug, PartialEq)]
pub enum Logged {
    /// A data or remote frame.
    Frame(CanFrame),
    /// An error frame.
    Error(ErrorFrame),
}

/// One parsed candump line.
#[derive(Clone, Debug, PartialEq)]
pub struct LogLine {
    /// The timestamp (since the Unix epoch, or bus time).
    pub stamp: Duration,
    /// The interface.
    pub interface: String,
    /// The frame.
    pub logged: Logged,
}

fn hex_bytes(s: &str) -> Option<Vec<u8>> {
    if !s.len().is_multiple_of(2) || !s.bytes().all(|b| b.is_ascii_hexdigit()) {
        return None;
    }
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).ok())
        .collect()
}

/// Parses one `candump -L` line (classic CAN; no CAN FD, no `_dlc`
/// escape, no direction suffix).
pub fn parse_line(line: &str) -> Result<LogLine, String> {
    let bad = |why: &str| format!("`{line}`: {why}");
    let rest = line
        .trim_end()
        .strip_prefix('(')
        .ok_or_else(|| bad("no `(`"))?;
    let (stamp, rest) = rest.split_once(") ").ok_or_else(|| bad("no `) `"))?;
    let (sec, usec) = stamp
        .split_once('.')
        .ok_or_else(|| bad("no `.` in the timestamp"))?;
    if usec.len() != 6 {
        return Err(bad("the timestamp needs six decimals"));
    }
    let sec: u64 = sec.parse().map_err(|_| bad("bad seconds"))?;
    let usec: u32 = usec.parse().map_err(|_| bad("bad microseconds"))?;
    let stamp = Duration::from_secs(sec) + Duration::from_micros(u64::from(usec));
    let (iface, frame) = rest.split_once(' ').ok_or_else(|| bad("no interface"))?;
    let (id, data) = frame.split_once('#').ok_or_else(|| bad("no `#`"))?;
    if data.starts_with('#') {
        return Err(bad("CAN FD frames are not supported"));
    }
    if !id.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(bad("the id is not hex"));
    }
    let value = u32::from_str_radix(id, 16).map_err(|_| bad("bad id"))?;
    let logged = match id.len() {
        3 => {
            let f = if let Some(r) = data.strip_prefix('R') {
                let len = if r.is_empty() {
                    0
                } else {
                    r.parse::<u8>().map_err(|_| bad("bad remote DLC"))?
                };
                CanFrame::remote(value, false, len)
            } else {
                CanFrame::new(
                    value,
                    false,
                    &hex_bytes(data).ok_or_else(|| bad("bad data"))?,
                )
            };
            Logged::Frame(f.ok_or_else(|| bad("frame out of range"))?)
        }
        8 if value & ERR_FLAG != 0 => {
            let bytes = hex_bytes(data).ok_or_else(|| bad("bad data"))?;
            let mut d = [0u8; 8];
            if bytes.len() > 8 {
                return Err(bad("more than 8 bytes"));
            }
            d[..bytes.len()].copy_from_slice(&bytes);
            Logged::Error(ErrorFrame {
                class: value & 0x1FFF_FFFF,
                data: d,
            })
        }
        8 => {
            let f = if let Some(r) = data.strip_prefix('R') {
                let len = if r.is_empty() {
                    0
                } else {
                    r.parse::<u8>().map_err(|_| bad("bad remote DLC"))?
                };
                CanFrame::remote(value, true, len)
            } else {
                CanFrame::new(
                    value,
                    true,
                    &hex_bytes(data).ok_or_else(|| bad("bad data"))?,
                )
            };
            Logged::Frame(f.ok_or_else(|| bad("frame out of range"))?)
        }
        _ => return Err(bad("the id needs 3 or 8 hex digits")),
    };
    Ok(LogLine {
        stamp,
        interface: iface.to_string(),
        logged,
    })
}

/// A candump-format log that is flushed after every [`flush`](Self::flush)
/// (the driver calls it once per period), so a crash loses at most the
/// current period.
pub struct CandumpLog {
    out: Box<dyn Write + Send>,
    interface: String,
    line: String,
    lines: u64,
}

impl CandumpLog {
    /// A log of bus `interface` into `out` (buffered here; give it an
    /// unbuffered file).
    pub fn new(out: Box<dyn Write + Send>, interface: &str) -> Self {
        CandumpLog {
            out,
            interface: interface.to_string(),
            line: String::with_capacity(4096),
            lines: 0,
        }
    }

    /// Logs a data or remote frame.
    pub fn frame(&mut self, stamp: Duration, frame: &CanFrame) {
        push_frame(&mut self.line, stamp, &self.interface, frame);
        self.lines += 1;
    }

    /// Logs an error frame.
    pub fn error(&mut self, stamp: Duration, frame: &ErrorFrame) {
        push_error(&mut self.line, stamp, &self.interface, frame);
        self.lines += 1;
    }

    /// Writes what was logged since the last flush (one `write` call).
    pub fn flush(&mut self) -> io::Result<()> {
        if !self.line.is_empty() {
            self.out.write_all(self.line.as_bytes())?;
            self.line.clear();
        }
        self.out.flush()
    }

    /// Lines logged.
    pub fn lines(&self) -> u64 {
        self.lines
    }
}
