//! The CAN codec: every layout option round-trips (property tests), known
//! bit patterns and edge cases, the spec's and the DBC's maps, malformed
//! frames rejected with a counted reason, and the candump log format.

use crate::rig_common;

use crate::rig_common::{rig4, rig4_dbc};
use hydrac_core::{Command, Measurement};
use hydrac_rig::bus::{CanFrame, ErrorFrame, err_class};
use hydrac_rig::candump::{Logged, frame_line, parse_line, push_error};
use hydrac_rig::codec::{
    CanMap, Encoded, Layout, MapError, Quantity, Reject, RejectCounts, ValueKind,
};
use hydrac_spec::can_map::signal_bits;
use hydrac_spec::schema::{ByteOrder, Direction};
use proptest::prelude::*;

fn int(signed: bool) -> ValueKind {
    ValueKind::Integer { signed }
}

/// A valid layout: order, kind, DLC, length and a start bit that fits.
fn layout() -> impl Strategy<Value = Layout> {
    layout_of(
        prop_oneof![
            4 => any::<bool>().prop_map(int),
            1 => Just(ValueKind::Float32),
            1 => Just(ValueKind::Float64),
        ]
        .boxed(),
        64,
    )
}

/// A valid integer layout of at most `max_len` bits.
fn int_layout(max_len: u16) -> impl Strategy<Value = Layout> {
    layout_of(any::<bool>().prop_map(int).boxed(), max_len)
}

fn layout_of(kinds: BoxedStrategy<ValueKind>, max_len: u16) -> impl Strategy<Value = Layout> {
    (
        prop_oneof![Just(ByteOrder::LittleEndian), Just(ByteOrder::BigEndian)],
        kinds,
        1u8..=8,
        1u16..=max_len,
        any::<u16>(),
        prop_oneof![
            Just(1.0),
            Just(1e-6),
            Just(0.001),
            Just(-2.5),
            Just(1000.0),
            1e-3f64..1e3
        ],
        prop_oneof![Just(0.0), -1e3f64..1e3],
    )
        .prop_map(|(order, kind, dlc, len, pick, scale, offset)| {
            let (dlc, len) = match kind {
                ValueKind::Float32 => (dlc.max(4), 32),
                ValueKind::Float64 => (8, 64),
                _ => (dlc, len.min(u16::from(dlc) * 8)),
            };
            let size = u16::from(dlc) * 8;
            let start = match order {
                ByteOrder::LittleEndian => pick % (size - len + 1),
                ByteOrder::BigEndian => {
                    // LSB position in the big-endian word, then its MSB.
                    let lo = (8 - u16::from(dlc)) * 8;
                    let lsb = lo + pick % (64 - len - lo + 1);
                    let msb = lsb + len - 1;
                    (7 - msb / 8) * 8 + msb % 8
                }
            };
            Layout::new(start, len, order, kind, scale, offset, None, dlc)
                .unwrap_or_else(|e| panic!("{start} {len} {order:?} {dlc}: {e}"))
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// A layout is accepted exactly when the spec's validator accepts it,
    /// and both agree on the bits it occupies.
    #[test]
    fn layouts_agree_with_the_spec_validator(
        start in 0u16..70, len in 1u16..=64, be in any::<bool>(), dlc in 0u8..=8,
    ) {
        let order = if be { ByteOrder::BigEndian } else { ByteOrder::LittleEndian };
        let ours = Layout::new(start, len, order, int(false), 1.0, 0.0, None, dlc);
        let spec = signal_bits(start, len, order, dlc);
        prop_assert_eq!(ours.is_ok(), spec.is_ok(), "{:?} vs {:?}", ours, spec);
        if let (Ok(l), Ok(mut bits)) = (ours, spec) {
            let mut mine = l.bits();
            mine.sort_unstable();
            bits.sort_unstable();
            prop_assert_eq!(mine, bits);
        }
    }

    /// Raw bits round-trip and nothing outside the signal's bits changes.
    #[test]
    fn raw_bits_round_trip(l in layout(), raw in any::<u64>(), background in any::<[u8; 8]>()) {
        let mut data = background;
        l.put_raw(&mut data, raw);
        let m = if l.length == 64 { u64::MAX } else { (1u64 << l.length) - 1 };
        prop_assert_eq!(l.raw(&data), raw & m);
        let mut touched = 0u64;
        for b in l.bits() {
            touched |= 1 << b;
        }
        let changed = u64::from_le_bytes(data) ^ u64::from_le_bytes(background);
        prop_assert_eq!(changed & !touched, 0, "bits outside the signal changed");
        // The start bit is the LSB (Intel) or the MSB (Motorola).
        let bits = l.bits();
        let start = if l.order == ByteOrder::LittleEndian { bits[0] } else { bits[bits.len() - 1] };
        prop_assert_eq!(start, l.start_bit);
    }

    /// Every integer raw value decodes and encodes back to the same bits,
    /// for signals up to 50 bits. Decoding rounds `raw·scale + offset` and
    /// encoding `(v − offset)/scale`, so `r` is off by at most about
    /// `(3·|raw| + |offset/scale|)·2⁻⁵³`: below ½ (exact rounding back)
    /// for |raw| < 2⁵⁰ with these offsets and scales, not for 51–52 bits
    /// (a 52-bit raw with scale 1e-6 came back one off).
    #[test]
    fn integer_values_round_trip(l in int_layout(50), raw in any::<u64>(), background in any::<[u8; 8]>()) {
        let mut data = background;
        l.put_raw(&mut data, raw);
        let v = l.decode(&data);
        let mut again = background;
        prop_assert_eq!(l.encode(v, &mut again), Encoded::Exact, "{} of {:?}", v, l);
        prop_assert_eq!(again, data);
    }

    /// Physical values inside the range come back within half a step.
    #[test]
    fn physical_values_round_trip(l in int_layout(52), f in 0.0f64..=1.0) {
        let (lo, hi) = l.physical_limits();
        let v = lo + f * (hi - lo);
        let mut data = [0u8; 8];
        prop_assert_eq!(l.encode(v, &mut data), Encoded::Exact);
        let back = l.decode(&data);
        prop_assert!((back - v).abs() <= 0.5 * l.scale.abs() * (1.0 + 1e-9) + 1e-12 * v.abs(),
            "{} -> {} (scale {})", v, back, l.scale);
    }

    /// Values beyond the range saturate to its nearest end.
    #[test]
    fn out_of_range_saturates(l in int_layout(52), beyond in 1.0f64..1e6, above in any::<bool>()) {
        let (lo, hi) = l.physical_limits();
        let span = (hi - lo).max(l.scale.abs());
        let v = if above { hi + beyond * span } else { lo - beyond * span };
        let mut data = [0u8; 8];
        prop_assert_eq!(l.encode(v, &mut data), Encoded::Saturated);
        let end = if above { hi } else { lo };
        prop_assert!((l.decode(&data) - end).abs() <= 1e-9 * end.abs().max(l.scale.abs()));
    }

    /// float32 and float64 signals carry the float exactly (scale 1).
    #[test]
    fn floats_round_trip(be in any::<bool>(), x in any::<f32>(), y in any::<f64>(), start in 0u16..=32) {
        prop_assume!(x.is_finite() && y.is_finite());
        let order = if be { ByteOrder::BigEndian } else { ByteOrder::LittleEndian };
        let s = if be { (start / 8) * 8 + 7 } else { start };
        let l32 = Layout::new(s, 32, order, ValueKind::Float32, 1.0, 0.0, None, 8).expect("fits");
        let mut d = [0u8; 8];
        prop_assert_eq!(l32.encode(f64::from(x), &mut d), Encoded::Exact);
        prop_assert_eq!(l32.decode(&d), f64::from(x));
        let s64 = if be { 7 } else { 0 };
        let l64 = Layout::new(s64, 64, order, ValueKind::Float64, 1.0, 0.0, None, 8).expect("fits");
        prop_assert_eq!(l64.encode(y, &mut d), Encoded::Exact);
        prop_assert_eq!(l64.decode(&d), y);
    }
}

#[test]
fn known_bit_patterns() {
    let data = [0x12, 0x34, 0x56, 0x78, 0x9A, 0xBC, 0xDE, 0xF0];
    let le16 = Layout::plain(0, 16, 8).unwrap();
    assert_eq!(le16.raw(&data), 0x3412);
    let be16 = Layout::new(7, 16, ByteOrder::BigEndian, int(false), 1.0, 0.0, None, 8).unwrap();
    assert_eq!(be16.raw(&data), 0x1234);
    // Motorola across a byte: start bit 3 (byte 0, bit 3) is the MSB; bits
    // 3..0 of byte 0 then 7..4 of byte 1.
    let be8 = Layout::new(3, 8, ByteOrder::BigEndian, int(false), 1.0, 0.0, None, 2).unwrap();
    assert_eq!(be8.raw(&[0x0A, 0xB0, 0, 0, 0, 0, 0, 0]), 0xAB);
    assert_eq!(be8.bits(), vec![12, 13, 14, 15, 0, 1, 2, 3]);
    // Intel across a byte: 8 bits from bit 4.
    let le8 = Layout::plain(4, 8, 2).unwrap();
    assert_eq!(le8.raw(&[0xB0, 0x0A, 0, 0, 0, 0, 0, 0]), 0xAB);
    // 64-bit signals, both orders.
    let le64 = Layout::plain(0, 64, 8).unwrap();
    assert_eq!(le64.raw(&data), u64::from_le_bytes(data));
    let be64 = Layout::new(7, 64, ByteOrder::BigEndian, int(true), 1.0, 0.0, None, 8).unwrap();
    assert_eq!(be64.raw(&data), u64::from_be_bytes(data));
    assert_eq!(be64.raw_value(&[0xFF; 8]), -1.0);
    // One bit at the very end of the frame.
    let bit63 = Layout::plain(63, 1, 8).unwrap();
    assert_eq!(bit63.raw(&[0, 0, 0, 0, 0, 0, 0, 0x80]), 1);
    let be_last = Layout::new(56, 1, ByteOrder::BigEndian, int(false), 1.0, 0.0, None, 8).unwrap();
    assert_eq!(be_last.bits(), vec![56]);
}

#[test]
fn signed_scaled_and_offset_values() {
    // 12-bit two's complement: −1 is all ones, −2048 and 2047 the ends.
    let l = Layout::new(
        4,
        12,
        ByteOrder::LittleEndian,
        int(true),
        0.5,
        10.0,
        None,
        2,
    )
    .unwrap();
    let mut d = [0u8; 8];
    assert_eq!(l.encode(9.5, &mut d), Encoded::Exact);
    assert_eq!(l.raw(&d), 0xFFF);
    assert_eq!(l.physical_limits(), (10.0 - 1024.0, 10.0 + 1023.5));
    assert_eq!(l.encode(-5000.0, &mut d), Encoded::Saturated);
    assert_eq!(l.raw(&d), 0x800);
    assert_eq!(l.decode(&d), 10.0 - 1024.0);
    // Rounding up over the end saturates too.
    assert_eq!(l.encode(10.0 + 1023.6, &mut d), Encoded::Saturated);
    assert_eq!(l.decode(&d), 10.0 + 1023.5);
    // A negative scale flips the range.
    let n = Layout::new(
        0,
        8,
        ByteOrder::LittleEndian,
        int(false),
        -1.0,
        0.0,
        None,
        1,
    )
    .unwrap();
    assert_eq!(n.physical_limits(), (-255.0, 0.0));
    assert_eq!(n.encode(-3.0, &mut d), Encoded::Exact);
    assert_eq!(n.raw(&d), 3);
    // NaN is written as the physical 0 (or the range end nearest it).
    assert_eq!(n.encode(f64::NAN, &mut d), Encoded::NonFinite);
    assert_eq!(n.decode(&d), 0.0);
    // A DBC range narrows the physical limits.
    let r = Layout::new(
        0,
        16,
        ByteOrder::LittleEndian,
        int(true),
        1.0 / 32767.0,
        0.0,
        Some((-1.0, 1.0)),
        2,
    )
    .unwrap();
    assert_eq!(r.encode(1.5, &mut d), Encoded::Saturated);
    assert_eq!(r.raw(&d), 32767);
    // The rig4 valve scale: ±1 is ±32767 exactly.
    let v = Layout::new(
        0,
        16,
        ByteOrder::LittleEndian,
        int(true),
        3.051850947599719e-5,
        0.0,
        None,
        2,
    )
    .unwrap();
    assert_eq!(v.encode(-1.0, &mut d), Encoded::Exact);
    assert_eq!(v.raw_value(&d), -32767.0);
    assert_eq!(v.encode(0.0, &mut d), Encoded::Exact);
    assert_eq!(v.raw(&d), 0);
}

#[test]
fn bad_layouts_are_refused() {
    let e =
        |r: Result<Layout, hydrac_rig::codec::LayoutError>| r.map(|_| ()).unwrap_err().to_string();
    assert!(e(Layout::plain(0, 0, 8)).contains("outside 1..=64"));
    assert!(e(Layout::plain(0, 65, 8)).contains("outside 1..=64"));
    assert!(e(Layout::plain(60, 8, 8)).contains("exceed"));
    assert!(e(Layout::plain(0, 9, 1)).contains("exceed"));
    let be = |s, l, d| Layout::new(s, l, ByteOrder::BigEndian, int(false), 1.0, 0.0, None, d);
    assert!(
        be(0, 16, 8).is_ok(),
        "Motorola from bit 0: byte 0 bit 0, byte 1, byte 2 bits 7..1"
    );
    assert!(
        e(be(56, 16, 8)).contains("runs past byte 7"),
        "{}",
        e(be(56, 16, 8))
    );
    assert!(e(be(7, 16, 1)).contains("runs past byte 0"));
    assert!(e(be(64, 1, 8)).contains("outside"));
    assert!(
        e(Layout::new(
            0,
            16,
            ByteOrder::LittleEndian,
            ValueKind::Float32,
            1.0,
            0.0,
            None,
            8
        ))
        .contains("32 bits")
    );
    assert!(
        e(Layout::new(
            0,
            8,
            ByteOrder::LittleEndian,
            int(false),
            0.0,
            0.0,
            None,
            8
        ))
        .contains("non-zero")
    );
    assert!(
        e(Layout::new(
            0,
            8,
            ByteOrder::LittleEndian,
            int(false),
            f64::NAN,
            0.0,
            None,
            8
        ))
        .contains("finite")
    );
}

#[test]
fn rig4_map_from_the_spec() {
    let (_, map) = rig4();
    assert_eq!(map.frames.len(), 8);
    let ids: Vec<u32> = map.frames.iter().map(|f| f.id).collect();
    assert_eq!(
        ids,
        [0x050, 0x060, 0x181, 0x182, 0x183, 0x184, 0x201, 0x202]
    );
    assert_eq!(map.find(Quantity::Position(1)), Some((3, 0)));
    assert_eq!(map.find(Quantity::RodValve(3)), Some((7, 3)));
    assert_eq!(map.frames[2].label(), "swing_sensors (0x181)");
    assert!(map.frames[2].is_sensor_frame() && !map.frames[0].is_sensor_frame());
}

fn command(seed: u64) -> Command<4> {
    let mut c = Command::CLOSED;
    for k in 0..4 {
        c.u_head[k] = ((seed.wrapping_mul(2654435761).wrapping_add(k as u64 * 97) % 2001) as f64
            - 1000.0)
            / 1000.0;
        c.u_rod[k] = -c.u_head[k] * 0.37;
    }
    c
}

fn decode_command(map: &CanMap, frames: &[CanFrame]) -> Command<4> {
    let mut c = Command::CLOSED;
    for f in frames {
        let d = map.decode(f, Direction::Tx).expect("valid");
        for &(q, v) in d.values() {
            match q {
                Quantity::HeadValve(j) => c.u_head[j] = v,
                Quantity::RodValve(j) => c.u_rod[j] = v,
                _ => {}
            }
        }
    }
    c
}

fn decode_measurement(map: &CanMap, frames: &[CanFrame]) -> (Measurement<4>, bool) {
    let mut m = Measurement::ZERO;
    let mut stop = false;
    for f in frames {
        let d = map.decode(f, Direction::Rx).expect("valid");
        for &(q, v) in d.values() {
            match q {
                Quantity::Position(j) => m.q[j] = v,
                Quantity::HeadPressure(j) => m.p_head[j] = v,
                Quantity::RodPressure(j) => m.p_rod[j] = v,
                Quantity::Stop => stop = v >= 0.5,
                _ => {}
            }
        }
    }
    (m, stop)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Commands and measurements survive both maps (inline and DBC) within
    /// the quantization: 1/32767 per spool, 1e-6 rad, 1 kPa; float32
    /// positions to f32 precision.
    #[test]
    fn maps_round_trip(seed in any::<u64>(), q in prop::array::uniform4(-1.5f64..1.5),
                       p in prop::array::uniform8(0.0f64..19e6), stop in any::<bool>(), hb in any::<u64>()) {
        for (map, dbc) in [(rig4().1, false), (rig4_dbc().1, true)] {
            let c = command(seed);
            let mut frames = Vec::new();
            prop_assert_eq!(map.encode_command(&c, hb, &mut frames), 0);
            prop_assert_eq!(frames.len(), 3);
            let back = decode_command(&map, &frames);
            for k in 0..4 {
                prop_assert!((back.u_head[k] - c.u_head[k]).abs() <= 0.5 / 32767.0 + 1e-12);
                prop_assert!((back.u_rod[k] - c.u_rod[k]).abs() <= 0.5 / 32767.0 + 1e-12);
            }
            // The heartbeat is the counter modulo 256.
            let hbf = frames.iter().find(|f| f.id() == 0x060).expect("heartbeat");
            prop_assert_eq!(u64::from(hbf.data()[0]), hb % 256);
            let m = Measurement { time: 0.0, q, p_head: [p[0], p[1], p[2], p[3]], p_rod: [p[4], p[5], p[6], p[7]] };
            prop_assert_eq!(map.encode_sensors(&m, stop, 0, &mut frames), 0);
            prop_assert_eq!(frames.len(), 5);
            let (mb, sb) = decode_measurement(&map, &frames);
            prop_assert_eq!(sb, stop);
            for k in 0..4 {
                let tol = if dbc && k == 0 { f64::from(f32::EPSILON) * 2.0 } else { 0.5e-6 + 1e-12 };
                prop_assert!((mb.q[k] - m.q[k]).abs() <= tol, "q{} {} {}", k, mb.q[k], m.q[k]);
                prop_assert!((mb.p_head[k] - m.p_head[k]).abs() <= 500.0 + 1e-6);
                prop_assert!((mb.p_rod[k] - m.p_rod[k]).abs() <= 500.0 + 1e-6);
            }
        }
    }
}

#[test]
fn dbc_map_uses_every_option() {
    let (_, map) = rig4_dbc();
    let f = |name: &str| map.frames.iter().find(|f| f.name == name).expect(name);
    let swing = f("swing_sensors");
    assert_eq!(swing.signals[0].layout.kind, ValueKind::Float32);
    assert_eq!(swing.signals[1].layout.order, ByteOrder::BigEndian);
    assert_eq!(swing.signals[1].layout.range, Some((0.0, 20e6)));
    let boom = f("boom_sensors");
    assert_eq!(
        (boom.signals[0].layout.order, boom.signals[0].layout.kind),
        (ByteOrder::BigEndian, int(true))
    );
    let arm = f("arm_sensors");
    assert_eq!(arm.signals[0].layout.offset, -3.0);
    assert_eq!(
        arm.signals.len(),
        3,
        "the unbound `spare` signal is not in the map"
    );
    let valves = f("valves_arm_bucket");
    assert!(valves.extended && valves.id == 0x202 && valves.direction == Direction::Tx);
    assert_eq!(valves.label(), "valves_arm_bucket (0x00000202)");
    assert_eq!(f("controller_heartbeat").direction, Direction::Tx);
}

#[test]
fn bad_dbc_maps_are_refused() {
    let joints: Vec<String> = ["swing", "boom", "arm", "bucket"]
        .map(String::from)
        .to_vec();
    let (c, _) = rig4_dbc();
    let dbc = c
        .spec
        .rig
        .as_ref()
        .and_then(|r| r.dbc.clone())
        .expect("dbc");
    let text = rig_common::RIG4_DBC;
    // A message carrying a sensor and a command.
    let mixed = text;
    let mut b = dbc.clone();
    for (k, v) in b.bindings.0.iter_mut() {
        if k.value == "arm.head_valve" {
            v.value = "arm_sensors.spare".into();
        }
    }
    let e = CanMap::from_dbc(mixed, &b, &joints).unwrap_err();
    assert!(e.0.contains("both sensor and command"), "{e}");
    // A multiplexed signal.
    let mux = text.replace(" SG_ spare : 24|8@1+", " SG_ spare M : 24|8@1+");
    let mut b = dbc.clone();
    for (k, v) in b.bindings.0.iter_mut() {
        if k.value == "arm.position" {
            v.value = "arm_sensors.spare".into();
        }
    }
    let e = CanMap::from_dbc(&mux, &b, &joints).unwrap_err();
    assert!(e.0.contains("multiplexed"), "{e}");
    // Not a DBC.
    let e: MapError = CanMap::from_dbc("BO_ x", &dbc, &joints).unwrap_err();
    assert!(e.0.contains("not a valid DBC"), "{e}");
}

#[test]
fn malformed_frames_are_rejected_with_a_reason() {
    let (_, map) = rig4_dbc();
    let mut counts = RejectCounts::default();
    let mut reject = |f: CanFrame, dir| {
        let r = map.decode(&f, dir).unwrap_err();
        counts.count(&r);
        (r, r.describe(&map, &f))
    };
    let (r, text) = reject(CanFrame::new(0x7FF, false, &[0; 8]).unwrap(), Direction::Rx);
    assert_eq!(r, Reject::UnknownId);
    assert!(text.contains("0x7FF"), "{text}");
    // The same id as an extended frame is another frame.
    let (r, _) = reject(CanFrame::new(0x181, true, &[0; 8]).unwrap(), Direction::Rx);
    assert_eq!(r, Reject::UnknownId);
    let (r, text) = reject(CanFrame::new(0x201, false, &[0; 8]).unwrap(), Direction::Rx);
    assert!(matches!(r, Reject::WrongDirection { .. }), "{r:?}");
    assert!(text.contains("valves_swing_boom (0x201)"), "{text}");
    let (r, _) = reject(CanFrame::remote(0x181, false, 8).unwrap(), Direction::Rx);
    assert!(matches!(r, Reject::Remote { .. }));
    let (r, text) = reject(CanFrame::new(0x182, false, &[0; 6]).unwrap(), Direction::Rx);
    assert_eq!(
        r,
        Reject::WrongDlc {
            frame: 3,
            expected: 8,
            got: 6
        }
    );
    assert!(text.contains("6 bytes, the map says 8"), "{text}");
    // 30 MPa is outside the DBC range [0, 20 MPa] of the pressure.
    let mut d = [0u8; 8];
    map.frames[3].signals[1].layout.put_raw(&mut d, 30_000);
    let (r, text) = reject(CanFrame::new(0x182, false, &d).unwrap(), Direction::Rx);
    assert!(
        matches!(r, Reject::OutOfRange { signal: 1, value, .. } if value == 30e6),
        "{r:?}"
    );
    assert!(
        text.contains("boom_sensors.head_pressure") && text.contains("outside [0, 20000000]"),
        "{text}"
    );
    assert_eq!(
        counts,
        RejectCounts {
            unknown_id: 2,
            wrong_direction: 1,
            remote_frame: 1,
            wrong_dlc: 1,
            out_of_range: 1
        }
    );
    assert_eq!(counts.total(), 6);
    // A valid frame passes.
    assert!(
        map.decode(
            &CanFrame::new(0x182, false, &[0; 8]).unwrap(),
            Direction::Rx
        )
        .is_ok()
    );
}

#[test]
fn candump_lines_are_exact() {
    use std::time::Duration;
    let t = Duration::new(1_699_999_999, 123_456_789);
    let f = CanFrame::new(
        0x181,
        false,
        &[0x00, 0x11, 0x22, 0x33, 0x44, 0x55, 0x66, 0x77],
    )
    .unwrap();
    assert_eq!(
        frame_line(t, "vcan0", &f),
        "(1699999999.123456) vcan0 181#0011223344556677"
    );
    let e = CanFrame::new(0x1234_5678, true, &[0xDE, 0xAD]).unwrap();
    assert_eq!(
        frame_line(t, "can0", &e),
        "(1699999999.123456) can0 12345678#DEAD"
    );
    let z = CanFrame::new(0x5, false, &[]).unwrap();
    assert_eq!(
        frame_line(Duration::ZERO, "can0", &z),
        "(0.000000) can0 005#"
    );
    let r = CanFrame::remote(0x50, false, 1).unwrap();
    assert_eq!(frame_line(t, "can0", &r), "(1699999999.123456) can0 050#R1");
    let r0 = CanFrame::remote(0x50, false, 0).unwrap();
    assert_eq!(frame_line(t, "can0", &r0), "(1699999999.123456) can0 050#R");
    let mut s = String::new();
    push_error(
        &mut s,
        t,
        "can0",
        &ErrorFrame {
            class: err_class::BUS_OFF,
            data: [0; 8],
        },
    );
    assert_eq!(s, "(1699999999.123456) can0 20000040#0000000000000000\n");
    let back = parse_line(s.trim_end()).unwrap();
    assert_eq!(
        back.logged,
        Logged::Error(ErrorFrame {
            class: 0x40,
            data: [0; 8]
        })
    );
    assert!(parse_line("(1.12345) can0 181#00").is_err(), "six decimals");
    assert!(
        parse_line("(1.123456) can0 1811#00").is_err(),
        "3 or 8 digits"
    );
    assert!(parse_line("(1.123456) can0 181#0").is_err(), "whole bytes");
    assert!(
        parse_line("(1.123456) can0 800#00").is_err(),
        "11-bit range"
    );
}

proptest! {
    /// Lines parse back to the same frame, and socketcan's independent
    /// candump reader reads them and prints them back byte for byte.
    #[test]
    fn candump_round_trip(id in any::<u32>(), ext in any::<bool>(), data in prop::collection::vec(any::<u8>(), 0..=8),
                          remote in any::<bool>(), secs in 0u64..4_000_000_000, us in 0u32..1_000_000) {
        let id = if ext { id & 0x1FFF_FFFF } else { id & 0x7FF };
        let f = if remote {
            CanFrame::remote(id, ext, data.len() as u8).unwrap()
        } else {
            CanFrame::new(id, ext, &data).unwrap()
        };
        let t = std::time::Duration::new(secs, us * 1000);
        let line = frame_line(t, "vcan0", &f);
        let back = parse_line(&line).unwrap();
        prop_assert_eq!(back.logged, Logged::Frame(f));
        prop_assert_eq!(back.stamp, t);
        #[cfg(target_os = "linux")]
        {
            let text = format!("{line}\n");
            let mut rd = socketcan::dump::Reader::from_reader(text.as_bytes());
            let rec = rd.next_record().expect("socketcan parses it").expect("one record");
            prop_assert_eq!(rec.to_string(), line);
        }
    }
}
