//! The YAML front end, measured: serde-saphyr (hydrac's choice) against
//! yaml_serde on the same document, and each phase of `hydrac check`.
//! Ratios are against the serde-saphyr generic parse in the same run.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const RIG4: &str = include_str!("../manipulators/rig4.yaml");

fn parsers(c: &mut Criterion) {
    let mut g = c.benchmark_group("yaml_to_generic_value/rig4");
    g.bench_function("serde_saphyr", |b| {
        b.iter(|| serde_saphyr::from_str::<serde_json::Value>(black_box(RIG4)).map(|_| ()))
    });
    g.bench_function("yaml_serde", |b| {
        b.iter(|| yaml_serde::from_str::<yaml_serde::Value>(black_box(RIG4)).map(|_| ()))
    });
    g.finish();

    let mut g = c.benchmark_group("check_phases/rig4");
    g.bench_function("located_tree", |b| {
        b.iter(|| hydrac_spec::node::parse_tree(black_box(RIG4), "rig4.yaml").map(|_| ()))
    });
    g.bench_function("parse_structural_and_typed", |b| {
        b.iter(|| hydrac_spec::parse("rig4.yaml", black_box(RIG4)).map(|_| ()))
    });
    let reader = hydrac_spec::DirReader(std::path::Path::new("manipulators"));
    g.bench_function("check_full", |b| {
        b.iter(|| {
            hydrac_spec::check("rig4.yaml", black_box(RIG4), &reader)
                .result
                .map(|_| ())
        })
    });
    g.finish();
}

criterion_group!(benches, parsers);
criterion_main!(benches);
