//! The velocity estimator (second-order tracking differentiator at the
//! control rate, exact for signals linear between samples): it tracks a
//! ramp with zero velocity error and a sine with the gain and lag of
//! `ω²/(s² + 2ζωs + ω²)`, and it is what `arc_step` uses as q̇.

// Joint-indexed checks read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::arc_common::*;
use hydrac_core::arc::filter::{FilterState, SecondOrderFilter};
use hydrac_core::arc::{ArcMeasurement, ArcReference, ArcVariant, arc_init, arc_step};
use proptest::prelude::*;

const T: f64 = 1.0 / 300.0;

/// Gain and phase of ω²/(s² + 2ζωs + ω²) at frequency `w0`.
fn response(omega: f64, zeta: f64, w0: f64) -> (f64, f64) {
    let re = omega * omega - w0 * w0;
    let im = 2.0 * zeta * omega * w0;
    let den = (re * re + im * im).sqrt();
    (omega * omega / den, -im.atan2(re))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Sine of any frequency up to 5 Hz: after the transient, q̇̂ equals
    /// A·w0·|G|·cos(w0·t + ∠G), i.e. the estimate lags by −∠G/w0
    /// (≈ 2ζ/ω at low frequency).
    #[test]
    fn sine_is_tracked_with_the_expected_lag(
        bandwidth in 10.0f64..40.0,
        zeta in 0.6f64..1.2,
        w0 in 0.5f64..30.0,
        amp in 0.01f64..0.5,
    ) {
        let omega = 2.0 * core::f64::consts::PI * bandwidth;
        let f = SecondOrderFilter::new(omega, zeta, T);
        let (gain, phase) = response(omega, zeta, w0);
        let mut s = FilterState::at_rest(0.0);
        let mut worst: f64 = 0.0;
        for k in 1..=900 {
            let t = k as f64 * T;
            s = f.step(&s, amp * (w0 * t).sin());
            if t > 1.0 {
                let want = amp * w0 * gain * (w0 * t + phase).cos();
                worst = worst.max((s.rate - want).abs());
            }
        }
        // First-order hold of a sine: error O((w0·T)²) of the amplitude,
        // plus the sampled staircase of the slope through G (~1e-6); the lag
        // itself is 2ζ·w0/ω ≥ 2e-3 of the amplitude, far above this.
        let tol = amp * w0 * (1e-5 + 0.1 * (w0 * T).powi(2));
        prop_assert!(worst <= tol, "error {worst} > {tol}");
    }
}

#[test]
fn ramp_is_tracked_without_velocity_error() {
    let f = SecondOrderFilter::new(2.0 * core::f64::consts::PI * 25.0, 0.9, T);
    let mut s = FilterState::at_rest(0.3);
    for k in 1..=300 {
        s = f.step(&s, 0.3 + 0.43 * k as f64 * T);
    }
    assert!((s.rate - 0.43).abs() < 1e-9, "{}", s.rate);
    // The position estimate lags by 2ζ/ω (in time).
    let lag = (0.3 + 0.43 * 300.0 * T - s.value) / 0.43;
    assert!((lag - 2.0 * 0.9 / f.omega).abs() < 1e-9, "{lag}");
}

#[test]
fn regressor_filter_has_unit_gain_and_gives_the_derivative() {
    // H_f = ω_f²/(s+ω_f)²: on a ramp the value lags by 2/ω_f, the rate is
    // the ramp's slope.
    let w = 2.0 * core::f64::consts::PI * 10.0;
    let f = SecondOrderFilter::new(w, 1.0, T);
    let mut s = FilterState::at_rest(0.0);
    for k in 1..=900 {
        s = f.step(&s, 2.0 * k as f64 * T);
    }
    assert!((s.rate - 2.0).abs() < 1e-9);
    assert!((2.0 * 900.0 * T - s.value - 2.0 * 2.0 / w).abs() < 1e-9);
}

/// `arc_step` uses the estimator on the encoder: a ramp on the swing joint
/// gives q̇̂ = slope after the transient, and no velocity on the others.
#[test]
fn arc_step_estimates_velocity_from_the_encoder() {
    let model = arm();
    let params = params(&model, ArcVariant::C1Lugre);
    let mut m = ArcMeasurement::<f64, N> {
        q: [0.2, 0.3, 0.0, 0.0],
        p_head: [3e6; N],
        p_rod: [2e6; N],
    };
    let mut state = arc_init(&model, &params, &m);
    let r = ArcReference {
        q: m.q,
        qd: [0.0; N],
        qdd: [0.0; N],
        qddd: [0.0; N],
    };
    let mut qd = [0.0; N];
    for _ in 0..150 {
        m.q[0] += 0.25 * T;
        let out = arc_step(&model, &params, &state, &m, &r);
        let (next, tel) = (out.state, out.telemetry);
        state = next;
        qd = tel.qd_est;
    }
    assert!((qd[0] - 0.25).abs() < 1e-9, "{qd:?}");
    assert!(qd[1].abs() < 1e-12 && qd[2].abs() < 1e-12 && qd[3] == 0.0);
}
