//! A crate scaffolded by `hydrac new` runs its own compiled controllers for
//! every joint count 1..=12 (issue 12: 1, 3, 5, 7..=11 joints silently ran
//! the direct engine, because the commands run a spec at a model capacity
//! of 2, 4, 6 or 12 while compiled code has the exact joint count).
//!
//! Fast: no controller is traced or compiled. A spec of n joints is
//! registered with [`hydrac::engines::register`] the way the scaffold's
//! `main` does it — `Compiled::new::<n>` with the fingerprint the generated
//! code records (`fingerprint` of the model and parameters of capacity
//! exactly n, as `trace_controller` computes it) — and a stand-in
//! controller; the test checks the `engine:` line `compare` prints.

use std::sync::OnceLock;

use hydrac::engines::{Compiled, EngineChoice};
use hydrac_codegen::controller_fns::fingerprint;
use hydrac_core::arc::ArcVariant;
use hydrac_core::{Command, Controller, Measurement, Reference, Telemetry};
use hydrac_spec::Checked;
use hydrac_spec::controller_params::generated_params;
use hydrac_spec::model::model_from_checked;

/// A chain of `n` revolute joints like planar2's elbow (small links).
fn spec_yaml(n: usize) -> String {
    let mut joints = String::new();
    let mut cylinders = String::new();
    let mut friction = String::new();
    let mut uncertainty = String::new();
    let mut experiment = String::new();
    for k in 0..n {
        let parent = if k == 0 {
            String::new()
        } else {
            format!("    parent: j{}\n", k - 1)
        };
        let x = if k == 0 { "0" } else { "0.3 m" };
        joints.push_str(&format!(
            "  - name: j{k}\n{parent}    kind: revolute\n    axis: [0, 1, 0]\n    origin: {{ xyz: [{x}, 0, 0] }}\n    limits: [0 deg, 110 deg]\n    velocity_limit: 1.2 rad/s\n    link:\n      mass: 2 kg\n      com: [0.15 m, 0, 0]\n      inertia: {{ ixx: 0.002 kg*m^2, iyy: 0.02 kg*m^2, izz: 0.02 kg*m^2 }}\n"
        ));
        cylinders.push_str(&format!(
            "  - joint: j{k}\n    bore: 32 mm\n    rod: 18 mm\n    stroke: 250 mm\n    retracted_length: 380 mm\n    dead_volume: {{ head: 0.07 L, rod: 0.06 L }}\n    mounting: {{ triangle: {{ a: 0.49 m, b: 0.145 m, phi: 40 deg }} }}\n    leakage: 1e-13 m^3/(s*Pa)\n"
        ));
        friction.push_str(&format!(
            "  j{k}:\n    coulomb_viscous: {{ coulomb: 18 N*m, viscous: 20 N*m*s/rad, smoothing_velocity: 0.01 rad/s }}\n"
        ));
        uncertainty.push_str(&format!(
            "    j{k}:\n      coulomb: {{ min: 5 N*m, max: 45 N*m }}\n      viscous: {{ min: 6 N*m*s/rad, max: 50 N*m*s/rad }}\n      disturbance: {{ min: -40 N*m, nominal: 0 N*m, max: 40 N*m }}\n      delta_force: 8 N*m\n"
        ));
        experiment.push_str(&format!(
            "      j{k}:\n        point_to_point: {{ from: 0.4 rad, to: 1.4 rad, v_max: 0.5 rad/s, a_max: 1.0 rad/s^2, dwell: 1 s }}\n"
        ));
    }
    format!(
        "name: chain{n}\n\
         control:\n  rate: 300 Hz\n\
         gravity: [0, 0, -9.81]\n\
         joints:\n{joints}\
         cylinders:\n{cylinders}\
         hydraulics:\n  supply: {{ constant_pressure: 10 MPa }}\n  tank: 0.2 MPa\n  bulk_modulus: 0.8 GPa\n  valves:\n    rated_flow: 12 L/min\n    rated_drop: 35 bar\n    bandwidth: 60 Hz\n    damping: 0.7\n\
         friction:\n{friction}\
         uncertainty:\n  joints:\n{uncertainty}\
         controller:\n  variant: c2_coulomb_viscous\n  gains:\n    k1: 15 1/s\n    k2: 100 N*m*s/rad\n    k2s: 25 N*m*s/rad\n    k_force: 100 1/s\n    k_pressure: 40 1/s\n    gamma1: 0\n    gamma2: 0\n    gamma_force: 200\n    gamma_pressure: 400\n    gamma_mismatch: 1000\n    coupling_weight: 1e4\n  offside_pressure: 1.5 MPa\n  mode_hysteresis: 200 N\n  velocity_estimator:\n    bandwidth: 25 Hz\n  adaptation:\n    parameters: [coulomb, viscous, disturbance]\n    initial_covariance: 10\n    forgetting: 0.998\n    covariance_bound: 1000\n    regressor_filter: 10 Hz\n\
         experiments:\n  set1:\n    duration: 5 s\n    joints:\n{experiment}"
    )
}

/// The checked spec of `n` joints.
fn checked(n: usize) -> Checked {
    let dir = std::env::temp_dir().join(format!("hydrac-scaffold-engines-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join(format!("chain{n}.yaml"));
    std::fs::write(&path, spec_yaml(n)).expect("write spec");
    let outcome = hydrac_spec::load(&path).expect("load");
    let _ = std::fs::remove_file(&path);
    match outcome.result {
        Ok(c) => c,
        Err(d) => panic!(
            "chain{n} is invalid:\n{}",
            d.render_with(&outcome.sources, false)
        ),
    }
}

/// Stands in for a compiled controller of `N` joints (nothing is run).
struct Stub;

impl<const N: usize> Controller<N> for Stub {
    fn reset(&mut self, _m: &Measurement<N>) {}
    fn step(&mut self, _m: &Measurement<N>, _r: &Reference<N>) -> (Command<N>, Telemetry<N>) {
        (Command::CLOSED, Telemetry::ZERO)
    }
    fn name(&self) -> &'static str {
        "stub"
    }
}

fn label(n: usize) -> &'static str {
    Box::leak(format!("chain{n} (compiled in)").into_boxed_str())
}

/// What the scaffold's `main` registers for the spec `c` of `N` joints:
/// its C1, C2 and coupled controllers with the fingerprints generated code
/// of `c` records.
fn compiled<const N: usize>(c: &Checked) -> Vec<Compiled> {
    let model = model_from_checked(c).expect("model");
    let exact = model.to_capacity::<N>().expect("N joints");
    generated_params(c, &model)
        .iter()
        .map(|p| {
            let p = p.to_capacity::<N>().expect("params");
            let v: ArcVariant = p.variant;
            Compiled::new::<N>(v, fingerprint(&exact, &p), label(N), || {
                Box::new(Stub) as Box<dyn Controller<N>>
            })
        })
        .collect()
}

/// The checked specs of 1..=12 joints, registered once for the process.
fn specs() -> &'static [Checked] {
    static SPECS: OnceLock<Vec<Checked>> = OnceLock::new();
    SPECS.get_or_init(|| {
        let specs: Vec<Checked> = (1..=12).map(checked).collect();
        let mut all = Vec::new();
        macro_rules! register {
            ($($n:literal)*) => { $(all.extend(compiled::<$n>(&specs[$n - 1]));)* };
        }
        register!(1 2 3 4 5 6 7 8 9 10 11 12);
        hydrac::engines::register(all);
        specs
    })
}

fn runs_its_compiled_controllers(n: usize) {
    let c = &specs()[n - 1];
    assert_eq!(c.joints.len(), n);
    let line = hydrac::compare_engines(c, EngineChoice::Generated).expect("model");
    let ours = format!("generated (chain{n} (compiled in))");
    for variant in ["c1", "c2", "coupled"] {
        assert!(
            line.contains(&format!("{variant} {ours}")),
            "{n} joints (capacity {}): {variant} does not run the compiled controller: {line}",
            hydrac::capacity(n)
        );
    }
    assert!(line.contains("pid direct"), "{line}");
    // `--engine direct` still means the direct engine.
    let direct = hydrac::compare_engines(c, EngineChoice::Direct).expect("model");
    assert!(!direct.contains("generated"), "{direct}");
}

macro_rules! per_count {
    ($($name:ident $n:literal)*) => {
        $(
            #[test]
            fn $name() {
                runs_its_compiled_controllers($n);
            }
        )*
    };
}

per_count! {
    joints_01 1 joints_02 2 joints_03 3 joints_04 4 joints_05 5 joints_06 6
    joints_07 7 joints_08 8 joints_09 9 joints_10 10 joints_11 11 joints_12 12
}
