//! Real-time factor of the simulator (simulated seconds per wall second) on
//! `set1` of planar2, rig4, subsea6 and dual12 at the default step: the PID on the
//! direct plant and on the generated plant (`generated/<name>/src/plant.rs`),
//! and the generated C1 on the generated plant.
//!
//! Each iteration simulates [`SIMULATED`] seconds (no log, metrics on). The
//! throughput is declared as one element per simulated millisecond, so
//! criterion's `thrpt` in **Kelem/s is the real-time factor** (1 Kelem/s =
//! 1000 simulated ms per wall second = 1× real time). Run with
//! `cargo bench -p hydrac-runtime --bench sim` (one group per spec, the
//! variants side by side in one run).

use std::any::Any;
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use hydrac_core::Controller;
use hydrac_runtime::controllers;
use hydrac_runtime::sim::{
    CompiledPlant, PlantCatalog, SimOptions, SimSetup, plant_code, simulate,
};

/// Simulated seconds per iteration.
const SIMULATED: f64 = 5.0;

macro_rules! plant {
    ($name:ident, $krate:ident, $n:literal) => {
        static $name: CompiledPlant<$n> = CompiledPlant {
            label: stringify!($krate),
            fingerprint: $krate::plant::FINGERPRINT,
            evaluate: $krate::plant::evaluate_into,
            rates: $krate::plant::rates_into,
            frozen: $krate::plant::frozen_jacobian_into,
        };
    };
}

plant!(PLANAR2, hydrac_planar2, 2);
plant!(RIG4, hydrac_rig4, 4);
plant!(SUBSEA6, hydrac_subsea6, 6);
plant!(DUAL12, hydrac_dual12, 12);

static PLANTS: [&(dyn Any + Send + Sync); 4] = [&PLANAR2, &RIG4, &SUBSEA6, &DUAL12];

fn bench_spec<const N: usize>(c: &mut Criterion, name: &str, c1: fn() -> Box<dyn Controller<N>>) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators");
    let checked = hydrac_spec::load(&dir.join(format!("{name}.yaml")))
        .expect("spec readable")
        .result
        .expect("spec valid");
    let setup = SimSetup::<N>::from_checked(&checked, "set1", &dir).expect("setup");
    let direct = SimOptions {
        duration: Some(SIMULATED),
        ..SimOptions::default()
    };
    let generated = SimOptions {
        plants: PlantCatalog(&PLANTS),
        ..direct
    };
    assert!(
        plant_code(&setup, &generated).is_some(),
        "{name}: the generated plant is stale (hydrac generate)"
    );
    let mut group = c.benchmark_group(format!("sim_real_time_factor/{name}_set1"));
    group.throughput(Throughput::Elements((SIMULATED * 1000.0) as u64));
    group.sample_size(20);
    group.measurement_time(Duration::from_secs(4));
    let pid = || controllers::build::<N>("pid", &checked, &setup.nominal).expect("pid");
    group.bench_function("pid_direct_plant", |b| {
        b.iter(|| {
            let mut ctl = pid();
            let r = simulate(&setup, &mut *ctl, &direct, &mut ()).expect("run");
            black_box(r.metrics.joints[0].e_max)
        })
    });
    group.bench_function("pid_generated_plant", |b| {
        b.iter(|| {
            let mut ctl = pid();
            let r = simulate(&setup, &mut *ctl, &generated, &mut ()).expect("run");
            black_box(r.metrics.joints[0].e_max)
        })
    });
    group.bench_function("c1_generated_generated_plant", |b| {
        b.iter(|| {
            let mut ctl = c1();
            let r = simulate(&setup, &mut *ctl, &generated, &mut ()).expect("run");
            black_box(r.metrics.joints[0].e_max)
        })
    });
    group.finish();
}

fn benches(c: &mut Criterion) {
    bench_spec::<2>(c, "planar2", || Box::new(hydrac_planar2::c1::controller()));
    bench_spec::<4>(c, "rig4", || Box::new(hydrac_rig4::c1::controller()));
    bench_spec::<6>(c, "subsea6", || Box::new(hydrac_subsea6::c1::controller()));
    bench_spec::<12>(c, "dual12", || Box::new(hydrac_dual12::c1::controller()));
}

criterion_group!(sim, benches);
criterion_main!(sim);
