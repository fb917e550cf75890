//! End to end over the in-memory bus: the emulator (true plant, noise) and
//! the driver with C1 (direct engine) on rig4 set 1, compared with the pure
//! simulation (`hydrac sim spec/manipulators/rig4.yaml --experiment set1
//! --controller c1`). The bus quantizes (1e-6 rad, 1 kPa, 1/32767). The
//! emulator's default timing, [`CommandTiming::NextPeriod`], is one period
//! of transport delay: the simulator's default latency (rig4 gives no
//! `control.latency`, so one control period); [`CommandTiming::SamePeriod`]
//! is the simulator at `SimOptions { latency: Some(0.0), .. }`. With the
//! same timing the two differ only by the bus quantization, per joint.

use crate::rig_common;

use crate::rig_common::{BenchOptions, Logs, bench, rig4, spec_dir};
use hydrac_rig::CommandTiming;
use hydrac_rig::bus::End;
use hydrac_rig::candump::{Logged, parse_line};
use hydrac_rig::emulator::EmulatorConfig;
use hydrac_runtime::controllers;
use hydrac_runtime::metrics::Metrics;
use hydrac_runtime::sim::{Observer, SimInstant, SimOptions, SimSetup, simulate};

const JOINTS: [&str; 4] = ["swing", "boom", "arm", "bucket"];

/// The pure simulation with the spec's latency (`None`: one period, as
/// [`CommandTiming::NextPeriod`]) or the given one (`Some(0.0)`: as
/// [`CommandTiming::SamePeriod`]).
fn pure_sim(latency: Option<f64>) -> Metrics {
    let (c, _) = rig4();
    let setup = SimSetup::<4>::from_checked(&c, "set1", &spec_dir()).unwrap();
    assert!(
        (setup.latency - rig_common::T).abs() < 1e-15,
        "rig4's default latency is one period"
    );
    let mut ctl = controllers::build::<4>("c1", &c, &setup.nominal).unwrap();
    let options = SimOptions {
        latency,
        ..SimOptions::default()
    };
    simulate(&setup, &mut *ctl, &options, &mut ())
        .unwrap()
        .metrics
}

/// The simulation at the emulator's timing.
fn sim_for(timing: CommandTiming) -> Metrics {
    pure_sim(match timing {
        CommandTiming::NextPeriod => None,
        CommandTiming::SamePeriod => Some(0.0),
    })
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

/// Per joint, bus over simulation: (e_max ratio, ITAE ratio); printed.
fn report(name: &str, sim: &Metrics, bus: &Metrics) -> Vec<(f64, f64)> {
    let mut ratios = Vec::new();
    for (k, j) in JOINTS.iter().enumerate() {
        let (s, b) = (sim.joints[k].e_max, bus.joints[k].e_max);
        let (si, bi) = (sim.joints[k].itae, bus.joints[k].itae);
        println!(
            "{name:<32} {j:<7} e_max sim {s:.6} bus {b:.6} (ratio {:.4})  ITAE sim {si:.6} bus {bi:.6} (ratio {:.4})",
            b / s,
            bi / si
        );
        ratios.push((b / s, bi / si));
    }
    ratios
}

/// How closely the bus run's metrics follow the simulation at the same
/// timing: relative bounds on each joint's e_max and ITAE ratio.
#[derive(Clone, Copy)]
struct Agree {
    e_max: f64,
    itae: f64,
}

/// No delay (rig4's shipped gains, the law with its integral surface,
/// friction compensation along q̇_d and γ_m = 0): e_max ratios 0.9846 /
/// 0.9895 / 1.0096 / 1.0040, ITAE 0.9987 / 1.0020 / 0.9934 / 0.9967 for
/// swing / boom / arm / bucket; the DBC map e_max 0.9870 / 0.9801 / 0.9996
/// / 0.9903, ITAE 0.9986 / 1.0053 / 0.9973 / 1.0024 (measured). e_max is
/// one sample of a noisy signal, so its bound is the wider.
const NO_DELAY: Agree = Agree {
    e_max: 0.08,
    itae: 0.03,
};

/// One period of delay (the trajectories agree to 1e-6 rad over the first
/// periods, [`emulator_timing_is_the_simulators`]): measured e_max 0.9901 /
/// 1.0063 / 1.0048 / 0.9800, ITAE 1.0034 / 0.9958 / 1.0020 / 0.9992. The
/// previous law's tuned loops amplified the bus quantization (1e-6 rad,
/// 1 kPa, 1/32767 of a spool) to e_max ratios of 1.73 (boom) and 1.89
/// (bucket): the friction compensation on the estimated velocity was the
/// stiff, delayed loop that did it (docs/gains.md, "Mechanisms").
const ONE_PERIOD: Agree = NO_DELAY;

/// Every joint's e_max and ITAE ratio within `bound` of 1.
fn assert_agree(what: &str, ratios: &[(f64, f64)], bound: Agree) {
    for (k, j) in JOINTS.iter().enumerate() {
        let (e, i) = ratios[k];
        assert!(
            (e - 1.0).abs() <= bound.e_max && (i - 1.0).abs() <= bound.itae,
            "{what}, {j}: e_max ratio {e:.4} (bound {}), ITAE ratio {i:.4} (bound {})",
            bound.e_max,
            bound.itae
        );
    }
}

/// The bound for a timing.
fn agree(timing: CommandTiming) -> Agree {
    match timing {
        CommandTiming::NextPeriod => ONE_PERIOD,
        CommandTiming::SamePeriod => NO_DELAY,
    }
}

#[test]
fn c1_over_the_bus_tracks_like_the_simulation() {
    let (next, logs, b) = over_bus(CommandTiming::NextPeriod, false);
    let (same, _, _) = over_bus(CommandTiming::SamePeriod, false);
    // One period of delay on both sides (the simulator's default latency),
    // and none on either.
    let r_next = report(
        "bus, one period delay",
        &sim_for(CommandTiming::NextPeriod),
        &next,
    );
    let r_same = report("bus, no delay", &sim_for(CommandTiming::SamePeriod), &same);
    // Bus quantization is the only difference (see NO_DELAY, ONE_PERIOD).
    assert_agree("one period delay", &r_next, ONE_PERIOD);
    assert_agree("no delay", &r_same, NO_DELAY);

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
    let (dbc, _, _) = over_bus(CommandTiming::SamePeriod, true);
    let r = report(
        "DBC bus, no delay",
        &sim_for(CommandTiming::SamePeriod),
        &dbc,
    );
    assert_agree("DBC, no delay", &r, NO_DELAY);
}

#[test]
fn generated_c1_over_the_bus_tracks_like_the_simulation() {
    // The compiled controller of `generated/rig4` in the same loop.
    for timing in [CommandTiming::NextPeriod, CommandTiming::SamePeriod] {
        let generated = Box::new(hydrac_rig4::c1::controller());
        let (bus, _, _) = over_bus_with(timing, false, Some(generated));
        let what = format!("generated C1, {timing:?}");
        let r = report(&what, &sim_for(timing), &bus);
        assert_agree(&what, &r, agree(timing));
    }
}

/// The true joint positions of the first `periods` control instants of the
/// simulation at `latency` and of the bus run at `timing`.
fn early_positions(
    timing: CommandTiming,
    latency: Option<f64>,
    periods: usize,
) -> (Vec<[f64; 4]>, Vec<[f64; 4]>) {
    struct Positions(Vec<[f64; 4]>);
    impl Observer<4> for Positions {
        fn period(&mut self, r: &SimInstant<'_, 4>) -> std::io::Result<()> {
            self.0.push(r.state.q);
            Ok(())
        }
    }
    let (c, _) = rig4();
    let setup = SimSetup::<4>::from_checked(&c, "set1", &spec_dir()).unwrap();
    let mut ctl = controllers::build::<4>("c1", &c, &setup.nominal).unwrap();
    let mut sim = Positions(Vec::new());
    let options = SimOptions {
        latency,
        duration: Some(periods as f64 * rig_common::T),
        ..SimOptions::default()
    };
    simulate(&setup, &mut *ctl, &options, &mut sim).unwrap();
    let mut b = bench(BenchOptions {
        emulator: EmulatorConfig {
            timing,
            ..EmulatorConfig::default()
        },
        ..BenchOptions::default()
    });
    let mut bus = Vec::new();
    b.run(periods as f64 * rig_common::T, |k, d, e| {
        let r = d.last();
        if r.stepped {
            // The driver starts at the first period, as the simulation.
            assert_eq!(r.experiment_time, Some(k as f64 * rig_common::T));
            bus.push(e.published().q);
        }
    });
    sim.0.truncate(periods);
    bus.truncate(periods);
    assert_eq!(sim.0.len(), periods);
    assert_eq!(bus.len(), periods);
    (sim.0, bus)
}

fn largest_difference(a: &[[f64; 4]], b: &[[f64; 4]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (p - q).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn emulator_timing_is_the_simulators() {
    // Over the first 10 periods (before the loops amplify the bus
    // quantization) the true trajectories agree to 1e-6 rad at the same
    // timing (bound 2e-6; measured 1.8e-7 / 2.8e-7), and part by more than
    // 5e-6 rad when the timings differ by one period (with main's gains
    // 5.3e-5 / 5.4e-5, with the shipped tuned ones 9.6e-6 / 9.7e-6):
    // NextPeriod is the simulator's default latency, SamePeriod its zero
    // latency.
    let same = |timing, latency| {
        let (sim, bus) = early_positions(timing, latency, 10);
        // The first control instant: the same initial state, bit for bit.
        assert_eq!(sim[0], bus[0]);
        largest_difference(&sim, &bus)
    };
    let matched = [
        same(CommandTiming::NextPeriod, None),
        same(CommandTiming::SamePeriod, Some(0.0)),
    ];
    let crossed = [
        same(CommandTiming::NextPeriod, Some(0.0)),
        same(CommandTiming::SamePeriod, None),
    ];
    let e = |d: [f64; 2]| d.map(|v| format!("{v:.3e}")).join(", ");
    println!(
        "largest |Δq| over 10 periods: matched {}, crossed {}",
        e(matched),
        e(crossed)
    );
    for d in matched {
        assert!(d < 2e-6, "same timing: {d:.3e} rad apart");
    }
    for d in crossed {
        assert!(d > 5e-6, "one period apart, yet only {d:.3e} rad");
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
