//! Proves that the dynamics, friction, hydraulics and plant calls allocate
//! nothing: a counting global allocator wraps the system allocator, and each
//! call is run (f64 and Dual<f64>) between two reads of the counter.
//!
//! Runs without the libtest harness (`harness = false`), so this is the only
//! thread and the count is exact.

mod common;
mod counting_alloc;

use counting_alloc::allocations;
use std::hint::black_box;

use common::*;
use hydrac_core::dynamics::*;
use hydrac_core::hydraulics::*;
use hydrac_core::plant::{PlantInput, PlantState, plant_derivative};
use hydrac_core::{Dual, Friction, Model};

fn main() {
    // The counter itself works: a Box is one allocation.
    let boxed = allocations(|| {
        black_box(Box::new(black_box(1u64)));
    });
    assert_eq!(boxed, 1, "the counting allocator does not see allocations");

    const N: usize = 8;
    let model: Model<N> = black_box(random_model(7, 8));
    let q = black_box([0.1, -0.2, 0.3, 0.4, -0.5, 0.6, 0.2, -0.1]);
    let qd = black_box([0.5; N]);
    let qdd = black_box([-0.3; N]);
    let qdual: [Dual<f64>; N] = q.map(Dual::variable);
    let qd_dual = qd.map(Dual::constant);
    let mut results: Vec<(&str, usize)> = Vec::with_capacity(32);

    let mut check = |name: &'static str, f: &mut dyn FnMut()| {
        // Warm up once (lazy statics, if any, are not the call's cost).
        f();
        let n = allocations(&mut *f);
        results.push((name, n));
    };

    check("rnea", &mut || {
        black_box(rnea(&model, &q, &qd, &qdd));
    });
    check("rnea<Dual>", &mut || {
        black_box(rnea(&model, &qdual, &qd_dual, &qd_dual));
    });
    check("passivity_rnea", &mut || {
        black_box(passivity_rnea(&model, &q, &qd, &qdd, &qdd));
    });
    check("passivity_rnea<Dual>", &mut || {
        black_box(passivity_rnea(&model, &qdual, &qd_dual, &qd_dual, &qd_dual));
    });
    check("gravity", &mut || {
        black_box(gravity(&model, &q));
    });
    check("mass_matrix (CRBA)", &mut || {
        black_box(mass_matrix(&model, &q));
    });
    check("mass_matrix<Dual>", &mut || {
        black_box(mass_matrix(&model, &qdual));
    });
    check("coriolis_matrix", &mut || {
        black_box(coriolis_matrix(&model, &q, &qd));
    });
    check("forward_dynamics", &mut || {
        black_box(forward_dynamics(&model, &q, &qd, &qdd));
    });
    check("forward_dynamics<Dual>", &mut || {
        black_box(forward_dynamics(&model, &qdual, &qd_dual, &qd_dual));
    });
    check("energies", &mut || {
        black_box(kinetic_energy(&model, &q, &qd));
        black_box(potential_energy(&model, &q));
    });
    check("friction", &mut || {
        for j in model.joints() {
            black_box(j.friction.torque(black_box(0.3), black_box(1e-4)));
            black_box(j.friction.z_rate(black_box(0.3), black_box(1e-4)));
            black_box(j.friction.torque(Dual::variable(0.3), Dual::constant(1e-4)));
        }
        let cv = Friction::CoulombViscous(hydrac_core::CoulombViscous {
            coulomb: 30.0,
            viscous: 5.0,
            smoothing: 0.01,
        });
        black_box(cv.torque(black_box(0.2), 0.0));
    });
    let a = cylinder();
    check("hydraulics", &mut || {
        let v = &a.head_valve;
        let g = &a.geometry;
        black_box(v.head_flow(black_box(0.4), 10e6, 4e6, 0.1e6));
        black_box(v.rod_flow(black_box(-0.4), 10e6, 4e6, 0.1e6));
        black_box(v.head_command(black_box(1e-4), 10e6, 4e6, 0.1e6, 0.5e6));
        black_box(v.rod_command(black_box(-1e-4), 10e6, 4e6, 0.1e6, 0.5e6));
        black_box(v.spool_acceleration(black_box(0.1), 0.0, 0.5));
        let (vi, vo) = a.chamber_volumes(black_box(0.2));
        black_box(chamber_pressure_rates(
            g, 0.9e9, vi, vo, 0.01, 1e-4, 1e-4, 1e-7,
        ));
        black_box(leakage_flow(1e-13, 5e6, 1e6));
        black_box(chamber_stiffness(g, 0.9e9, 0.1));
        black_box(
            Supply::LoadSensing {
                margin: 1e6,
                max_pressure: 2e7,
            }
            .pressure(black_box(5e6)),
        );
        black_box(a.jacobian(Dual::variable(0.2)));
    });
    check("plant_derivative", &mut || {
        let mut x = PlantState::<f64, N>::zero();
        x.q = q;
        x.qd = qd;
        x.p_head = [5e6; N];
        x.p_rod = [3e6; N];
        x.spool_head = [0.2; N];
        let u = PlantInput {
            u_head: [0.3; N],
            u_rod: [-0.2; N],
            disturbance: [0.0; N],
        };
        black_box(plant_derivative(&model, &x, &u));
    });

    let mut failed = false;
    for (name, n) in &results {
        println!("{name:<24} {n} allocations");
        failed |= *n != 0;
    }
    if failed {
        eprintln!("heap allocation in a core call");
        std::process::exit(1);
    }
    println!("no_alloc: {} calls, 0 allocations", results.len());
}
