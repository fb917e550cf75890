//! Dual-number derivatives agree with central finite differences, for first
//! derivatives (`Dual<f64>`) and second derivatives (`Dual<Dual<f64>>`).

use hydrac_core::{Dual, Scalar, derivative};
use proptest::prelude::*;

/// Central finite difference of `f` at `x` with step `h`.
fn central(f: impl Fn(f64) -> f64, x: f64, h: f64) -> f64 {
    (f(x + h) - f(x - h)) / (2.0 * h)
}

/// First derivative by Dual.
fn d1<F: Fn(Dual<f64>) -> Dual<f64>>(f: F, x: f64) -> f64 {
    derivative(f, x).1
}

fn assert_close(got: f64, want: f64, tol: f64, what: &str, x: f64) {
    let err = (got - want).abs();
    assert!(
        err <= tol * (1.0 + want.abs()),
        "{what} at x = {x}: dual {got}, finite difference {want}, error {err}"
    );
}

/// Generates a proptest for a generic test function `$f` over `$range`, checking
/// value, first derivative and second derivative.
macro_rules! check {
    ($name:ident, $f:ident, $range:expr) => {
        proptest! {
            #[test]
            fn $name(x in $range) {
                // value part equals the plain f64 evaluation exactly
                let (v, d) = derivative($f::<Dual<f64>>, x);
                prop_assert_eq!(v, $f::<f64>(x));
                // first derivative vs central difference of f
                let fd = central($f::<f64>, x, 1e-6);
                assert_close(d, fd, 1e-6, concat!(stringify!($f), "'"), x);
                // second derivative by Dual<Dual> vs central difference of the
                // (exact) Dual first derivative
                let dd = derivative(|y: Dual<f64>| derivative($f::<Dual<Dual<f64>>>, y).1, x).1;
                let fdd = central(|y| d1($f::<Dual<f64>>, y), x, 1e-5);
                assert_close(dd, fdd, 1e-5, concat!(stringify!($f), "''"), x);
                // first-derivative part of the hyper-dual agrees with Dual<f64>
                let inner = derivative(|y: Dual<f64>| derivative($f::<Dual<Dual<f64>>>, y).0, x);
                prop_assert!((inner.1 - d).abs() <= 1e-12 * (1.0 + d.abs()));
            }
        }
    };
}

fn f_sin<S: Scalar>(x: S) -> S {
    (x * S::from_f64(1.3)).sin()
}
fn f_cos<S: Scalar>(x: S) -> S {
    (x * x).cos()
}
fn f_exp<S: Scalar>(x: S) -> S {
    (x * S::from_f64(0.7)).exp()
}
fn f_tanh<S: Scalar>(x: S) -> S {
    (x * S::from_f64(2.0)).tanh()
}
fn f_sqrt<S: Scalar>(x: S) -> S {
    (x * x + x).sqrt()
}
fn f_div<S: Scalar>(x: S) -> S {
    (x * x + S::one()) / (x + S::from_f64(3.0))
}
fn f_abs<S: Scalar>(x: S) -> S {
    (x * x * x - x).abs()
}
fn f_min<S: Scalar>(x: S) -> S {
    x.sin().min(x * S::from_f64(0.5))
}
fn f_max<S: Scalar>(x: S) -> S {
    x.sin().max(x * S::from_f64(0.5))
}
fn f_mul_add<S: Scalar>(x: S) -> S {
    x.mul_add(x.sin(), x * x * x)
}
fn f_atan2<S: Scalar>(x: S) -> S {
    (S::from_f64(1.5) + x.sin()).atan2(x)
}
fn f_atan2_y<S: Scalar>(x: S) -> S {
    x.atan2(S::from_f64(0.5) + x * x)
}
fn f_clamp<S: Scalar>(x: S) -> S {
    (x * x).clamp(S::from_f64(1.0), S::from_f64(4.0))
}
fn f_square<S: Scalar>(x: S) -> S {
    x.sin().square()
}
fn f_neg_sub<S: Scalar>(x: S) -> S {
    let mut y = -x;
    y -= x.cos();
    y *= x;
    y /= S::from_f64(2.0) + x.sin();
    y += S::one();
    y
}

check!(sin_matches_fd, f_sin, -10.0..10.0f64);
check!(cos_matches_fd, f_cos, -3.0..3.0f64);
check!(exp_matches_fd, f_exp, -5.0..5.0f64);
check!(tanh_matches_fd, f_tanh, -3.0..3.0f64);
check!(sqrt_matches_fd, f_sqrt, 0.1..10.0f64);
check!(div_matches_fd, f_div, -2.5..5.0f64);
// |x³ − x| has kinks at −1, 0, 1: sample away from them.
check!(
    abs_matches_fd,
    f_abs,
    prop_oneof![-3.0..-1.05f64, -0.95..-0.05f64, 0.05..0.95f64, 1.05..3.0f64]
);
// sin x = x/2 at 0 and ±1.895494...: sample away from the crossings.
check!(
    min_matches_fd,
    f_min,
    prop_oneof![-5.0..-1.95f64, -1.85..-0.05f64, 0.05..1.85f64, 1.95..5.0f64]
);
check!(
    max_matches_fd,
    f_max,
    prop_oneof![-5.0..-1.95f64, -1.85..-0.05f64, 0.05..1.85f64, 1.95..5.0f64]
);
check!(mul_add_matches_fd, f_mul_add, -4.0..4.0f64);
check!(atan2_matches_fd, f_atan2, -5.0..5.0f64);
check!(atan2_y_matches_fd, f_atan2_y, -5.0..5.0f64);
check!(
    clamp_matches_fd,
    f_clamp,
    prop_oneof![-3.0..-2.05f64, -1.95..-1.05f64, 1.05..1.95f64, 2.05..3.0f64]
);
check!(square_matches_fd, f_square, -5.0..5.0f64);
check!(ops_match_fd, f_neg_sub, -3.0..3.0f64);

#[test]
fn known_derivatives() {
    // d/dx sqrt(x) at 4 = 1/4; d²/dx² = −1/(4 x^1.5) = −1/32
    let (v, d) = derivative(|x: Dual<f64>| x.sqrt(), 4.0);
    assert_eq!((v, d), (2.0, 0.25));
    let dd = derivative(
        |y: Dual<f64>| derivative(|x: Dual<Dual<f64>>| x.sqrt(), y).1,
        4.0,
    )
    .1;
    assert!((dd + 1.0 / 32.0).abs() < 1e-15);
    // atan2(y, x) at (1, 1) with y = t, x = 1: derivative x/(x²+y²) = 1/2
    let (a, da) = derivative(|t: Dual<f64>| t.atan2(Dual::constant(1.0)), 1.0);
    assert!((a - core::f64::consts::FRAC_PI_4).abs() < 1e-15);
    assert!((da - 0.5).abs() < 1e-15);
    // tanh' at 0 is 1, tanh'' at 0 is 0
    assert_eq!(derivative(|x: Dual<f64>| x.tanh(), 0.0), (0.0, 1.0));
    // abs picks the branch by sign, min/max pick value and derivative together
    assert_eq!(derivative(|x: Dual<f64>| x.abs(), -3.0), (3.0, -1.0));
    assert_eq!(derivative(|x: Dual<f64>| x.abs(), 3.0), (3.0, 1.0));
    let two = Dual::constant(2.0);
    assert_eq!(derivative(|x: Dual<f64>| x.min(two), 1.0), (1.0, 1.0));
    assert_eq!(derivative(|x: Dual<f64>| x.min(two), 3.0), (2.0, 0.0));
    assert_eq!(derivative(|x: Dual<f64>| x.max(two), 1.0), (2.0, 0.0));
    assert_eq!(derivative(|x: Dual<f64>| x.max(two), 3.0), (3.0, 1.0));
    // select_ge compares real parts only and selects both parts
    let s = Dual::select_ge(
        Dual {
            re: 1.0,
            eps: -100.0,
        },
        Dual {
            re: 1.0,
            eps: 100.0,
        },
        Dual { re: 7.0, eps: 8.0 },
        Dual { re: 9.0, eps: 10.0 },
    );
    assert_eq!(s, Dual { re: 7.0, eps: 8.0 });
}
