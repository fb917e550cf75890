//! The law in closed loop with the core plant (`plant_derivative`, RK4 at
//! 18 kHz, zero-order hold at 300 Hz, encoder noise 1e-4 rad), on the test
//! arm of `arc_common` (its wrist held by stiction) with a plant that deviates from the model (β × 0.85,
//! friction × 1.2): every variant tracks a sine on swing and boom, the
//! independent-metering variants hold the offside chamber at p_c, and the
//! head-chamber estimator finds the plant's bulk modulus.
//!
//! Thresholds are the measured values (in the comments) with a margin of
//! about 1.5–2×; the runtime simulator (hydrac-runtime) is the reference for
//! the paper's experiments, this test only guards the law itself.

// Joint-indexed checks read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::arc_common::*;
use hydrac_core::arc::{ArcController, ArcVariant};
use hydrac_core::dynamics::{gravity, mass_matrix};
use hydrac_core::plant::{PlantInput, PlantState, plant_derivative};
use hydrac_core::{Controller, Friction, Measurement, Model, Reference};

const RATE: f64 = 300.0;
const SUB: usize = 60;

struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (a, b) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * a.ln()).sqrt() * (2.0 * core::f64::consts::PI * b).cos()
    }
}

/// The test arm with a wrist whose stiction (90 N·m) holds it against
/// gravity, so the passive joint does not swing.
fn held_arm() -> Model<N> {
    let mut m = arm();
    let held = m.joints()[0].friction;
    m.joints_mut()[2].friction = held;
    m.refresh();
    m
}

fn plant(model: &Model<N>) -> Model<N> {
    let mut p = model.clone();
    p.hydraulics.bulk_modulus *= 0.85;
    for j in p.joints_mut() {
        if let Friction::Lugre(l) = &mut j.friction {
            l.sigma0 *= 1.2;
            l.sigma1 *= 1.2;
            l.sigma2 *= 1.2;
        }
    }
    p.refresh();
    p
}

fn add(a: &PlantState<f64, N>, d: &PlantState<f64, N>, h: f64) -> PlantState<f64, N> {
    let f = |x: &[f64; N], y: &[f64; N]| -> [f64; N] { std::array::from_fn(|i| x[i] + h * y[i]) };
    PlantState {
        q: f(&a.q, &d.q),
        qd: f(&a.qd, &d.qd),
        z: f(&a.z, &d.z),
        p_head: f(&a.p_head, &d.p_head),
        p_rod: f(&a.p_rod, &d.p_rod),
        spool_head: f(&a.spool_head, &d.spool_head),
        spool_head_rate: f(&a.spool_head_rate, &d.spool_head_rate),
        spool_rod: f(&a.spool_rod, &d.spool_rod),
        spool_rod_rate: f(&a.spool_rod_rate, &d.spool_rod_rate),
    }
}

fn rk4(m: &Model<N>, x: &PlantState<f64, N>, u: &PlantInput<f64, N>, h: f64) -> PlantState<f64, N> {
    let k1 = plant_derivative(m, x, u).0;
    let k2 = plant_derivative(m, &add(x, &k1, h / 2.0), u).0;
    let k3 = plant_derivative(m, &add(x, &k2, h / 2.0), u).0;
    let k4 = plant_derivative(m, &add(x, &k3, h), u).0;
    let mut s = add(x, &k1, h / 6.0);
    s = add(&s, &k2, h / 3.0);
    s = add(&s, &k3, h / 3.0);
    s = add(&s, &k4, h / 6.0);
    for i in 0..N {
        s.p_head[i] = s.p_head[i].max(0.0);
        s.p_rod[i] = s.p_rod[i].max(0.0);
        s.spool_head[i] = s.spool_head[i].clamp(-1.0, 1.0);
        s.spool_rod[i] = s.spool_rod[i].clamp(-1.0, 1.0);
    }
    s
}

/// Swing 0.4 + 0.2·sin(1.5t), boom 0.3 + 0.1·sin(t), with a smooth ramp-in
/// of the amplitude over the first second.
fn reference(t: f64) -> Reference<N> {
    let mut r = Reference::hold([0.4, 0.3, 0.0, 0.0]);
    for (i, (a, w)) in [(0.2, 1.5), (0.1, 1.0)].into_iter().enumerate() {
        // Amplitude a·s(t), s = 3τ² − 2τ³ for τ = min(t, 1): derivatives to jerk.
        let tau = t.min(1.0);
        let on = t < 1.0;
        let s = 3.0 * tau * tau - 2.0 * tau * tau * tau;
        let s1 = if on { 6.0 * tau - 6.0 * tau * tau } else { 0.0 };
        let s2 = if on { 6.0 - 12.0 * tau } else { 0.0 };
        let s3 = if on { -12.0 } else { 0.0 };
        let (sn, cs) = (w * t).sin_cos();
        let (f, f1, f2, f3) = (sn, w * cs, -w * w * sn, -w * w * w * cs);
        r.q[i] += a * s * f;
        r.qd[i] = a * (s1 * f + s * f1);
        r.qdd[i] = a * (s2 * f + 2.0 * s1 * f1 + s * f2);
        r.qddd[i] = a * (s3 * f + 3.0 * s2 * f1 + 3.0 * s1 * f2 + s * f3);
    }
    r
}

struct Outcome {
    e_max: [f64; 2],
    offside_ok: [f64; 2],
    beta_head: [f64; 2],
}

fn run(variant: ArcVariant, seconds: f64) -> Outcome {
    let model = held_arm();
    let truth = plant(&model);
    // As shipped for rig4: D_Fn, ΔM and the bulk moduli adapt, the friction
    // parameters stay nominal.
    // Velocity-loop gains scaled to each joint's inertia as rig4's are
    // (K2/M ≈ 25 1/s, K2s ≈ K2/4, γ_F/M ≈ 20 1/s²).
    let mut p = params(&model, variant);
    let mm = mass_matrix(&model, &model.mid_range());
    for (i, j) in p.joints.iter_mut().enumerate() {
        for b in j.mech.iter_mut().take(3) {
            b.adapt = false;
        }
        let m = mm[i][i];
        j.gains.k2 = 25.0 * m;
        j.gains.k2s = 6.0 * m;
        j.gains.gamma_force = 20.0 * m;
    }
    let mut c = ArcController::new(model.clone(), p);
    let mut x = PlantState::<f64, N>::zero();
    x.q = reference(0.0).q;
    let g = gravity(&truth, &x.q);
    for (i, j) in truth.joints().iter().enumerate() {
        if let Some(a) = &j.actuator {
            let f = g[i] / a.jacobian(x.q[i]);
            let (ai, ao) = (a.geometry.head_area(), a.geometry.rod_side_area());
            if f >= (ai - ao) * 1.5e6 {
                x.p_rod[i] = 1.5e6;
                x.p_head[i] = (f + ao * 1.5e6) / ai;
            } else {
                x.p_head[i] = 1.5e6;
                x.p_rod[i] = (ai * 1.5e6 - f) / ao;
            }
        }
    }
    let mut rng = Rng(7);
    let mut measure = |x: &PlantState<f64, N>, t: f64| {
        let mut m = Measurement::<N> {
            time: t,
            ..Measurement::ZERO
        };
        for i in 0..N {
            m.q[i] = x.q[i] + 1e-4 * rng.normal();
            m.p_head[i] = x.p_head[i] + 1e4 * rng.normal();
            m.p_rod[i] = x.p_rod[i] + 1e4 * rng.normal();
        }
        m
    };
    c.reset(&measure(&x, 0.0));
    let steps = (seconds * RATE) as usize;
    let h = 1.0 / RATE / SUB as f64;
    let mut out = Outcome {
        e_max: [0.0; 2],
        offside_ok: [0.0; 2],
        beta_head: [0.0; 2],
    };
    let mut scored = 0.0;
    for k in 0..steps {
        let t = k as f64 / RATE;
        let r = reference(t);
        let m = measure(&x, t);
        let (cmd, tel) = c.step_detailed(&m, &r);
        assert!(cmd.is_finite());
        if t >= 1.0 {
            scored += 1.0;
        }
        for i in 0..2 {
            out.e_max[i] = out.e_max[i].max((x.q[i] - r.q[i]).abs());
            if t >= 1.0 && tel.offside_error[i].abs() <= 0.3e6 {
                out.offside_ok[i] += 1.0;
            }
        }
        let u = PlantInput {
            u_head: cmd.u_head,
            u_rod: cmd.u_rod,
            disturbance: [0.0; N],
        };
        for _ in 0..SUB {
            x = rk4(&truth, &x, &u, h);
        }
    }
    for i in 0..2 {
        out.offside_ok[i] /= scored;
        out.beta_head[i] = 1.0 / c.state().theta_head[i][0];
    }
    out
}

#[test]
fn every_variant_tracks_and_adaptation_finds_the_bulk_modulus() {
    // Measured (seed 7, 6 s), swing/boom: e_max C1 1.00/2.56 mrad, C2
    // 2.51/9.39 mrad, coupled 1.04/2.47 mrad; offside in band C1 99.7/100 %,
    // C2 100/96.9 %; β̂_head 0.67–0.77 GPa against the plant's 0.68 GPa.
    let truth = 0.85 * 0.8e9;
    let mut c1 = [0.0; 2];
    for (variant, limit) in [
        (ArcVariant::C1Lugre, [0.002, 0.004]),
        (ArcVariant::C2CoulombViscous, [0.004, 0.015]),
        (ArcVariant::CoupledValve, [0.002, 0.004]),
    ] {
        let o = run(variant, 6.0);
        for i in 0..2 {
            assert!(
                o.e_max[i] < limit[i],
                "{variant:?} joint {i}: e_max {}",
                o.e_max[i]
            );
            if variant.independent_metering() {
                assert!(
                    o.offside_ok[i] > 0.9,
                    "{variant:?} joint {i}: {}",
                    o.offside_ok[i]
                );
            }
            assert!(
                (o.beta_head[i] - truth).abs() < 0.2 * truth,
                "{variant:?} joint {i}: β̂ {} GPa",
                o.beta_head[i] / 1e9
            );
        }
        match variant {
            ArcVariant::C1Lugre => c1 = o.e_max,
            // LuGre compensation beats Coulomb + viscous (measured 0.40, 0.27).
            ArcVariant::C2CoulombViscous => {
                for i in 0..2 {
                    assert!(
                        c1[i] < 0.7 * o.e_max[i],
                        "joint {i}: C1 {} C2 {}",
                        c1[i],
                        o.e_max[i]
                    );
                }
            }
            ArcVariant::CoupledValve => {}
        }
    }
}
