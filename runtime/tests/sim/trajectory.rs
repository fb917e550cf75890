//! Trajectories: analytic derivatives against finite differences, limits,
//! continuity, ramp-in, splines.

use hydrac_runtime::trajectory::{
    CubicSpline, JointTrajectory, Piece, Piecewise, SmoothMove, read_csv_samples,
};
use proptest::prelude::*;

/// Largest |derivative k| (k = 0..4) sampled over [t0, t1].
fn peaks(tr: &JointTrajectory, t0: f64, t1: f64) -> [f64; 4] {
    let mut m = [0.0f64; 4];
    for i in 0..=4000 {
        let s = tr.eval(t0 + (t1 - t0) * i as f64 / 4000.0);
        for k in 0..4 {
            m[k] = m[k].max(s[k].abs());
        }
    }
    m
}

/// Checks q̇, q̈, q⃛ against central differences (step `h`) of q, q̇, q̈ at
/// `t`, unless a breakpoint (where the next-higher derivative jumps) is within
/// 2h. The tolerance is relative to the derivative's peak nearby.
fn check_derivatives(tr: &JointTrajectory, t: f64, h: f64) -> Result<(), TestCaseError> {
    let near_break = tr
        .breakpoints(t + 1.0)
        .iter()
        .any(|b| (b - t).abs() < 2.0 * h);
    prop_assume!(!near_break);
    let scale = peaks(tr, t - 1.0, t + 1.0);
    let (lo, mid, hi) = (tr.eval(t - h), tr.eval(t), tr.eval(t + h));
    for k in 0..3 {
        let fd = (hi[k] - lo[k]) / (2.0 * h);
        prop_assert!(
            (fd - mid[k + 1]).abs() <= 1e-6 * (1.0 + scale[k + 1]),
            "t = {t}: d/dt of derivative {k} is {fd} by differences, {} analytic",
            mid[k + 1]
        );
    }
    Ok(())
}

/// A difference step well below the ramp time of a move.
fn step_for(from: f64, to: f64, v: f64, a: f64) -> f64 {
    1e-5 * SmoothMove::new(from, to, v, a).unwrap().ramp.min(1.0)
}

fn moves() -> impl Strategy<Value = (f64, f64, f64, f64, f64)> {
    (
        -1.5f64..1.5,
        -1.5f64..1.5,
        0.05f64..2.0,
        0.05f64..5.0,
        0.0f64..2.0,
    )
        .prop_filter("a real move", |(a, b, ..)| (a - b).abs() > 1e-3)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn point_to_point_derivatives_are_exact((from, to, v, a, dwell) in moves(), t in 0.0f64..40.0) {
        let tr = JointTrajectory::point_to_point(from, to, v, a, dwell).unwrap();
        check_derivatives(&tr, t, step_for(from, to, v, a))?;
    }

    #[test]
    fn sine_derivatives_are_exact(
        c in -1.0f64..1.0, amp in 0.0f64..1.0, w in 0.1f64..8.0,
        phase in -3.2f64..3.2, ramp in 0.0f64..5.0, t in -1.0f64..20.0,
    ) {
        let tr = JointTrajectory::sine(c, amp, w, phase, ramp).unwrap();
        let h = 1e-4 * (1.0 / w).min(if ramp > 0.0 { ramp } else { 1.0 }).min(1.0);
        check_derivatives(&tr, t, h)?;
    }

    #[test]
    fn segment_derivatives_are_exact(
        start in -1.0f64..1.0,
        steps in prop::collection::vec((-1.0f64..1.0, 0.1f64..1.0, 0.2f64..3.0, 0.0f64..1.0), 1..6),
        t in 0.0f64..30.0,
    ) {
        let tr = segments(start, &steps);
        let mut at = start;
        let mut h = 1e-5f64;
        for s in &steps {
            if (s.0 - at).abs() > 0.0 {
                h = h.min(step_for(at, s.0, s.1, s.2));
            }
            at = s.0;
        }
        check_derivatives(&tr, t, h)?;
    }

    #[test]
    fn spline_derivatives_are_exact(
        knots in prop::collection::vec((0.05f64..1.0, -1.0f64..1.0), 2..12),
        frac in 0.0f64..1.0,
    ) {
        let (t, q) = samples(&knots);
        let end = *t.last().unwrap();
        let tr = JointTrajectory::Spline(CubicSpline::natural(t, q).unwrap());
        check_derivatives(&tr, frac * end, 1e-5)?;
    }

    /// Sampled peaks never exceed the limits, and the profile is not needlessly
    /// slow: it reaches `a_max`, and `v_max` when the distance allows it.
    #[test]
    fn point_to_point_respects_and_reaches_the_limits((from, to, v, a, dwell) in moves()) {
        let tr = JointTrajectory::point_to_point(from, to, v, a, dwell).unwrap();
        let JointTrajectory::Piecewise(p) = &tr else { unreachable!() };
        // Sample the whole period, and each velocity ramp densely.
        let n = 20_000;
        let mut times: Vec<f64> = (0..=n).map(|i| p.period() * i as f64 / n as f64).collect();
        let mut t0 = 0.0;
        for piece in p.pieces() {
            let d = match piece {
                Piece::Dwell { duration, .. } => *duration,
                Piece::Move(m) => {
                    for start in [t0, t0 + m.ramp + m.cruise] {
                        times.extend((0..=2000).map(|i| start + m.ramp * i as f64 / 2000.0));
                    }
                    m.duration()
                }
            };
            t0 += d;
        }
        let (mut vpk, mut apk) = (0.0f64, 0.0f64);
        for t in times {
            let s = tr.eval(t);
            vpk = vpk.max(s[1].abs());
            apk = apk.max(s[2].abs());
            prop_assert!(s[0] >= from.min(to) - 1e-12 && s[0] <= from.max(to) + 1e-12, "overshoot {s:?}");
        }
        prop_assert!(vpk <= v * (1.0 + 1e-9), "peak speed {vpk} > v_max {v}");
        prop_assert!(apk <= a * (1.0 + 1e-9), "peak acceleration {apk} > a_max {a}");
        let reachable = v.min((a * (to - from).abs() / 1.875).sqrt());
        prop_assert!(vpk >= reachable * (1.0 - 1e-6), "peak speed {vpk}, could reach {reachable}");
        prop_assert!(apk >= a * (1.0 - 1e-3), "peak acceleration {apk}, a_max {a}");
    }

    /// Position, velocity, acceleration and jerk are continuous across every
    /// breakpoint of moves and segments.
    #[test]
    fn segments_are_continuous_to_jerk(
        start in -1.0f64..1.0,
        steps in prop::collection::vec((-1.0f64..1.0, 0.1f64..1.0, 0.2f64..3.0, 0.0f64..1.0), 1..6),
    ) {
        let tr = segments(start, &steps);
        let breaks = tr.breakpoints(1e3);
        let scale = peaks(&tr, 0.0, *breaks.last().unwrap());
        let eps = 1e-11;
        for b in breaks {
            let (l, r) = (tr.eval(b - eps), tr.eval(b + eps));
            for k in 0..4 {
                prop_assert!(
                    (l[k] - r[k]).abs() < 1e-6 * (1.0 + scale[k]),
                    "derivative {k} jumps at t = {b}: {l:?} vs {r:?}"
                );
            }
        }
        // After the last step the joint rests at the last target.
        let last = steps.last().unwrap().0;
        prop_assert_eq!(tr.eval(1e4), [last, 0.0, 0.0, 0.0]);
    }

    /// The spline passes through every sample, is C² at the knots and has zero
    /// curvature at both ends (natural).
    #[test]
    fn spline_interpolates_and_is_c2(knots in prop::collection::vec((0.05f64..1.0, -1.0f64..1.0), 3..12)) {
        let (t, q) = samples(&knots);
        let s = CubicSpline::natural(t.clone(), q.clone()).unwrap();
        let tr = JointTrajectory::Spline(s);
        for (ti, qi) in t.iter().zip(&q) {
            prop_assert!((tr.eval(*ti)[0] - qi).abs() < 1e-12, "misses ({ti}, {qi})");
        }
        let scale = peaks(&tr, t[0], t[t.len() - 1]);
        let eps = 1e-11;
        for ti in &t[1..t.len() - 1] {
            let (l, r) = (tr.eval(ti - eps), tr.eval(ti + eps));
            for k in 0..3 {
                prop_assert!(
                    (l[k] - r[k]).abs() < 1e-6 * (1.0 + scale[k]),
                    "derivative {k} jumps at knot {ti}: {l:?} {r:?}"
                );
            }
            // The jerk does jump at a knot (piecewise-cubic), by design.
        }
        prop_assert!(tr.eval(t[0] + eps)[2].abs() < 1e-6 * (1.0 + scale[2]));
        prop_assert!(tr.eval(t[t.len() - 1] - eps)[2].abs() < 1e-6 * (1.0 + scale[2]));
    }
}

fn samples(knots: &[(f64, f64)]) -> (Vec<f64>, Vec<f64>) {
    let mut t = Vec::new();
    let mut acc = 0.0;
    for (dt, _) in knots {
        t.push(acc);
        acc += dt;
    }
    (t, knots.iter().map(|k| k.1).collect())
}

fn segments(start: f64, steps: &[(f64, f64, f64, f64)]) -> JointTrajectory {
    let mut at = start;
    let mut pieces = Vec::new();
    for &(to, v, a, dwell) in steps {
        pieces.push(Piece::Move(SmoothMove::new(at, to, v, a).unwrap()));
        pieces.push(Piece::Dwell {
            at: to,
            duration: dwell,
        });
        at = to;
    }
    JointTrajectory::Piecewise(Piecewise::new(start, pieces, false))
}

#[test]
fn point_to_point_runs_dwell_move_dwell_move() {
    // rig4 set1 swing.
    let tr = JointTrajectory::point_to_point(0.2, 0.81, 0.43, 0.6, 1.5).unwrap();
    let m = SmoothMove::new(0.2, 0.81, 0.43, 0.6).unwrap();
    let t_move = m.duration();
    // T_a = 1.875·0.43/0.6, T_c = 0.61/0.43 − T_a.
    assert!(
        (t_move - (2.0 * 1.34375 + (0.61 / 0.43 - 1.34375))).abs() < 1e-12,
        "{t_move}"
    );
    assert_eq!(tr.eval(0.0), [0.2, 0.0, 0.0, 0.0]);
    assert_eq!(tr.eval(1.5), [0.2, 0.0, 0.0, 0.0]);
    let there = tr.eval(1.5 + t_move + 0.75);
    assert!(
        (there[0] - 0.81).abs() < 1e-15 && there[1] == 0.0,
        "{there:?}"
    );
    let halfway_back = tr.eval(3.0 + 1.5 * t_move);
    assert!((halfway_back[0] - 0.505).abs() < 1e-12 && (halfway_back[1] + 0.43).abs() < 1e-12);
    let period = 3.0 + 2.0 * t_move;
    for t in [0.3, 2.0, 4.1, 7.7] {
        let (a, b) = (tr.eval(t), tr.eval(t + 3.0 * period));
        for k in 0..4 {
            assert!(
                (a[k] - b[k]).abs() < 1e-9,
                "not periodic at {t}: {a:?} {b:?}"
            );
        }
    }
    // Peak jerk (10/√3)·v_p/T_a² = 3.079·a_max/T_a at u = (3 − √3)/6 of the ramp.
    let u = (3.0 - 3f64.sqrt()) / 6.0;
    let j = tr.eval(1.5 + u * 1.34375)[3];
    assert!((j - 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) * 0.43 / 1.34375f64.powi(2)).abs() < 1e-12);
    assert!(
        (j - 10.0 / 3f64.sqrt() * 0.43 / 1.34375f64.powi(2)).abs() < 1e-12,
        "{j}"
    );
    assert!((j - 3.0792 * 0.6 / 1.34375).abs() < 1e-4, "{j}");
}

#[test]
fn sine_ramp_in_starts_at_rest_and_ends_on_the_pure_sine() {
    // rig4 set2 arm: −1.15 rad + 10°·sin(1.2t + 90°), 3 s ramp.
    let (c, a, w, ph, r) = (-1.15, 10f64.to_radians(), 1.2, 90f64.to_radians(), 3.0);
    let tr = JointTrajectory::sine(c, a, w, ph, r).unwrap();
    assert_eq!(tr.eval(0.0), [c, 0.0, 0.0, 0.0]);
    assert_eq!(tr.eval(-0.5), [c, 0.0, 0.0, 0.0]);
    // Fourth-order contact: after 1 ms the motion has hardly begun.
    let early = tr.eval(1e-3);
    assert!(
        (early[0] - c).abs() < 1e-12
            && early[1].abs() < 1e-9
            && early[2].abs() < 1e-6
            && early[3].abs() < 5e-3
    );
    for t in [3.0, 4.2, 11.0, 19.9] {
        let s = tr.eval(t);
        let (sin, cos) = (w * t + ph).sin_cos();
        let pure = [
            c + a * sin,
            a * w * cos,
            -a * w * w * sin,
            -a * w * w * w * cos,
        ];
        for k in 0..4 {
            assert!((s[k] - pure[k]).abs() < 1e-12, "t = {t}: {s:?} vs {pure:?}");
        }
    }
    // The ramp never overshoots the amplitude.
    for i in 0..3000 {
        let q = tr.eval(i as f64 * 1e-3)[0];
        assert!((q - c).abs() <= a + 1e-15);
    }
}

#[test]
fn sine_without_ramp_is_the_pure_sine() {
    let tr = JointTrajectory::sine(0.5, 0.2, 1.5, 0.0, 0.0).unwrap();
    let s = tr.eval(1.0);
    assert!((s[0] - (0.5 + 0.2 * 1.5f64.sin())).abs() < 1e-15);
    assert!((s[1] - 0.3 * 1.5f64.cos()).abs() < 1e-15);
}

#[test]
fn spline_of_a_line_is_the_line() {
    let t: Vec<f64> = vec![0.0, 0.3, 1.0, 1.1, 2.5];
    let q: Vec<f64> = t.iter().map(|t| 0.1 + 0.4 * t).collect();
    let tr = JointTrajectory::Spline(CubicSpline::natural(t, q).unwrap());
    for t in [0.01, 0.5, 1.05, 2.2] {
        let s = tr.eval(t);
        assert!(
            (s[0] - (0.1 + 0.4 * t)).abs() < 1e-14 && (s[1] - 0.4).abs() < 1e-13,
            "{s:?}"
        );
        assert!(s[2].abs() < 1e-12 && s[3].abs() < 1e-10, "{s:?}");
    }
    // Outside the samples it holds the end samples at rest.
    assert_eq!(tr.eval(-1.0), [0.1, 0.0, 0.0, 0.0]);
    assert_eq!(tr.eval(9.0), [0.1 + 0.4 * 2.5, 0.0, 0.0, 0.0]);
}

#[test]
fn spline_of_dense_sine_samples_recovers_its_derivatives() {
    let t: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
    let q: Vec<f64> = t.iter().map(|t| t.sin()).collect();
    let tr = JointTrajectory::Spline(CubicSpline::natural(t, q).unwrap());
    for t in [2.025, 4.0, 6.51, 8.0] {
        let s = tr.eval(t);
        assert!((s[0] - t.sin()).abs() < 1e-6, "{t}: {s:?}");
        assert!((s[1] - t.cos()).abs() < 1e-4, "{t}: {s:?}");
        assert!((s[2] + t.sin()).abs() < 2e-3, "{t}: {s:?}");
    }
}

#[test]
fn csv_samples_are_read_like_the_checker_reads_them() {
    let text = "# recorded\nt, q1 ,q2\n0,0.1,5\n\n0.5,0.2,6\n1.0,0.25,7\n";
    let (t, q) = read_csv_samples(text, "t", "q1").unwrap();
    assert_eq!(t, vec![0.0, 0.5, 1.0]);
    assert_eq!(q, vec![0.1, 0.2, 0.25]);
    let e = read_csv_samples(text, "t", "q3").unwrap_err();
    assert!(e.contains("no column `q3`") && e.contains("q1, q2"), "{e}");
    let e = read_csv_samples("t,q\n0,1\n1,x\n", "t", "q").unwrap_err();
    assert!(e.contains("line 3"), "{e}");
    let e = CubicSpline::natural(vec![0.0, 1.0, 1.0], vec![0.0; 3]).unwrap_err();
    assert!(e.contains("sample 3"), "{e}");
}

#[test]
fn bad_parameters_are_errors_not_nans() {
    assert!(SmoothMove::new(0.0, 1.0, 0.0, 1.0).is_err());
    assert!(SmoothMove::new(0.0, 1.0, 1.0, -1.0).is_err());
    assert!(SmoothMove::new(0.0, f64::NAN, 1.0, 1.0).is_err());
    assert!(JointTrajectory::point_to_point(0.0, 1.0, 1.0, 1.0, -1.0).is_err());
    assert!(JointTrajectory::sine(0.0, 1.0, 1.0, 0.0, f64::INFINITY).is_err());
    // A zero-length move is fine: it holds.
    let tr = JointTrajectory::point_to_point(0.3, 0.3, 1.0, 1.0, 0.0).unwrap();
    assert_eq!(tr.eval(5.0), [0.3, 0.0, 0.0, 0.0]);
}
