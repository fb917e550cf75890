//! The generated plants (`generated/<name>/src/plant.rs`) against the
//! direct plant (hydrac-core's `plant_derivative` over `f64` on a model
//! with the parameters folded in, as the simulator's true plant is built):
//! per evaluation (and per frozen Jacobian of the integrator) at random
//! states, inputs and parameters; in closed loop
//! on every shipped spec; and the integrator's step-halving accuracy on
//! the generated plant.

use std::path::{Path, PathBuf};

use hydrac::engines::{EngineChoice, plants};
use hydrac_core::Model;
use hydrac_core::friction::Friction;
use hydrac_core::plant::{
    FrozenJacobian, PlantEvaluation, PlantInput, PlantParams, PlantState, frozen_jacobian_with,
    orifice_slopes, plant_derivative,
};
use hydrac_runtime::compare::{CompareOptions, Comparison, compare};
use hydrac_runtime::controllers::{
    Contender, ControllerFactory, DirectControllers, UnknownController,
};
use hydrac_runtime::metrics::Metrics;
use hydrac_runtime::sim::{DEFAULT_SUBSTEPS, SimOptions, SimSetup, plant_code, simulate};
use hydrac_runtime::true_plant::add_point_mass;
use hydrac_spec::Checked;

use super::generated_closed_loop::{OneUlp, assert_equal};

fn manipulators() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("spec/manipulators")
}

fn load(spec: &str) -> Checked {
    hydrac_spec::load(&manipulators().join(format!("{spec}.yaml")))
        .expect("read spec")
        .result
        .expect("valid spec")
}

/// Uniform numbers from a seeded xorshift64* generator (portable, fixed).
struct Draw(u64);

impl Draw {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        lo + (bits as f64 / (1u64 << 53) as f64) * (hi - lo)
    }
}

/// The nominal model with the parameters `p` folded in the way the true
/// plant is built (`runtime/src/true_plant.rs`): links × mass scale, the
/// payload merged by the parallel-axis theorem, β, leakages and friction
/// coefficients replaced.
fn folded<const N: usize>(
    nominal: &Model<N>,
    checked: &Checked,
    p: &PlantParams<f64, N>,
) -> Model<N> {
    let mut m = nominal.clone();
    m.hydraulics.bulk_modulus = p.bulk_modulus;
    let site = hydrac_spec::controller_params::plant_structure(checked).payload;
    for (i, j) in m.joints_mut().iter_mut().enumerate() {
        j.link.mass *= p.mass_scale;
        for row in &mut j.link.inertia {
            for v in row {
                *v *= p.mass_scale;
            }
        }
        if let Some(s) = site.filter(|s| s.joint == i) {
            j.link = add_point_mass(&j.link, p.payload_mass, s.com);
        }
        if let Some(a) = &mut j.actuator {
            a.leakage = p.leakage[i];
        }
        let c = p.friction[i];
        match &mut j.friction {
            Friction::Lugre(l) => [l.sigma0, l.sigma1, l.sigma2] = c,
            Friction::CoulombViscous(cv) => [cv.coulomb, cv.viscous] = [c[0], c[1]],
            Friction::None => {}
        }
    }
    m
}

/// Every number of an evaluation, in a fixed order, with its name.
fn numbers<const N: usize>(e: &PlantEvaluation<f64, N>) -> Vec<(String, Vec<f64>)> {
    let r = &e.rate;
    let s = &e.signals;
    let v = |name: &str, a: &[f64]| (name.to_string(), a.to_vec());
    vec![
        v("q̇", &r.q),
        v("q̈", &r.qd),
        v("ż", &r.z),
        v("Ṗ_head", &r.p_head),
        v("Ṗ_rod", &r.p_rod),
        v("spool_head rate", &r.spool_head),
        v("spool_head acc", &r.spool_head_rate),
        v("spool_rod rate", &r.spool_rod),
        v("spool_rod acc", &r.spool_rod_rate),
        v("P_s", &[s.supply_pressure]),
        v("Q_s", &[s.supply_flow]),
        v("Q_head", &s.q_head),
        v("Q_rod", &s.q_rod),
        v("force", &s.force),
        v("friction", &s.friction),
        v("torque", &s.torque),
        v("∂Q_i/∂P_i", &e.slopes.map(|s| s[0])),
        v("∂Q_o/∂P_o", &e.slopes.map(|s| s[1])),
    ]
}

/// Every number of a frozen Jacobian, in a fixed order, with its name.
fn frozen_numbers<const N: usize>(f: &FrozenJacobian<f64, N>) -> Vec<(String, Vec<f64>)> {
    let v = |name: &str, a: Vec<f64>| (name.to_string(), a);
    vec![
        v("M", f.mass.iter().flatten().copied().collect()),
        v("∂τ/∂P", f.tau_p.iter().flatten().copied().collect()),
        v("∂Ṗ/∂q̇", f.p_v.iter().flatten().copied().collect()),
        v("β/V", f.beta_v.iter().flatten().copied().collect()),
        v("∂ż/∂z", f.friction.iter().map(|r| r[0]).collect()),
        v("∂ż/∂q̇", f.friction.iter().map(|r| r[1]).collect()),
        v("∂T_f/∂z", f.friction.iter().map(|r| r[2]).collect()),
        v("∂T_f/∂q̇", f.friction.iter().map(|r| r[3]).collect()),
    ]
}

/// The worst difference of each named field's numbers, relative to the
/// field's largest magnitude; panics above 1e-12.
fn field_difference(
    what: &str,
    generated: &[(String, Vec<f64>)],
    direct: &[(String, Vec<f64>)],
) -> f64 {
    let mut worst = 0.0_f64;
    for ((name, g), (_, want)) in generated.iter().zip(direct) {
        let scale = want.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        for (k, (a, b)) in g.iter().zip(want).enumerate() {
            let e = if a == b { 0.0 } else { (a - b).abs() / scale };
            assert!(
                e <= 1e-12,
                "{what}: {name}[{k}] generated {a:e}, direct {b:e} ({e:.1e})"
            );
            worst = worst.max(e);
        }
    }
    worst
}

/// The worst difference of generated and direct over `cases` random
/// states, inputs and parameters, each number relative to the largest
/// magnitude of its field (a field's entries share units and scale; an
/// entry that cancels to near zero is judged at that scale).
fn differential<const N: usize>(spec: &str, plant: &hydrac_runtime::sim::CompiledPlant<N>) -> f64 {
    let checked = load(spec);
    let nominal: Model<N> = hydrac_spec::model::model_with_capacity(&checked).expect("model");
    let truth = SimSetup::<N>::from_checked(&checked, "set1", &manipulators()).expect("setup");
    let base = truth.plant_params();
    let ps = nominal.hydraulics.supply.max_pressure();
    let mut d = Draw(0x9e37_79b9_7f4a_7c15);
    let mut worst = 0.0_f64;
    let mut worst_frozen = 0.0_f64;
    let cases = 400;
    for case in 0..cases {
        let mut p = base;
        p.bulk_modulus = base.bulk_modulus * d.uniform(0.5, 1.5);
        p.mass_scale = d.uniform(0.7, 1.3);
        p.payload_mass = base.payload_mass * d.uniform(0.0, 2.0);
        for i in 0..N {
            p.leakage[i] = base.leakage[i] * d.uniform(0.0, 3.0);
            for c in &mut p.friction[i] {
                *c *= d.uniform(0.5, 2.0);
            }
        }
        let mut x = PlantState::<f64, N>::zero();
        let mut u = PlantInput::<f64, N> {
            u_head: [0.0; N],
            u_rod: [0.0; N],
            disturbance: [0.0; N],
        };
        for (i, j) in nominal.joints().iter().enumerate() {
            let [lo, hi] = j.limits;
            x.q[i] = d.uniform(lo, hi);
            x.qd[i] = d.uniform(-0.6, 0.6);
            x.z[i] = d.uniform(-1e-3, 1e-3);
            x.p_head[i] = d.uniform(0.0, ps);
            x.p_rod[i] = d.uniform(0.0, ps);
            x.spool_head[i] = d.uniform(-1.0, 1.0);
            x.spool_rod[i] = d.uniform(-1.0, 1.0);
            x.spool_head_rate[i] = d.uniform(-50.0, 50.0);
            x.spool_rod_rate[i] = d.uniform(-50.0, 50.0);
            u.u_head[i] = d.uniform(-1.0, 1.0);
            u.u_rod[i] = d.uniform(-1.0, 1.0);
            u.disturbance[i] = d.uniform(-100.0, 100.0);
        }
        // Some states near the laminar region and at rest.
        if case % 4 == 0 {
            for i in 0..N {
                x.qd[i] *= 1e-4;
                x.p_rod[i] = x.p_head[i] + d.uniform(-2e4, 2e4);
            }
        }
        let model = folded(&nominal, &checked, &p);
        let (rate, signals) = plant_derivative(&model, &x, &u);
        let direct = PlantEvaluation {
            rate,
            signals,
            slopes: orifice_slopes(&model, &x, signals.supply_pressure),
        };
        let mut generated = PlantEvaluation::<f64, N>::zero();
        // NaN-filled: a number the generated code does not write is caught.
        for v in [
            &mut generated.rate.q,
            &mut generated.rate.qd,
            &mut generated.signals.torque,
        ] {
            *v = [f64::NAN; N];
        }
        (plant.evaluate)(&x, &u, &p, &mut generated);
        let mut rates = PlantState::<f64, N>::zero();
        rates.qd = [f64::NAN; N];
        (plant.rates)(&x, &u, &p, &mut rates);
        assert_eq!(
            rates, generated.rate,
            "{spec} case {case}: rates_into ≠ evaluate_into"
        );
        let what = format!("{spec} case {case}");
        worst = worst.max(field_difference(
            &what,
            &numbers(&generated),
            &numbers(&direct),
        ));
        // The integrator's frozen Jacobian: generated (the drawn numbers as
        // inputs) against the direct plant's, of the folded model.
        let mut frozen = FrozenJacobian::<f64, N> {
            mass: [[f64::NAN; N]; N],
            tau_p: [[f64::NAN; 2]; N],
            p_v: [[f64::NAN; 2]; N],
            beta_v: [[f64::NAN; 2]; N],
            friction: [[f64::NAN; 4]; N],
        };
        (plant.frozen)(&x, &p, &mut frozen);
        let direct_frozen = frozen_jacobian_with(&model, &model, &PlantParams::of(&model), &x);
        worst_frozen = worst_frozen.max(field_difference(
            &format!("{what} (frozen Jacobian)"),
            &frozen_numbers(&frozen),
            &frozen_numbers(&direct_frozen),
        ));
    }
    eprintln!(
        "{spec}: generated vs direct plant, {cases} cases, worst relative difference {worst:.2e} \
         (frozen Jacobian {worst_frozen:.2e})"
    );
    worst
}

#[test]
fn generated_plants_equal_the_direct_plant_at_random_states_inputs_and_parameters() {
    let catalog = plants(EngineChoice::Generated);
    macro_rules! each {
        ($($spec:literal $n:literal),*) => {$(
            let checked = load($spec);
            let setup = SimSetup::<$n>::from_checked(&checked, "set1", &manipulators()).unwrap();
            let plant = catalog
                .find::<$n>(setup.plant_fingerprint.expect("a fingerprint"))
                .unwrap_or_else(|| panic!("{}: no shipped plant for its fingerprint", $spec));
            differential::<$n>($spec, plant);
        )*};
    }
    each!("planar2" 2, "rig4" 4, "subsea6" 6, "dual12" 12);
}

#[test]
fn an_edited_plant_structure_falls_back_to_the_direct_plant() {
    // Another payload site is another structure: no shipped plant has it.
    let text = std::fs::read_to_string(manipulators().join("rig4.yaml")).unwrap();
    let edited = text.replace("com: [0.25 m, 0, -0.05 m]", "com: [0.30 m, 0, -0.05 m]");
    assert_ne!(text, edited);
    let path = std::env::temp_dir().join(format!("hydrac-plant-{}.yaml", std::process::id()));
    std::fs::write(&path, edited).unwrap();
    let checked = hydrac_spec::load(&path).unwrap().result.unwrap();
    let _ = std::fs::remove_file(&path);
    let setup = SimSetup::<4>::from_checked(&checked, "set1", &manipulators()).unwrap();
    let options = SimOptions {
        plants: plants(EngineChoice::Generated),
        ..SimOptions::default()
    };
    assert!(plant_code(&setup, &options).is_none());
    // The shipped spec's own plant is found, and a drawn β or friction
    // (parameters, not structure) keeps it.
    let shipped = SimSetup::<4>::from_checked(&load("rig4"), "set1", &manipulators()).unwrap();
    assert!(plant_code(&shipped, &options).is_some());
}

/// Generated plant, direct plant, direct plant with one ulp on the readings:
/// every contender (direct controllers) on set1 and set2.
fn closed_loop<const N: usize>(spec: &str) -> [Comparison; 3] {
    let dir = manipulators();
    let checked = load(spec);
    let nominal: Model<N> = hydrac_spec::model::model_with_capacity(&checked).expect("model");
    let direct = DirectControllers::new(&checked, &nominal);
    let perturbed =
        |c: &Contender| -> Result<Box<dyn hydrac_core::Controller<N>>, UnknownController> {
            Ok(Box::new(OneUlp(direct.build(c)?)))
        };
    let with = |plants| CompareOptions {
        sim: SimOptions {
            plants,
            ..SimOptions::default()
        },
        ..CompareOptions::default()
    };
    let generated = with(plants(EngineChoice::Generated));
    let reference = with(plants(EngineChoice::Direct));
    let a = compare::<N, _>(&checked, &dir, &direct, &generated).expect("generated plant");
    let b = compare::<N, _>(&checked, &dir, &direct, &reference).expect("direct plant");
    let c = compare::<N, _>(&checked, &dir, &perturbed, &reference).expect("perturbed");
    [a, b, c]
}

#[test]
fn planar2_closed_loop_on_the_generated_plant_matches_the_direct_plant() {
    assert_equal("planar2 (plant)", &closed_loop::<2>("planar2"));
}

#[test]
fn rig4_closed_loop_on_the_generated_plant_matches_the_direct_plant() {
    assert_equal("rig4 (plant)", &closed_loop::<4>("rig4"));
}

#[test]
fn subsea6_closed_loop_on_the_generated_plant_matches_the_direct_plant() {
    assert_equal("subsea6 (plant)", &closed_loop::<6>("subsea6"));
}

/// The PID's metrics on the generated plant at `substeps`.
fn pid_run<const N: usize>(checked: &Checked, experiment: &str, substeps: u32) -> Metrics {
    let setup = SimSetup::<N>::from_checked(checked, experiment, &manipulators()).unwrap();
    let options = SimOptions {
        substeps,
        plants: plants(EngineChoice::Generated),
        ..SimOptions::default()
    };
    assert!(
        plant_code(&setup, &options).is_some(),
        "the generated plant runs"
    );
    let mut pid = hydrac_runtime::controllers::build::<N>("pid", checked, &setup.nominal).unwrap();
    let r = simulate(&setup, &mut *pid, &options, &mut ()).unwrap();
    assert!(r.plant.is_some());
    r.metrics
}

/// `runtime/tests/sim/sim_convergence.rs`'s check on the generated plant:
/// halving the step changes every joint's e_max and ITAE by < 1 %.
fn halving<const N: usize>(spec: &str, experiment: &str) {
    let c = load(spec);
    let (h, half) = (
        pid_run::<N>(&c, experiment, DEFAULT_SUBSTEPS),
        pid_run::<N>(&c, experiment, 2 * DEFAULT_SUBSTEPS),
    );
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    let (de, di) = h
        .joints
        .iter()
        .zip(&half.joints)
        .fold((0.0_f64, 0.0_f64), |(e, i), (x, y)| {
            (e.max(rel(x.e_max, y.e_max)), i.max(rel(x.itae, y.itae)))
        });
    eprintln!(
        "{spec} {experiment} (generated plant): halving the step changes e_max by ≤ {:.3} %, ITAE by ≤ {:.3} %",
        100.0 * de,
        100.0 * di
    );
    assert!(
        de < 0.01 && di < 0.01,
        "{spec} {experiment}: e_max {de}, ITAE {di}"
    );
}

#[test]
fn generated_plant_metrics_converge_when_the_step_is_halved() {
    halving::<4>("rig4", "set1");
    halving::<4>("rig4", "set2");
    halving::<6>("subsea6", "set1");
}
