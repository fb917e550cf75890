//! Generated code versus the direct engine, in the same run, for every
//! shipped spec: RNEA, Slotine–Li, M(q), G(q); plus the time the compiler
//! takes to trace, optimize and emit a whole crate.
//!
//! The direct engine is measured twice: with the capacity-12 model the
//! run-time engine uses for any YAML (`direct`), and with a model of exactly
//! the spec's DOF (`direct_n`, the same monomorphization the tracer sees).
//!
//! `newton_euler` times the Newton–Euler RNEA and Slotine–Li against the
//! spatial reference they replaced (`hydrac_core::dynamics::reference`),
//! direct and generated, in the same run: subsea6 and the generic 6R arm of
//! spec/tests/fixtures/urdf (its code and the spatial code generated before,
//! in `benches/ne/`).
//!
//! Run: `cargo bench -p hydrac-codegen --bench model`
//! (`-- newton_euler` for that comparison alone).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use hydrac_codegen::{CrateInput, generate_crate};
use hydrac_core::dynamics::{gravity, mass_matrix, passivity_rnea, reference, rnea};
use hydrac_core::{MAX_DOF, Model};
use hydrac_spec::Checked;
use hydrac_spec::model::model_with_capacity;

fn checked(name: &str) -> Checked {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../spec/manipulators")
        .join(format!("{name}.yaml"));
    let outcome = hydrac_spec::load(&path).expect("readable spec");
    outcome.result.expect("valid spec")
}

/// A state away from special points: mid-range ± a bit, moving.
fn state<const N: usize>(m: &Model<N>) -> [[f64; N]; 4] {
    let [mut q, mut v, mut w, mut a] = [m.mid_range(), [0.0; N], [0.0; N], [0.0; N]];
    for (i, (((q, v), w), a)) in q
        .iter_mut()
        .zip(&mut v)
        .zip(&mut w)
        .zip(&mut a)
        .take(m.dof())
        .enumerate()
    {
        let t = i as f64;
        *q += 0.05 * (t + 1.0).sin();
        *v = 0.3 * (t + 0.5).cos();
        *w = 0.25 * (t + 0.9).cos();
        *a = 0.7 * (t + 0.2).sin();
    }
    [q, v, w, a]
}

/// Widens an exact-N state to the capacity-12 arrays of the run-time engine.
fn widen<const N: usize>(x: &[[f64; N]; 4]) -> [[f64; MAX_DOF]; 4] {
    let mut y = [[0.0; MAX_DOF]; 4];
    for (yk, xk) in y.iter_mut().zip(x) {
        yk[..N].copy_from_slice(xk);
    }
    y
}

macro_rules! bench_spec {
    ($fn_name:ident, $krate:ident, $n:literal) => {
        fn $fn_name(c: &mut Criterion) {
            const N: usize = $n;
            let name = $krate::NAME;
            let spec = checked(name);
            let m12: Model<MAX_DOF> = model_with_capacity(&spec).expect("fits");
            let mn: Model<N> = model_with_capacity(&spec).expect("fits");
            let [q, v, w, a] = state(&mn);
            let [q12, v12, w12, a12] = widen(&[q, v, w, a]);

            let mut g = c.benchmark_group(format!("{name}/rnea"));
            g.bench_function("generated", |b| {
                b.iter(|| $krate::rnea(black_box(&q), black_box(&v), black_box(&a)))
            });
            g.bench_function("direct", |b| {
                b.iter(|| rnea(&m12, black_box(&q12), black_box(&v12), black_box(&a12)))
            });
            g.bench_function("direct_n", |b| {
                b.iter(|| rnea(&mn, black_box(&q), black_box(&v), black_box(&a)))
            });
            g.finish();

            let mut g = c.benchmark_group(format!("{name}/passivity_rnea"));
            g.bench_function("generated", |b| {
                b.iter(|| {
                    $krate::passivity_rnea(
                        black_box(&q),
                        black_box(&v),
                        black_box(&w),
                        black_box(&a),
                    )
                })
            });
            g.bench_function("direct", |b| {
                b.iter(|| {
                    passivity_rnea(
                        &m12,
                        black_box(&q12),
                        black_box(&v12),
                        black_box(&w12),
                        black_box(&a12),
                    )
                })
            });
            g.bench_function("direct_n", |b| {
                b.iter(|| {
                    passivity_rnea(
                        &mn,
                        black_box(&q),
                        black_box(&v),
                        black_box(&w),
                        black_box(&a),
                    )
                })
            });
            g.finish();

            let mut g = c.benchmark_group(format!("{name}/mass_matrix"));
            g.bench_function("generated", |b| {
                b.iter(|| $krate::mass_matrix(black_box(&q)))
            });
            g.bench_function("direct", |b| b.iter(|| mass_matrix(&m12, black_box(&q12))));
            g.bench_function("direct_n", |b| b.iter(|| mass_matrix(&mn, black_box(&q))));
            g.finish();

            let mut g = c.benchmark_group(format!("{name}/gravity"));
            g.bench_function("generated", |b| b.iter(|| $krate::gravity(black_box(&q))));
            g.bench_function("direct", |b| b.iter(|| gravity(&m12, black_box(&q12))));
            g.bench_function("direct_n", |b| b.iter(|| gravity(&mn, black_box(&q))));
            g.finish();

            let gen_input = hydrac_spec::controller_params::generator_input(&spec).expect("model");
            let command = format!("hydrac generate spec/manipulators/{name}.yaml");
            let input = CrateInput {
                name,
                description: gen_input.description.as_deref(),
                command: &command,
                joints: &gen_input.joints,
                controllers: &gen_input.controllers,
                home: hydrac_codegen::krate::Home::GENERATED,
                plant: gen_input.plant,
            };
            c.bench_function(&format!("{name}/codegen"), |b| {
                b.iter(|| generate_crate(black_box(&m12), &input).expect("generate"))
            });
        }
    };
}

/// Generated model functions the comparison needs beyond the shipped crates.
mod ne {
    /// The generic 6R arm, Newton–Euler.
    #[path = "generic6r.rs"]
    pub mod generic6r;
    /// The generic 6R arm, spatial.
    #[path = "generic6r_spatial.rs"]
    pub mod generic6r_spatial;
    /// subsea6, spatial (before the Newton–Euler passes).
    #[path = "subsea6_spatial.rs"]
    pub mod subsea6_spatial;
}

type Rnea6 = fn(&[f64; 6], &[f64; 6], &[f64; 6]) -> [f64; 6];
type Passivity6 = fn(&[f64; 6], &[f64; 6], &[f64; 6], &[f64; 6]) -> [f64; 6];

/// Old (spatial) against new (Newton–Euler), direct at capacity 12 and at
/// exactly 6 joints, and generated; `gen` is (old, new) of each function.
fn old_vs_new(
    c: &mut Criterion,
    name: &str,
    m12: &Model<MAX_DOF>,
    rnea_gen: (Rnea6, Rnea6),
    passivity_gen: (Passivity6, Passivity6),
) {
    let mn: Model<6> = m12.to_capacity().expect("6 joints");
    let [q, v, w, a] = state(&mn);
    let [q12, v12, w12, a12] = widen(&[q, v, w, a]);
    // The generated code computes what both engines do.
    let (g_old, g_new) = (rnea_gen.0(&q, &v, &a), rnea_gen.1(&q, &v, &a));
    for (x, y) in g_old.iter().zip(&g_new) {
        assert!(
            (x - y).abs() <= 1e-10 * (1.0 + x.abs()),
            "{name}: {x} vs {y}"
        );
    }
    let mut g = c.benchmark_group(format!("newton_euler/{name}/rnea"));
    g.bench_function("generated_spatial", |b| {
        b.iter(|| rnea_gen.0(black_box(&q), black_box(&v), black_box(&a)))
    });
    g.bench_function("generated_ne", |b| {
        b.iter(|| rnea_gen.1(black_box(&q), black_box(&v), black_box(&a)))
    });
    g.bench_function("direct_spatial", |b| {
        b.iter(|| reference::rnea(m12, black_box(&q12), black_box(&v12), black_box(&a12)))
    });
    g.bench_function("direct_ne", |b| {
        b.iter(|| rnea(m12, black_box(&q12), black_box(&v12), black_box(&a12)))
    });
    g.bench_function("direct_n_spatial", |b| {
        b.iter(|| reference::rnea(&mn, black_box(&q), black_box(&v), black_box(&a)))
    });
    g.bench_function("direct_n_ne", |b| {
        b.iter(|| rnea(&mn, black_box(&q), black_box(&v), black_box(&a)))
    });
    g.finish();
    let mut g = c.benchmark_group(format!("newton_euler/{name}/passivity_rnea"));
    let args = (black_box(q), black_box(v), black_box(w), black_box(a));
    g.bench_function("generated_spatial", |b| {
        b.iter(|| passivity_gen.0(&black_box(args).0, &args.1, &args.2, &args.3))
    });
    g.bench_function("generated_ne", |b| {
        b.iter(|| passivity_gen.1(&black_box(args).0, &args.1, &args.2, &args.3))
    });
    g.bench_function("direct_spatial", |b| {
        b.iter(|| {
            reference::passivity_rnea(
                m12,
                black_box(&q12),
                black_box(&v12),
                black_box(&w12),
                black_box(&a12),
            )
        })
    });
    g.bench_function("direct_ne", |b| {
        b.iter(|| {
            passivity_rnea(
                m12,
                black_box(&q12),
                black_box(&v12),
                black_box(&w12),
                black_box(&a12),
            )
        })
    });
    g.finish();
}

fn newton_euler(c: &mut Criterion) {
    let subsea6: Model<MAX_DOF> = model_with_capacity(&checked("subsea6")).expect("fits");
    old_vs_new(
        c,
        "subsea6",
        &subsea6,
        (ne::subsea6_spatial::rnea, hydrac_subsea6::rnea),
        (
            ne::subsea6_spatial::passivity_rnea,
            hydrac_subsea6::passivity_rnea,
        ),
    );
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../spec/tests/fixtures/urdf/generic6r_dynamics.yaml");
    let generic = hydrac_spec::dynamics::load_dynamics(&path)
        .expect("readable")
        .result
        .expect("valid")
        .model;
    old_vs_new(
        c,
        "generic6r",
        &generic,
        (ne::generic6r_spatial::rnea, ne::generic6r::rnea),
        (
            ne::generic6r_spatial::passivity_rnea,
            ne::generic6r::passivity_rnea,
        ),
    );
}

bench_spec!(planar2, hydrac_planar2, 2);
bench_spec!(rig4, hydrac_rig4, 4);
bench_spec!(subsea6, hydrac_subsea6, 6);
bench_spec!(dual12, hydrac_dual12, 12);

criterion_group!(benches, planar2, rig4, subsea6, dual12, newton_euler);
criterion_main!(benches);
