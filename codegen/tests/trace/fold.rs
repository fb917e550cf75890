//! The optimizer's rules one at a time: constant folding and snapping,
//! identities, negation absorption, canonical operand order (CSE), DCE,
//! operation counts, the angle-addition pass, the emitter's `sincos`,
//! in-place stores and stage markers, reciprocals of constant and shared
//! divisors, and misuse of the tracing session.

use core::f64::consts::{FRAC_PI_2, PI};

use hydrac_codegen::emit::{StageMarkers, format_file, stage_comments, stage_texts};
use hydrac_codegen::{Expr, Node, Op, Trace, TraceOptions};
use hydrac_core::spatial::Mat3;
use hydrac_core::{Scalar, derivative};

fn c(v: f64) -> Expr {
    Expr::constant(v)
}

#[test]
fn multiplying_by_zero_or_one_folds() {
    let t = Trace::new();
    let [x] = t.input::<1>("x");
    assert_eq!((x * c(0.0)).as_constant(), Some(0.0));
    assert_eq!((c(0.0) * x).as_constant(), Some(0.0));
    assert_eq!(x * c(1.0), x);
    assert_eq!(c(1.0) * x, x);
    assert_eq!(x * c(-1.0), -x);
    assert_eq!((c(0.0) / x).as_constant(), Some(0.0));
    assert_eq!(x / c(1.0), x);
    assert_eq!(x / x, c(1.0));
}

#[test]
fn adding_zero_and_subtracting_fold() {
    let t = Trace::new();
    let [x, y] = t.input::<2>("x");
    assert_eq!(x + c(0.0), x);
    assert_eq!(c(0.0) + x, x);
    assert_eq!(x - c(0.0), x);
    assert_eq!(c(0.0) - x, -x);
    assert_eq!(-(-x), x);
    assert_eq!((x - x).as_constant(), Some(0.0));
    assert_eq!((x - y) + y, x);
    assert_eq!((x + y) - y, x);
    assert_eq!((x + y) - x, y);
}

#[test]
fn constant_subtrees_fold_with_libm() {
    let _t = Trace::new();
    let e = (c(2.0) * c(3.0) + c(1.0)).sqrt();
    assert_eq!(e.as_constant(), Some(libm::sqrt(7.0)));
    assert_eq!(c(0.3).sin().as_constant(), Some(libm::sin(0.3)));
    assert_eq!(
        c(0.3).atan2(c(-2.0)).as_constant(),
        Some(libm::atan2(0.3, -2.0))
    );
    assert_eq!(
        Expr::select_ge(c(1.0), c(2.0), c(5.0), c(6.0)).as_constant(),
        Some(6.0)
    );
    assert_eq!(c(-3.0).abs().as_constant(), Some(3.0));
    assert_eq!(c(-3.0).max(c(2.0)).as_constant(), Some(2.0));
}

#[test]
fn near_exact_constants_snap() {
    let _t = Trace::new();
    // cos(π/2) = 6.1e-17 in f64, sin(π) = 1.2e-16
    assert!(libm::cos(FRAC_PI_2) != 0.0);
    assert_eq!(c(FRAC_PI_2).cos().as_constant(), Some(0.0));
    assert_eq!(c(PI).sin().as_constant(), Some(0.0));
    assert_eq!(c(PI).cos().as_constant(), Some(-1.0));
    assert_eq!(c(1.0 - 2e-16).as_constant(), Some(1.0));
    assert_eq!(c(-1.0 - 4e-16).as_constant(), Some(-1.0));
    assert_eq!(c(5e-16).as_constant(), Some(0.0));
    // -0.0 is normalized; genuine small values stay.
    assert_eq!(
        c(-0.0).as_constant().map(f64::to_bits),
        Some(0.0f64.to_bits())
    );
    assert_eq!(c(1e-13).as_constant(), Some(1e-13));
    assert_eq!(c(1.0 + 1e-14).as_constant(), Some(1.0 + 1e-14));
}

#[test]
fn a_rotation_by_a_constant_right_angle_folds_to_a_permutation() {
    let t = Trace::new();
    let [x, y, z] = t.input::<3>("v");
    let r = Mat3::<Expr>::axis_angle([0.0, 0.0, 1.0], c(FRAC_PI_2));
    for (row, want) in
        r.0.iter()
            .zip([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    {
        let got: Vec<Option<f64>> = row.iter().map(|e| e.as_constant()).collect();
        assert_eq!(got, want.map(Some).to_vec());
    }
    // R·v is a pure permutation with one sign change: no operation but a negation.
    let v = r.mul_vec(&hydrac_core::spatial::Vec3::new(x, y, z));
    let g = t.finish(&v.0);
    let counts = g.counts();
    assert_eq!(counts.total(), 1, "{counts}");
    assert_eq!(g.eval(&[&[1.0, 2.0, 3.0]]), vec![-2.0, 1.0, 3.0]);
}

#[test]
fn commutative_operands_share_one_node() {
    let t = Trace::new();
    let [a, b] = t.input::<2>("x");
    assert_eq!(a * b, b * a);
    assert_eq!(a + b, b + a);
    assert_eq!(a.min(b), b.min(a));
    assert_eq!(a.max(b), b.max(a));
    assert_ne!(a - b, b - a);
    let s = a * b + b * a;
    let g = t.finish(&[s]);
    // one product, one sum
    assert_eq!(g.counts().total(), 2);
}

#[test]
fn without_cse_equal_products_stay_separate() {
    let t = Trace::with_options(TraceOptions { cse: false });
    let [a, b] = t.input::<2>("x");
    let s = a * b + b * a;
    let g = t.finish(&[s]);
    assert_eq!(g.counts().total(), 3);
}

#[test]
fn negations_are_absorbed_exactly() {
    let t = Trace::new();
    let [x, y] = t.input::<2>("x");
    let sub = x + (-y);
    let add = x - (-y);
    let prod = (-x) * y;
    let g = t.finish(&[sub, add, prod, (-x) * (-y), -(c(2.0) * x), x + c(-3.0)]);
    let ops: Vec<Option<Op>> = g
        .outputs
        .iter()
        .map(|o| match g.nodes[o.index()] {
            Node::Op(op, _) => Some(op),
            _ => None,
        })
        .collect();
    assert_eq!(
        ops,
        vec![
            Some(Op::Sub),
            Some(Op::Add),
            Some(Op::Neg),
            Some(Op::Mul),
            Some(Op::Mul),
            Some(Op::Sub)
        ]
    );
    let args: [&[f64]; 1] = [&[1.5, -0.25]];
    let (x, y) = (1.5, -0.25);
    assert_eq!(
        g.eval(&args),
        vec![
            x + (-y),
            x - (-y),
            (-x) * y,
            (-x) * (-y),
            -(2.0 * x),
            x + -3.0
        ]
    );
}

#[test]
fn dead_code_is_dropped() {
    let t = Trace::new();
    let [x, y] = t.input::<2>("x");
    let _unused = (x * y).sin() + x.exp();
    let out = x + c(1.0);
    let g = t.finish(&[out]);
    // input x, constant 1, the sum: no y, no product, no sin or exp
    assert_eq!(g.nodes.len(), 3);
    assert_eq!(g.counts().total(), 1);
    assert_eq!(g.traced.total(), 5);
}

#[test]
fn operation_counts_by_class() {
    let t = Trace::new();
    let [x, y] = t.input::<2>("x");
    let e = (x * y + x / y).sqrt() + x.sin() * y.cos() - x.abs().max(y) + x.tanh();
    let g = t.finish(&[e]);
    let k = g.counts();
    assert_eq!(
        (k.add, k.mul, k.div, k.sqrt, k.trig, k.other),
        (4, 2, 1, 1, 3, 2)
    );
    assert_eq!(k.total(), 13);
    assert_eq!(
        k.to_string(),
        "13 ops (4 add, 2 mul, 1 div, 1 sqrt, 3 trig, 2 other)"
    );
}

#[test]
fn mul_add_is_lowered_and_dual_traces_derivatives() {
    let t = Trace::new();
    let [x, y, z] = t.input::<3>("x");
    assert_eq!(x.mul_add(y, z), x * y + z);
    // d/dx (x·x·x) = 3x²
    let (v, d) = derivative(|u| u * u * u, x);
    let g = t.finish(&[v, d]);
    let out = g.eval(&[&[2.0, 0.0, 0.0]]);
    assert_eq!(out, vec![8.0, 12.0]);
}

#[test]
fn interpreted_graph_equals_f64_bit_for_bit() {
    fn f<S: Scalar>(x: S, y: S) -> S {
        let a = (x * S::from_f64(0.7) - y).cos() * x + S::select_ge(x, y, x.exp(), y.tanh());
        a / (S::one() + y * y).sqrt() + x.atan2(y).min(S::from_f64(0.5))
    }
    let t = Trace::new();
    let [x, y] = t.input::<2>("x");
    let g = t.finish(&[f(x, y)]);
    for &(a, b) in &[(0.3, -1.2), (-2.0, 0.5), (1.0, 1.0), (4.5, 3.25)] {
        assert_eq!(g.eval(&[&[a, b]])[0].to_bits(), f(a, b).to_bits());
    }
}

#[test]
#[should_panic(expected = "outside a Trace")]
fn an_expr_needs_a_trace() {
    let _ = Expr::constant(1.0);
}

#[test]
#[should_panic(expected = "earlier Trace")]
fn an_expr_of_a_finished_trace_is_refused() {
    let t = Trace::new();
    let [x] = t.input::<1>("x");
    let _ = t.finish(&[x]);
    let _t2 = Trace::new();
    let _ = x + x;
}

#[test]
#[should_panic(expected = "already active")]
fn one_trace_at_a_time() {
    let _a = Trace::new();
    let _b = Trace::new();
}

#[test]
#[should_panic(expected = "must match")]
fn input_names_cannot_clash_with_temporaries() {
    let t = Trace::new();
    let _ = t.input::<1>("t");
}

#[test]
#[should_panic(expected = "must match")]
fn input_names_cannot_end_in_a_digit() {
    let t = Trace::new();
    let _ = t.input::<12>("q1");
}

#[test]
fn shifted_angles_reuse_the_angles_trigonometry() {
    let t = Trace::new();
    let [x] = t.input::<1>("x");
    let outs = [
        (x + c(0.8)).sin(),
        (x + c(0.8)).cos(),
        x.sin(),
        (x - c(0.3)).cos(),
    ];
    let g = t.finish(&outs);
    // sin x and cos x only: the shifted calls became angle-addition products.
    assert_eq!(g.counts().trig, 2);
    for v in [-2.5, -0.1, 0.0, 0.7, 3.0] {
        let want = [
            libm::sin(v + 0.8),
            libm::cos(v + 0.8),
            libm::sin(v),
            libm::cos(v - 0.3),
        ];
        for (got, want) in g.eval(&[&[v]]).iter().zip(want) {
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON,
                "{v}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn two_shifted_angles_share_the_angles_trigonometry() {
    // Two shifted angles of x and no sin x or cos x: four calls become two.
    let t = Trace::new();
    let [x] = t.input::<1>("x");
    let outs = [
        (x + c(0.8)).sin(),
        (x + c(0.8)).cos(),
        (x - c(0.3)).sin(),
        (x - c(0.3)).cos(),
    ];
    let g = t.finish(&outs);
    assert_eq!(g.counts().trig, 2);
    for v in [-2.5, 0.0, 0.7, 3.0] {
        let want = [
            libm::sin(v + 0.8),
            libm::cos(v + 0.8),
            libm::sin(v - 0.3),
            libm::cos(v - 0.3),
        ];
        for (got, want) in g.eval(&[&[v]]).iter().zip(want) {
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON,
                "{v}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn a_shifted_angle_alone_keeps_its_call() {
    // Without sin x or cos x in the graph the rewrite would add calls.
    let t = Trace::new();
    let [x] = t.input::<1>("x");
    let g = t.finish(&[(x + c(0.8)).sin(), (x + c(0.8)).cos()]);
    assert_eq!(g.counts().trig, 2);
    assert_eq!(g.counts().add, 1);
    // Without CSE nothing is shared, so nothing is rewritten either.
    let t = Trace::with_options(TraceOptions { cse: false });
    let [x] = t.input::<1>("x");
    let g = t.finish(&[(x + c(0.8)).sin(), x.sin(), x.cos()]);
    assert_eq!(g.counts().trig, 3);
}

#[test]
fn dividing_by_a_constant_multiplies_by_its_reciprocal() {
    let t = Trace::new();
    let [x] = t.input::<1>("x");
    let q = x / c(0.02);
    let exact = x / c(-4.0);
    // A denormal reciprocal would lose digits, and one below the snapping
    // threshold (1e-15) would become 0: those divisions stay.
    let huge = x / c(1e308);
    let large = x / c(1e16);
    let g = t.finish(&[q, exact, huge, large]);
    assert_eq!(g.counts().div, 2);
    assert_eq!(g.counts().mul, 2);
    assert_eq!(g.snapped, 0);
    for v in [-3.7, 1e-9, 0.5, 123.25] {
        let got = g.eval(&[&[v]]);
        assert!((got[0] - v / 0.02).abs() <= f64::EPSILON * (v / 0.02).abs());
        assert_eq!(got[1], v / -4.0);
        assert_eq!(got[2], v / 1e308);
        assert_eq!(got[3], v / 1e16);
    }
}

#[test]
fn divisions_by_one_divisor_share_its_reciprocal() {
    let t = Trace::new();
    let [x, y, d, e] = t.input::<4>("x");
    let outs = [x / d, y / d, c(3.0) / d, x / e];
    let g = t.finish(&outs);
    // 1/d once (three quotients become products), x/e alone stays a division.
    assert_eq!(g.counts().div, 2);
    assert_eq!(g.counts().mul, 3);
    for [xv, yv, dv, ev] in [[1.5, -2.0, 0.3, 7.0], [1e3, 4e-3, -9.5, 0.125]] {
        let got = g.eval(&[&[xv, yv, dv, ev]]);
        let want = [xv / dv, yv / dv, 3.0 / dv, xv / ev];
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() <= 2.0 * f64::EPSILON * w.abs(), "{g} vs {w}");
        }
        assert_eq!(got[3], want[3]);
    }
    // A lone division keeps its one operation.
    let t = Trace::new();
    let [x, d] = t.input::<2>("x");
    let g = t.finish(&[x / d]);
    assert_eq!((g.counts().div, g.counts().mul), (1, 0));
}

#[test]
fn sin_and_cos_of_one_angle_are_emitted_as_one_sincos() {
    let t = Trace::new();
    let [x, y] = t.input::<2>("x");
    let g = t.finish(&[x.sin() * y, x.cos(), y.sin()]);
    let text = hydrac_codegen::emit::body_with(&g, |outs| quote::quote!([#(#outs),*])).to_string();
    let text: String = text.split_whitespace().collect();
    assert_eq!(text.matches("libm::sincos(x0)").count(), 1, "{text}");
    assert_eq!(text.matches("libm::sin(x1)").count(), 1, "{text}");
    assert!(!text.contains("libm::cos("), "{text}");
}

#[test]
fn outputs_are_stored_into_their_places_right_after_their_let() {
    let t = Trace::new();
    let [x, y] = t.input::<2>("x");
    let p = x * y;
    let g = t.finish(&[p + x, x, p]);
    let places = [
        quote::quote!(out.a),
        quote::quote!(out.b),
        quote::quote!(out.c[0]),
    ];
    let text = hydrac_codegen::emit::body_into(&g, &places, StageMarkers::Omit).to_string();
    let text: String = text.split_whitespace().collect();
    // Inputs first; each computed value stored right after its definition.
    assert!(
        text.ends_with("out.b=x0;lett0=x0*x1;out.c[0]=t0;lett1=x0+t0;out.a=t1;"),
        "{text}"
    );
}

#[test]
fn cos_before_sin_is_one_sincos_too() {
    let t = Trace::new();
    let [x] = t.input::<1>("x");
    let g = t.finish(&[x.cos(), x.sin() * c(3.0)]);
    let text = hydrac_codegen::emit::body_with(&g, |outs| quote::quote!([#(#outs),*])).to_string();
    let text: String = text.split_whitespace().collect();
    // The cos node comes first; the tuple still binds (sin, cos).
    assert!(text.contains("let(t1,t0)=libm::sincos(x0);"), "{text}");
    for v in [-1.0, 0.4, 2.0] {
        let out = g.eval(&[&[v]]);
        assert_eq!((out[0], out[1]), (libm::cos(v), 3.0 * libm::sin(v)));
    }
}

#[test]
fn an_angle_subtracted_from_a_constant_is_not_shifted() {
    // c − x is not x ± c: sin(c − x) keeps its call even beside sin x.
    let t = Trace::new();
    let [x] = t.input::<1>("x");
    let g = t.finish(&[(c(0.8) - x).sin(), (c(0.8) - x).cos(), x.sin(), x.cos()]);
    assert_eq!(g.counts().trig, 4);
    let out = g.eval(&[&[0.3]]);
    assert_eq!(out[0], libm::sin(0.8 - 0.3));
}

#[test]
fn stage_markers_land_at_each_stages_first_statement_in_order() {
    let t = Trace::new();
    let [x, y] = t.input::<2>("x");
    Expr::begin_stage("1: products", None);
    let p = x * y;
    // A stage whose only value is shared with an earlier one gets no marker.
    Expr::begin_stage("2: nothing new", None);
    let shared = y * x;
    Expr::begin_stage("3: per joint", Some(4));
    let q = p + x;
    Expr::begin_stage("4: constants only", None);
    let k = c(2.0) * c(3.0);
    Expr::begin_stage("5: scaled", None);
    let g = t.finish(&[q * k, shared]);
    let places = [quote::quote!(out.a), quote::quote!(out.b)];
    let body = hydrac_codegen::emit::body_into(&g, &places, StageMarkers::Comments);
    let file = quote::quote!(fn f(x: &[f64; 2], out: &mut O) { #body });
    let code = stage_comments(&format_file(file), &stage_texts(&g));
    let lines: Vec<&str> = code.lines().map(str::trim).collect();
    let at = |needle: &str| lines.iter().position(|l| l.starts_with(needle));
    let first = at("// Stage 1: products").expect("stage 1 marked");
    let third = at("// Stage 3 [joint 4]: per joint").expect("stage 3 marked");
    assert!(lines[first + 1].starts_with("let t0 = x0 * x1;"), "{code}");
    assert!(lines[third + 1].starts_with("let t1 = x0 + t0;"), "{code}");
    let fifth = at("// Stage 5: scaled").expect("stage 5 marked");
    assert!(lines[fifth + 1].starts_with("let t2 = 6.0 * t1;"), "{code}");
    assert!(first < third && third < fifth, "{code}");
    assert!(
        at("// Stage 2").is_none() && at("// Stage 4").is_none(),
        "{code}"
    );
    assert!(!code.contains("hydrac_stage_marker"), "{code}");
    // Without markers the tokens are the same statements.
    let plain = hydrac_codegen::emit::body_into(&g, &places, StageMarkers::Omit).to_string();
    assert!(!plain.contains("hydrac_stage_marker"), "{plain}");
}
