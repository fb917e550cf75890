//! Operation counts of the Newton–Euler RNEA and Slotine–Li against the
//! spatial reference they replaced, traced → emitted, for subsea6, the
//! generic 6R fixture arms and any 12-joint shipped spec; the generic arm
//! meets issue 15's goal (≤ 650 flops).
//!
//! Print the table (docs/compiler.md):
//! `cargo test --release -p hydrac-codegen --test trace rnea_counts -- --nocapture`.

use std::path::{Path, PathBuf};

use hydrac_codegen::{Graph, Node, Op, Trace, TraceOptions};
use hydrac_core::Model;
use hydrac_core::dynamics::{self, reference};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The model of a full or dynamics-only spec.
fn model(path: &Path) -> Model {
    let outcome = hydrac_spec::dynamics::load_dynamics(path).expect("read spec");
    outcome.result.expect("valid spec").model
}

/// Flops (add, sub, mul, div, neg) and libm calls (sin/cos, sqrt) of a
/// graph's nodes.
fn flops(g: &Graph) -> (usize, usize) {
    let (mut f, mut calls) = (0, 0);
    for n in &g.nodes {
        if let Node::Op(op, _) = n {
            match op {
                Op::Add | Op::Sub | Op::Mul | Op::Div | Op::Neg => f += 1,
                Op::Sin | Op::Cos | Op::Sqrt => calls += 1,
                other => panic!("unexpected {other:?} in a dynamics function"),
            }
        }
    }
    (f, calls)
}

/// (traced flops, emitted flops, emitted libm calls) of one function.
struct Count {
    traced: usize,
    emitted: usize,
    calls: usize,
}

fn count<const N: usize>(
    f: impl Fn(&[hydrac_codegen::Expr; N], &Trace) -> Vec<hydrac_codegen::Expr>,
) -> Count {
    let t = Trace::with_options(TraceOptions::default());
    let q = t.input::<N>("q");
    let out = f(&q, &t);
    let g = t.finish(&out);
    let traced = g.traced.add + g.traced.mul + g.traced.div + g.traced.other;
    let (emitted, calls) = flops(&g);
    Count {
        traced,
        emitted,
        calls,
    }
}

/// Old and new RNEA and Slotine–Li of one model.
fn counts<const N: usize>(m: &Model<N>) -> [Count; 4] {
    let rnea_old = count(|q, t| {
        let (v, a) = (t.input::<N>("qd"), t.input::<N>("qdd"));
        reference::rnea(m, q, &v, &a).to_vec()
    });
    let rnea_new = count(|q, t| {
        let (v, a) = (t.input::<N>("qd"), t.input::<N>("qdd"));
        dynamics::rnea(m, q, &v, &a).to_vec()
    });
    let pass_old = count(|q, t| {
        let (v, w, a) = (t.input::<N>("v"), t.input::<N>("w"), t.input::<N>("a"));
        reference::passivity_rnea(m, q, &v, &w, &a).to_vec()
    });
    let pass_new = count(|q, t| {
        let (v, w, a) = (t.input::<N>("v"), t.input::<N>("w"), t.input::<N>("a"));
        dynamics::passivity_rnea(m, q, &v, &w, &a).to_vec()
    });
    [rnea_old, rnea_new, pass_old, pass_new]
}

fn row(name: &str, c: &[Count; 4]) -> String {
    let cell = |c: &Count| format!("{:>5} → {:>4} ({:>2})", c.traced, c.emitted, c.calls);
    format!(
        "| {name:<26} | {} | {} | {} | {} |",
        cell(&c[0]),
        cell(&c[1]),
        cell(&c[2]),
        cell(&c[3])
    )
}

#[test]
fn newton_euler_op_counts() {
    let fixtures = root().join("spec/tests/fixtures/urdf");
    let mut specs = vec![
        root().join("spec/manipulators/subsea6.yaml"),
        fixtures.join("generic6r_dynamics.yaml"),
        fixtures.join("generic6r_random_dynamics.yaml"),
    ];
    // A shipped spec of 12 joints, when there is one.
    let mut shipped: Vec<PathBuf> = std::fs::read_dir(root().join("spec/manipulators"))
        .expect("spec/manipulators")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
        .filter(|p| model(p).dof() == 12)
        .collect();
    shipped.sort();
    specs.extend(shipped);
    println!("flops = add + sub + mul + div + neg, traced → emitted (sin/cos/sqrt calls emitted)");
    println!(
        "| spec                       | rnea spatial          | rnea Newton–Euler     | passivity spatial     | passivity Newton–Euler |"
    );
    println!("|---|---|---|---|---|");
    for path in &specs {
        let m = model(path);
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        let c = match m.dof() {
            6 => counts(&m.to_capacity::<6>().unwrap()),
            12 => counts(&m.to_capacity::<12>().unwrap()),
            n => panic!("{name}: {n} joints"),
        };
        println!("{}", row(&name, &c));
        assert!(c[1].emitted < c[0].emitted, "{name}: rnea not leaner");
        assert!(
            c[3].emitted < c[2].emitted,
            "{name}: passivity_rnea not leaner"
        );
        if name == "generic6r_dynamics" {
            assert!(
                c[1].emitted <= 650,
                "generic 6R RNEA takes {} flops (goal ≤ 650)",
                c[1].emitted
            );
        }
    }
}
