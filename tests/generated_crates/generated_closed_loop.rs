//! Closed loop, generated ≡ direct: every shipped spec's set1 and set2 with
//! C1, C2 and the coupled-valve baseline, once with the generated engine
//! (`generated/<name>/src/{c1,c2,coupled}.rs`) and once with the direct
//! engine, against the same true plant and noise. Every joint's e_max, ITAE
//! and RMS, the throttling losses and the energies agree to 1e-9 relative,
//! except where the loop itself amplifies rounding (see [`tolerance`]).

use std::path::Path;

use hydrac_core::arc::ArcVariant;
use hydrac_core::{Command, Controller, Measurement, Model, Reference, Telemetry};
use hydrac_runtime::compare::{CompareOptions, Comparison, compare};
use hydrac_runtime::controllers::{
    C1, C2, COUPLED, Contender, ControllerFactory, DirectControllers, UnknownController,
};
use hydrac_runtime::metrics::Metrics;

const TOLERANCE: f64 = 1e-9;

/// The direct engine's controller with every encoder reading moved by one
/// unit in the last place: what a rounding-level difference does to the
/// closed loop.
pub(crate) struct OneUlp<const N: usize>(pub(crate) Box<dyn Controller<N>>);

impl<const N: usize> Controller<N> for OneUlp<N> {
    fn reset(&mut self, m: &Measurement<N>) {
        self.0.reset(m);
    }

    fn step(&mut self, m: &Measurement<N>, r: &Reference<N>) -> (Command<N>, Telemetry<N>) {
        let mut m = *m;
        for q in &mut m.q {
            *q = f64::from_bits(q.to_bits() + 1);
        }
        self.0.step(&m, r)
    }

    fn name(&self) -> &'static str {
        self.0.name()
    }
}

/// Generated, direct, and direct with one-ulp-perturbed readings.
fn run<const N: usize>(
    spec: &str,
    generated: impl Fn(ArcVariant) -> Box<dyn Controller<N>> + Sync,
) -> [Comparison; 3] {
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
    let direct = DirectControllers::new(&checked, &nominal);
    let factory = |c: &Contender| -> Result<Box<dyn Controller<N>>, UnknownController> {
        let v = match c.controller {
            "c1" => ArcVariant::C1Lugre,
            "c2" => ArcVariant::C2CoulombViscous,
            _ => ArcVariant::CoupledValve,
        };
        Ok(generated(v))
    };
    let perturbed = |c: &Contender| -> Result<Box<dyn Controller<N>>, UnknownController> {
        Ok(Box::new(OneUlp(direct.build(c)?)))
    };
    let a = compare::<N, _>(&checked, &dir, &factory, &options).expect("generated runs");
    let b = compare::<N, _>(&checked, &dir, &direct, &options).expect("direct runs");
    let c = compare::<N, _>(&checked, &dir, &perturbed, &options).expect("perturbed runs");
    [a, b, c]
}

/// The worst relative difference of two runs' metrics (every joint's e_max,
/// ITAE, RMS and throttling loss, and the energies).
pub(crate) fn worst_difference(a: &Metrics, b: &Metrics) -> f64 {
    let mut pairs = vec![
        (a.supply_energy, b.supply_energy),
        (a.load_sensing_energy, b.load_sensing_energy),
    ];
    for (ja, jb) in a.joints.iter().zip(&b.joints) {
        pairs.push((ja.e_max, jb.e_max));
        pairs.push((ja.itae, jb.itae));
        pairs.push((ja.rms, jb.rms));
        pairs.push((ja.throttling_loss, jb.throttling_loss));
    }
    pairs
        .into_iter()
        .map(|(x, y)| {
            if x == y {
                0.0
            } else if x.is_nan() || y.is_nan() {
                f64::INFINITY
            } else {
                (x - y).abs() / x.abs().max(y.abs())
            }
        })
        .fold(0.0, f64::max)
}

/// 1e-9 relative, except for a loop that amplifies rounding: where one ulp
/// on the encoder readings moves the direct engine's own metrics by more
/// than 1e-7 (`sensitivity`), ten times that, at most [`LOOSEST`]. Those are subsea6's C2 and
/// coupled-valve runs, which track the wrist with errors of ~0.1 rad: there
/// a rounding-level difference grows over the 20 s to 1e-7..1e-6, whether
/// it comes from the other engine or from one ulp on the readings. A
/// generated engine that computed something else would differ by far more.
pub(crate) fn tolerance(sensitivity: f64) -> f64 {
    if sensitivity > 1e-7 {
        (10.0 * sensitivity).min(LOOSEST)
    } else {
        TOLERANCE
    }
}

/// No run may differ by more than this, however sensitive its loop.
const LOOSEST: f64 = 1e-5;

pub(crate) fn assert_equal(spec: &str, [generated, direct, perturbed]: &[Comparison; 3]) {
    let mut worst = 0.0_f64;
    let runs = generated
        .experiments
        .iter()
        .zip(&direct.experiments)
        .zip(&perturbed.experiments);
    for ((eg, ed), ep) in runs {
        for ((rg, rd), rp) in eg.runs.iter().zip(&ed.runs).zip(&ep.runs) {
            let label = format!("{spec} {} {}", eg.name, rg.contender.label);
            assert!(
                rg.failure.is_none() && rd.failure.is_none() && rp.failure.is_none(),
                "{label} failed"
            );
            assert_eq!(rg.metrics.samples, rd.metrics.samples, "{label}");
            let sensitivity = worst_difference(&rd.metrics, &rp.metrics);
            let bound = tolerance(sensitivity);
            let difference = worst_difference(&rg.metrics, &rd.metrics);
            eprintln!(
                "{label}: worst relative metric difference {difference:.2e} (one ulp on the \
                 readings: {sensitivity:.2e}; bound {bound:.1e})"
            );
            assert!(
                difference <= bound,
                "{label}: metrics differ by {difference:.2e} (bound {bound:.1e})\n\
                 generated {:?}\ndirect {:?}",
                rg.metrics,
                rd.metrics
            );
            worst = worst.max(difference);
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
            let runs = run::<$n>(stringify!($name), |v| -> Box<dyn Controller<$n>> {
                match v {
                    ArcVariant::C1Lugre => Box::new($krate::c1::controller()),
                    ArcVariant::C2CoulombViscous => Box::new($krate::c2::controller()),
                    ArcVariant::CoupledValve => Box::new($krate::coupled::controller()),
                }
            });
            assert_equal(stringify!($name), &runs);
        }
    };
}

closed_loop!(planar2, hydrac_planar2, 2);
closed_loop!(rig4, hydrac_rig4, 4);
closed_loop!(subsea6, hydrac_subsea6, 6);
closed_loop!(dual12, hydrac_dual12, 12);
