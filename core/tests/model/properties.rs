//! Dynamics identities on random kinematic trees (mixed revolute/prismatic,
//! random axes, origins, inertias, gravity): the checks of DESIGN §10 that do
//! not need a spec. The same identities over the shipped specs live in
//! spec/tests/dynamics.rs.

// Matrix code reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::common::*;
use hydrac_core::dynamics::*;
use hydrac_core::hydraulics::chamber_pressure_rates;
use hydrac_core::plant::{PlantInput, PlantState, plant_derivative};
use hydrac_core::{Dual, FrictionSite, Model, Scalar};
use proptest::prelude::*;

const N: usize = 8;

fn dual_along(q: &[f64; N], dir: &[f64; N]) -> [Dual<f64>; N] {
    core::array::from_fn(|i| Dual {
        re: q[i],
        eps: dir[i],
    })
}

fn consts(x: &[f64; N]) -> [Dual<f64>; N] {
    x.map(Dual::constant)
}

fn scale_of(m: &[[f64; N]; N]) -> f64 {
    m.iter()
        .flatten()
        .fold(0.0_f64, |a, &b| a.max(b.abs()))
        .max(1e-9)
}

/// Inputs: a model seed, a dof and state vectors.
fn case() -> impl Strategy<Value = (u64, usize, [f64; N], [f64; N], [f64; N], [f64; N])> {
    let v = || prop::array::uniform8(-2.0..2.0f64);
    (any::<u64>(), 1..=N, v(), v(), v(), v())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn mass_matrix_is_spd_and_matches_kinetic_energy((seed, n, q, qd, _, _) in case()) {
        let model = random_model(seed, n);
        let m = mass_matrix(&model, &q);
        for i in 0..n {
            for j in 0..n {
                prop_assert_eq!(m[i][j], m[j][i]);
            }
        }
        // Cholesky succeeds with positive pivots.
        let mut l = [[0.0; N]; N];
        for j in 0..n {
            let d = m[j][j] - (0..j).map(|k| l[j][k] * l[j][k]).sum::<f64>();
            prop_assert!(d > 0.0, "pivot {} = {}", j, d);
            l[j][j] = d.sqrt();
            for i in j + 1..n {
                l[i][j] = (m[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>()) / l[j][j];
            }
        }
        let t = kinetic_energy(&model, &q, &qd);
        let quad: f64 = (0..n).map(|i| (0..n).map(|j| qd[i] * m[i][j] * qd[j]).sum::<f64>()).sum();
        prop_assert!((2.0 * t - quad).abs() <= 1e-10 * quad.abs().max(1.0), "2T = {} vs {}", 2.0 * t, quad);
    }

    #[test]
    fn mdot_minus_2c_is_skew((seed, n, q, qd, _, _) in case()) {
        let model = random_model(seed, n);
        // Ṁ = dM/dt along q̇, exactly, with Dual numbers.
        let md = mass_matrix(&model, &dual_along(&q, &qd));
        let c = coriolis_matrix(&model, &q, &qd);
        let mut nmat = [[0.0; N]; N];
        for i in 0..n {
            for j in 0..n {
                nmat[i][j] = md[i][j].eps - 2.0 * c[i][j];
            }
        }
        let m = mass_matrix(&model, &q);
        let vmax = qd.iter().fold(0.0_f64, |a, &b| a.max(b.abs()));
        let scale = scale_of(&nmat).max(scale_of(&m) * vmax).max(1.0);
        for i in 0..n {
            for j in 0..n {
                prop_assert!((nmat[i][j] + nmat[j][i]).abs() <= 1e-10 * scale,
                    "N + Nᵀ at ({}, {}) = {}", i, j, nmat[i][j] + nmat[j][i]);
            }
        }
        // C(q, q̇)·q̇ is the Coriolis torque of RNEA.
        let cq = coriolis_torque(&model, &q, &qd);
        for i in 0..n {
            let row: f64 = (0..n).map(|j| c[i][j] * qd[j]).sum();
            prop_assert!((row - cq[i]).abs() <= 1e-10 * (1.0 + cq[i].abs()));
        }
    }

    #[test]
    fn momentum_and_rate_match_the_mass_matrix_and_its_rate((seed, n, q, qd, _, _) in case()) {
        let model = random_model(seed, n);
        // Reference: M and Ṁ (CRBA on duals along q̇) times q̇.
        let md = mass_matrix(&model, &dual_along(&q, &qd));
        let (p, pd) = momentum_and_rate(&model, &q, &qd);
        let vmax = qd.iter().fold(0.0_f64, |a, &b| a.max(b.abs())).max(1e-3);
        let m_scale = scale_of(&md.map(|r| r.map(|x| x.re)));
        let md_scale = scale_of(&md.map(|r| r.map(|x| x.eps)));
        for i in 0..n {
            let p_ref: f64 = (0..n).map(|k| md[i][k].re * qd[k]).sum();
            let pd_ref: f64 = (0..n).map(|k| md[i][k].eps * qd[k]).sum();
            prop_assert!((p[i] - p_ref).abs() <= 1e-12 * m_scale * vmax * n as f64,
                "M q̇ [{}] = {} vs {}", i, p[i], p_ref);
            prop_assert!((pd[i] - pd_ref).abs() <= 1e-12 * md_scale.max(m_scale * vmax) * vmax * n as f64,
                "Ṁ q̇ [{}] = {} vs {}", i, pd[i], pd_ref);
        }
        for i in n..N {
            prop_assert_eq!((p[i], pd[i]), (0.0, 0.0));
        }
    }

    #[test]
    fn christoffel_symmetry((seed, n, q, v, w, _) in case()) {
        // The Slotine–Li C is the Christoffel one: C(q, v)·w = C(q, w)·v.
        let model = random_model(seed, n);
        let z = [0.0; N];
        let g = gravity(&model, &q);
        let a = passivity_rnea(&model, &q, &v, &w, &z);
        let b = passivity_rnea(&model, &q, &w, &v, &z);
        for i in 0..n {
            let scale = 1.0 + (a[i] - g[i]).abs();
            prop_assert!((a[i] - b[i]).abs() <= 1e-10 * scale, "{} vs {}", a[i], b[i]);
        }
    }

    #[test]
    fn forward_dynamics_inverts_rnea((seed, n, q, qd, tau, _) in case()) {
        let model = random_model(seed, n);
        let tau = tau.map(|t| 200.0 * t);
        let qdd = forward_dynamics(&model, &q, &qd, &tau);
        let back = rnea(&model, &q, &qd, &qdd);
        for i in 0..n {
            prop_assert!((back[i] - tau[i]).abs() <= 1e-8 * (1.0 + tau[i].abs()),
                "joint {}: {} vs {}", i, back[i], tau[i]);
        }
    }

    #[test]
    fn slotine_li_with_w_equal_v_is_rnea((seed, n, q, qd, qdd, w) in case()) {
        let model = random_model(seed, n);
        let a = passivity_rnea(&model, &q, &qd, &qd, &qdd);
        let b = rnea(&model, &q, &qd, &qdd);
        for i in 0..n {
            prop_assert!((a[i] - b[i]).abs() <= 1e-10 * (1.0 + b[i].abs()));
        }
        // And in general it is M a + C(q, v) w + G.
        let m = mass_matrix(&model, &q);
        let c = coriolis_matrix(&model, &q, &qd);
        let g = gravity(&model, &q);
        let s = passivity_rnea(&model, &q, &qd, &w, &qdd);
        for i in 0..n {
            let want: f64 = (0..n).map(|j| m[i][j] * qdd[j] + c[i][j] * w[j]).sum::<f64>() + g[i];
            prop_assert!((s[i] - want).abs() <= 1e-9 * (1.0 + want.abs()), "{} vs {}", s[i], want);
        }
    }

    #[test]
    fn gravity_is_the_gradient_of_potential_energy((seed, n, q, _, _, _) in case()) {
        let model = random_model(seed, n);
        let g = gravity(&model, &q);
        for k in 0..n {
            let mut e = [0.0; N];
            e[k] = 1.0;
            let du = potential_energy(&model, &dual_along(&q, &e)).eps;
            prop_assert!((du - g[k]).abs() <= 1e-10 * (1.0 + g[k].abs()), "k {}: {} vs {}", k, du, g[k]);
        }
    }

    #[test]
    fn dual_derivatives_match_central_differences((seed, n, q, qd, qdd, dir) in case()) {
        // d/ds RNEA(q + s·dir, q̇, q̈) by Dual vs a central difference.
        let model = random_model(seed, n);
        let exact = rnea(&model, &dual_along(&q, &dir), &consts(&qd), &consts(&qdd));
        let h = 1e-6;
        let shift = |s: f64| -> [f64; N] { core::array::from_fn(|i| q[i] + s * dir[i]) };
        let plus = rnea(&model, &shift(h), &qd, &qdd);
        let minus = rnea(&model, &shift(-h), &qd, &qdd);
        for i in 0..n {
            let fd = (plus[i] - minus[i]) / (2.0 * h);
            let scale = 1.0 + exact[i].eps.abs() + exact[i].re.abs();
            prop_assert!((fd - exact[i].eps).abs() <= 1e-6 * scale, "joint {}: fd {} dual {}", i, fd, exact[i].eps);
        }
        // Same for the cylinder lengths (J_h·dir).
        let x = model.cylinder_lengths(&dual_along(&q, &dir));
        let jh = model.cylinder_jacobians(&q);
        let xp = model.cylinder_lengths(&shift(h));
        let xm = model.cylinder_lengths(&shift(-h));
        for i in 0..n {
            let fd = (xp[i] - xm[i]) / (2.0 * h);
            prop_assert!((fd - x[i].eps).abs() <= 1e-7);
            prop_assert!((x[i].eps - jh[i] * dir[i]).abs() <= 1e-12);
        }
    }

    #[test]
    fn plant_derivative_is_consistent((seed, n, q, qd, p, u) in case()) {
        // The plant's q̈ is the forward dynamics of J_h·F_L − T_f + D_F, and
        // RNEA of it returns that torque.
        let model: Model<N> = random_model(seed, n);
        let mut x = PlantState::<f64, N>::zero();
        x.q = q.map(|v| 0.5 * v);
        x.qd = qd;
        x.z = q.map(|v| v * 1e-4);
        x.p_head = p.map(|v| 5e6 + 2e6 * v);
        x.p_rod = p.map(|v| 4e6 - 1.5e6 * v);
        x.spool_head = u.map(|v| 0.5 * v);
        x.spool_rod = u.map(|v| -0.4 * v);
        let input = PlantInput { u_head: u, u_rod: u.map(|v| -v), disturbance: [3.0; N] };
        let (d, sig) = plant_derivative(&model, &x, &input);
        let back = rnea(&model, &x.q, &x.qd, &d.qd);
        for i in 0..n {
            prop_assert!((back[i] - sig.torque[i]).abs() <= 1e-7 * (1.0 + sig.torque[i].abs()));
            prop_assert_eq!(d.q[i], x.qd[i]);
            if let Some(a) = &model.joints()[i].actuator {
                let j = &model.joints()[i];
                let jh = a.jacobian(x.q[i]);
                // Friction at the cylinder moves at J_h·q̇ and acts through J_h.
                let friction = match j.friction_site {
                    FrictionSite::Joint => j.friction.torque(x.qd[i], x.z[i]),
                    FrictionSite::Cylinder => jh * j.friction.torque(jh * x.qd[i], x.z[i]),
                };
                let want = jh * (a.geometry.head_area() * x.p_head[i]
                    - a.geometry.rod_side_area() * x.p_rod[i])
                    - friction + 3.0;
                prop_assert!((sig.torque[i] - want).abs() <= 1e-9 * want.abs().max(1.0));
            }
        }
        prop_assert_eq!(sig.supply_pressure, 10e6);
        let _ = <f64 as Scalar>::one();
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Dual derivatives of the hydraulic and friction laws against central
    /// differences (away from the kinks at x_v = 0, q̇ = 0 and the stroke
    /// ends' volume clamp, where the models are only C⁰).
    #[test]
    fn hydraulics_and_friction_duals_match_central_differences(
        p in 0.2e6..9.9e6f64,
        x in prop_oneof![-1.0..-1e-3f64, 1e-3..1.0f64],
        v in prop_oneof![-0.5..-1e-3f64, 1e-3..0.5f64],
        z in -2e-3..2e-3f64,
        q in -0.9..0.9f64,
    ) {
        let a = cylinder();
        let valve = a.head_valve;
        let (ps, pt) = (10e6, 0.1e6);
        let central = |f: &dyn Fn(f64) -> f64, at: f64, h: f64| (f(at + h) - f(at - h)) / (2.0 * h);
        let close = |fd: f64, exact: f64, what: &str| -> Result<(), TestCaseError> {
            prop_assert!((fd - exact).abs() <= 1e-5 * (exact.abs() + 1e-12), "{}: fd {} vs dual {}", what, fd, exact);
            Ok(())
        };
        // Head and rod flow w.r.t. chamber pressure and spool position.
        let fi = |pp: f64| valve.head_flow(x, ps, pp, pt);
        let di = valve.head_flow(Dual::constant(x), Dual::constant(ps), Dual::variable(p), Dual::constant(pt)).eps;
        close(central(&fi, p, 1.0), di, "∂Q_i/∂P_i")?;
        let fo = |pp: f64| valve.rod_flow(x, ps, pp, pt);
        let dof = valve.rod_flow(Dual::constant(x), Dual::constant(ps), Dual::variable(p), Dual::constant(pt)).eps;
        close(central(&fo, p, 1.0), dof, "∂Q_o/∂P_o")?;
        let fx = |xx: f64| valve.head_flow(xx, ps, p, pt);
        let dx = valve.head_flow(Dual::variable(x), Dual::constant(ps), Dual::constant(p), Dual::constant(pt)).eps;
        close(central(&fx, x, 1e-7), dx, "∂Q_i/∂x_v")?;
        // Chamber pressure rates w.r.t. the joint position (through V and J_h),
        // away from the volume clamp at the stroke ends (a kink too).
        let y = a.piston_position(q);
        prop_assume!(y > 1e-3 && y < a.geometry.stroke - 1e-3);
        let rates = |qq: Dual<f64>| {
            let (vi, vo) = a.chamber_volumes(qq);
            let yd = a.jacobian(qq) * Dual::constant(v);
            chamber_pressure_rates(&a.geometry, Dual::constant(0.9e9), vi, vo, yd,
                Dual::constant(1e-4), Dual::constant(2e-4), Dual::constant(0.0))
        };
        let (ri, ro) = rates(Dual::variable(q));
        close(central(&|qq| rates(Dual::constant(qq)).0.re, q, 1e-6), ri.eps, "∂Ṗ_i/∂q")?;
        close(central(&|qq| rates(Dual::constant(qq)).1.re, q, 1e-6), ro.eps, "∂Ṗ_o/∂q")?;
        // LuGre torque w.r.t. velocity and bristle state.
        let l = hydrac_core::Lugre::from_torques(4e4, 250.0, 60.0, 55.0, 40.0, 0.02, Some(0.01));
        let tv = l.torque(Dual::variable(v), Dual::constant(z)).eps;
        close(central(&|vv| l.torque(vv, z), v, 1e-8), tv, "∂T_f/∂q̇")?;
        let tz = l.torque(Dual::constant(v), Dual::variable(z)).eps;
        close(central(&|zz| l.torque(v, zz), z, 1e-9), tz, "∂T_f/∂z")?;
    }
}

/// The random model with degenerate geometry: axes along base axes, no
/// origin rotations and some offsets zero, so parallel, intersecting and
/// coincident axes (the re-framing's special cases) all occur.
fn aligned_model(seed: u64, n: usize) -> Model<N> {
    let mut model = random_model(seed, n);
    model.update_joints(|joints| {
        for (i, j) in joints.iter_mut().enumerate() {
            let k = (seed as usize).wrapping_add(i * 7) % 3;
            j.axis = [0.0; 3];
            j.axis[k] = if (seed >> i) & 1 == 0 { 1.0 } else { -1.0 };
            j.origin_rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
            for (c, t) in j.origin_translation.iter_mut().enumerate() {
                if (seed >> (i + c)).is_multiple_of(3) {
                    *t = 0.0;
                }
            }
        }
    });
    model
}

/// `|a − b| ≤ tol·(1 + max|b|)` entry by entry, over the first `n`.
fn assert_equal_to(
    a: &[f64; N],
    b: &[f64; N],
    n: usize,
    tol: f64,
    what: &str,
) -> Result<(), TestCaseError> {
    let scale = 1.0 + b[..n].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for i in 0..n {
        prop_assert!(
            (a[i] - b[i]).abs() <= tol * scale,
            "{} joint {}: {} vs {} (scale {})",
            what,
            i,
            a[i],
            b[i],
            scale
        );
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The Newton–Euler passes (link frames, regrouped inertias) equal the
    /// spatial reference they replace, on random trees and on degenerate
    /// geometry, and without the cached frames.
    #[test]
    fn newton_euler_equals_the_spatial_reference((seed, n, q, v, w, a) in case(), aligned in any::<bool>()) {
        let mut model = if aligned { aligned_model(seed, n) } else { random_model(seed, n) };
        let want = reference::rnea(&model, &q, &v, &a);
        assert_equal_to(&rnea(&model, &q, &v, &a), &want, n, 1e-12, "rnea")?;
        let want_p = reference::passivity_rnea(&model, &q, &v, &w, &a);
        assert_equal_to(&passivity_rnea(&model, &q, &v, &w, &a), &want_p, n, 1e-12, "passivity_rnea")?;
        let want_c = reference::coriolis_torque(&model, &q, &v);
        assert_equal_to(&coriolis_torque(&model, &q, &v), &want_c, n, 1e-12, "coriolis_torque")?;
        // The CRBA, normwise over the whole matrix.
        let want_m = reference::mass_matrix(&model, &q);
        let got_m = mass_matrix(&model, &q);
        let m_scale = scale_of(&want_m);
        for i in 0..N {
            for k in 0..N {
                prop_assert!((got_m[i][k] - want_m[i][k]).abs() <= 1e-12 * m_scale,
                    "mass_matrix ({}, {}): {} vs {} (scale {})", i, k, got_m[i][k], want_m[i][k], m_scale);
            }
        }
        // Stale frames (after joints_mut) are rebuilt per call: same numbers.
        let fresh = rnea(&model, &q, &v, &a);
        let _ = model.joints_mut();
        prop_assert!(model.ne_frames().is_none());
        prop_assert_eq!(rnea(&model, &q, &v, &a), fresh);
        model.refresh();
        prop_assert_eq!(rnea(&model, &q, &v, &a), fresh);
    }
}
