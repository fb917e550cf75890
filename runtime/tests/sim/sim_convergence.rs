//! The integrator's accuracy on the metrics that are reported: halving the
//! step changes e_max and ITAE of every joint by less than 1 %, and the
//! default ROS2 step agrees with a fine explicit RK4 reference.

use std::path::{Path, PathBuf};

use hydrac_runtime::controllers;
use hydrac_runtime::metrics::Metrics;
use hydrac_runtime::sim::{DEFAULT_SUBSTEPS, Method, SimOptions, SimSetup, simulate};
use hydrac_spec::Checked;

fn manipulators() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators")
}

fn load(name: &str) -> Checked {
    hydrac_spec::load(&manipulators().join(format!("{name}.yaml")))
        .unwrap()
        .result
        .unwrap()
}

fn run<const N: usize>(c: &Checked, experiment: &str, options: SimOptions) -> Metrics {
    let setup = SimSetup::<N>::from_checked(c, experiment, &manipulators()).unwrap();
    let mut pid = controllers::build::<N>("pid", c, &setup.nominal).unwrap();
    simulate(&setup, &mut *pid, &options, &mut ())
        .unwrap()
        .metrics
}

/// Largest relative change of e_max and of ITAE over the joints.
fn change(a: &Metrics, b: &Metrics) -> (f64, f64) {
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    a.joints
        .iter()
        .zip(&b.joints)
        .fold((0.0, 0.0), |(e, i), (x, y)| {
            (e.max(rel(x.e_max, y.e_max)), i.max(rel(x.itae, y.itae)))
        })
}

fn halving<const N: usize>(spec: &str, experiment: &str) -> (f64, f64) {
    let c = load(spec);
    let at = |substeps| {
        run::<N>(
            &c,
            experiment,
            SimOptions {
                substeps,
                ..SimOptions::default()
            },
        )
    };
    let (h, half) = (at(DEFAULT_SUBSTEPS), at(2 * DEFAULT_SUBSTEPS));
    let (de, di) = change(&h, &half);
    eprintln!(
        "{spec} {experiment}: halving the step changes e_max by ≤ {:.3} %, ITAE by ≤ {:.3} %",
        100.0 * de,
        100.0 * di
    );
    (de, di)
}

#[test]
fn rig4_set1_metrics_converge_when_the_step_is_halved() {
    let (de, di) = halving::<4>("rig4", "set1");
    assert!(de < 0.01 && di < 0.01, "e_max {de}, ITAE {di}");
}

#[test]
fn rig4_set2_metrics_converge_when_the_step_is_halved() {
    let (de, di) = halving::<4>("rig4", "set2");
    assert!(de < 0.01 && di < 0.01, "e_max {de}, ITAE {di}");
}

#[test]
fn subsea6_metrics_converge_when_the_step_is_halved() {
    // The stiffest shipped spec: 207 bar, 30 mL dead volumes, 80 Hz valves.
    let (de, di) = halving::<6>("subsea6", "set1");
    assert!(de < 0.01 && di < 0.01, "e_max {de}, ITAE {di}");
}

#[test]
fn dual12_metrics_converge_when_the_step_is_halved() {
    // The largest shipped spec: twelve joints on a branched tree, the
    // slew's 300 kg·m² against the wrist roll's 0.018 kg·m².
    let (de, di) = halving::<12>("dual12", "set1");
    assert!(de < 0.01 && di < 0.01, "e_max {de}, ITAE {di}");
}

#[test]
fn ros2_agrees_with_a_fine_rk4_reference() {
    // RK4 over the whole state at 64 steps per period (19.2 kHz) as the
    // independent reference, on the whole of rig4 set1.
    let c = load("rig4");
    let ros2 = run::<4>(&c, "set1", SimOptions::default());
    let rk4 = run::<4>(
        &c,
        "set1",
        SimOptions {
            substeps: 64,
            method: Method::Rk4,
            ..SimOptions::default()
        },
    );
    let (de, di) = change(&ros2, &rk4);
    eprintln!(
        "ROS2 ({DEFAULT_SUBSTEPS} steps/period) vs RK4 (64): e_max {:.3} %, ITAE {:.3} %",
        100.0 * de,
        100.0 * di
    );
    assert!(de < 0.01 && di < 0.01, "e_max {de}, ITAE {di}");
}
