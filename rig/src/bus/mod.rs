//! The CAN bus the rig driver and the emulator talk over: one small trait,
//! [`Bus`], with a SocketCAN implementation ([`SocketCanBus`], Linux, cargo
//! feature `socketcan`, on by default) and an in-memory one ([`MemBus`]) for
//! deterministic tests.
//!
//! Frames are classic CAN 2.0 ([`CanFrame`]: 11- or 29-bit id, 0–8 bytes,
//! data or remote). Errors the controller reports (error frames: bus-off,
//! error-passive, protocol and transceiver faults) and socket errors come back
//! as [`BusError`]; [`BusError::is_fatal`] says whether the rig must enter the
//! safe state (everything but lost arbitration and error-counter warnings).
//! The in-memory bus with fault injection is in [`mem`] (re-exported here).

pub mod mem;

pub use mem::*;

use std::time::{Duration, UNIX_EPOCH};

/// Largest 11-bit identifier.
pub const SFF_MASK: u32 = 0x7FF;
/// Largest 29-bit identifier.
pub const EFF_MASK: u32 = 0x1FFF_FFFF;
/// The error-frame flag of a SocketCAN id word (`CAN_ERR_FLAG`).
pub const ERR_FLAG: u32 = 0x2000_0000;

/// Error class bits of a SocketCAN error frame (`linux/can/error.h`).
pub mod err_class {
    /// TX timeout (by the netdevice driver).
    pub const TX_TIMEOUT: u32 = 0x001;
    /// Lost arbitration (normal on a shared bus).
    pub const LOST_ARBITRATION: u32 = 0x002;
    /// Controller problems (details in data\[1\]).
    pub const CONTROLLER: u32 = 0x004;
    /// Protocol violations.
    pub const PROTOCOL: u32 = 0x008;
    /// Transceiver status.
    pub const TRANSCEIVER: u32 = 0x010;
    /// No acknowledge on transmission.
    pub const NO_ACK: u32 = 0x020;
    /// Bus off.
    pub const BUS_OFF: u32 = 0x040;
    /// Bus error (may flood).
    pub const BUS_ERROR: u32 = 0x080;
    /// The controller restarted (after bus-off).
    pub const RESTARTED: u32 = 0x100;
    /// Error counters in data\[6..8\].
    pub const COUNTERS: u32 = 0x200;
    /// Controller data\[1\]: RX or TX buffer overflow.
    pub const CTRL_OVERFLOW: u8 = 0x01 | 0x02;
    /// Controller data\[1\]: reached error-passive (RX or TX).
    pub const CTRL_PASSIVE: u8 = 0x10 | 0x20;
}

/// A classic CAN 2.0 frame: identifier, format, remote flag and up to 8
/// data bytes (bytes past `len` are zero).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct CanFrame {
    id: u32,
    extended: bool,
    remote: bool,
    len: u8,
    data: [u8; 8],
}

impl CanFrame {
    /// A data frame; `None` when the id does not fit 11 (29 if `extended`)
    /// bits or there are more than 8 bytes.
    pub fn new(id: u32, extended: bool, data: &[u8]) -> Option<Self> {
        let max = if extended { EFF_MASK } else { SFF_MASK };
        if id > max || data.len() > 8 {
            return None;
        }
        let mut d = [0u8; 8];
        d[..data.len()].copy_from_slice(data);
        Some(CanFrame {
            id,
            extended,
            remote: false,
            len: data.len() as u8,
            data: d,
        })
    }

    /// A remote (RTR) frame asking for `len` bytes (0..=8).
    pub fn remote(id: u32, extended: bool, len: u8) -> Option<Self> {
        let mut f = Self::new(id, extended, &[])?;
        if len > 8 {
            return None;
        }
        f.remote = true;
        f.len = len;
        Some(f)
    }

    /// The identifier (without flags).
    pub fn id(&self) -> u32 {
        self.id
    }

    /// True for a 29-bit identifier.
    pub fn is_extended(&self) -> bool {
        self.extended
    }

    /// True for a remote (RTR) frame.
    pub fn is_remote(&self) -> bool {
        self.remote
    }

    /// The data length code (0..=8).
    pub fn len(&self) -> u8 {
        self.len
    }

    /// True when the frame carries no data bytes.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The data bytes (`len` of them; empty for a remote frame).
    pub fn data(&self) -> &[u8] {
        if self.remote {
            &[]
        } else {
            &self.data[..usize::from(self.len)]
        }
    }

    /// The data zero-padded to 8 bytes.
    pub fn payload(&self) -> [u8; 8] {
        self.data
    }

    /// The same frame with another length (bytes past it zeroed, new bytes
    /// zero) — how a fault injector makes a wrong-DLC frame.
    pub fn with_len(mut self, len: u8) -> Self {
        let len = len.min(8);
        for b in &mut self.data[usize::from(len)..] {
            *b = 0;
        }
        self.len = len;
        self
    }

    /// The data XOR-ed with `mask` (within `len`).
    pub fn xored(mut self, mask: &[u8; 8]) -> Self {
        for (b, m) in self.data.iter_mut().zip(mask).take(usize::from(self.len)) {
            *b ^= m;
        }
        self
    }
}

/// An error frame as SocketCAN delivers it: the error class bits and the
/// 8 data bytes with the details.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ErrorFrame {
    /// Error class bits ([`err_class`]).
    pub class: u32,
    /// Details (controller status in data\[1\], protocol in data\[2..4\],
    /// transceiver in data\[4\], counters in data\[6..8\]).
    pub data: [u8; 8],
}

impl ErrorFrame {
    /// A bus-off error frame.
    pub const BUS_OFF: ErrorFrame = ErrorFrame {
        class: err_class::BUS_OFF,
        data: [0; 8],
    };

    /// True when the frame reports bus-off.
    pub fn is_bus_off(&self) -> bool {
        self.class & err_class::BUS_OFF != 0
    }

    /// True unless the frame only reports lost arbitration, error-counter
    /// values or controller warnings (error-active/warning levels), which are
    /// normal on a loaded bus.
    pub fn is_fatal(&self) -> bool {
        use err_class::*;
        let benign = LOST_ARBITRATION | COUNTERS;
        let mut class = self.class & !benign;
        if class & CONTROLLER != 0 && self.data[1] & (CTRL_OVERFLOW | CTRL_PASSIVE) == 0 {
            class &= !CONTROLLER;
        }
        class != 0
    }

    /// A one-line description of the classes set.
    pub fn describe(&self) -> String {
        use err_class::*;
        let names = [
            (TX_TIMEOUT, "tx timeout"),
            (LOST_ARBITRATION, "lost arbitration"),
            (CONTROLLER, "controller problem"),
            (PROTOCOL, "protocol violation"),
            (TRANSCEIVER, "transceiver fault"),
            (NO_ACK, "no ack"),
            (BUS_OFF, "bus off"),
            (BUS_ERROR, "bus error"),
            (RESTARTED, "controller restarted"),
            (COUNTERS, "error counters"),
        ];
        let mut parts: Vec<String> = names
            .iter()
            .filter(|(bit, _)| self.class & bit != 0)
            .map(|(_, n)| (*n).to_string())
            .collect();
        if self.class & CONTROLLER != 0 {
            let d = self.data[1];
            let mut what = Vec::new();
            if d & CTRL_OVERFLOW != 0 {
                what.push("buffer overflow");
            }
            if d & CTRL_PASSIVE != 0 {
                what.push("error passive");
            }
            if d & 0x0C != 0 {
                what.push("error warning");
            }
            if !what.is_empty() {
                parts.push(format!("({})", what.join(", ")));
            }
        }
        if self.class & COUNTERS != 0 {
            parts.push(format!("tx={} rx={}", self.data[6], self.data[7]));
        }
        if parts.is_empty() {
            format!("error frame {:#x}", self.class)
        } else {
            parts.join(", ")
        }
    }
}

/// What went wrong on the bus.
#[derive(Clone, Debug, PartialEq)]
pub enum BusError {
    /// The controller is bus-off (error frame or a send refused for it).
    BusOff,
    /// An error frame other than bus-off.
    ErrorFrame(ErrorFrame),
    /// A socket error (interface down, TX queue full, ...).
    Io(String),
}

impl BusError {
    /// True when the rig must enter the safe state.
    pub fn is_fatal(&self) -> bool {
        match self {
            BusError::ErrorFrame(e) => e.is_fatal(),
            _ => true,
        }
    }

    /// The error frame to log (bus-off as [`ErrorFrame::BUS_OFF`]), if any.
    pub fn error_frame(&self) -> Option<ErrorFrame> {
        match self {
            BusError::BusOff => Some(ErrorFrame::BUS_OFF),
            BusError::ErrorFrame(e) => Some(*e),
            _ => None,
        }
    }
}

impl std::fmt::Display for BusError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BusError::BusOff => f.write_str("bus off"),
            BusError::ErrorFrame(e) => write!(f, "error frame: {}", e.describe()),
            BusError::Io(e) => write!(f, "socket error: {e}"),
        }
    }
}

impl std::error::Error for BusError {}

/// A received frame with its receive time (wall clock since the Unix epoch;
/// the kernel's socket timestamp on SocketCAN, bus time on [`MemBus`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Received {
    /// The frame.
    pub frame: CanFrame,
    /// Receive time since the Unix epoch, if the bus knows it.
    pub timestamp: Option<Duration>,
}

/// A CAN bus endpoint.
pub trait Bus {
    /// Queues a frame for transmission. Never blocks.
    fn send(&mut self, frame: &CanFrame) -> Result<(), BusError>;

    /// The next received frame: `timeout` `None` (or zero) does not wait,
    /// otherwise waits up to `timeout`; `Ok(None)` when nothing arrived.
    /// Error frames come back as `Err`, one per call.
    fn recv(&mut self, timeout: Option<Duration>) -> Result<Option<Received>, BusError>;

    /// The interface name for logs (`can0`, `vcan0`, `mem`).
    fn interface(&self) -> &str;
}

impl<B: Bus + ?Sized> Bus for Box<B> {
    fn send(&mut self, frame: &CanFrame) -> Result<(), BusError> {
        (**self).send(frame)
    }
    fn recv(&mut self, timeout: Option<Duration>) -> Result<Option<Received>, BusError> {
        (**self).recv(timeout)
    }
    fn interface(&self) -> &str {
        (**self).interface()
    }
}

// ------------------------------------------------------------------ SocketCAN

#[cfg(all(feature = "socketcan", target_os = "linux"))]
pub use socket::SocketCanBus;

#[cfg(all(feature = "socketcan", target_os = "linux"))]
mod socket {
    use super::*;
    use socketcan::{CanSocket, EmbeddedFrame, ExtendedId, Id, Socket, SocketOptions, StandardId};
    use std::os::fd::AsFd;

    /// A raw SocketCAN socket on one interface: non-blocking, error frames
    /// enabled, kernel receive timestamps on, own frames not looped back.
    pub struct SocketCanBus {
        socket: CanSocket,
        interface: String,
    }

    impl SocketCanBus {
        /// Opens `interface` (`can0`, `vcan0`).
        pub fn open(interface: &str) -> Result<Self, BusError> {
            let socket = CanSocket::open(interface).map_err(|e| {
                BusError::Io(format!("cannot open CAN interface `{interface}`: {e}"))
            })?;
            let setup = || -> std::io::Result<()> {
                socket.set_nonblocking(true)?;
                socket.set_error_filter_accept_all()?;
                socket.set_recv_timestamp(true)?;
                Ok(())
            };
            setup().map_err(|e| BusError::Io(format!("cannot configure `{interface}`: {e}")))?;
            Ok(SocketCanBus {
                socket,
                interface: interface.to_string(),
            })
        }

        fn convert(frame: socketcan::CanFrame) -> Result<CanFrame, BusError> {
            let (id, extended) = match frame.id() {
                Id::Standard(s) => (u32::from(s.as_raw()), false),
                Id::Extended(e) => (e.as_raw(), true),
            };
            match frame {
                socketcan::CanFrame::Data(d) => CanFrame::new(id, extended, d.data())
                    .ok_or_else(|| BusError::Io("malformed frame from the socket".into())),
                socketcan::CanFrame::Remote(r) => CanFrame::remote(id, extended, r.dlc() as u8)
                    .ok_or_else(|| BusError::Io("malformed remote frame from the socket".into())),
                socketcan::CanFrame::Error(e) => {
                    let mut data = [0u8; 8];
                    for (d, s) in data.iter_mut().zip(e.data()) {
                        *d = *s;
                    }
                    let ef = ErrorFrame {
                        class: e.error_bits(),
                        data,
                    };
                    Err(if ef.is_bus_off() {
                        BusError::BusOff
                    } else {
                        BusError::ErrorFrame(ef)
                    })
                }
            }
        }
    }

    impl Bus for SocketCanBus {
        fn send(&mut self, frame: &CanFrame) -> Result<(), BusError> {
            let id: Id = if frame.is_extended() {
                ExtendedId::new(frame.id()).map(Id::Extended)
            } else {
                StandardId::new(frame.id() as u16).map(Id::Standard)
            }
            .ok_or_else(|| BusError::Io(format!("id {:#x} out of range", frame.id())))?;
            let f = if frame.is_remote() {
                socketcan::CanFrame::new_remote(id, usize::from(frame.len()))
            } else {
                socketcan::CanFrame::new(id, frame.data())
            }
            .ok_or_else(|| BusError::Io("frame cannot be built".into()))?;
            self.socket.write_frame(&f).map_err(|e| {
                let what = match e.raw_os_error() {
                    Some(nix::libc::ENETDOWN) => "network is down (interface down or bus-off)",
                    Some(nix::libc::ENOBUFS) | Some(nix::libc::EAGAIN) => {
                        "TX queue full (frames are not getting onto the bus)"
                    }
                    _ => "",
                };
                BusError::Io(if what.is_empty() {
                    format!("send on {}: {e}", self.interface)
                } else {
                    format!("send on {}: {what}: {e}", self.interface)
                })
            })
        }

        fn recv(&mut self, timeout: Option<Duration>) -> Result<Option<Received>, BusError> {
            if let Some(t) = timeout.filter(|t| !t.is_zero()) {
                use nix::poll::{PollFd, PollFlags, PollTimeout, poll};
                let ms = u16::try_from(t.as_millis().max(1)).unwrap_or(u16::MAX);
                let mut fds = [PollFd::new(self.socket.as_fd(), PollFlags::POLLIN)];
                match poll(&mut fds, PollTimeout::from(ms)) {
                    Ok(0) => return Ok(None),
                    Ok(_) | Err(nix::errno::Errno::EINTR) => {}
                    Err(e) => return Err(BusError::Io(format!("poll on {}: {e}", self.interface))),
                }
            }
            match self.socket.read_frame_with_timestamp() {
                Ok((frame, stamp)) => {
                    let timestamp = stamp.duration_since(UNIX_EPOCH).ok();
                    Self::convert(frame).map(|frame| Some(Received { frame, timestamp }))
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted
                    ) =>
                {
                    Ok(None)
                }
                Err(e) => Err(BusError::Io(format!("receive on {}: {e}", self.interface))),
            }
        }

        fn interface(&self) -> &str {
            &self.interface
        }
    }
}
