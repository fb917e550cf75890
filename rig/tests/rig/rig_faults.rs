//! One test per safety trigger: the driver (C1 on rig4 set 1) runs against
//! the emulator on the in-memory bus in simulated time, a fault is injected,
//! and each test proves that the closed command went on the wire in the
//! period the fault was detected, that this period is at most one period
//! after the fault became detectable, that the closed command is held (no
//! restart) and that the fault is logged (event log and CSV).

use crate::rig_common;

use crate::rig_common::{
    BenchOptions, Faulty, PHASE, T, assert_safe_state, assert_valves_were_open, bench,
    driver_period, rig4, spec_dir,
};
use hydrac_rig::Trigger;
use hydrac_rig::bus::{BusEvent, End, ErrorFrame, FaultAction, FaultRule, err_class};
use hydrac_rig::emulator::EmulatorConfig;
use hydrac_runtime::controllers;
use hydrac_runtime::sim::SimSetup;

/// The fault injection time, s (the controller is tracking by then).
const AT: f64 = 0.5;

/// The first wire time at or after `t` of frame `id` (sent by the emulator).
fn sent_at(b: &rig_common::Bench, id: u32, t: f64) -> f64 {
    b.control
        .transcript()
        .iter()
        .find(|r| r.from == Some(End::B) && r.frame.id() == id && r.time >= t - 1e-12)
        .map(|r| r.time)
        .expect("frame sent")
}

#[test]
fn stale_sensor_frame() {
    let mut b = bench(BenchOptions::default());
    b.control
        .add_rule(FaultRule::from_time(0x182, AT, FaultAction::Drop));
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::SensorStale);
    assert_valves_were_open(&b, &f);
    assert_eq!(f.frame.as_deref(), Some("boom_sensors (0x182)"));
    // The last boom frame was received in the driver period after its
    // send; the data became too old `sensor_timeout` later, and the driver
    // noticed in the first period after that.
    let last = b
        .control
        .transcript()
        .iter()
        .filter(|r| r.frame.id() == 0x182)
        .map(|r| r.time)
        .fold(0.0, f64::max);
    let received = last + PHASE;
    let stale_from = received + 0.010;
    assert!(
        f.time > stale_from && f.time <= stale_from + T + 1e-9,
        "{} vs {stale_from}",
        f.time
    );
    assert!(f.value.is_some_and(|age| age > 0.010) && f.limit == Some(0.010));
    assert!(
        f.message
            .contains("last received 13.33 ms ago > rig.sensor_timeout 10.00 ms"),
        "{}",
        f.message
    );
}

#[test]
fn missing_sensor_frame_at_start() {
    let mut b = bench(BenchOptions {
        driver: Box::new(|c| c.startup_timeout = 0.1),
        ..BenchOptions::default()
    });
    b.control
        .add_rule(FaultRule::from_time(0x184, 0.0, FaultAction::Drop));
    b.run(1.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::SensorMissing);
    assert!(f.time > 0.1 && f.time <= 0.1 + T + 1e-9, "{}", f.time);
    assert_eq!(f.frame.as_deref(), Some("bucket_sensors (0x184)"));
    // The controller never ran, every valve frame was closed.
    assert_eq!(b.driver.report().running_periods, 0);
    assert!(b.valve_frames().iter().all(|r| r.frame.data() == [0; 8]));
}

#[test]
fn implausible_position_jump() {
    let mut b = bench(BenchOptions::default());
    // Bit 14 of the boom position (1e-6 rad per bit): a 16 mrad jump in one
    // period, 4.9 rad/s, more than 5 × the 0.6 rad/s velocity limit.
    let mut xor = [0u8; 8];
    xor[1] = 0x40;
    b.control
        .add_rule(FaultRule::once(0x182, AT, FaultAction::Corrupt(xor)));
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::Implausible);
    assert_valves_were_open(&b, &f);
    assert_eq!(f.joint.as_deref(), Some("boom"));
    // Detected in the period that received the corrupted frame.
    assert_eq!(f.period, driver_period(sent_at(&b, 0x182, AT) + PHASE));
    assert!(f.message.contains("encoder glitch"), "{}", f.message);
}

#[test]
fn implausible_pressure_below_vacuum() {
    // The DBC map's bucket head pressure is signed (Motorola, bytes 4–5 of
    // 0x184): −0.8 MPa is in its DBC range but below vacuum.
    let mut b = bench(BenchOptions {
        dbc: true,
        ..BenchOptions::default()
    });
    let mut mask = [0u8; 8];
    let mut bits = [0u8; 8];
    mask[4] = 0xFF;
    mask[5] = 0xFF;
    bits[4..6].copy_from_slice(&(-800i16).to_be_bytes());
    b.control.add_rule(FaultRule::once(
        0x184,
        AT,
        FaultAction::Overwrite { mask, bits },
    ));
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::Implausible);
    assert_valves_were_open(&b, &f);
    assert_eq!(
        (f.joint.as_deref(), f.quantity.as_deref()),
        (Some("bucket"), Some("head_pressure"))
    );
    assert_eq!((f.value, f.limit), (Some(-0.8e6), Some(-0.5e6)));
    assert_eq!(f.period, driver_period(sent_at(&b, 0x184, AT) + PHASE));
}

#[test]
fn non_finite_sensor_value() {
    // The DBC map carries the swing position as float32: all ones is NaN.
    let mut b = bench(BenchOptions {
        dbc: true,
        ..BenchOptions::default()
    });
    let mut mask = [0u8; 8];
    mask[..4].copy_from_slice(&[0xFF; 4]);
    b.control.add_rule(FaultRule::once(
        0x181,
        AT,
        FaultAction::Overwrite {
            mask,
            bits: [0xFF; 8],
        },
    ));
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::SensorNonFinite);
    assert_valves_were_open(&b, &f);
    assert_eq!(
        (f.joint.as_deref(), f.quantity.as_deref()),
        (Some("swing"), Some("position"))
    );
    assert!(f.value.is_some_and(f64::is_nan));
    assert_eq!(f.period, driver_period(sent_at(&b, 0x181, AT) + PHASE));
}

#[test]
fn joint_limit() {
    // Hold the start pose, then drive the swing with both valves open at
    // 0.3 until it leaves [−0.2, 1.2] rad minus the 2° margin.
    let (c, _) = rig4();
    let setup = SimSetup::<4>::from_checked(&c, "set1", &spec_dir()).unwrap();
    let inner = controllers::build::<4>("c1", &c, &setup.nominal).unwrap();
    let mut b = bench(BenchOptions {
        experiment: None,
        controller: Some(Box::new(Faulty {
            inner,
            from: 30,
            steps: 0,
            nan: false,
            push: Some((0, -0.3)),
        })),
        ..BenchOptions::default()
    });
    let mut q = Vec::new();
    b.run(10.0, |_, d, _| {
        q.push((d.last().period, d.last().measurement.q[0]))
    });
    let f = assert_safe_state(&b, Trigger::JointLimit);
    assert_valves_were_open(&b, &f);
    assert_eq!(f.joint.as_deref(), Some("swing"));
    let margin = 2f64.to_radians();
    let (lo, hi) = (-0.2 + margin, 1.2 - margin);
    // The period before was inside, the fault's period outside: detected
    // in the first period the measurement crossed.
    let at = q.iter().position(|(p, _)| *p == f.period).unwrap();
    let (inside, outside) = (q[at - 1].1, q[at].1);
    assert!((lo..=hi).contains(&inside), "{inside}");
    assert!(
        !(lo..=hi).contains(&outside) && f.value == Some(outside),
        "{outside}"
    );
    assert!(f.limit == Some(lo) || f.limit == Some(hi));
}

#[test]
fn pressure_limit() {
    let mut b = bench(BenchOptions::default());
    // Swing head pressure (bytes 4–5 of 0x181) to 15 MPa > 14 MPa.
    let mut mask = [0u8; 8];
    let mut bits = [0u8; 8];
    mask[4] = 0xFF;
    mask[5] = 0xFF;
    bits[4..6].copy_from_slice(&15_000u16.to_le_bytes());
    b.control.add_rule(FaultRule::once(
        0x181,
        AT,
        FaultAction::Overwrite { mask, bits },
    ));
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::PressureLimit);
    assert_valves_were_open(&b, &f);
    assert_eq!(
        (f.joint.as_deref(), f.quantity.as_deref()),
        (Some("swing"), Some("head_pressure"))
    );
    assert_eq!((f.value, f.limit), (Some(15e6), Some(14e6)));
    assert_eq!(f.period, driver_period(sent_at(&b, 0x181, AT) + PHASE));
}

#[test]
fn controller_non_finite_output() {
    let (c, _) = rig4();
    let setup = SimSetup::<4>::from_checked(&c, "set1", &spec_dir()).unwrap();
    let inner = controllers::build::<4>("c1", &c, &setup.nominal).unwrap();
    let mut b = bench(BenchOptions {
        controller: Some(Box::new(Faulty {
            inner,
            from: 150,
            steps: 0,
            nan: true,
            push: None,
        })),
        ..BenchOptions::default()
    });
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::ControllerNonFinite);
    assert_valves_were_open(&b, &f);
    // Step 150 is period 150 (the controller started in period 0).
    assert_eq!(f.period, 150);
    assert_eq!(
        (f.joint.as_deref(), f.quantity.as_deref()),
        (Some("arm"), Some("u_rod"))
    );
}

#[test]
fn bus_error_frame() {
    let mut b = bench(BenchOptions::default());
    // A warning (lost arbitration, error counters) is counted, not a fault ...
    b.control.schedule(
        0.2,
        BusEvent::Error {
            to: End::A,
            frame: ErrorFrame {
                class: err_class::LOST_ARBITRATION | err_class::COUNTERS,
                data: [0, 0, 0, 0, 0, 0, 90, 3],
            },
        },
    );
    // ... error-passive is.
    let mut data = [0u8; 8];
    data[1] = 0x20;
    b.control.schedule(
        AT,
        BusEvent::Error {
            to: End::A,
            frame: ErrorFrame {
                class: err_class::CONTROLLER,
                data,
            },
        },
    );
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::BusError);
    assert_valves_were_open(&b, &f);
    assert_eq!(b.driver.report().bus_warnings, 1);
    assert!(f.time >= AT && f.time - AT <= T, "{f}");
    assert!(f.message.contains("error passive"), "{}", f.message);
    let events = b.logs.events.text();
    assert!(
        events.contains("bus_warning: error frame: lost arbitration, error counters, tx=90 rx=3"),
        "{events}"
    );
    // The error frames are in the bus log as candump writes them.
    assert!(
        b.logs
            .candump
            .text()
            .contains(" mem 20000004#0020000000000000"),
        "{}",
        b.logs.candump.text()
    );
}

#[test]
fn bus_error_on_send() {
    let mut b = bench(BenchOptions::default());
    b.control.schedule(
        AT,
        BusEvent::SendError {
            end: End::A,
            message: "TX queue full (ENOBUFS)".into(),
        },
    );
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::BusError);
    assert!(f.message.contains("ENOBUFS"), "{}", f.message);
    assert!(f.time >= AT && f.time - AT <= T, "{f}");
}

#[test]
fn bus_off() {
    // A safe hold longer than the amplifiers' 0.1 s watchdog, to see it trip.
    let mut b = bench(BenchOptions {
        driver: Box::new(|c| c.safe_hold = 60),
        ..BenchOptions::default()
    });
    b.control.schedule(AT, BusEvent::BusOff);
    let mut held = Vec::new();
    b.run(2.0, |_, d, e| held.push((d.last().period, *e.held())));
    let f = b.driver.fault().cloned().expect("fault");
    assert_eq!(f.trigger, Trigger::BusOff);
    assert!(f.time >= AT && f.time - AT <= T, "{f}");
    // Nothing gets onto a bus that is off: the driver commanded the safe
    // state in that period (and kept doing so), and the valve amplifiers'
    // watchdog closed the valves 0.1 s after the last frame.
    let rec = b.driver.last();
    assert!(rec.sent_closed);
    assert!(b.control.transcript().iter().all(|r| r.time < AT + 1e-9));
    let closed_at = held
        .iter()
        .find(|(p, h)| *p > f.period && *h == hydrac_core::Command::CLOSED)
        .map(|(p, _)| *p as f64 * T)
        .expect("the watchdog closed the valves");
    assert!(
        closed_at > AT + 0.1 && closed_at <= AT + 0.1 + 2.0 * T,
        "{closed_at}"
    );
    assert!(b.logs.events.text().contains("fault: FAULT bus_off"));
    assert_eq!(b.emulator.report().watchdog_trips, 1);
}

#[test]
fn operator_stop_frame() {
    let mut b = bench(BenchOptions {
        emulator: EmulatorConfig {
            stop_at: Some(AT),
            ..EmulatorConfig::default()
        },
        ..BenchOptions::default()
    });
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::OperatorStopFrame);
    assert_valves_were_open(&b, &f);
    let stop = b
        .control
        .transcript()
        .into_iter()
        .find(|r| r.frame.id() == 0x050 && r.frame.data() == [1])
        .expect("stop frame");
    assert_eq!(f.period, driver_period(stop.time + PHASE));
    assert_eq!(f.frame.as_deref(), Some("operator_status (0x050)"));
}

#[test]
fn start_pose_too_far_from_the_experiment() {
    let mut b = bench(BenchOptions::default());
    let mut x = b.emulator.setup().initial_state();
    x.q[0] += 0.1;
    b.emulator.set_state(x);
    b.run(1.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::StartPose);
    assert_eq!(f.period, 0);
    assert_eq!(
        b.driver.report().running_periods,
        0,
        "the controller never stepped"
    );
    assert!(b.valve_frames().iter().all(|r| r.frame.data() == [0; 8]));
}

#[test]
fn malformed_frames_are_counted_and_logged_without_a_fault() {
    let mut b = bench(BenchOptions {
        dbc: true,
        ..BenchOptions::default()
    });
    let c = &b.control;
    c.schedule(
        0.2,
        BusEvent::Foreign(hydrac_rig::CanFrame::new(0x7FF, false, &[1, 2]).unwrap()),
    );
    c.schedule(
        0.3,
        BusEvent::Foreign(hydrac_rig::CanFrame::remote(0x181, false, 8).unwrap()),
    );
    c.schedule(
        0.4,
        BusEvent::Foreign(hydrac_rig::CanFrame::new(0x201, false, &[0; 8]).unwrap()),
    );
    c.add_rule(FaultRule::once(0x183, 0.5, FaultAction::Length(6)));
    // Arm head pressure 30 MPa: outside the DBC range [0, 20 MPa].
    let mut mask = [0u8; 8];
    let mut bits = [0u8; 8];
    mask[4] = 0xFF;
    mask[5] = 0xFF;
    bits[4..6].copy_from_slice(&30_000u16.to_le_bytes());
    c.add_rule(FaultRule::once(
        0x183,
        0.6,
        FaultAction::Overwrite { mask, bits },
    ));
    let r = b.run(1.0, |_, _, _| {});
    assert!(
        r.driver.fault.is_none(),
        "one lost frame is within the sensor timeout"
    );
    let n = r.driver.rejected;
    assert_eq!(
        (
            n.unknown_id,
            n.remote_frame,
            n.wrong_direction,
            n.wrong_dlc,
            n.out_of_range
        ),
        (1, 1, 1, 1, 1)
    );
    let events = b.logs.events.text();
    for (code, what) in [
        ("unknown_id", "id 0x7FF is not in the CAN map"),
        (
            "remote_frame",
            "remote request for frame swing_sensors (0x181)",
        ),
        (
            "wrong_direction",
            "frame valves_swing_boom (0x201) arrived but is one this side sends",
        ),
        (
            "wrong_dlc",
            "frame arm_sensors (0x183) has 6 bytes, the map says 8",
        ),
        (
            "out_of_range",
            "frame arm_sensors (0x183): signal `arm_sensors.head_pressure` = 30000000 is outside [0, 20000000]",
        ),
    ] {
        assert!(
            events.contains(&format!("rejected {code}: {what}")),
            "{code}:\n{events}"
        );
    }
    // The CSV counts them too.
    let last = b
        .logs
        .csv
        .text()
        .lines()
        .last()
        .map(str::to_string)
        .unwrap();
    assert!(last.ends_with(",5,"), "{last}");
}

#[test]
fn dry_run_sends_only_closed_valves() {
    let mut b = bench(BenchOptions {
        driver: Box::new(|c| c.dry_run = true),
        ..BenchOptions::default()
    });
    let q0 = b.emulator.published().q;
    let r = b.run(2.0, |_, _, _| {});
    assert!(r.driver.fault.is_none());
    assert!(r.driver.running_periods > 500, "the controller ran");
    assert!(
        b.valve_frames().iter().all(|r| r.frame.data() == [0; 8]),
        "only closed valves on the bus"
    );
    // The CSV has what the controller asked for (non-zero), and zeros sent.
    let csv = b.logs.csv.text();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let (u, sent) = (
        header.iter().position(|h| *h == "u_head_swing").unwrap(),
        header.iter().position(|h| *h == "sent_head_swing").unwrap(),
    );
    let asked = csv.lines().skip(1).any(|l| {
        l.split(',')
            .nth(u)
            .is_some_and(|v| v.parse::<f64>().unwrap_or(0.0).abs() > 1e-3)
    });
    assert!(asked, "the controller commanded the swing");
    assert!(
        csv.lines()
            .skip(1)
            .all(|l| l.split(',').nth(sent) == Some("0"))
    );
    // The plant stayed where it was (valves closed: leakage only).
    let q1 = b.emulator.published().q;
    assert!((q1[0] - q0[0]).abs() < 1e-3, "{} {}", q0[0], q1[0]);
}

/// A late emulator that catches up: at `at` it runs `extra` periods back
/// to back (its plant moves that many periods; the sensor frames of all of
/// them are on the bus when the driver next reads it, one driver period
/// later). Returns the bench after `seconds`.
fn with_catch_up_burst(dbc: bool, at: f64, extra: u64, seconds: f64) -> rig_common::Bench {
    let mut b = bench(BenchOptions {
        dbc,
        ..BenchOptions::default()
    });
    let k_at = (at / T).round() as u64;
    let clock = hydrac_rig::rt::SimClock::new();
    b.run(seconds, |k, _, emulator| {
        if k == k_at {
            let ns = ((k as f64 + 0.75) * T * 1e9) as u64;
            for i in 0..extra {
                let tick = hydrac_rig::rt::Tick {
                    index: k + 1 + i,
                    deadline: ns,
                    woke: ns,
                    wall: std::time::Duration::from_nanos(ns),
                };
                let _ = emulator.period(&clock, tick);
            }
        }
    });
    b
}

/// The emulator's plant advances 26 periods between two sensor frames the
/// driver reads one period apart (a starved host, as under TCG). With the
/// shipped map's sample counters the driver counts 26 sensor periods and
/// the jump is plausible: no fault, the run ends normally. The same run on
/// the DBC map, which has no counters, trips the plausibility check on the
/// driver's own clock: the false fault the counters remove.
#[test]
fn sample_counters_keep_a_late_hosts_burst_plausible() {
    // Set 1's swing cruises at 0.43 rad/s from about 2.3 s on: 26 periods
    // move it 37 mrad; one period's plausible step is 13.3 mrad.
    let (at, extra) = (2.6, 25);
    let b = with_catch_up_burst(false, at, extra, 3.2);
    assert!(
        b.driver.fault().is_none(),
        "fault with counters: {:?}\n{}",
        b.driver.fault(),
        b.logs.events.text()
    );
    // The burst's older samples were read and passed over, not used.
    assert!(b.driver.report().repeated_samples == 0);
    let without = with_catch_up_burst(true, at, extra, 3.2);
    let f = without
        .driver
        .fault()
        .cloned()
        .expect("no counters: the burst looks like a jump");
    assert_eq!(f.trigger, Trigger::Implausible, "{f}");
    assert!(f.message.contains("encoder glitch"), "{}", f.message);
}

/// A sensor node that keeps sending its last sample (same counter, as a
/// hung node's buffer does) goes stale, although its frames keep arriving.
#[test]
fn a_repeated_sample_is_not_fresh() {
    let mut b = bench(BenchOptions::default());
    // From AT on every boom frame carries the counter of the first one.
    b.control.add_rule(FaultRule::from_time(
        0x182,
        AT,
        FaultAction::Overwrite {
            mask: [0, 0, 0, 0xFF, 0, 0, 0, 0],
            bits: [0, 0, 0, 0x5A, 0, 0, 0, 0],
        },
    ));
    b.run(2.0, |_, _, _| {});
    let f = assert_safe_state(&b, Trigger::SensorStale);
    assert_eq!(f.frame.as_deref(), Some("boom_sensors (0x182)"));
    assert!(b.driver.report().repeated_samples > 0);
    assert!(f.time < AT + 0.02 + T, "{}", f.time);
}
