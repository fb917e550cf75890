//! Closed-form dynamics: the planar 2-link arm (M, C, G), a pendulum, a
//! prismatic joint under gravity and a revolute–prismatic (polar) arm.

// Matrix code reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::common::*;
use hydrac_core::dynamics::*;
use hydrac_core::{Dual, Scalar};

fn assert_close(got: f64, want: f64, tol: f64, what: &str) {
    assert!(
        (got - want).abs() <= tol * (1.0 + want.abs()),
        "{what}: got {got}, want {want}"
    );
}

#[test]
fn planar2_matches_closed_form() {
    let model = planar2();
    let poses = [
        ([0.3, -0.7], [0.8, -1.3], [0.5, 2.0]),
        ([-1.2, 2.1], [-0.4, 0.9], [-3.0, 0.1]),
        ([0.0, 0.0], [1.0, 1.0], [0.0, 0.0]),
        ([2.5, 1.57], [0.0, 2.0], [1.0, -1.0]),
    ];
    for (q, qd, qdd) in poses {
        let (m_cf, c_cf, g_cf) = planar2_closed_form(q, qd);
        let mm = mass_matrix(&model, &q);
        let cc = coriolis_matrix(&model, &q, &qd);
        let gg = gravity(&model, &q);
        for i in 0..2 {
            assert_close(gg[i], g_cf[i], 1e-12, "G");
            for j in 0..2 {
                assert_close(mm[i][j], m_cf[i][j], 1e-12, "M");
                assert_close(cc[i][j], c_cf[i][j], 1e-12, "C");
            }
        }
        // τ = M q̈ + C q̇ + G, and the Slotine–Li pass with w = q̇.
        let tau = rnea(&model, &q, &qd, &qdd);
        let sl = passivity_rnea(&model, &q, &qd, &qd, &qdd);
        for i in 0..2 {
            let want = (0..2)
                .map(|j| m_cf[i][j] * qdd[j] + c_cf[i][j] * qd[j])
                .sum::<f64>()
                + g_cf[i];
            assert_close(tau[i], want, 1e-12, "RNEA");
            assert_close(sl[i], want, 1e-12, "Slotine–Li");
        }
        // Slotine–Li with a different reference velocity: M a + C(q, q̇) w + G.
        let w = [qd[1] - 0.3, 2.0 * qd[0]];
        let sl = passivity_rnea(&model, &q, &qd, &w, &qdd);
        for i in 0..2 {
            let want = (0..2)
                .map(|j| m_cf[i][j] * qdd[j] + c_cf[i][j] * w[j])
                .sum::<f64>()
                + g_cf[i];
            assert_close(sl[i], want, 1e-12, "Slotine–Li, w ≠ v");
        }
        // Energies: T = ½ q̇ᵀ M q̇; U from the centres of mass.
        let t = kinetic_energy(&model, &q, &qd);
        let t_cf = 0.5
            * (0..2)
                .map(|i| (0..2).map(|j| qd[i] * m_cf[i][j] * qd[j]).sum::<f64>())
                .sum::<f64>();
        assert_close(t, t_cf, 1e-12, "T");
        let p = &PLANAR2;
        let u_cf = G
            * (p.m1 * p.lc1 * q[0].sin()
                + p.m2 * (p.l1 * q[0].sin() + p.lc2 * (q[0] + q[1]).sin()));
        assert_close(potential_energy(&model, &q), u_cf, 1e-12, "U");
        // Forward dynamics inverts the closed form.
        let tau_cf: [f64; 2] = core::array::from_fn(|i| {
            (0..2)
                .map(|j| m_cf[i][j] * qdd[j] + c_cf[i][j] * qd[j])
                .sum::<f64>()
                + g_cf[i]
        });
        let acc = forward_dynamics(&model, &q, &qd, &tau_cf);
        for i in 0..2 {
            assert_close(acc[i], qdd[i], 1e-10, "forward dynamics");
        }
    }
}

#[test]
fn pendulum_matches_closed_form() {
    let (m, l, iyy) = (3.5, 0.8, 0.12);
    let model = pendulum(m, l, iyy);
    for q in [0.0, 0.4, -1.1, 2.9] {
        for (qd, qdd) in [(0.0, 0.0), (1.7, -2.0), (-0.3, 4.0)] {
            let tau = rnea(&model, &[q], &[qd], &[qdd])[0];
            // Bob below the axis at q = 0; rotating about +y moves it to −x.
            let want = (m * l * l + iyy) * qdd + m * G * l * libm::sin(q);
            assert_close(tau, want, 1e-12, "pendulum τ");
        }
        assert_close(
            mass_matrix(&model, &[q])[0][0],
            m * l * l + iyy,
            1e-12,
            "pendulum M",
        );
        assert_close(
            coriolis_matrix(&model, &[q], &[3.0])[0][0],
            0.0,
            1e-12,
            "pendulum C",
        );
        assert_close(
            potential_energy(&model, &[q]),
            -m * G * l * libm::cos(q),
            1e-12,
            "pendulum U",
        );
        // Free swing from rest at q: q̈ = −m g l sin q/(m l² + I).
        let acc = forward_dynamics(&model, &[q], &[0.0], &[0.0])[0];
        assert_close(
            acc,
            -m * G * l * libm::sin(q) / (m * l * l + iyy),
            1e-12,
            "pendulum q̈",
        );
    }
}

#[test]
fn prismatic_under_gravity() {
    let m = 12.0;
    // Vertical axis: τ = m (q̈ + g), whatever the position.
    let vertical = prismatic(
        m,
        [0.0, 0.0, 1.0],
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    );
    for q in [0.0, 0.37, 0.9] {
        for qdd in [0.0, -2.5, 1.0] {
            let tau = rnea(&vertical, &[q], &[0.8], &[qdd])[0];
            assert_close(tau, m * (qdd + G), 1e-12, "vertical prismatic");
        }
        assert_close(mass_matrix(&vertical, &[q])[0][0], m, 1e-12, "prismatic M");
        // Potential energy rises linearly with q at rate m·g.
        let (_, du) = hydrac_core::derivative(|x: Dual<f64>| potential_energy(&vertical, &[x]), q);
        assert_close(du, m * G, 1e-12, "dU/dq");
    }
    // Axis x of a joint frame pitched 30° (rotation about y): the axis in the
    // base is (cos 30°, 0, −sin 30°), so gravity pulls along +axis: G = −m g sin 30°.
    let a = 30f64.to_radians();
    let pitched = prismatic(
        m,
        [1.0, 0.0, 0.0],
        [
            [a.cos(), 0.0, a.sin()],
            [0.0, 1.0, 0.0],
            [-a.sin(), 0.0, a.cos()],
        ],
    );
    let g = gravity(&pitched, &[0.4])[0];
    assert_close(g, -m * G * a.sin(), 1e-12, "inclined prismatic");
    // Released from rest it slides down the incline at g·sin 30°.
    let acc = forward_dynamics(&pitched, &[0.4], &[0.0], &[0.0])[0];
    assert_close(acc, G * a.sin(), 1e-12, "inclined prismatic q̈");
}

#[test]
fn polar_arm_coriolis() {
    // θ about z, r = x0 + q2 along the rotating x axis, point mass m.
    let (i0, m, x0) = (2.0, 5.0, 0.4);
    let model = polar(i0, m, x0);
    let q = [0.7, 0.25];
    let qd = [1.3, -0.6];
    let r = x0 + q[1];
    let mm = mass_matrix(&model, &q);
    assert_close(mm[0][0], i0 + m * r * r, 1e-12, "M11");
    assert_close(mm[0][1], 0.0, 1e-12, "M12");
    assert_close(mm[1][1], m, 1e-12, "M22");
    let cq = coriolis_torque(&model, &q, &qd);
    assert_close(cq[0], 2.0 * m * r * qd[1] * qd[0], 1e-12, "Coriolis on θ");
    assert_close(cq[1], -m * r * qd[0] * qd[0], 1e-12, "centrifugal on r");
    // The Christoffel C: [[m r ṙ, m r θ̇], [−m r θ̇, 0]].
    let c = coriolis_matrix(&model, &q, &qd);
    let want = [[m * r * qd[1], m * r * qd[0]], [-m * r * qd[0], 0.0]];
    for i in 0..2 {
        for j in 0..2 {
            assert_close(c[i][j], want[i][j], 1e-12, "polar C");
        }
    }
    // Gravity is normal to the plane of motion.
    let g = gravity(&model, &q);
    assert_close(g[0], 0.0, 1e-12, "G1");
    assert_close(g[1], 0.0, 1e-12, "G2");
}

#[test]
fn ldlt_solves_a_known_system() {
    let a = [[4.0, 2.0, 0.6], [2.0, 5.0, 1.0], [0.6, 1.0, 3.0]];
    let x = [1.0, -2.0, 0.5];
    let b: [f64; 3] = core::array::from_fn(|i| (0..3).map(|j| a[i][j] * x[j]).sum());
    let got = ldlt_solve(&a, &b, 3);
    for i in 0..3 {
        assert_close(got[i], x[i], 1e-14, "LDLᵀ");
    }
    // Only the leading block is used; the rest of x is zero.
    let got = ldlt_solve(&a, &[8.0, 10.0, 99.0], 2);
    assert_close(got[0], 5.0 / 4.0, 1e-14, "LDLᵀ 2×2 x0");
    assert_close(got[1], 1.5, 1e-14, "LDLᵀ 2×2 x1");
    assert_eq!(got[2], 0.0);
    let _ = <f64 as Scalar>::zero();
}

#[test]
fn unused_capacity_stays_zero() {
    // A 2-joint model in a capacity-8 model gives zeros beyond dof.
    let small = planar2();
    let mut big = hydrac_core::Model::<8>::new(small.gravity, small.hydraulics);
    for j in small.joints() {
        big.push(*j).unwrap();
    }
    let q = [0.3, -0.7, 9.0, 9.0, 9.0, 9.0, 9.0, 9.0];
    let tau = rnea(&big, &q, &[1.0; 8], &[1.0; 8]);
    let small_tau = rnea(&small, &[0.3, -0.7], &[1.0; 2], &[1.0; 2]);
    assert_eq!(&tau[..2], &small_tau[..]);
    assert!(tau[2..].iter().all(|&t| t == 0.0));
    let mm = mass_matrix(&big, &q);
    assert!(mm[2..].iter().all(|r| r.iter().all(|&e| e == 0.0)));
    // Too many joints / bad parents are errors, not panics.
    let mut m1 = hydrac_core::Model::<1>::new(small.gravity, small.hydraulics);
    m1.push(small.joints()[0]).unwrap();
    assert_eq!(
        m1.push(small.joints()[0]),
        Err(hydrac_core::ModelError::TooManyJoints { capacity: 1 })
    );
    let mut m2 = hydrac_core::Model::<2>::new(small.gravity, small.hydraulics);
    assert_eq!(
        m2.push(small.joints()[1]),
        Err(hydrac_core::ModelError::ParentNotBefore {
            joint: 0,
            parent: 0
        })
    );
}
