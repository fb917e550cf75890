//! Mounting kinematics: J_h = dx/dq and dJ_h/dq (obtained by Dual evaluation of
//! the one length formula) agree with finite differences and closed forms; the
//! four-bar length agrees with an independent construction; `sweep` finds
//! extrema and sign changes.

use hydrac_core::{Mounting, sweep};
use proptest::prelude::*;

fn central(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

const TRIANGLE: Mounting = Mounting::Triangle {
    a: 0.55,
    b: 0.28,
    phi: 0.610_865_238_198_015_3, // 35°
};

/// A plausible excavator bucket linkage (metres; origin at the bucket pivot on
/// the stick tip, the stick running along −x). Assembles for q in [−1.0, 1.2].
fn bucket(branch: f64) -> Mounting {
    Mounting::FourBar {
        cylinder_base: [-1.2, 0.3],
        rocker_pivot: [-0.40, 0.0],
        rocker: 0.32,
        coupler: 0.36,
        crank: 0.30,
        crank_phi: 2.0,
        branch,
    }
}

const BUCKET_RANGE: core::ops::Range<f64> = -1.0..1.2;

/// Four-bar length by an independent construction (law of cosines at the rocker
/// pivot B), for comparison with the branch-free implementation.
fn four_bar_reference(m: &Mounting, q: f64) -> (f64, f64) {
    let Mounting::FourBar {
        cylinder_base,
        rocker_pivot: b,
        rocker,
        coupler,
        crank,
        crank_phi,
        branch,
    } = *m
    else {
        unreachable!()
    };
    let d = [crank * (q + crank_phi).cos(), crank * (q + crank_phi).sin()];
    let v = [d[0] - b[0], d[1] - b[1]];
    let dist = v[0].hypot(v[1]);
    let theta = v[1].atan2(v[0]);
    let alpha =
        ((rocker * rocker + dist * dist - coupler * coupler) / (2.0 * rocker * dist)).acos();
    let ang = theta + branch * alpha;
    let c = [b[0] + rocker * ang.cos(), b[1] + rocker * ang.sin()];
    let cross = v[0] * (c[1] - b[1]) - v[1] * (c[0] - b[0]);
    let len = (c[0] - cylinder_base[0]).hypot(c[1] - cylinder_base[1]);
    (len, cross)
}

fn all_mountings() -> [(Mounting, core::ops::Range<f64>); 6] {
    [
        (TRIANGLE, -0.5..2.0),
        (
            Mounting::Linear {
                radius: 0.08,
                x0: 0.7,
            },
            -2.0..2.0,
        ),
        (
            Mounting::Linear {
                radius: -0.05,
                x0: 0.9,
            },
            -2.0..2.0,
        ),
        (Mounting::Direct { x0: 0.45 }, -0.2..0.3),
        (bucket(1.0), BUCKET_RANGE),
        (bucket(-1.0), BUCKET_RANGE),
    ]
}

proptest! {
    #[test]
    fn jacobian_is_derivative_of_length(idx in 0usize..6, t in 0.0..1.0f64) {
        let (m, r) = all_mountings()[idx].clone();
        let q = r.start + t * (r.end - r.start);
        prop_assert!(m.four_bar_assembles(q));
        let j = m.jacobian(q);
        let fd = central(|x| m.length(x), q, 1e-6);
        prop_assert!((j - fd).abs() <= 1e-7 * (1.0 + fd.abs()), "{m:?} q={q}: J={j} fd={fd}");
        let dj = m.jacobian_derivative(q);
        let fdd = central(|x| m.jacobian(x), q, 1e-5);
        prop_assert!((dj - fdd).abs() <= 1e-6 * (1.0 + fdd.abs()), "{m:?} q={q}: dJ={dj} fd={fdd}");
    }

    #[test]
    fn triangle_matches_closed_form(
        a in 0.2..1.5f64, b in 0.1..0.6f64, phi in -1.0..1.0f64, q in -1.0..1.0f64,
    ) {
        let m = Mounting::Triangle { a, b, phi };
        let s = q + phi;
        // keep away from the folded configurations (x → |a − b|, sqrt' singular)
        prop_assume!(s.cos() < 0.999);
        let x = (a * a + b * b - 2.0 * a * b * s.cos()).sqrt();
        prop_assert!((m.length(q) - x).abs() <= 1e-14 * x);
        let j = a * b * s.sin() / x;
        prop_assert!((m.jacobian(q) - j).abs() <= 1e-12 * (1.0 + j.abs()));
        // dJ/dq = ab·cos(s)/x − J²/x
        let dj = a * b * s.cos() / x - j * j / x;
        prop_assert!((m.jacobian_derivative(q) - dj).abs() <= 1e-11 * (1.0 + dj.abs()));
    }

    #[test]
    fn four_bar_matches_reference(q in BUCKET_RANGE, branch in prop_oneof![Just(1.0), Just(-1.0)]) {
        let m = bucket(branch);
        let (len, cross) = four_bar_reference(&m, q);
        prop_assert!(cross * branch > 0.0, "reference C on the wrong side");
        prop_assert!((m.length(q) - len).abs() <= 1e-12, "q={q}: {} vs {len}", m.length(q));
    }
}

#[test]
fn linear_and_direct_are_exact() {
    let m = Mounting::Linear {
        radius: -0.05,
        x0: 0.9,
    };
    assert_eq!(m.length(2.0), 0.8);
    assert_eq!(m.jacobian(0.3), -0.05);
    assert_eq!(m.jacobian_derivative(0.3), 0.0);
    let d = Mounting::Direct { x0: 0.45 };
    assert_eq!(d.length(0.05), 0.5);
    assert_eq!(d.jacobian(0.05), 1.0);
    assert_eq!(d.jacobian_derivative(0.05), 0.0);
    assert!(
        m.four_bar_assembles(1e9) && d.four_bar_assembles(0.0) && TRIANGLE.four_bar_assembles(0.0)
    );
}

#[test]
fn triangle_known_values() {
    // a = 0.5, b = 0.3, φ = 0: x(0) = 0.2, x(π) = 0.8, x(π/2) = √0.34, J(π/2) = 0.15/√0.34
    let m = Mounting::Triangle {
        a: 0.5,
        b: 0.3,
        phi: 0.0,
    };
    assert!((m.length(0.0) - 0.2).abs() < 1e-15);
    assert!((m.length(core::f64::consts::PI) - 0.8).abs() < 1e-15);
    let h = core::f64::consts::FRAC_PI_2;
    assert!((m.length(h) - 0.34f64.sqrt()).abs() < 1e-15);
    assert!((m.jacobian(h) - 0.15 / 0.34f64.sqrt()).abs() < 1e-15);
    // dJ/dq at π/2 = −J²/x = −(0.15²/0.34)/√0.34
    assert!((m.jacobian_derivative(h) + 0.0225 / 0.34 / 0.34f64.sqrt()).abs() < 1e-14);
}

#[test]
fn four_bar_assembly_check() {
    let m = bucket(1.0);
    assert!(m.four_bar_assembles(0.0));
    assert!(m.four_bar_assembles(-1.0) && m.four_bar_assembles(1.2));
    // at q = −2 the crank points along +x: |D − B| = 0.7 > rocker + coupler = 0.68
    assert!(!m.four_bar_assembles(-2.0));
    // the length stays finite there (branch-free sqrt(max(h², 0)))
    assert!(m.length(-2.0).is_finite());
    // a linkage whose links are far too short never assembles
    let impossible = Mounting::FourBar {
        cylinder_base: [-1.2, 0.3],
        rocker_pivot: [-0.40, 0.0],
        rocker: 0.05,
        coupler: 0.05,
        crank: 0.30,
        crank_phi: 2.0,
        branch: 1.0,
    };
    for i in 0..=20 {
        let q = -3.0 + 0.3 * i as f64;
        assert!(!impossible.four_bar_assembles(q), "q = {q}");
        assert!(impossible.length(q).is_finite());
    }
    // the two branches give different cylinder lengths
    assert!((bucket(1.0).length(0.0) - bucket(-1.0).length(0.0)).abs() > 0.1);
}

#[test]
fn sweep_monotone_range() {
    let m = Mounting::Triangle {
        a: 0.5,
        b: 0.3,
        phi: 0.0,
    };
    let s = sweep(&m, 0.2, 2.5, 100);
    assert_eq!(s.q_at_min_length, 0.2);
    assert_eq!(s.q_at_max_length, 2.5);
    assert_eq!(s.min_length, m.length(0.2));
    assert_eq!(s.max_length, m.length(2.5));
    assert!(s.jacobian_min > 0.0);
    // J = ab·sin q / x peaks where cos q = b/a = 0.6 (q ≈ 0.9273), at J = b = 0.3
    assert!((s.jacobian_max - 0.3).abs() < 1e-4);
    assert!(!s.jacobian_sign_changes);
}

#[test]
fn sweep_interior_extrema_and_sign_change() {
    let m = Mounting::Triangle {
        a: 0.5,
        b: 0.3,
        phi: 0.0,
    };
    // max length 0.8 at q = π inside [2.5, 3.8]; J changes sign there
    let s = sweep(&m, 2.5, 3.8, 1301);
    assert!((s.q_at_max_length - core::f64::consts::PI).abs() <= 0.5e-3 + 1e-12);
    assert!((s.max_length - 0.8).abs() < 1e-6);
    assert!(s.jacobian_min < 0.0 && s.jacobian_max > 0.0);
    assert!(s.jacobian_sign_changes);
    // min length 0.2 at q = 0 inside [−1, 1], 200 samples (none exactly at 0)
    let s = sweep(&m, -1.0, 1.0, 200);
    assert!(s.q_at_min_length.abs() < 0.006);
    assert!((s.min_length - 0.2).abs() < 1e-4);
    assert!(s.jacobian_sign_changes);
}

#[test]
fn sweep_zero_jacobian_counts_as_sign_change() {
    let m = Mounting::Triangle {
        a: 0.5,
        b: 0.3,
        phi: 0.0,
    };
    // 201 samples on [0, 1]: J(0) = 0 exactly at the first sample, positive elsewhere
    let s = sweep(&m, 0.0, 1.0, 201);
    assert_eq!(s.jacobian_min, 0.0);
    assert!(s.jacobian_sign_changes);
    // a transmission with |J| < 1e-9 everywhere is singular
    let flat = Mounting::Linear {
        radius: 1e-10,
        x0: 0.5,
    };
    assert!(sweep(&flat, -1.0, 1.0, 10).jacobian_sign_changes);
    // a negative transmission is not a sign change
    let neg = Mounting::Linear {
        radius: -0.05,
        x0: 0.9,
    };
    let s = sweep(&neg, -1.0, 1.0, 3);
    assert!(!s.jacobian_sign_changes);
    assert_eq!((s.jacobian_min, s.jacobian_max), (-0.05, -0.05));
    assert_eq!((s.q_at_min_length, s.q_at_max_length), (1.0, -1.0));
    assert!((s.min_length - 0.85).abs() < 1e-15 && (s.max_length - 0.95).abs() < 1e-15);
}

#[test]
fn sweep_takes_at_least_two_samples() {
    let m = Mounting::Direct { x0: 0.5 };
    for n in [0, 1, 2] {
        let s = sweep(&m, -0.1, 0.2, n);
        assert_eq!((s.q_at_min_length, s.q_at_max_length), (-0.1, 0.2));
        assert!((s.min_length - 0.4).abs() < 1e-15 && (s.max_length - 0.7).abs() < 1e-15);
    }
}

#[test]
fn bucket_sweep_is_finite() {
    let s = sweep(&bucket(1.0), -1.0, 1.2, 221);
    assert!(s.min_length.is_finite() && s.max_length.is_finite());
    assert!(s.min_length < s.max_length);
    assert!(s.jacobian_min.is_finite() && s.jacobian_max.is_finite());
}
