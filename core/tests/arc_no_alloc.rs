//! Proves that the controller step allocates nothing: a counting global
//! allocator wraps the system allocator, and `arc_init`, `arc_step` (f64 and
//! `Dual<f64>`) and `ArcController::step` of every variant run between two
//! reads of the counter.
//!
//! Runs without the libtest harness (`harness = false`), so this is the only
//! thread and the count is exact.

mod arc_common;
mod counting_alloc;

use counting_alloc::allocations;
use std::hint::black_box;

use arc_common::*;
use hydrac_core::arc::{
    ArcController, ArcMeasurement, ArcReference, ArcVariant, ForceRateAcceleration, arc_init,
    arc_step,
};
use hydrac_core::{Controller, Dual, Measurement, Reference, Scalar};

fn lift<S: Scalar>(x: [f64; N]) -> [S; N] {
    x.map(S::from_f64)
}

fn main() {
    let boxed = allocations(|| {
        black_box(Box::new(black_box(1u64)));
    });
    assert_eq!(boxed, 1, "the counting allocator does not see allocations");

    let model = black_box(arm());
    let m = Measurement::<N> {
        time: 0.0,
        q: black_box([0.4, 0.3, 0.1, 0.0]),
        p_head: black_box([4e6, 5e6, 0.0, 0.0]),
        p_rod: black_box([1.5e6, 1.5e6, 0.0, 0.0]),
    };
    let r = Reference::<N> {
        q: [0.41, 0.29, 0.0, 0.0],
        qd: [0.2, -0.1, 0.0, 0.0],
        qdd: [0.5, 0.1, 0.0, 0.0],
        qddd: [-1.0, 0.0, 0.0, 0.0],
    };
    let mut results: Vec<(String, usize)> = Vec::with_capacity(16);
    let mut check = |name: String, f: &mut dyn FnMut()| {
        f();
        let n = allocations(&mut *f);
        results.push((name, n));
    };

    for variant in [
        ArcVariant::C1Lugre,
        ArcVariant::C2CoulombViscous,
        ArcVariant::CoupledValve,
    ] {
        for rate in [
            ForceRateAcceleration::Reference,
            ForceRateAcceleration::ModelPrediction,
        ] {
            let mut p = params(&model, variant);
            p.force_rate = rate;
            let p = black_box(p);
            let am = ArcMeasurement::<f64, N>::from_measurement(&m);
            let ar = ArcReference::<f64, N>::from_reference(&r);
            let state = arc_init(&model, &p, &am);
            check(format!("arc_init {variant:?}"), &mut || {
                black_box(arc_init(&model, &p, &am));
            });
            check(format!("arc_step {variant:?} {rate:?}"), &mut || {
                black_box(arc_step(&model, &p, &state, &am, &ar));
            });
            let dm = ArcMeasurement::<Dual<f64>, N> {
                q: lift(m.q),
                p_head: lift(m.p_head),
                p_rod: lift(m.p_rod),
            };
            let dr = ArcReference::<Dual<f64>, N> {
                q: lift(r.q),
                qd: lift(r.qd),
                qdd: lift(r.qdd),
                qddd: lift(r.qddd),
            };
            let dstate = arc_init(&model, &p, &dm);
            check(format!("arc_step<Dual> {variant:?} {rate:?}"), &mut || {
                black_box(arc_step(&model, &p, &dstate, &dm, &dr));
            });
            let mut c = ArcController::new(model.clone(), p.clone());
            c.reset(&m);
            check(
                format!("ArcController::step {variant:?} {rate:?}"),
                &mut || {
                    black_box(c.step(&m, &r));
                },
            );
        }
    }

    let mut failed = false;
    for (name, n) in &results {
        println!("{name:<60} {n} allocations");
        failed |= *n != 0;
    }
    if failed {
        eprintln!("heap allocation in a controller step");
        std::process::exit(1);
    }
    println!("arc_no_alloc: {} calls, 0 allocations", results.len());
}
