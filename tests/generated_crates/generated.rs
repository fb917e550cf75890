//! Differential test of the compiler: the generated crates (compiled
//! `generated/<name>/`) against the direct engine (hydrac-core over `f64`)
//! on 10,000 random states per shipped spec, for every model function.
//!
//! Tolerance, per result (a torque vector, the whole of M): every entry
//! within `1e-12 · max_j |direct_j|` (normwise relative error). An entry that
//! is a small difference of large terms (a wrist torque next to a shoulder
//! torque) carries rounding error of the size of those terms in the direct
//! engine itself, so it is judged against the result's scale, not its own.
//! The largest plain elementwise relative error is printed as well.
//! Separately, the compiled code must equal the optimized graph's
//! interpreter bit for bit (the emitter adds or reorders nothing).

use hydrac_codegen::ModelFunction;
use hydrac_codegen::krate::trace_all;
use hydrac_core::Model;
use hydrac_core::dynamics::{gravity, mass_matrix, passivity_rnea, rnea};

const SAMPLES: usize = 10_000;
const TOLERANCE: f64 = 1e-12;

fn model<const N: usize>(name: &str) -> Model<N> {
    let path = format!(
        "{}/spec/manipulators/{name}.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    let outcome = hydrac_spec::load(std::path::Path::new(&path)).expect("read spec");
    let checked = outcome.result.expect("shipped spec is valid");
    hydrac_spec::model::model_with_capacity::<N>(&checked).expect("model")
}

/// splitmix64, enough for test inputs and the same on every platform.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Worst errors seen for one function.
#[derive(Default)]
struct Worst {
    /// max |g − d| / max |d|
    normwise: f64,
    /// max |g − d| / |d| over entries with |d| ≥ 1e-9 · max |d|
    elementwise: f64,
}

fn compare(
    name: &str,
    f: ModelFunction,
    generated: &[f64],
    direct: &[f64],
    interpreted: &[f64],
    worst: &mut Worst,
) {
    assert_eq!(generated.len(), direct.len());
    let largest = direct.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    for (i, ((&g, &d), &v)) in generated.iter().zip(direct).zip(interpreted).enumerate() {
        assert_eq!(
            g.to_bits(),
            v.to_bits(),
            "{name} {}[{i}]: compiled {g:e} ≠ interpreted {v:e}",
            f.name()
        );
        let e = (g - d).abs();
        let normwise = if largest > 0.0 { e / largest } else { e };
        assert!(
            normwise <= TOLERANCE,
            "{name} {}[{i}]: generated {g:e}, direct {d:e} (largest entry {largest:e})",
            f.name()
        );
        worst.normwise = worst.normwise.max(normwise);
        if d.abs() >= 1e-9 * largest && d != 0.0 {
            worst.elementwise = worst.elementwise.max(e / d.abs());
        }
    }
}

macro_rules! differential {
    ($test:ident, $krate:ident, $n:literal) => {
        #[test]
        fn $test() {
            const N: usize = $n;
            let name = $krate::NAME;
            assert_eq!($krate::DOF, N);
            let m = model::<N>(name);
            let traced = trace_all(&m).expect("trace");
            let mut rng = Rng(0x00c0_ffee ^ N as u64);
            let mut worst: Vec<Worst> = traced.iter().map(|_| Worst::default()).collect();
            for _ in 0..SAMPLES {
                let mut q = [0.0; N];
                let mut qd = [0.0; N];
                let mut w = [0.0; N];
                let mut qdd = [0.0; N];
                for (i, j) in m.joints().iter().enumerate() {
                    q[i] = rng.uniform(j.limits[0], j.limits[1]);
                    qd[i] = rng.uniform(-2.0, 2.0);
                    w[i] = rng.uniform(-2.0, 2.0);
                    qdd[i] = rng.uniform(-5.0, 5.0);
                }
                for (t, worst) in traced.iter().zip(&mut worst) {
                    let (generated, direct, args): (Vec<f64>, Vec<f64>, Vec<&[f64]>) =
                        match t.function {
                            ModelFunction::Rnea => (
                                $krate::rnea(&q, &qd, &qdd).to_vec(),
                                rnea(&m, &q, &qd, &qdd).to_vec(),
                                vec![&q, &qd, &qdd],
                            ),
                            ModelFunction::PassivityRnea => (
                                $krate::passivity_rnea(&q, &qd, &w, &qdd).to_vec(),
                                passivity_rnea(&m, &q, &qd, &w, &qdd).to_vec(),
                                vec![&q, &qd, &w, &qdd],
                            ),
                            ModelFunction::MassMatrix => (
                                $krate::mass_matrix(&q).concat(),
                                mass_matrix(&m, &q).concat(),
                                vec![&q],
                            ),
                            ModelFunction::Gravity => (
                                $krate::gravity(&q).to_vec(),
                                gravity(&m, &q).to_vec(),
                                vec![&q],
                            ),
                            ModelFunction::CylinderLengths => (
                                $krate::cylinder_lengths(&q).to_vec(),
                                m.cylinder_lengths(&q).to_vec(),
                                vec![&q],
                            ),
                            ModelFunction::CylinderJacobians => (
                                $krate::cylinder_jacobians(&q).to_vec(),
                                m.cylinder_jacobians(&q).to_vec(),
                                vec![&q],
                            ),
                        };
                    let interpreted = t.graph.eval(&args);
                    compare(name, t.function, &generated, &direct, &interpreted, worst);
                }
            }
            for (t, w) in traced.iter().zip(&worst) {
                eprintln!(
                    "{name:<8} {:<20} {SAMPLES} states: normwise {:.1e}, elementwise {:.1e}",
                    t.function.name(),
                    w.normwise,
                    w.elementwise
                );
            }
        }
    };
}

differential!(planar2_generated_equals_direct, hydrac_planar2, 2);
differential!(rig4_generated_equals_direct, hydrac_rig4, 4);
differential!(subsea6_generated_equals_direct, hydrac_subsea6, 6);
differential!(dual12_generated_equals_direct, hydrac_dual12, 12);
