//! The traced graphs of every shipped spec, evaluated by the graph
//! interpreter, agree with the direct engine (hydrac-core over `f64`), and
//! the optimizer meets the operation-count goal.

use hydrac_codegen::krate::trace_all;
use hydrac_codegen::{ModelFunction, TracedFunction};
use hydrac_core::dynamics::{gravity, mass_matrix, passivity_rnea, rnea};
use hydrac_core::{MAX_DOF, Model};

const SPECS: [&str; 4] = ["planar2", "rig4", "subsea6", "dual12"];

fn model(name: &str) -> Model {
    let path = format!(
        "{}/../spec/manipulators/{name}.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    let outcome = hydrac_spec::load(std::path::Path::new(&path)).expect("read spec");
    let checked = outcome.result.expect("shipped spec is valid");
    hydrac_spec::model::model_from_checked(&checked).expect("model")
}

/// splitmix64: a tiny deterministic generator, enough for test inputs.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

fn direct(m: &Model, f: ModelFunction, x: &[[f64; MAX_DOF]; 4]) -> Vec<f64> {
    let n = m.dof();
    let [q, a, b, c] = x;
    match f {
        ModelFunction::Rnea => rnea(m, q, a, b)[..n].to_vec(),
        ModelFunction::PassivityRnea => passivity_rnea(m, q, a, b, c)[..n].to_vec(),
        ModelFunction::MassMatrix => mass_matrix(m, q)[..n]
            .iter()
            .flat_map(|r| r[..n].to_vec())
            .collect(),
        ModelFunction::Gravity => gravity(m, q)[..n].to_vec(),
        ModelFunction::CylinderLengths => m.cylinder_lengths(q)[..n].to_vec(),
        ModelFunction::CylinderJacobians => m.cylinder_jacobians(q)[..n].to_vec(),
    }
}

/// Largest `|g − d| / max(|d|, 1e-300)` over the entries whose magnitude is
/// not below 1e-9 of the result's largest, and the largest normwise error
/// `|g − d| / max_j |d_j|` over all entries.
fn errors(g: &[f64], d: &[f64]) -> (f64, f64) {
    let scale = d.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    let mut elem: f64 = 0.0;
    let mut norm: f64 = 0.0;
    for (x, y) in g.iter().zip(d) {
        let e = (x - y).abs();
        if y.abs() >= 1e-9 * scale {
            elem = elem.max(e / y.abs().max(1e-300));
        }
        if scale > 0.0 {
            norm = norm.max(e / scale);
        }
    }
    (elem, norm)
}

#[test]
fn interpreted_graphs_match_the_direct_engine() {
    for name in SPECS {
        let m = model(name);
        let fns: Vec<TracedFunction> = trace_all(&m).expect("trace");
        let mut rng = Rng(0x5eed ^ name.len() as u64);
        for f in &fns {
            let (mut worst_elem, mut worst_norm) = (0.0_f64, 0.0_f64);
            for _ in 0..500 {
                let mut x = [[0.0; MAX_DOF]; 4];
                for (i, j) in m.joints().iter().enumerate() {
                    let [lo, hi] = j.limits;
                    x[0][i] = rng.uniform(lo, hi);
                    for v in &mut x[1..] {
                        v[i] = rng.uniform(-2.0, 2.0);
                    }
                }
                let args: Vec<&[f64]> = (0..f.graph.args.len()).map(|k| &x[k][..]).collect();
                let g = f.graph.eval(&args);
                let d = direct(&m, f.function, &x);
                let (e, n) = errors(&g, &d);
                worst_elem = worst_elem.max(e);
                worst_norm = worst_norm.max(n);
            }
            eprintln!(
                "{name} {:<20} elementwise {worst_elem:.2e} normwise {worst_norm:.2e}",
                f.function.name()
            );
            // dual12's entries span more decades (the slew's kN·m against the
            // wrist rolls' N·m; entries down to 1e-9 of the largest count):
            // its RNEA reached 4.5e-12 and its Slotine–Li pass 1.6e-11
            // elementwise at 4e-16 normwise, the rounding of a small entry
            // summed from large, cancelling terms.
            let bound = if name == "dual12" { 1e-10 } else { 1e-12 };
            assert!(
                worst_elem <= bound,
                "{name} {}: relative error {worst_elem:e}",
                f.function.name()
            );
        }
    }
}

#[test]
fn subsea6_rnea_meets_the_operation_goal() {
    let m = model("subsea6");
    let fns = trace_all(&m).expect("trace");
    let rnea = fns
        .iter()
        .find(|f| f.function == ModelFunction::Rnea)
        .expect("rnea traced");
    let total = rnea.counts().total();
    assert!(
        total <= 900,
        "subsea6 RNEA takes {total} operations (goal ≤ 900)"
    );
}
