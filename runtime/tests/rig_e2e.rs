//! End to end over the in-memory bus: the emulator (true plant, noise) and
//! the driver with C1 (direct engine) on rig4 set 1, compared with the pure
//! simulation (`hydrac sim spec/manipulators/rig4.yaml --experiment set1
//! --controller c1`). The bus quantizes (1e-6 rad, 1 kPa, 1/32767) and,
//! with the default emulator timing, adds one period of transport delay.

mod rig_common;

use hydrac_runtime::controllers;
use hydrac_runtime::metrics::Metrics;
use hydrac_runtime::rig::CommandTiming;
use hydrac_runtime::rig::bus::End;
use hydrac_runtime::rig::candump::{Logged, parse_line};
use hydrac_runtime::rig::emulator::EmulatorConfig;
use hydrac_runtime::sim::{SimOptions, SimSetup, simulate};
use rig_common::{BenchOptions, Logs, bench, rig4, spec_dir};

const JOINTS: [&str; 4] = ["swing", "boom", "arm", "bucket"];

fn pure_sim() -> Metrics {
    let (c, _) = rig4();
    let setup = SimSetup::<4>::from_checked(&c, "set1", &spec_dir()).unwrap();
    let mut ctl = controllers::build::<4>("c1", &c, &setup.nominal).unwrap();
    simulate(&setup, &mut *ctl, &SimOptions::default(), &mut ())
        .unwrap()
        .metrics
}

fn over_bus(timing: CommandTiming, dbc: bool) -> (Metrics, Logs, rig_common::Bench) {
    over_bus_with(timing, dbc, None)
}

fn over_bus_with(
    timing: CommandTiming,
    dbc: bool,
    controller: Option<Box<dyn hydrac_core::Controller<4>>>,
) -> (Metrics, Logs, rig_common::Bench) {
    let mut b = bench(BenchOptions {
        dbc,
        controller,
        emulator: EmulatorConfig {
            timing,
            ..EmulatorConfig::default()
        },
        ..BenchOptions::default()
    });
    let r = b.run(25.0, |_, _, _| {});
    assert!(r.driver.fault.is_none(), "{:?}", r.driver.fault);
    assert_eq!(
        r.driver.running_periods, 6001,
        "0..=20 s at 300 Hz, as the simulation"
    );
    assert_eq!(r.driver.rejected.total(), 0);
    assert_eq!(r.emulator.rejected.total(), 0);
    let logs = b.logs.clone();
    (r.metrics, logs, b)
}

fn report(name: &str, sim: &Metrics, bus: &Metrics) -> Vec<f64> {
    let mut ratios = Vec::new();
    for (k, j) in JOINTS.iter().enumerate() {
        let (s, b) = (sim.joints[k].e_max, bus.joints[k].e_max);
        let (si, bi) = (sim.joints[k].itae, bus.joints[k].itae);
        println!(
            "{name:<28} {j:<7} e_max sim {s:.6} bus {b:.6} ({:+.1} %)  ITAE sim {si:.5} bus {bi:.5} ({:+.1} %)",
            100.0 * (b / s - 1.0),
            100.0 * (bi / si - 1.0)
        );
        ratios.push(b / s);
    }
    ratios
}

#[test]
fn c1_over_the_bus_tracks_like_the_simulation() {
    let sim = pure_sim();
    let (next, logs, b) = over_bus(CommandTiming::NextPeriod, false);
    let (same, _, _) = over_bus(CommandTiming::SamePeriod, false);
    let r_next = report("bus, one period delay", &sim, &next);
    let r_same = report("bus, simulator timing", &sim, &same);
    // The bar: swing e_max within 20 % of the pure simulation's.
    assert!(
        (r_next[0] - 1.0).abs() <= 0.20,
        "swing e_max ratio {:.3}",
        r_next[0]
    );
    assert!(
        (r_same[0] - 1.0).abs() <= 0.20,
        "swing e_max ratio {:.3}",
        r_same[0]
    );
    // Measured (see ARCHITECTURE.md, Rig): with the simulator's timing only
    // the quantization differs, every joint within 2 % (bound 4 %). One
    // period of delay costs the swing 12 % but boom, arm and bucket 2–4×
    // (their force loops are tuned without delay): bounded here only
    // against divergence.
    for (k, j) in JOINTS.iter().enumerate() {
        assert!((r_same[k] - 1.0).abs() <= 0.04, "{j}: {:.3}", r_same[k]);
        assert!(
            next.joints[k].e_max < 0.1,
            "{j} diverged with one period of delay"
        );
    }

    // The driver's own bus log is the wire transcript (the in-memory bus's
    // independent record): the same frames in the same order.
    let wire = b.control.transcript();
    let logged: Vec<_> = logs
        .candump
        .text()
        .lines()
        .map(|l| parse_line(l).expect("candump line"))
        .collect();
    // The driver logs what it sent and what it received; the wire has both
    // ends' frames, so they agree frame for frame (operator, sensors,
    // heartbeat, valves), with the receive time of the driver's period.
    assert_eq!(
        logged.len(),
        wire.len(),
        "every frame on the wire is in the driver's log"
    );
    for (l, w) in logged.iter().zip(&wire) {
        assert_eq!(l.logged, Logged::Frame(w.frame));
        let lag = l.stamp.as_secs_f64() - w.time;
        match w.from {
            Some(End::A) => assert!(lag.abs() < 1e-6, "sent frames: logged at the send time"),
            _ => assert!(
                (0.0..=rig_common::T).contains(&lag),
                "received within the period: {lag}"
            ),
        }
    }
}

#[test]
fn c1_over_a_dbc_map_tracks_like_the_simulation() {
    // The DBC map (float32, Motorola, offsets, extended id) end to end.
    let sim = pure_sim();
    let (dbc, _, _) = over_bus(CommandTiming::SamePeriod, true);
    let r = report("DBC bus, simulator timing", &sim, &dbc);
    for (k, j) in JOINTS.iter().enumerate() {
        assert!((r[k] - 1.0).abs() <= 0.04, "{j}: {:.3}", r[k]);
    }
}

#[test]
fn generated_c1_over_the_bus_tracks_like_the_simulation() {
    // The compiled controller of `generated/rig4` in the same loop.
    let sim = pure_sim();
    let generated = Box::new(hydrac_rig4::c1::controller());
    let (bus, _, _) = over_bus_with(CommandTiming::NextPeriod, false, Some(generated));
    let r = report("generated C1, one period delay", &sim, &bus);
    assert!((r[0] - 1.0).abs() <= 0.20, "swing e_max ratio {:.3}", r[0]);
    let (bus, _, _) = over_bus_with(
        CommandTiming::SamePeriod,
        false,
        Some(Box::new(hydrac_rig4::c1::controller())),
    );
    let r = report("generated C1, simulator timing", &sim, &bus);
    for (k, j) in JOINTS.iter().enumerate() {
        assert!((r[k] - 1.0).abs() <= 0.04, "{j}: {:.3}", r[k]);
    }
}

#[test]
fn co_simulation_is_deterministic() {
    let run = || {
        let mut b = bench(BenchOptions::default());
        let r = b.run(2.0, |_, _, _| {});
        (
            r.metrics.joints[0].e_max,
            b.logs.csv.text(),
            b.logs.candump.text(),
        )
    };
    let (a, b) = (run(), run());
    assert_eq!(a.0.to_bits(), b.0.to_bits());
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
}
