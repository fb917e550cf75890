//! The direct engine (hydrac-core over f64) on the shipped specs: RNEA, the
//! Slotine–Li pass, CRBA, forward dynamics and the full plant derivative
//! (DESIGN §5: rigid body + cylinders + valves + chambers + friction) —
//! the baseline generated code is measured against.
//!
//! Each is measured twice: with the run-time engine's capacity-12 model
//! (`Model<MAX_DOF>`, what `hydrac` uses for any YAML) and with a model of
//! exactly the spec's DOF (`Model<N>`, as generated code would use).
//!
//! Run: `cargo bench -p hydrac-spec --bench dynamics`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use hydrac_core::dynamics::{forward_dynamics, mass_matrix, passivity_rnea, rnea};
use hydrac_core::plant::{PlantInput, PlantState, plant_derivative};
use hydrac_core::{MAX_DOF, Model};
use hydrac_spec::model::model_with_capacity;

fn load<const N: usize>(name: &str) -> Model<N> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("manipulators")
        .join(format!("{name}.yaml"));
    let outcome = hydrac_spec::load(&path).expect("readable spec");
    let checked = outcome.result.expect("valid spec");
    model_with_capacity::<N>(&checked).expect("fits")
}

/// A state away from every special point: mid-range ± a bit, moving, pressurised.
fn state<const N: usize>(m: &Model<N>) -> ([f64; N], [f64; N], [f64; N], PlantState<f64, N>) {
    let mut q = m.mid_range();
    let mut qd = [0.0; N];
    let mut qdd = [0.0; N];
    for i in 0..m.dof() {
        let t = i as f64;
        q[i] += 0.05 * (t + 1.0).sin();
        qd[i] = 0.3 * (t + 0.5).cos();
        qdd[i] = 0.7 * (t + 0.2).sin();
    }
    let mut x = PlantState::<f64, N>::zero();
    x.q = q;
    x.qd = qd;
    for i in 0..m.dof() {
        x.z[i] = 1e-5;
        x.p_head[i] = 4e6;
        x.p_rod[i] = 3e6;
        x.spool_head[i] = 0.2;
        x.spool_rod[i] = 0.15;
    }
    (q, qd, qdd, x)
}

fn bench_model<const N: usize>(c: &mut Criterion, name: &str, label: &str) {
    let m: Model<N> = load(name);
    let (q, qd, qdd, x) = state(&m);
    let w: [f64; N] = core::array::from_fn(|i| qd[i] - 0.1);
    let u = PlantInput {
        u_head: [0.3; N],
        u_rod: [0.25; N],
        disturbance: [0.0; N],
    };
    let tau = rnea(&m, &q, &qd, &qdd);
    let mut g = c.benchmark_group(format!("{name}/{label}"));
    g.bench_function("rnea", |b| {
        b.iter(|| {
            rnea(
                black_box(&m),
                black_box(&q),
                black_box(&qd),
                black_box(&qdd),
            )
        })
    });
    g.bench_function("slotine_li", |b| {
        b.iter(|| {
            passivity_rnea(
                black_box(&m),
                black_box(&q),
                black_box(&qd),
                black_box(&w),
                black_box(&qdd),
            )
        })
    });
    g.bench_function("crba", |b| {
        b.iter(|| mass_matrix(black_box(&m), black_box(&q)))
    });
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            forward_dynamics(
                black_box(&m),
                black_box(&q),
                black_box(&qd),
                black_box(&tau),
            )
        })
    });
    g.bench_function("plant_derivative", |b| {
        b.iter(|| plant_derivative(black_box(&m), black_box(&x), black_box(&u)))
    });
    g.finish();
}

fn dynamics(c: &mut Criterion) {
    bench_model::<MAX_DOF>(c, "planar2", "n12");
    bench_model::<2>(c, "planar2", "exact");
    bench_model::<MAX_DOF>(c, "rig4", "n12");
    bench_model::<4>(c, "rig4", "exact");
    bench_model::<MAX_DOF>(c, "subsea6", "n12");
    bench_model::<6>(c, "subsea6", "exact");
    bench_model::<MAX_DOF>(c, "dual12", "n12"); // 12 joints: capacity and exact DOF coincide
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = dynamics
}
criterion_main!(benches);
