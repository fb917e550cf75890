//! Friction given per cylinder (docs/examples/crane2.yaml): the simulated
//! plant's joint friction is `J_h(q)·F_f(J_h(q)·q̇)` with the cylinder's own
//! parameters, and with a constant lever the whole closed loop (plant,
//! controller model, observers, adaptation, gain design) equals the same
//! machine with the friction converted exactly to joint space.

use std::path::{Path, PathBuf};

use hydrac_core::Model;
use hydrac_core::plant::{PlantInput, PlantState, plant_derivative};
use hydrac_runtime::compare::{CompareOptions, Comparison, compare};
use hydrac_runtime::controllers::{C1, C1_NO_ADAPTATION, C2, DirectControllers};
use hydrac_runtime::sim::SimSetup;
use hydrac_spec::Checked;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/examples")
}

fn check(name: &str, text: &str) -> Checked {
    let outcome = hydrac_spec::check(name, text, &hydrac_spec::DirReader(&examples()));
    match outcome.result {
        Ok(c) => c,
        Err(d) => panic!("{name} is invalid: {d:?}"),
    }
}

fn crane2_text() -> String {
    std::fs::read_to_string(examples().join("crane2.yaml")).expect("read crane2.yaml")
}

/// LuGre written out from its definition (not core's code): force and
/// bristle rate of an element with these parameters at `(v, z)`.
#[allow(clippy::too_many_arguments)]
fn lugre_reference(
    sigma0: f64,
    sigma1: f64,
    sigma2: f64,
    static_force: f64,
    coulomb: f64,
    stribeck: f64,
    v: f64,
    z: f64,
) -> (f64, f64) {
    let g = (coulomb + (static_force - coulomb) * (-(v / stribeck).powi(2)).exp()) / sigma0;
    let zd = v - v.abs() * z / g;
    (sigma0 * z + sigma1 * zd + sigma2 * v, zd)
}

/// The true plant's joint friction torque (what the simulator integrates)
/// equals `J_h(q)·F_f(ẏ, z)` with `ẏ = J_h(q)·q̇` and the cylinders'
/// parameters from the YAML (× the plant's `friction_scale` 1.2), at poses
/// across both joints' ranges, where J_h differs up to 3.8×. J_h is the
/// central difference of the cylinder length, not the mount's Jacobian.
#[test]
fn simulated_joint_friction_is_the_cylinder_force_through_jh() {
    let checked = check("crane2.yaml", &crane2_text());
    let setup = SimSetup::<2>::from_checked(&checked, "slow", &examples()).expect("setup");
    let plant = &setup.plant;
    // crane2.yaml's cylinder friction (lift, fold): σ0, σ1, σ2, static,
    // Coulomb, Stribeck; the plant's friction_scale multiplies the forces.
    let s = 1.2;
    let cyl = [
        [2e6 * s, 2e4 * s, 4e3 * s, 1100.0 * s, 800.0 * s, 0.004],
        [1.5e6 * s, 1.5e4 * s, 3e3 * s, 750.0 * s, 550.0 * s, 0.004],
    ];
    let poses = [
        [-15f64, -120.0],
        [0.0, -100.0],
        [25.0, -75.0],
        [50.0, -50.0],
        [65.0, -30.0],
    ];
    let velocities = [-0.3, -0.02, 0.0, 0.004, 0.25];
    let mut levers = [Vec::new(), Vec::new()];
    for pose in poses {
        for (k, &qd) in velocities.iter().enumerate() {
            let mut x = PlantState::<f64, 2>::zero();
            x.q = pose.map(f64::to_radians);
            x.qd = [qd, -0.7 * qd];
            // Bristle states inside |z| ≤ α_s, different per case.
            x.z = [2e-4 * (k as f64 - 2.0), -1.5e-4 * (k as f64 - 1.5)];
            x.p_head = [5e6, 4e6];
            x.p_rod = [3e6, 2e6];
            let u = PlantInput {
                u_head: [0.0; 2],
                u_rod: [0.0; 2],
                disturbance: [0.0; 2],
            };
            let (d, sig) = plant_derivative(plant, &x, &u);
            for i in 0..2 {
                let a = plant.joints()[i].actuator.as_ref().expect("actuated");
                let h = 1e-6;
                let jh = (a.length(x.q[i] + h) - a.length(x.q[i] - h)) / (2.0 * h);
                let c = cyl[i];
                let v = jh * x.qd[i];
                let (force, zd) = lugre_reference(c[0], c[1], c[2], c[3], c[4], c[5], v, x.z[i]);
                let want = jh * force;
                assert!(
                    (sig.friction[i] - want).abs() <= 1e-6 * (1.0 + want.abs()),
                    "joint {i} at {pose:?}, q̇ {qd}: friction {} N·m, J_h·F_f = {want} N·m",
                    sig.friction[i]
                );
                assert!(
                    (d.z[i] - zd).abs() <= 1e-9 * (1.0 + zd.abs()),
                    "joint {i} at {pose:?}: ż {} m/s, want {zd}",
                    d.z[i]
                );
                levers[i].push(jh);
            }
        }
    }
    // The poses do span the leverage the example is about.
    let spread = |l: &[f64]| {
        l.iter().cloned().fold(f64::MIN, f64::max) / l.iter().cloned().fold(f64::MAX, f64::min)
    };
    assert!(
        spread(&levers[0]) > 1.8,
        "lift J_h spread {}",
        spread(&levers[0])
    );
    assert!(
        spread(&levers[1]) > 3.5,
        "fold J_h spread {}",
        spread(&levers[1])
    );
}

/// crane2 with linear mounts (constant J_h = r): friction at the cylinder,
/// or converted exactly to the joint (σ·r², forces·r, velocities/r, the
/// boxes likewise). `cylinder` picks which.
fn linear_crane(cylinder: bool) -> Checked {
    let r = [0.25, 0.2];
    let mut t = crane2_text()
        .replace(
            "mounting: { triangle: { a: 0.301 m, b: 0.80 m, phi: 35 deg } }",
            "mounting: { linear: { radius: 0.25 m, x0: 0.09 m } }",
        )
        .replace(
            "mounting: { triangle: { a: 0.728 m, b: 0.25 m, phi: 130 deg } }",
            "mounting: { linear: { radius: 0.2 m, x0: 0.44 m } }",
        )
        .replace("retracted_length: 515 mm", "")
        .replace("retracted_length: 472 mm", "");
    if cylinder {
        return check("crane2_linear.yaml", &t);
    }
    // Cut the two cylinder friction blocks and add the joint-space ones.
    let mut out = String::new();
    let mut skipping = false;
    for line in t.lines() {
        if line.starts_with("    friction:") {
            skipping = true;
            continue;
        }
        if skipping && line.starts_with("      ") {
            continue;
        }
        skipping = false;
        out.push_str(line);
        out.push('\n');
    }
    t = out;
    let cyl = [
        ("lift", [2e6, 2e4, 4e3, 1100.0, 800.0, 0.004]),
        ("fold", [1.5e6, 1.5e4, 3e3, 750.0, 550.0, 0.004]),
    ];
    let mut friction = String::from("friction:\n");
    for (k, (name, c)) in cyl.iter().enumerate() {
        let r = r[k];
        friction.push_str(&format!(
            "  {name}:\n    lugre: {{ sigma0: {:e}, sigma1: {:e}, sigma2: {:e}, static: {:e}, coulomb: {:e}, stribeck: {:e} }}\n",
            c[0] * r * r,
            c[1] * r * r,
            c[2] * r * r,
            c[3] * r,
            c[4] * r,
            c[5] / r
        ));
    }
    t = t.replace("\nsensors:", &format!("\n{friction}\nsensors:"));
    // The σ boxes: N/m and N·s/m at the cylinder, × r² at the joint.
    let boxes = [
        ("{ min: 1e6 N/m, max: 4e6 N/m }", 1e6, 4e6, 0),
        ("{ min: 1e4 N*s/m, max: 4e4 N*s/m }", 1e4, 4e4, 0),
        ("{ min: 2e3 N*s/m, max: 8e3 N*s/m }", 2e3, 8e3, 0),
        ("{ min: 0.75e6 N/m, max: 3e6 N/m }", 0.75e6, 3e6, 1),
        ("{ min: 0.75e4 N*s/m, max: 3e4 N*s/m }", 0.75e4, 3e4, 1),
        ("{ min: 1.5e3 N*s/m, max: 6e3 N*s/m }", 1.5e3, 6e3, 1),
    ];
    for (text, lo, hi, k) in boxes {
        assert!(t.contains(text), "crane2.yaml has the box {text}");
        let r2 = r[k] * r[k];
        t = t.replace(
            text,
            &format!("{{ min: {:e}, max: {:e} }}", lo * r2, hi * r2),
        );
    }
    check("crane2_linear_joint.yaml", &t)
}

fn compared(c: &Checked) -> Comparison {
    let nominal: Model<2> = hydrac_spec::model::model_with_capacity(c).expect("model");
    let options = CompareOptions {
        contenders: vec![C1, C1_NO_ADAPTATION, C2],
        ..CompareOptions::default()
    };
    compare::<2, _>(
        c,
        &examples(),
        &DirectControllers::new(c, &nominal),
        &options,
    )
    .expect("compare")
}

/// With a constant lever the cylinder-site law is the joint-site law in
/// other units: C1 (with σ0, σ2 and disturbance adaptation), C1 without
/// adaptation and C2 track both experiments with the same errors and
/// energies, to 1e-9 relative.
#[test]
fn constant_lever_cylinder_friction_equals_its_exact_joint_conversion() {
    let at_cylinder = compared(&linear_crane(true));
    let at_joint = compared(&linear_crane(false));
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-15;
    for (ea, eb) in at_cylinder.experiments.iter().zip(&at_joint.experiments) {
        for (ra, rb) in ea.runs.iter().zip(&eb.runs) {
            let who = format!("{} {}", ea.name, ra.contender.label);
            assert!(ra.failure.is_none() && rb.failure.is_none(), "{who} failed");
            for (j, (a, b)) in ra.metrics.joints.iter().zip(&rb.metrics.joints).enumerate() {
                assert!(
                    close(a.e_max, b.e_max),
                    "{who} joint {j} e_max {} vs {}",
                    a.e_max,
                    b.e_max
                );
                assert!(
                    close(a.itae, b.itae),
                    "{who} joint {j} ITAE {} vs {}",
                    a.itae,
                    b.itae
                );
            }
            assert!(
                close(ra.metrics.supply_energy, rb.metrics.supply_energy),
                "{who} supply energy"
            );
        }
    }
}
