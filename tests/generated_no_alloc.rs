//! The generated controllers allocate nothing: `init` and 1,000 `step`s of
//! every generated engine (C1, C2, coupled) of every shipped spec, and the
//! same through `hydrac_core::Controller`, under a counting global
//! allocator. Runs without the libtest harness (see Cargo.toml) so no other
//! thread allocates while it counts.

#[path = "../core/tests/counting_alloc/mod.rs"]
mod counting_alloc;

use std::hint::black_box;

use hydrac_core::arc::{ArcMeasurement, ArcOutput, ArcReference, ArcState};
use hydrac_core::{Command, Controller, Measurement, Reference, Telemetry};

type StepFn<const N: usize> =
    fn(&ArcState<f64, N>, &ArcMeasurement<f64, N>, &ArcReference<f64, N>) -> ArcOutput<f64, N>;

/// Allocations of `init` + 1,000 steps of one engine, and of 1,000 steps of
/// its controller type.
fn count<const N: usize, C: Controller<N>>(
    rest: [f64; N],
    init: fn(&ArcMeasurement<f64, N>) -> ArcState<f64, N>,
    step: StepFn<N>,
    mut controller: C,
) -> (usize, usize) {
    let m = ArcMeasurement {
        q: rest,
        p_head: [3e6; N],
        p_rod: [4e6; N],
    };
    let engine = counting_alloc::allocations(|| {
        let mut s = init(black_box(&m));
        for k in 0..1000 {
            let t = k as f64 / 300.0;
            let r = ArcReference {
                q: core::array::from_fn(|i| rest[i] + 0.05 * t),
                qd: [0.05; N],
                qdd: [0.0; N],
                qddd: [0.0; N],
            };
            let out = step(black_box(&s), black_box(&m), black_box(&r));
            black_box(out.command);
            s = out.state;
        }
        black_box(s);
    });
    let mut meas = Measurement::<N>::ZERO;
    meas.q = rest;
    meas.p_head = [3e6; N];
    meas.p_rod = [4e6; N];
    let through_trait = counting_alloc::allocations(|| {
        controller.reset(black_box(&meas));
        for k in 0..1000 {
            let mut r = Reference::<N>::ZERO;
            r.q = core::array::from_fn(|i| rest[i] + 0.05 * k as f64 / 300.0);
            let out: (Command<N>, Telemetry<N>) = controller.step(black_box(&meas), &r);
            black_box(out);
        }
    });
    (engine, through_trait)
}

macro_rules! check {
    ($failures:ident, $krate:ident, $n:literal, $($module:ident)*) => {
        $(
            let (engine, through_trait) = count::<$n, _>(
                $krate::$module::REST_POSITION,
                $krate::$module::init,
                $krate::$module::step,
                $krate::$module::controller(),
            );
            let name = concat!(stringify!($krate), "::", stringify!($module));
            println!("{name}: {engine} allocations in init + 1000 steps, {through_trait} through Controller");
            if engine + through_trait != 0 {
                $failures.push(name);
            }
        )*
    };
}

fn main() {
    // The counter sees allocations (or a zero below would prove nothing).
    assert_eq!(
        counting_alloc::allocations(|| {
            black_box(vec![1u8; 16]);
        }),
        1
    );
    let mut failures: Vec<&str> = Vec::new();
    check!(failures, hydrac_planar2, 2, c1 c2 coupled);
    check!(failures, hydrac_rig4, 4, c1 c2 coupled);
    check!(failures, hydrac_subsea6, 6, c1 c2 coupled);
    check!(failures, hydrac_dual12, 12, c1 c2 coupled);
    if !failures.is_empty() {
        eprintln!("allocating generated controllers: {failures:?}");
        std::process::exit(1);
    }
    println!("test result: ok. 12 generated controllers, 0 allocations");
}
