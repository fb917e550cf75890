//! Operator stop by signal: SIGINT delivered to this process (its own test
//! binary: signal handlers are process-wide) sets the stop flag through the
//! handler `hydrac rig` installs, and the driver enters the safe state in
//! the next period, logs it and stops (the CLI then exits 4).

use crate::rig_common;

use crate::rig_common::{BenchOptions, T, assert_safe_state, assert_valves_were_open, bench};
use hydrac_rig::Trigger;
use hydrac_rig::rt::stop_on_signals;
use nix::sys::signal::{Signal, raise};

#[test]
fn sigint_stops_the_rig_within_one_period() {
    let mut b = bench(BenchOptions::default());
    let flag = b.driver.stop_flag();
    stop_on_signals(&flag).expect("handlers");
    let mut raised_after = None;
    b.run(2.0, |k, _, _| {
        if k == 150 {
            raise(Signal::SIGINT).expect("raise");
            raised_after = Some(k);
        }
    });
    let f = assert_safe_state(&b, Trigger::OperatorStopSignal);
    assert_valves_were_open(&b, &f);
    // Raised after period 150 ran: the next period is the safe one.
    assert_eq!(raised_after, Some(150));
    assert_eq!(f.period, 151);
    assert!((f.time - 151.0 * T - rig_common::PHASE).abs() < 1e-6, "{f}");
    assert!(f.message.contains("SIGINT/SIGTERM"));
}
