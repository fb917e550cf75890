//! Physics of the simulated plant, without a controller: sealed cylinders
//! hold the load and conserve energy; the chambers' volume balance closes.

// Per-joint, per-chamber arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use std::path::{Path, PathBuf};

use hydrac_core::dynamics::{kinetic_energy, potential_energy};
use hydrac_core::friction::Friction;
use hydrac_core::hydraulics::leakage_flow;
use hydrac_core::plant::PlantState;
use hydrac_core::{Command, Model};
use hydrac_runtime::sim::{Integrator, Method, SimSetup};
use hydrac_spec::Checked;

fn manipulators() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators")
}

fn load(name: &str) -> Checked {
    hydrac_spec::load(&manipulators().join(format!("{name}.yaml")))
        .unwrap()
        .result
        .unwrap()
}

fn rig4() -> SimSetup<4> {
    SimSetup::<4>::from_checked(&load("rig4"), "set1", &manipulators()).unwrap()
}

/// The true rig4 without friction and, if `sealed`, without leakage.
fn frictionless(sealed: bool) -> (Model<4>, PlantState<f64, 4>) {
    let setup = rig4();
    let mut m = setup.plant.clone();
    for j in m.joints_mut() {
        j.friction = Friction::None;
        if sealed && let Some(a) = &mut j.actuator {
            a.leakage = 0.0;
        }
    }
    m.refresh();
    let mut x = setup.initial_state();
    // Off equilibrium: the hydraulic springs start to oscillate.
    for i in 0..4 {
        x.p_head[i] += 0.3e6;
    }
    (m, x)
}

/// The energies of the sealed, frictionless plant: mechanical `T + U`, the
/// quadratic estimate `T + U + Σ V·P²/(2β)`, and the exact energy of this
/// chamber model. Each sealed chamber keeps its oil mass, `c = V·exp(P/β)`;
/// its stored energy as a function of pressure is then
/// `c·β·(1 − e^{−x}·(1 + x))`, `x = P/β` (≈ V·P²/(2β)). Written with the
/// masses `c` of the initial state so it does not amplify position errors by
/// β as `−V·(P + β)` would.
fn energies(m: &Model<4>, x: &PlantState<f64, 4>, c: &[[f64; 2]; 4]) -> (f64, f64, f64) {
    let mech = kinetic_energy(m, &x.q, &x.qd) + potential_energy(m, &x.q);
    let beta = m.hydraulics.bulk_modulus;
    let (vi, vo) = m.chamber_volumes(&x.q);
    let (mut quad, mut exact) = (mech, mech);
    for i in 0..4 {
        for (s, (v, p)) in [(vi[i], x.p_head[i]), (vo[i], x.p_rod[i])]
            .into_iter()
            .enumerate()
        {
            quad += v * p * p / (2.0 * beta);
            let r = p / beta;
            // 1 − e^{−x}(1 + x) = −expm1(−x) − x·e^{−x}, well conditioned.
            exact += c[i][s] * beta * (-(-r).exp_m1() - r * (-r).exp());
        }
    }
    (mech, quad, exact)
}

/// Oil masses (as `V·exp(P/β)`) of every chamber.
fn masses(m: &Model<4>, x: &PlantState<f64, 4>) -> [[f64; 2]; 4] {
    let beta = m.hydraulics.bulk_modulus;
    let (vi, vo) = m.chamber_volumes(&x.q);
    std::array::from_fn(|i| {
        [
            vi[i] * (x.p_head[i] / beta).exp(),
            vo[i] * (x.p_rod[i] / beta).exp(),
        ]
    })
}

/// Runs the sealed, frictionless rig4 with closed valves for `seconds`;
/// returns the largest joint drift (rad), the spreads (max − min) of the
/// quadratic and the exact energy and of the mechanical energy (the energy
/// exchanged with the hydraulic springs), J.
fn closed_valves(substeps: u32, seconds: f64) -> (f64, f64, f64, f64) {
    let (m, mut x) = frictionless(true);
    let q0 = x.q;
    let c = masses(&m, &x);
    let h = 1.0 / 300.0 / f64::from(substeps);
    let mut integ = Integrator::new(m.clone(), [0.0; 4], Method::default(), h, substeps);
    let u = integ.input(&Command::CLOSED);
    let spread = |v: &[f64]| {
        v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - v.iter().cloned().fold(f64::INFINITY, f64::min)
    };
    let (mut mech, mut quad, mut exact) = (vec![], vec![], vec![]);
    let mut drift = 0.0f64;
    let steps = (seconds / h).round() as usize;
    for _ in 0..=steps {
        let (a, b, e) = energies(&m, &x, &c);
        mech.push(a);
        quad.push(b);
        exact.push(e);
        for i in 0..4 {
            drift = drift.max((x.q[i] - q0[i]).abs());
        }
        integ.step(&mut x, &u);
    }
    assert_eq!(integ.end_stop_contacts(), 0);
    (drift, spread(&quad), spread(&exact), spread(&mech))
}

#[test]
fn sealed_cylinders_hold_the_load_and_conserve_energy() {
    let (drift, quad, exact, exchanged) = closed_valves(4, 2.0);
    eprintln!(
        "drift {drift} rad; spreads: quadratic {quad} J, exact {exact} J, mechanical {exchanged} J"
    );
    // The load is held: the joints only ride on the hydraulic springs.
    assert!(drift < 5e-3, "drift {drift} rad");
    assert!(
        exchanged > 0.3,
        "the springs oscillate: {exchanged} J exchanged"
    );
    // Total energy = mechanical + stored hydraulic stays constant to 1 % of
    // the energy the springs exchange (exact form), 3 % with the quadratic
    // estimate Σ V·P²/(2β).
    assert!(
        exact < 0.01 * exchanged,
        "exact energy spread {exact} J of {exchanged} J"
    );
    assert!(
        quad < 0.03 * exchanged,
        "quadratic energy spread {quad} J of {exchanged} J"
    );
    // What is left is the method's numerical damping, O(h³) per unit time:
    // halving the step cuts it by more than 4×.
    let (_, _, finer, _) = closed_valves(8, 2.0);
    eprintln!("exact spread at h/2: {finer} J");
    assert!(finer < exact / 4.0, "step halving: {exact} J → {finer} J");
}

#[test]
fn leakage_only_dissipates() {
    let (m, mut x) = frictionless(false);
    let substeps = 2;
    let h = 1.0 / 300.0 / f64::from(substeps);
    let mut integ = Integrator::new(m.clone(), [0.0; 4], Method::default(), h, substeps);
    let u = integ.input(&Command::CLOSED);
    let c = masses(&m, &x);
    let e0 = energies(&m, &x, &c).1;
    let mut worst: f64 = 0.0;
    for _ in 0..1200 {
        integ.step(&mut x, &u);
        worst = worst.max(energies(&m, &x, &c).1 - e0);
    }
    let end = energies(&m, &x, &c).1;
    eprintln!("leakage: largest rise {worst} J, {e0} J → {end} J");
    // Numerical damping only removes energy too: it never rises.
    assert!(worst <= 1e-9 * e0, "energy rose by {worst} J");
    assert!(end < e0 - 0.1, "leakage dissipates: {e0} J → {end} J");
}

/// Per chamber over `seconds` with both valves open: `∫(Q_in) dt` against the
/// volume change plus the compression `∫(V/β)·dP`; returns the largest
/// residual relative to `∫|Q| dt`.
fn volume_balance(substeps: u32, seconds: f64) -> f64 {
    let setup = rig4();
    let m = setup.plant.clone();
    let beta = m.hydraulics.bulk_modulus;
    let mut x = setup.initial_state();
    let h = 1.0 / 300.0 / f64::from(substeps);
    let mut integ = Integrator::new(m.clone(), setup.disturbance, Method::default(), h, substeps);
    let mut c = Command::CLOSED;
    for i in 0..4 {
        c.u_head[i] = 0.15;
        c.u_rod[i] = 0.15;
    }
    let u = integ.input(&c);
    let n = (seconds / h).round() as usize;
    let (v0i, v0o) = m.chamber_volumes(&x.q);
    // Net inflow of each chamber at the previous step and its integral.
    let mut prev: Option<[[f64; 2]; 4]> = None;
    let mut inflow = [[0.0; 2]; 4];
    let mut gross = [[0.0; 2]; 4];
    let mut compression = [[0.0; 2]; 4];
    for _ in 0..n {
        let before = x;
        let sig = integ.step(&mut x, &u);
        let net: [[f64; 2]; 4] = std::array::from_fn(|i| {
            let a = m.joints()[i].actuator.unwrap();
            let ql = leakage_flow(a.leakage, before.p_head[i], before.p_rod[i]);
            [sig.q_head[i] - ql, -sig.q_rod[i] + ql]
        });
        if let Some(p) = prev {
            for i in 0..4 {
                for s in 0..2 {
                    inflow[i][s] += 0.5 * h * (p[i][s] + net[i][s]);
                    gross[i][s] += 0.5 * h * (p[i][s].abs() + net[i][s].abs());
                }
            }
        }
        prev = Some(net);
        // ∫(V/β)·dP with V at the step's midpoint.
        let (vb, ob) = m.chamber_volumes(&before.q);
        let (va, oa) = m.chamber_volumes(&x.q);
        for i in 0..4 {
            compression[i][0] += 0.5 * (vb[i] + va[i]) / beta * (x.p_head[i] - before.p_head[i]);
            compression[i][1] += 0.5 * (ob[i] + oa[i]) / beta * (x.p_rod[i] - before.p_rod[i]);
        }
        assert!(
            (0..4).all(|i| x.p_head[i] > 0.0 && x.p_rod[i] > 0.0),
            "no cavitation in this test"
        );
    }
    let (v1i, v1o) = m.chamber_volumes(&x.q);
    let (_, sig) = hydrac_core::plant::plant_derivative(&m, &x, &u);
    let mut worst: f64 = 0.0;
    for i in 0..4 {
        // The trapezoid above covers up to the last step's start: add it.
        let a = m.joints()[i].actuator.unwrap();
        let ql = leakage_flow(a.leakage, x.p_head[i], x.p_rod[i]);
        let end = [sig.q_head[i] - ql, -sig.q_rod[i] + ql];
        let p = prev.unwrap();
        for s in 0..2 {
            let total = inflow[i][s] + 0.5 * h * (p[i][s] + end[s]);
            let dv = if s == 0 {
                v1i[i] - v0i[i]
            } else {
                v1o[i] - v0o[i]
            };
            let residual = total - dv - compression[i][s];
            worst = worst.max(residual.abs() / gross[i][s]);
        }
    }
    worst
}

#[test]
fn chamber_volume_balance_closes() {
    let coarse = volume_balance(2, 0.4);
    let fine = volume_balance(4, 0.4);
    eprintln!("volume balance residual: {coarse} (h), {fine} (h/2)");
    // To integration accuracy: 0.1 % of the flow moved, second order in h.
    assert!(coarse < 1e-3, "residual {coarse}");
    assert!(fine < coarse / 3.0, "halving the step: {coarse} → {fine}");
}
