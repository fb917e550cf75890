//! Closed loop, generated ≡ direct: every shipped spec's set1 and set2 with
//! C1, C2 and the coupled-valve baseline, once with the generated engine
//! (`generated/<name>/src/{c1,c2,coupled}.rs`) and once with the direct
//! engine, against the same true plant and noise. Every joint's e_max, ITAE
//! and RMS, the throttling losses and the energies agree to 1e-9 relative
//! (subsea6's C2 and coupled runs: 1e-6, see [`tolerance`]).

use std::path::Path;

use hydrac_core::arc::ArcVariant;
use hydrac_core::{Controller, Model};
use hydrac_runtime::compare::{
    C1, C2, COUPLED, CompareOptions, Comparison, Contender, DirectEngine, compare,
};
use hydrac_runtime::controllers::UnknownController;

const TOLERANCE: f64 = 1e-9;

fn run<const N: usize>(
    spec: &str,
    generated: impl Fn(ArcVariant) -> Box<dyn Controller<N>> + Sync,
) -> (Comparison, Comparison) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/manipulators");
    let checked = hydrac_spec::load(&dir.join(format!("{spec}.yaml")))
        .expect("read spec")
        .result
        .expect("valid spec");
    let nominal: Model<N> = hydrac_spec::model::model_with_capacity(&checked).expect("model");
    let options = CompareOptions {
        contenders: vec![C1, C2, COUPLED],
        ..CompareOptions::default()
    };
    let direct = DirectEngine::new(&checked, &nominal);
    let factory = |c: &Contender| -> Result<Box<dyn Controller<N>>, UnknownController> {
        let v = match c.controller {
            "c1" => ArcVariant::C1Lugre,
            "c2" => ArcVariant::C2CoulombViscous,
            _ => ArcVariant::CoupledValve,
        };
        Ok(generated(v))
    };
    let a = compare::<N, _>(&checked, &dir, &factory, &options).expect("generated runs");
    let b = compare::<N, _>(&checked, &dir, &direct, &options).expect("direct runs");
    (a, b)
}

/// 1e-9 relative, except subsea6's C2 and coupled-valve runs: measured
/// 2.9e-8 (c2, both sets) and 1.1e-7 (coupled, set1) — those loops track
/// the wrist with errors of ~0.1 rad, where a rounding-level difference
/// between the engines grows over the 20 s; they get 1e-6. Every other
/// run agrees to ≤ 1e-10 (see the printed values).
fn tolerance(spec: &str, contender: &str) -> f64 {
    match (spec, contender) {
        ("subsea6", "c2" | "coupled") => 1e-6,
        _ => TOLERANCE,
    }
}

fn assert_equal(spec: &str, generated: &Comparison, direct: &Comparison) {
    let mut worst = 0.0_f64;
    for (eg, ed) in generated.experiments.iter().zip(&direct.experiments) {
        for (rg, rd) in eg.runs.iter().zip(&ed.runs) {
            let label = format!("{spec} {} {}", eg.name, rg.contender.label);
            let tolerance = tolerance(spec, rg.contender.label);
            let close =
                |a: f64, b: f64| a == b || (a - b).abs() <= tolerance * a.abs().max(b.abs());
            let mut run_worst = 0.0_f64;
            assert!(
                rg.failure.is_none() && rd.failure.is_none(),
                "{label} failed"
            );
            let (mg, md) = (&rg.metrics, &rd.metrics);
            assert_eq!(mg.samples, md.samples, "{label}");
            let mut pairs = vec![
                ("supply energy", mg.supply_energy, md.supply_energy),
                (
                    "load-sensing energy",
                    mg.load_sensing_energy,
                    md.load_sensing_energy,
                ),
            ];
            for (k, (jg, jd)) in mg.joints.iter().zip(&md.joints).enumerate() {
                pairs.push(("e_max", jg.e_max, jd.e_max));
                pairs.push(("ITAE", jg.itae, jd.itae));
                pairs.push(("RMS", jg.rms, jd.rms));
                pairs.push(("throttling", jg.throttling_loss, jd.throttling_loss));
                assert!(
                    close(jg.e_max, jd.e_max) && close(jg.itae, jd.itae) && close(jg.rms, jd.rms),
                    "{label} joint {k}: generated e_max {} ITAE {} RMS {}, direct {} {} {}",
                    jg.e_max,
                    jg.itae,
                    jg.rms,
                    jd.e_max,
                    jd.itae,
                    jd.rms
                );
            }
            for (what, g, d) in pairs {
                assert!(close(g, d), "{label} {what}: generated {g}, direct {d}");
                if d != 0.0 {
                    run_worst = run_worst.max((g - d).abs() / d.abs());
                }
            }
            eprintln!(
                "{label}: worst relative metric difference {run_worst:.2e} (bound {tolerance:.0e})"
            );
            worst = worst.max(run_worst);
        }
    }
    eprintln!(
        "{spec}: generated vs direct closed loop, worst relative metric difference {worst:.2e}"
    );
}

macro_rules! closed_loop {
    ($name:ident, $krate:ident, $n:literal) => {
        #[test]
        fn $name() {
            let (g, d) = run::<$n>(stringify!($name), |v| -> Box<dyn Controller<$n>> {
                match v {
                    ArcVariant::C1Lugre => Box::new($krate::c1::controller()),
                    ArcVariant::C2CoulombViscous => Box::new($krate::c2::controller()),
                    ArcVariant::CoupledValve => Box::new($krate::coupled::controller()),
                }
            });
            assert_equal(stringify!($name), &g, &d);
        }
    };
}

closed_loop!(planar2, hydrac_planar2, 2);
closed_loop!(rig4, hydrac_rig4, 4);
closed_loop!(subsea6, hydrac_subsea6, 6);
