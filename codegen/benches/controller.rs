//! The controller step, generated versus direct, in the same run, for every
//! shipped spec and variant: one period of the adaptive robust law
//! (`hydrac_core::arc::arc_step` over `f64` on a model of exactly the
//! spec's DOF, against the generated `step_into` of `generated/<name>/`,
//! which `ArcController` calls, writing into its other buffer), from a
//! state reached by 300 closed-loop-like periods. Plus the time the
//! compiler takes to trace, optimize and emit one controller.
//!
//! Run: `cargo bench -p hydrac-codegen --bench controller`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use hydrac_codegen::controller_fns::trace_controller;
use hydrac_core::Model;
use hydrac_core::arc::{
    ArcMeasurement, ArcOutput, ArcParams, ArcReference, ArcState, ArcVariant, arc_init, arc_step,
};
use hydrac_spec::Checked;

fn checked(name: &str) -> Checked {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../spec/manipulators")
        .join(format!("{name}.yaml"));
    let outcome = hydrac_spec::load(&path).expect("readable spec");
    outcome.result.expect("valid spec")
}

/// A generated `step_into`: writes the next state, commands and telemetry
/// in place (what `ArcController` calls every period).
type StepInto<const N: usize> =
    fn(&ArcState<f64, N>, &ArcMeasurement<f64, N>, &ArcReference<f64, N>, &mut ArcOutput<f64, N>);

/// A measurement, reference and state after 300 periods of a slow sine
/// about mid-range with pressures around a third of supply.
fn inputs<const N: usize>(
    model: &Model<N>,
    params: &ArcParams<N>,
) -> (
    ArcState<f64, N>,
    ArcMeasurement<f64, N>,
    ArcReference<f64, N>,
) {
    let supply = model.hydraulics.supply.max_pressure();
    let mid = model.mid_range();
    let mut m = ArcMeasurement {
        q: mid,
        p_head: [0.35 * supply; N],
        p_rod: [0.3 * supply; N],
    };
    let mut s = arc_init(model, params, &m);
    let mut r = ArcReference {
        q: mid,
        qd: [0.0; N],
        qdd: [0.0; N],
        qddd: [0.0; N],
    };
    for k in 0..300 {
        let t = k as f64 / 300.0;
        #[allow(clippy::needless_range_loop)] // five arrays indexed alike
        for i in 0..N {
            let w = 1.0 + 0.3 * i as f64;
            r.q[i] = mid[i] + 0.05 * (w * t).sin();
            r.qd[i] = 0.05 * w * (w * t).cos();
            r.qdd[i] = -0.05 * w * w * (w * t).sin();
            r.qddd[i] = -0.05 * w * w * w * (w * t).cos();
            m.q[i] = r.q[i] + 1e-4 * (13.0 * t + i as f64).sin();
            m.p_head[i] = supply * (0.35 + 0.05 * (3.0 * t + i as f64).sin());
        }
        s = arc_step(model, params, &s, &m, &r).state;
    }
    (s, m, r)
}

macro_rules! bench_spec {
    ($fn_name:ident, $krate:ident, $n:literal) => {
        fn $fn_name(c: &mut Criterion) {
            let name = stringify!($fn_name);
            let spec = checked(name);
            let model: Model<$n> = hydrac_spec::model::model_with_capacity(&spec).expect("model");
            let variants: [(ArcVariant, StepInto<$n>); 3] = [
                (ArcVariant::C1Lugre, $krate::c1::step_into),
                (ArcVariant::C2CoulombViscous, $krate::c2::step_into),
                (ArcVariant::CoupledValve, $krate::coupled::step_into),
            ];
            for (variant, generated) in variants {
                let params = hydrac_spec::controller_params::arc_params(&spec, &model, variant);
                let (s, m, r) = inputs(&model, &params);
                let mut out = arc_step(&model, &params, &s, &m, &r);
                let mut g = c.benchmark_group(format!("{name}/{}_step", variant.name()));
                g.bench_function("generated", |b| {
                    b.iter(|| {
                        generated(
                            black_box(&s),
                            black_box(&m),
                            black_box(&r),
                            black_box(&mut out),
                        )
                    })
                });
                g.bench_function("direct", |b| {
                    b.iter(|| {
                        arc_step(&model, &params, black_box(&s), black_box(&m), black_box(&r))
                    })
                });
                g.finish();
                if variant == ArcVariant::C1Lugre {
                    c.bench_function(&format!("{name}/c1_codegen"), |b| {
                        b.iter(|| trace_controller(black_box(&model), black_box(&params)))
                    });
                }
            }
        }
    };
}

bench_spec!(planar2, hydrac_planar2, 2);
bench_spec!(rig4, hydrac_rig4, 4);
bench_spec!(subsea6, hydrac_subsea6, 6);
bench_spec!(dual12, hydrac_dual12, 12);

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2))
        .sample_size(50);
    targets = planar2, rig4, subsea6, dual12
}
criterion_main!(benches);
