//! Real-time factor of the simulator (simulated seconds per wall second) with
//! the PID on `set1` of planar2, rig4, subsea6 and dual12, at the default step.
//!
//! Each iteration simulates [`SIMULATED`] seconds (no log, metrics on). The
//! throughput is declared as one element per simulated millisecond, so
//! criterion's `thrpt` in **Kelem/s is the real-time factor** (1 Kelem/s =
//! 1000 simulated ms per wall second = 1× real time). Run with
//! `cargo bench -p hydrac-runtime --bench sim`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hydrac_runtime::controllers;
use hydrac_runtime::sim::{SimOptions, SimSetup, simulate};

/// Simulated seconds per iteration.
const SIMULATED: f64 = 5.0;

fn bench_spec<const N: usize>(c: &mut Criterion, name: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators");
    let checked = hydrac_spec::load(&dir.join(format!("{name}.yaml")))
        .expect("spec readable")
        .result
        .expect("spec valid");
    let setup = SimSetup::<N>::from_checked(&checked, "set1", &dir).expect("setup");
    let options = SimOptions {
        duration: Some(SIMULATED),
        ..SimOptions::default()
    };
    let mut group = c.benchmark_group("sim_real_time_factor");
    group.throughput(Throughput::Elements((SIMULATED * 1000.0) as u64));
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(4));
    group.bench_function(format!("{name}_set1_pid"), |b| {
        b.iter(|| {
            let mut ctl = controllers::build::<N>("pid", &checked, &setup.nominal).expect("pid");
            let r = simulate(&setup, &mut *ctl, &options, &mut ()).expect("run");
            black_box(r.metrics.joints[0].e_max)
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_spec::<2>(c, "planar2");
    bench_spec::<4>(c, "rig4");
    bench_spec::<6>(c, "subsea6");
    bench_spec::<12>(c, "dual12");
}

criterion_group!(sim, benches);
criterion_main!(sim);
