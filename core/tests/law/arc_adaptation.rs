//! The indirect adaptation (DESIGN §6.6): RLS with forgetting, covariance
//! bound and projection never leaves its box, freezes its covariance at the
//! bound, leaves non-adapted parameters alone, and converges on a
//! noise-free persistently exciting regressor.

// Joint-indexed checks read best with explicit indices.
#![allow(clippy::needless_range_loop)]

use hydrac_core::arc::adaptation::{
    AdaptationSettings, ParamBox, initial_covariance, nominal, rls_update, trace,
};
use proptest::prelude::*;

const SETTINGS: AdaptationSettings = AdaptationSettings {
    enabled: true,
    initial_covariance: 10.0,
    forgetting: 0.99,
    covariance_bound: 50.0,
};

fn boxes() -> [ParamBox; 4] {
    [
        ParamBox::adapted(1.6e4, 4e4, 1e5),
        ParamBox::adapted(100.0, 250.0, 625.0),
        ParamBox::fixed(60.0),
        ParamBox::adapted(-150.0, 0.0, 150.0),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

    /// Arbitrary (inconsistent, huge, tiny) samples: every estimate stays in
    /// its box, the fixed parameter never moves, trace(P) ≤ ρ_M, P stays
    /// symmetric with a non-negative diagonal.
    #[test]
    fn estimates_never_leave_their_boxes(
        samples in prop::collection::vec(
            (prop::array::uniform4(-1e3f64..1e3), -1e6f64..1e6, 0u32..4, -12i32..4),
            1..300,
        ),
        forgetting in 0.9f64..1.0,
    ) {
        let settings = AdaptationSettings { forgetting, ..SETTINGS };
        let b = boxes();
        let mut theta: [f64; 4] = nominal(&b);
        let mut cov: [[f64; 4]; 4] = initial_covariance(&b, &settings);
        for (phi, y, zeroed, exp) in samples {
            // Vary the scale over many decades and switch regressors off.
            let s = 10f64.powi(exp);
            let mut phi = phi.map(|p| p * s);
            phi[zeroed as usize] = 0.0;
            (theta, cov) = rls_update(&theta, &cov, &phi, y * s, &b, 20.0, &settings);
            for (t, bx) in theta.iter().zip(&b) {
                prop_assert!(t.is_finite());
                prop_assert!(*t >= bx.min && *t <= bx.max, "{t} outside [{}, {}]", bx.min, bx.max);
            }
            prop_assert_eq!(theta[2], 60.0);
            prop_assert!(trace(&cov) <= settings.covariance_bound * (1.0 + 1e-12));
            for i in 0..4 {
                prop_assert!(cov[i][i] >= 0.0, "{:?}", cov);
                prop_assert_eq!(cov[2][i], 0.0);
                for j in 0..4 {
                    prop_assert!((cov[i][j] - cov[j][i]).abs() <= 1e-9 * (1.0 + cov[i][i].abs()));
                }
            }
        }
    }

    /// A noise-free, persistently exciting regressor: the estimates converge
    /// to the true parameters (inside the box, not on its edge, where the
    /// projection holds an estimate that overshoots: a CI seed drew θ0 = min
    /// exactly), with forgetting and the covariance bound active.
    #[test]
    fn rls_converges_to_the_true_parameters(
        truth in (1.7e4f64..9.9e4, 110.0f64..615.0, -140.0f64..140.0),
        phase in 0.0f64..6.0,
    ) {
        let b = boxes();
        let true_theta = [truth.0, truth.1, 60.0, truth.2];
        let mut theta: [f64; 4] = nominal(&b);
        let mut cov: [[f64; 4]; 4] = initial_covariance(&b, &SETTINGS);
        for k in 0..3000 {
            let t = k as f64 / 300.0;
            // Three incommensurate sinusoids: the regressor spans R^3.
            let phi = [
                2e-3 * (1.3 * t + phase).sin(),
                0.1 * (3.7 * t).cos(),
                0.3 * (0.7 * t).sin(),
                -1.0,
            ];
            let y: f64 = phi.iter().zip(&true_theta).map(|(p, t)| p * t).sum();
            (theta, cov) = rls_update(&theta, &cov, &phi, y, &b, 20.0, &SETTINGS);
        }
        for (k, (t, want)) in theta.iter().zip(&true_theta).enumerate() {
            let width = b[k].max - b[k].min;
            prop_assert!((t - want).abs() <= 1e-6 * width.max(1.0), "θ{k} = {t}, want {want}");
        }
    }
}

#[test]
fn adaptation_off_changes_nothing() {
    let b = boxes();
    let theta: [f64; 4] = nominal(&b);
    let cov: [[f64; 4]; 4] = initial_covariance(&b, &AdaptationSettings::OFF);
    assert_eq!(cov, [[0.0; 4]; 4]);
    let (t, c) = rls_update(
        &theta,
        &cov,
        &[1.0, 2.0, 3.0, -1.0],
        1e4,
        &b,
        20.0,
        &AdaptationSettings::OFF,
    );
    assert_eq!(t, theta);
    assert_eq!(c, cov);
}

#[test]
fn covariance_freezes_at_the_bound_without_excitation() {
    let b = boxes();
    let mut theta: [f64; 4] = nominal(&b);
    let mut cov: [[f64; 4]; 4] = initial_covariance(&b, &SETTINGS);
    // No excitation: P grows as P/λ until the next step would exceed ρ_M.
    let mut last = trace(&cov);
    for _ in 0..1000 {
        (theta, cov) = rls_update(&theta, &cov, &[0.0; 4], 0.0, &b, 20.0, &SETTINGS);
        let tr = trace(&cov);
        assert!(tr >= last - 1e-12 && tr <= SETTINGS.covariance_bound);
        last = tr;
    }
    assert!(last > SETTINGS.covariance_bound * SETTINGS.forgetting);
    assert_eq!(theta, nominal::<f64, 4>(&b));
}
