//! The real-time loop on this machine's CLOCK_MONOTONIC.
//!
//! `loop_timing_60s_at_300hz` (ignored: it takes a minute) is the loop
//! timing measurement: C1 on rig4 set 1 against the emulator in a second
//! thread over the in-memory bus, 60 s at 300 Hz, wake-up latency
//! percentiles and overruns printed —
//! `cargo test -p hydrac-runtime --test rig rig_timing -- --ignored --nocapture`
//! (or `hydrac rig spec/manipulators/rig4.yaml --iface mem --experiment set1 --duration 60`).

use std::ops::ControlFlow;
use std::sync::atomic::Ordering;

use crate::rig_common::{rig4, spec_dir};
use hydrac_rig::bus::{MemTime, mem_bus};
use hydrac_rig::rt::{Clock, MonotonicClock, TimingStats, run_periodic};
use hydrac_rig::{
    Driver, DriverConfig, DriverLogs, Emulator, EmulatorConfig, ReferencePlan, SafetyConfig,
};
use hydrac_runtime::controllers;
use hydrac_runtime::sim::SimSetup;

#[test]
fn histogram_percentiles_are_exact_to_the_bin() {
    // Percentiles are the upper edge of their 50 ns bin (never above the
    // exact maximum).
    let bin = hydrac_rig::rt::HISTOGRAM_BIN_NS as f64 * 1e-3;
    let mut s = TimingStats::new(3_333_333);
    for us in 1..=100u64 {
        s.record(us * 1000, 10_000, us == 100, u64::from(us == 100));
    }
    let t = s.summary();
    assert_eq!(t.periods, 100);
    assert!((t.latency_p50_us - (50.0 + bin)).abs() < 1e-9, "{t}");
    assert!((t.latency_p99_us - (99.0 + bin)).abs() < 1e-9, "{t}");
    assert_eq!(t.latency_max_us, 100.0);
    assert_eq!((t.exec_p50_us, t.exec_max_us), (10.0, 10.0));
    assert_eq!((t.overruns, t.skipped), (1, 1));
    // Beyond the 20 ms histogram the maximum is still exact.
    s.record(45_000_000, 0, true, 13);
    assert_eq!(s.summary().latency_max_us, 45_000.0);
}

#[test]
fn absolute_deadlines_do_not_drift() {
    // 300 periods at 300 Hz with some work in each: every deadline is
    // start + k·T exactly, so the end time is start + 299·T plus one wake-up
    // latency, whatever the work and the latencies before.
    let mut clock = MonotonicClock;
    let period = 3_333_333u64;
    let mut stats = TimingStats::new(period);
    let start = clock.now() + period;
    let mut last = None;
    run_periodic(&mut clock, period, Some(start), &mut stats, |c, tick| {
        assert_eq!(tick.deadline, start + tick.index * period);
        assert!(tick.woke >= tick.deadline, "woke before the deadline");
        let t0 = c.now();
        while c.now() - t0 < 200_000 {} // 0.2 ms of work
        last = Some(tick);
        if tick.index >= 299 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    let t = stats.summary();
    let last = last.expect("ran");
    assert_eq!(last.deadline, start + 299 * period);
    assert!(t.periods + t.skipped >= 300 && t.periods <= 300, "{t}");
    let lateness = last.woke - last.deadline;
    assert!(lateness as f64 * 1e-3 <= t.latency_max_us + 1e-9, "{t}");
    assert!(t.exec_p50_us >= 200.0, "{t}");
    println!("1 s at 300 Hz: {t}");
}

#[test]
#[ignore = "a 60 s real-time run: the loop timing measurement"]
fn loop_timing_60s_at_300hz() {
    let (c, map) = rig4();
    let setup = SimSetup::<4>::from_checked(&c, "set1", &spec_dir()).unwrap();
    let controller = controllers::build::<4>("c1", &c, &setup.nominal).unwrap();
    let (a, b, _control) = mem_bus("mem", MemTime::Real(std::time::Instant::now()));
    let mut safety = SafetyConfig::from_checked(&c, &map).unwrap();
    // This measures the loop, not the safety: on a loaded machine the
    // emulator thread can stall longer than rig4's 10 ms sensor timeout
    // (seen: 17 ms), which would end the run with `sensor_stale`.
    safety.sensor_timeout = 0.1;
    let mut config = DriverConfig::new(1.0 / 300.0);
    config.duration = Some(60.0);
    let plan = ReferencePlan::experiment(&c, "set1", &spec_dir()).unwrap();
    let mut driver = Driver::new(
        map.clone(),
        a,
        controller,
        safety,
        config,
        plan,
        [true; 4],
        DriverLogs::default(),
    );
    let mut emulator = Emulator::new(setup, map, b, EmulatorConfig::default());
    let stop = emulator.stop_flag();
    let period = 3_333_333u64;
    let t0 = MonotonicClock.now() + 2 * period;
    let emu = std::thread::spawn(move || emulator.run(&mut MonotonicClock, Some(t0)));
    let report = driver.run(&mut MonotonicClock, Some(t0 + period / 2));
    stop.store(true, Ordering::SeqCst);
    let er = emu.join().expect("emulator");
    let t = report.timing.expect("timing");
    println!("driver:   {t}");
    if let Some(e) = er.timing {
        println!("emulator: {e}");
    }
    assert!(report.fault.is_none(), "{:?}", report.fault);
    assert_eq!(report.running_periods, 18_001 - t.skipped.min(18_001));
    // Generous bounds on a shared 2-core machine without PREEMPT_RT
    // (measured: see docs/rig.md): the median wake-up is well
    // inside the period, overruns are rare (≤ 2 %).
    assert!(t.latency_p50_us < 1000.0, "{t}");
    assert!(t.overruns * 50 <= t.periods, "{t}");
}
