//! Filter banks: which traced filter updates `find_filter_banks` turns into
//! one `ramp_step_bank` loop, and that the loop computes exactly what the
//! traced graph computes.

use hydrac_codegen::banks::find_filter_banks;
use hydrac_codegen::emit::{StageMarkers, body_into_with};
use hydrac_codegen::{Expr, Graph, Trace};
use hydrac_core::arc::filter::{FilterState, SecondOrderFilter, ramp_step, ramp_step_bank};
use proc_macro2::TokenStream;

/// The next state's place of a previous state's (`out.state.f` → `state.f`).
fn prev_of(p: &str) -> Option<String> {
    p.strip_prefix("out.").map(str::to_string)
}

/// Traces one period of the filter array `f` (`rows × cols`, `cols == 0`:
/// 1-D of `rows`), element `[i][j]` with coefficients `k(i, j)` and the new
/// input `u = 2·state.f[i][j].input + w[i][j]`; the outputs and their
/// places, in store order (`input` first, as the controller stores it).
fn trace_filters(
    rows: usize,
    cols: usize,
    k: &dyn Fn(usize, usize) -> [f64; 8],
) -> (Graph, Vec<String>) {
    trace_filters_fed(rows, cols, k, &|_, _, _, u| u)
}

/// Element `[i][j]`'s input from the new states traced before it and `u`.
type Feed = dyn Fn(usize, usize, &[FilterState<Expr>], Expr) -> Expr;

/// [`trace_filters`] with element `[i][j]`'s input replaced by
/// `feed(i, j, the new states traced so far, u)`.
fn trace_filters_fed(
    rows: usize,
    cols: usize,
    k: &dyn Fn(usize, usize) -> [f64; 8],
    feed: &Feed,
) -> (Graph, Vec<String>) {
    let t = Trace::new();
    let mut outputs: Vec<Expr> = Vec::new();
    let mut places = Vec::new();
    let mut done = Vec::new();
    for i in 0..rows {
        for j in 0..cols.max(1) {
            let ix = if cols == 0 {
                format!("[{i}]")
            } else {
                format!("[{i}][{j}]")
            };
            let s = FilterState {
                value: t.place(&format!("state.f{ix}.value")),
                rate: t.place(&format!("state.f{ix}.rate")),
                input: t.place(&format!("state.f{ix}.input")),
            };
            let u = Expr::constant(2.0) * s.input + t.place(&format!("w{ix}"));
            let u = feed(i, j, &done, u);
            let next = ramp_step(&k(i, j), &s, u);
            done.push(next);
            for (field, e) in [
                ("input", next.input),
                ("value", next.value),
                ("rate", next.rate),
            ] {
                outputs.push(e);
                places.push(format!("out.state.f{ix}.{field}"));
            }
        }
    }
    (t.finish(&outputs), places)
}

fn filter_k(omega: f64) -> [f64; 8] {
    SecondOrderFilter::new(omega, 1.0, 0.002).ramp_coefficients()
}

#[test]
fn a_filter_array_with_one_set_of_coefficients_is_one_bank() {
    let k = filter_k(40.0);
    let (graph, places) = trace_filters(5, 0, &|_, _| k);
    let banks = find_filter_banks(&graph, &places, &prev_of);
    assert_eq!(banks.len(), 1, "{banks:?}");
    assert_eq!(banks[0].coefficients, k);
    // Every element's value and rate, none of its inputs.
    assert_eq!(banks[0].roots.len(), 10);
    assert!(banks[0].roots.iter().all(|(_, p)| !p.ends_with(".input")));
    assert_eq!(banks[0].inputs.len(), 5);
    let call = banks[0].call().to_string();
    assert!(call.contains("ramp_step_bank"), "{call}");
    assert!(
        call.contains("& state . f") && call.contains("& mut out . state . f"),
        "{call}"
    );
}

#[test]
fn rows_of_a_2d_array_with_their_own_coefficients_are_banks_of_their_own() {
    // Row 1 is filtered at another frequency: no whole-array bank, one per row.
    let (graph, places) = trace_filters(3, 4, &|i, _| filter_k(if i == 1 { 25.0 } else { 40.0 }));
    let banks = find_filter_banks(&graph, &places, &prev_of);
    assert_eq!(banks.len(), 3, "{banks:?}");
    for (row, b) in banks.iter().enumerate() {
        let omega = if row == 1 { 25.0 } else { 40.0 };
        assert_eq!(b.coefficients, filter_k(omega), "row {row}");
        assert_eq!(b.roots.len(), 8);
        assert!(
            b.roots
                .iter()
                .all(|(_, p)| p.starts_with(&format!("out.state.f[{row}]["))),
            "row {row}: {:?}",
            b.roots
        );
        let call = b.call().to_string().replace(' ', "");
        assert!(call.contains(&format!("&mutout.state.f[{row}]")), "{call}");
    }
    // A whole 2-D array is passed flattened.
    let (graph, places) = trace_filters(3, 4, &|_, _| filter_k(40.0));
    let banks = find_filter_banks(&graph, &places, &prev_of);
    assert_eq!(banks.len(), 1);
    assert!(banks[0].call().to_string().contains("as_flattened_mut"));
}

#[test]
fn a_1d_array_whose_elements_differ_stays_unrolled() {
    let (graph, places) = trace_filters(4, 0, &|i, _| filter_k(40.0 + i as f64));
    assert!(find_filter_banks(&graph, &places, &prev_of).is_empty());
}

#[test]
fn an_update_of_another_shape_is_not_a_bank() {
    // `u − u₋` is formed (as the banked shape forms it) but enters the
    // value and the rate without the `k₂·u₋` term.
    let t = Trace::new();
    let mut outputs = Vec::new();
    let mut places = Vec::new();
    let c = Expr::constant;
    for i in 0..3 {
        let x = t.place(&format!("state.f[{i}].value"));
        let xd = t.place(&format!("state.f[{i}].rate"));
        let prev_u = t.place(&format!("state.f[{i}].input"));
        let u = c(2.0) * prev_u + t.place(&format!("w[{i}]"));
        let du = u - prev_u;
        for (field, e) in [
            ("input", u),
            ("value", (c(0.9) * x + c(0.002) * xd) + c(0.01) * du),
            ("rate", (c(-3.0) * x + c(0.8) * xd) + c(0.5) * du),
        ] {
            outputs.push(e);
            places.push(format!("out.state.f[{i}].{field}"));
        }
    }
    let graph = t.finish(&outputs);
    assert!(find_filter_banks(&graph, &places, &prev_of).is_empty());
}

#[test]
fn the_bank_loop_computes_the_traced_graph_bit_for_bit() {
    let (graph, places) = trace_filters(6, 0, &|_, _| filter_k(40.0));
    let banks = find_filter_banks(&graph, &places, &prev_of);
    assert_eq!(banks.len(), 1);
    // The coefficients as the bank found them in the graph (the emitted
    // literals), not as traced.
    let k = banks[0].coefficients;
    // Inputs in declaration order: per element value, rate, input, w.
    let prev: Vec<FilterState<f64>> = (0..6)
        .map(|i| FilterState {
            value: 0.3 + 0.17 * i as f64,
            rate: -1.1 + 0.9 * i as f64,
            input: 0.05 * i as f64 - 0.2,
        })
        .collect();
    let w: Vec<f64> = (0..6).map(|i| 0.013 * (i * i) as f64 - 0.04).collect();
    let mut args = Vec::new();
    for (p, &w) in prev.iter().zip(&w) {
        args.extend([p.value, p.rate, p.input, w]);
    }
    let arg_slices: Vec<&[f64]> = args.chunks(1).collect();
    let traced = graph.eval(&arg_slices);
    let mut next: Vec<FilterState<f64>> = prev
        .iter()
        .zip(&w)
        .map(|(p, &w)| FilterState {
            value: 0.0,
            rate: 0.0,
            input: 2.0 * p.input + w,
        })
        .collect();
    ramp_step_bank(&k, &prev, &mut next);
    for (i, n) in next.iter().enumerate() {
        for (j, got) in [n.input, n.value, n.rate].into_iter().enumerate() {
            assert_eq!(
                got.to_bits(),
                traced[3 * i + j].to_bits(),
                "{}",
                places[3 * i + j]
            );
        }
    }
}

#[test]
fn a_cascade_within_one_array_is_not_a_bank() {
    // Column 1 of each row filters column 0's new value (a second stage):
    // the loop would read column 1's input before column 0 is updated.
    let (graph, places) = trace_filters_fed(3, 2, &|_, _| filter_k(40.0), &|_, j, done, u| {
        if j == 1 {
            done.last().expect("column 0 first").value
        } else {
            u
        }
    });
    assert!(find_filter_banks(&graph, &places, &prev_of).is_empty());
}

#[test]
fn the_call_comes_after_the_last_computed_input_is_stored() {
    // Element 0's input is an operation; element 1's a constant the trace
    // creates after it (constants are numbered when first used).
    let (graph, places) = trace_filters_fed(2, 0, &|_, _| filter_k(40.0), &|i, _, _, u| {
        if i == 1 { Expr::constant(3.5) } else { u }
    });
    let banks = find_filter_banks(&graph, &places, &prev_of);
    assert_eq!(banks.len(), 1, "{banks:?}");
    let tokens: Vec<TokenStream> = places.iter().map(|p| p.parse().unwrap()).collect();
    let body = body_into_with(&graph, &tokens, StageMarkers::Omit, &banks)
        .to_string()
        .replace(' ', "");
    let store = body
        .find("out.state.f[0].input=")
        .expect("element 0's input stored");
    let call = body.find("ramp_step_bank(").expect("the bank called");
    assert!(store < call, "{body}");
    // The banked values are not computed unrolled.
    assert!(!body.contains("out.state.f[0].value="), "{body}");
}
