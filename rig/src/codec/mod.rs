//! The rig's CAN map: which frame carries which quantity, and how a signal's
//! bits turn into a physical value and back.
//!
//! A [`CanMap`] is built from the spec's `rig.frames` ([`CanMap::from_frames`])
//! or from a DBC file plus `rig.dbc.bindings` ([`CanMap::from_dbc`], parsed
//! with can-dbc) — [`CanMap::from_checked`] picks the one the spec gives.
//!
//! Bit layouts (Intel/Motorola, integer and float, scale, offset, DBC
//! range) are in [`layout`], re-exported here.
//!
//! Decoding rejects a frame — counted per [`Reject`] reason — when its id is
//! unknown, it travels the wrong way, it is a remote frame, its length is not
//! the frame's DLC, or a finite value lies outside the DBC `[min|max]`. A
//! rejected frame changes nothing (all signals are decoded before any is
//! applied). Non-finite values (NaN in a float signal) are passed on: the
//! safety layer stops the rig on them.

pub mod layout;

pub use layout::*;

use std::collections::HashMap;

use hydrac_core::{Command, Measurement};
use hydrac_spec::can_map::parse_binding;
use hydrac_spec::schema::{ByteOrder, DbcMap, Direction, Frame};
use hydrac_spec::{Checked, FileReader};

use super::bus::{CanFrame, EFF_MASK, SFF_MASK};

/// A quantity a signal carries; joint indices are model slots (the spec's
/// joints in topological order).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Joint position, rad or m.
    Position(usize),
    /// Head-chamber pressure, Pa.
    HeadPressure(usize),
    /// Rod-chamber pressure, Pa.
    RodPressure(usize),
    /// Head-valve spool command, −1..1.
    HeadValve(usize),
    /// Rod-valve spool command, −1..1.
    RodValve(usize),
    /// Operator stop (≥ 0.5: stop pressed).
    Stop,
    /// The controller's rolling heartbeat counter.
    Heartbeat,
    /// A sensor frame's rolling sample index (+1 per control period at the
    /// sensor, wrapped at the signal's width).
    SampleCounter,
}

impl Quantity {
    /// Which way it travels (`rx`: to the controller).
    pub fn direction(self) -> Direction {
        match self {
            Quantity::HeadValve(_) | Quantity::RodValve(_) | Quantity::Heartbeat => Direction::Tx,
            _ => Direction::Rx,
        }
    }

    /// True for positions and pressures (what sensor freshness is about).
    pub fn is_sensor(self) -> bool {
        matches!(
            self,
            Quantity::Position(_) | Quantity::HeadPressure(_) | Quantity::RodPressure(_)
        )
    }

    /// The joint slot, for per-joint quantities.
    pub fn joint(self) -> Option<usize> {
        match self {
            Quantity::Position(j)
            | Quantity::HeadPressure(j)
            | Quantity::RodPressure(j)
            | Quantity::HeadValve(j)
            | Quantity::RodValve(j) => Some(j),
            _ => None,
        }
    }

    /// The quantity's name without the joint (`position`, `stop`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Position(_) => "position",
            Quantity::HeadPressure(_) => "head_pressure",
            Quantity::RodPressure(_) => "rod_pressure",
            Quantity::HeadValve(_) => "head_valve",
            Quantity::RodValve(_) => "rod_valve",
            Quantity::Stop => "stop",
            Quantity::Heartbeat => "heartbeat",
            Quantity::SampleCounter => "sample_counter",
        }
    }
}

/// One signal of a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalMap {
    /// The signal's name: the `binds` text, or `Message.Signal` from a DBC.
    pub name: String,
    /// What it carries.
    pub quantity: Quantity,
    /// Its layout.
    pub layout: Layout,
}

/// One frame of the map.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameMap {
    /// The frame's (message's) name.
    pub name: String,
    /// Identifier.
    pub id: u32,
    /// 29-bit identifier.
    pub extended: bool,
    /// Data length code the frame must have.
    pub dlc: u8,
    /// `rx`: sent by the rig to the controller; `tx`: the other way.
    pub direction: Direction,
    /// Its signals.
    pub signals: Vec<SignalMap>,
}

impl FrameMap {
    /// True when the frame carries a position or pressure.
    pub fn is_sensor_frame(&self) -> bool {
        self.signals.iter().any(|s| s.quantity.is_sensor())
    }

    /// `name (0x181)`.
    pub fn label(&self) -> String {
        if self.extended {
            format!("{} ({:#010X})", self.name, self.id)
        } else {
            format!("{} ({:#05X})", self.name, self.id)
        }
    }
}

/// Why a received frame was not used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reject {
    /// No frame of the map has this id.
    UnknownId,
    /// The frame is in the map but travels the other way.
    WrongDirection {
        /// Frame index in the map.
        frame: usize,
    },
    /// A remote (RTR) frame.
    Remote {
        /// Frame index in the map.
        frame: usize,
    },
    /// Its length is not the frame's DLC.
    WrongDlc {
        /// Frame index in the map.
        frame: usize,
        /// The DLC of the map.
        expected: u8,
        /// The length received.
        got: u8,
    },
    /// A value lies outside the signal's range.
    OutOfRange {
        /// Frame index in the map.
        frame: usize,
        /// Signal index in the frame.
        signal: usize,
        /// The decoded value.
        value: f64,
    },
}

impl Reject {
    /// A short, stable reason code.
    pub fn code(&self) -> &'static str {
        match self {
            Reject::UnknownId => "unknown_id",
            Reject::WrongDirection { .. } => "wrong_direction",
            Reject::Remote { .. } => "remote_frame",
            Reject::WrongDlc { .. } => "wrong_dlc",
            Reject::OutOfRange { .. } => "out_of_range",
        }
    }

    /// A one-line description for the event log.
    pub fn describe(&self, map: &CanMap, frame: &CanFrame) -> String {
        let label = |i: usize| map.frames.get(i).map_or_else(String::new, FrameMap::label);
        match *self {
            Reject::UnknownId => format!("id {:#X} is not in the CAN map", frame.id()),
            Reject::WrongDirection { frame: i } => {
                format!("frame {} arrived but is one this side sends", label(i))
            }
            Reject::Remote { frame: i } => format!("remote request for frame {}", label(i)),
            Reject::WrongDlc {
                frame: i,
                expected,
                got,
            } => format!(
                "frame {} has {got} bytes, the map says {expected}",
                label(i)
            ),
            Reject::OutOfRange {
                frame: i,
                signal,
                value,
            } => {
                let s = map.frames.get(i).and_then(|f| f.signals.get(signal));
                let (name, range) =
                    s.map_or((String::new(), None), |s| (s.name.clone(), s.layout.range));
                match range {
                    Some((lo, hi)) => format!(
                        "frame {}: signal `{name}` = {value} is outside [{lo}, {hi}]",
                        label(i)
                    ),
                    None => format!("frame {}: signal `{name}` = {value}", label(i)),
                }
            }
        }
    }
}

/// Rejected frames by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct RejectCounts {
    /// [`Reject::UnknownId`].
    pub unknown_id: u64,
    /// [`Reject::WrongDirection`].
    pub wrong_direction: u64,
    /// [`Reject::Remote`].
    pub remote_frame: u64,
    /// [`Reject::WrongDlc`].
    pub wrong_dlc: u64,
    /// [`Reject::OutOfRange`].
    pub out_of_range: u64,
}

impl RejectCounts {
    /// Counts one rejection; returns the new count of its reason.
    pub fn count(&mut self, r: &Reject) -> u64 {
        let c = match r {
            Reject::UnknownId => &mut self.unknown_id,
            Reject::WrongDirection { .. } => &mut self.wrong_direction,
            Reject::Remote { .. } => &mut self.remote_frame,
            Reject::WrongDlc { .. } => &mut self.wrong_dlc,
            Reject::OutOfRange { .. } => &mut self.out_of_range,
        };
        *c += 1;
        *c
    }

    /// All rejections.
    pub fn total(&self) -> u64 {
        self.unknown_id
            + self.wrong_direction
            + self.remote_frame
            + self.wrong_dlc
            + self.out_of_range
    }
}

/// Why a CAN map cannot be built.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapError(pub String);

impl std::fmt::Display for MapError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for MapError {}

/// The most signals a frame can hold (one per bit).
pub const MAX_SIGNALS: usize = 64;

/// The decoded values of one frame, before they are applied.
#[derive(Clone, Copy, Debug)]
pub struct Decoded {
    /// Frame index in the map.
    pub frame: usize,
    len: usize,
    values: [(Quantity, f64); MAX_SIGNALS],
}

impl Decoded {
    /// `(quantity, physical value)` per signal.
    pub fn values(&self) -> &[(Quantity, f64)] {
        &self.values[..self.len]
    }
}

/// The frame/signal map of a rig (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct CanMap {
    /// The frames, in spec (DBC) order.
    pub frames: Vec<FrameMap>,
    /// Joint names by model slot.
    pub joints: Vec<String>,
    index: HashMap<(u32, bool), usize>,
}

fn quantity(binds: &str, joints: &[String]) -> Result<Quantity, MapError> {
    let b =
        parse_binding(binds).ok_or_else(|| MapError(format!("`{binds}` is not a rig quantity")))?;
    let slot = |j: &str| {
        joints
            .iter()
            .position(|n| n == j)
            .ok_or_else(|| MapError(format!("`{binds}`: no joint `{j}`")))
    };
    Ok(match (b.joint.as_deref(), b.quantity) {
        (None, "stop") => Quantity::Stop,
        (None, "sample_counter") => Quantity::SampleCounter,
        (None, _) => Quantity::Heartbeat,
        (Some(j), "position") => Quantity::Position(slot(j)?),
        (Some(j), "head_pressure") => Quantity::HeadPressure(slot(j)?),
        (Some(j), "rod_pressure") => Quantity::RodPressure(slot(j)?),
        (Some(j), "head_valve") => Quantity::HeadValve(slot(j)?),
        (Some(j), _) => Quantity::RodValve(slot(j)?),
    })
}

impl CanMap {
    /// The map of a checked spec: `rig.frames`, or `rig.dbc` read through
    /// `files` (relative to the spec).
    pub fn from_checked(checked: &Checked, files: &dyn FileReader) -> Result<Self, MapError> {
        let rig = checked
            .spec
            .rig
            .as_ref()
            .ok_or_else(|| MapError("the spec has no `rig` section".into()))?;
        let joints: Vec<String> = checked
            .joints
            .iter()
            .map(|j| j.name.value.clone())
            .collect();
        match (&rig.frames, &rig.dbc) {
            (Some(frames), _) => Self::from_frames(frames, &joints),
            (None, Some(dbc)) => {
                let text = files
                    .read(&dbc.file.value)
                    .map_err(|e| MapError(format!("cannot read `{}`: {e}", dbc.file.value)))?;
                Self::from_dbc(&text, dbc, &joints)
            }
            (None, None) => Err(MapError("the rig has no CAN map".into())),
        }
    }

    /// The map of inline `rig.frames`.
    pub fn from_frames(frames: &[Frame], joints: &[String]) -> Result<Self, MapError> {
        let mut out = Vec::with_capacity(frames.len());
        for f in frames {
            let dlc = f.dlc.as_ref().map_or(8, |d| d.value);
            let mut signals = Vec::with_capacity(f.signals.len());
            for s in &f.signals {
                let layout = Layout::new(
                    s.start_bit.value,
                    s.length.value,
                    s.byte_order.unwrap_or(ByteOrder::LittleEndian),
                    ValueKind::Integer { signed: s.signed },
                    s.scale.unwrap_or(1.0),
                    s.offset.unwrap_or(0.0),
                    None,
                    dlc,
                )
                .map_err(|e| {
                    MapError(format!(
                        "frame `{}` signal `{}`: {e}",
                        f.name.value, s.binds.value
                    ))
                })?;
                signals.push(SignalMap {
                    name: s.binds.value.clone(),
                    quantity: quantity(&s.binds.value, joints)?,
                    layout,
                });
            }
            out.push(FrameMap {
                name: f.name.value.clone(),
                id: f.id.value,
                extended: f.extended,
                dlc,
                direction: f.direction,
                signals,
            });
        }
        Self::new(out, joints)
    }

    /// The map of a DBC file (text) with the spec's bindings: every bound
    /// message becomes a frame with the bound signals (unbound signals of
    /// the message are left alone: zero when sent, ignored when received).
    pub fn from_dbc(text: &str, map: &DbcMap, joints: &[String]) -> Result<Self, MapError> {
        let dbc = can_dbc::Dbc::try_from(text)
            .map_err(|e| MapError(format!("`{}` is not a valid DBC file: {e}", map.file.value)))?;
        let mut frames: Vec<FrameMap> = Vec::new();
        for (binds, target) in map.bindings.iter() {
            let q = quantity(&binds.value, joints)?;
            let (mname, sname) = target.value.split_once('.').ok_or_else(|| {
                MapError(format!(
                    "binding `{}`: write `Message.Signal`",
                    target.value
                ))
            })?;
            let msg = dbc
                .messages
                .iter()
                .find(|m| m.name == mname)
                .ok_or_else(|| MapError(format!("no message `{mname}` in the DBC")))?;
            let sig = msg
                .signals
                .iter()
                .find(|s| s.name == sname)
                .ok_or_else(|| MapError(format!("no signal `{sname}` in message `{mname}`")))?;
            if sig.multiplexer_indicator != can_dbc::MultiplexIndicator::Plain {
                return Err(MapError(format!(
                    "`{}` is multiplexed; multiplexed signals are not supported",
                    target.value
                )));
            }
            let dlc = u8::try_from(msg.size)
                .ok()
                .filter(|d| *d <= 8)
                .ok_or_else(|| {
                    MapError(format!("message `{mname}` has {} bytes (> 8)", msg.size))
                })?;
            let (id, extended) = match msg.id {
                can_dbc::MessageId::Standard(id) => (u32::from(id), false),
                can_dbc::MessageId::Extended(id) => (id, true),
            };
            let order = match sig.byte_order {
                can_dbc::ByteOrder::LittleEndian => ByteOrder::LittleEndian,
                can_dbc::ByteOrder::BigEndian => ByteOrder::BigEndian,
            };
            let kind = match dbc.extended_value_type_for_signal(msg.id, &sig.name) {
                Some(can_dbc::SignalExtendedValueType::IEEEfloat32Bit) => ValueKind::Float32,
                Some(can_dbc::SignalExtendedValueType::IEEEdouble64bit) => ValueKind::Float64,
                _ => ValueKind::Integer {
                    signed: sig.value_type == can_dbc::ValueType::Signed,
                },
            };
            let num = |v: can_dbc::NumericValue| match v {
                can_dbc::NumericValue::Uint(u) => u as f64,
                can_dbc::NumericValue::Int(i) => i as f64,
                can_dbc::NumericValue::Double(d) => d,
            };
            let (start, len) = match (u16::try_from(sig.start_bit), u16::try_from(sig.size)) {
                (Ok(s), Ok(l)) => (s, l),
                _ => {
                    return Err(MapError(format!(
                        "`{}`: start bit {} / length {} out of range",
                        target.value, sig.start_bit, sig.size
                    )));
                }
            };
            let layout = Layout::new(
                start,
                len,
                order,
                kind,
                sig.factor,
                sig.offset,
                Some((num(sig.min), num(sig.max))),
                dlc,
            )
            .map_err(|e| MapError(format!("`{}`: {e}", target.value)))?;
            let signal = SignalMap {
                name: target.value.clone(),
                quantity: q,
                layout,
            };
            let direction = q.direction();
            match frames.iter_mut().find(|f| f.name == msg.name) {
                Some(f) if f.direction != direction => {
                    return Err(MapError(format!(
                        "message `{mname}` carries both sensor and command signals; \
                         a frame travels one way"
                    )));
                }
                Some(f) => f.signals.push(signal),
                None => frames.push(FrameMap {
                    name: msg.name.clone(),
                    id,
                    extended,
                    dlc,
                    direction,
                    signals: vec![signal],
                }),
            }
        }
        Self::new(frames, joints)
    }

    /// A map of explicit frames (checks ids are unique, signals fit and do
    /// not overlap, and every signal travels its frame's way).
    pub fn new(frames: Vec<FrameMap>, joints: &[String]) -> Result<Self, MapError> {
        let mut index = HashMap::new();
        for (i, f) in frames.iter().enumerate() {
            let max = if f.extended { EFF_MASK } else { SFF_MASK };
            if f.id > max || f.dlc > 8 {
                return Err(MapError(format!(
                    "frame `{}`: id {:#X} or DLC {} out of range",
                    f.name, f.id, f.dlc
                )));
            }
            if index.insert((f.id, f.extended), i).is_some() {
                return Err(MapError(format!("id {:#X} is used twice", f.id)));
            }
            if f.signals.len() > MAX_SIGNALS {
                return Err(MapError(format!("frame `{}` has too many signals", f.name)));
            }
            let mut used = 0u64;
            for s in &f.signals {
                if s.quantity.direction() != f.direction {
                    return Err(MapError(format!(
                        "frame `{}`: `{}` travels the other way",
                        f.name, s.name
                    )));
                }
                for b in s.layout.bits() {
                    if used & (1 << b) != 0 {
                        return Err(MapError(format!(
                            "frame `{}`: `{}` overlaps another signal at bit {b}",
                            f.name, s.name
                        )));
                    }
                    used |= 1 << b;
                }
            }
        }
        Ok(CanMap {
            frames,
            joints: joints.to_vec(),
            index,
        })
    }

    /// The index of the frame with this id.
    pub fn frame_index(&self, id: u32, extended: bool) -> Option<usize> {
        self.index.get(&(id, extended)).copied()
    }

    /// The frame carrying `q`, and the signal's index in it.
    pub fn find(&self, q: Quantity) -> Option<(usize, usize)> {
        self.frames.iter().enumerate().find_map(|(fi, f)| {
            f.signals
                .iter()
                .position(|s| s.quantity == q)
                .map(|si| (fi, si))
        })
    }

    /// Decodes a frame that this side receives (`direction`: `Rx` for the
    /// controller, `Tx` for the rig/emulator).
    pub fn decode(&self, frame: &CanFrame, direction: Direction) -> Result<Decoded, Reject> {
        let fi = self
            .frame_index(frame.id(), frame.is_extended())
            .ok_or(Reject::UnknownId)?;
        let f = &self.frames[fi];
        if f.direction != direction {
            return Err(Reject::WrongDirection { frame: fi });
        }
        if frame.is_remote() {
            return Err(Reject::Remote { frame: fi });
        }
        if frame.len() != f.dlc {
            return Err(Reject::WrongDlc {
                frame: fi,
                expected: f.dlc,
                got: frame.len(),
            });
        }
        let data = frame.payload();
        let mut out = Decoded {
            frame: fi,
            len: f.signals.len(),
            values: [(Quantity::Stop, 0.0); MAX_SIGNALS],
        };
        for (si, (s, slot)) in f.signals.iter().zip(out.values.iter_mut()).enumerate() {
            let v = s.layout.decode(&data);
            // A non-finite value (a float signal) is not a codec matter: it
            // goes on to the safety checks, which stop the rig.
            if let Some((lo, hi)) = s.layout.range
                && v.is_finite()
                && !(lo..=hi).contains(&v)
            {
                return Err(Reject::OutOfRange {
                    frame: fi,
                    signal: si,
                    value: v,
                });
            }
            *slot = (s.quantity, v);
        }
        Ok(out)
    }

    /// Encodes frame `index` with the value of every signal from `value`
    /// and the rolling `counter` (the heartbeat of a command frame, the
    /// sample index of a sensor frame; wrapped at its signal's width);
    /// returns the frame and how many signals saturated (or were not finite).
    pub fn encode(
        &self,
        index: usize,
        counter: u64,
        mut value: impl FnMut(Quantity) -> f64,
    ) -> (CanFrame, u32) {
        let f = &self.frames[index];
        let mut data = [0u8; 8];
        let mut clipped = 0;
        for s in &f.signals {
            if matches!(s.quantity, Quantity::Heartbeat | Quantity::SampleCounter) {
                s.layout.put_raw(&mut data, counter);
                continue;
            }
            if s.layout.encode(value(s.quantity), &mut data) != Encoded::Exact {
                clipped += 1;
            }
        }
        // `CanMap::new` checked the id range and DLC, so this cannot fail.
        let frame = CanFrame::new(f.id, f.extended, &data[..usize::from(f.dlc.min(8))])
            .expect("ids and DLCs are checked when the map is built");
        (frame, clipped)
    }

    /// Indices of the frames one side sends (`Tx`: the controller's).
    pub fn frames_of(&self, direction: Direction) -> impl Iterator<Item = usize> + '_ {
        self.frames
            .iter()
            .enumerate()
            .filter(move |(_, f)| f.direction == direction)
            .map(|(i, _)| i)
    }

    /// The valve frames (and heartbeat) for a command.
    pub fn encode_command<const N: usize>(
        &self,
        cmd: &Command<N>,
        heartbeat: u64,
        out: &mut Vec<CanFrame>,
    ) -> u32 {
        out.clear();
        let mut clipped = 0;
        for i in self.frames_of(Direction::Tx) {
            let (f, c) = self.encode(i, heartbeat, |q| match q {
                Quantity::HeadValve(j) => cmd.u_head.get(j).copied().unwrap_or(0.0),
                Quantity::RodValve(j) => cmd.u_rod.get(j).copied().unwrap_or(0.0),
                _ => 0.0,
            });
            clipped += c;
            out.push(f);
        }
        clipped
    }

    /// The sensor frames (and operator status) for a measurement, the
    /// `sample`-th of the sensors (in the frames' sample counters).
    pub fn encode_sensors<const N: usize>(
        &self,
        m: &Measurement<N>,
        stop: bool,
        sample: u64,
        out: &mut Vec<CanFrame>,
    ) -> u32 {
        out.clear();
        let mut clipped = 0;
        for i in self.frames_of(Direction::Rx) {
            let (f, c) = self.encode(i, sample, |q| match q {
                Quantity::Position(j) => m.q.get(j).copied().unwrap_or(0.0),
                Quantity::HeadPressure(j) => m.p_head.get(j).copied().unwrap_or(0.0),
                Quantity::RodPressure(j) => m.p_rod.get(j).copied().unwrap_or(0.0),
                Quantity::Stop => f64::from(u8::from(stop)),
                _ => 0.0,
            });
            clipped += c;
            out.push(f);
        }
        clipped
    }

    /// The sample counter of frame `index`: its signal's position in the
    /// frame and the counter's modulus `2^length`, if the frame has one.
    pub fn sample_counter(&self, index: usize) -> Option<(usize, u64)> {
        let f = self.frames.get(index)?;
        f.signals
            .iter()
            .position(|s| s.quantity == Quantity::SampleCounter)
            .map(|si| (si, 1u64 << f.signals[si].layout.length.min(63)))
    }

    /// The joint name of a slot.
    pub fn joint_name(&self, slot: usize) -> &str {
        self.joints.get(slot).map_or("?", String::as_str)
    }
}
