//! `hydrac inspect`: the numbers it prints are the core's, and argument
//! errors exit with 2.

// Matrix code reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use hydrac_core::MAX_DOF;
use hydrac_core::dynamics::{gravity, mass_matrix, rnea};

use crate::common::{RIG4, hydrac};

#[test]
fn json_matches_the_core() {
    let out = hydrac(&[
        "inspect",
        RIG4,
        "--q",
        "0.5, 20 deg, -60 deg, -0.3",
        "--qd",
        "0.2,0.1,-0.3,0.4",
        "--qdd",
        "1, 0, -2 rad/s^2, 0",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let outcome = hydrac_spec::load(std::path::Path::new(RIG4)).unwrap();
    let checked = outcome.result.unwrap();
    let model = hydrac_spec::model::model_from_checked(&checked).unwrap();
    let mut q = [0.0; MAX_DOF];
    let mut qd = [0.0; MAX_DOF];
    let mut qdd = [0.0; MAX_DOF];
    q[..4].copy_from_slice(&[0.5, 20f64.to_radians(), -60f64.to_radians(), -0.3]);
    qd[..4].copy_from_slice(&[0.2, 0.1, -0.3, 0.4]);
    qdd[..4].copy_from_slice(&[1.0, 0.0, -2.0, 0.0]);
    let tau = rnea(&model, &q, &qd, &qdd);
    let g = gravity(&model, &q);
    let m = mass_matrix(&model, &q);
    // `20 deg` is parsed as 20·(π/180), which may differ from to_radians() in the last bit.
    let close = |got: &serde_json::Value, want: f64| {
        let got = got.as_f64().unwrap();
        assert!(
            (got - want).abs() <= 1e-13 * (1.0 + want.abs()),
            "{got} vs {want}"
        );
    };
    for i in 0..4 {
        close(&v["rnea_torque"][i], tau[i]);
        close(&v["gravity"][i], g[i]);
        for j in 0..4 {
            close(&v["mass_matrix"][i][j], m[i][j]);
        }
        let a = model.joints()[i].actuator.unwrap();
        close(&v["cylinders"][i]["jacobian"], a.jacobian(q[i]));
        close(&v["cylinders"][i]["length_m"], a.length(q[i]));
        close(
            &v["cylinders"][i]["volume_head_m3"],
            a.chamber_volumes(q[i]).0,
        );
        close(
            &v["cylinders"][i]["volume_rod_m3"],
            a.chamber_volumes(q[i]).1,
        );
    }
    // τ = M q̈ + C q̇ + G, from the printed parts.
    for i in 0..4 {
        let mq: f64 = (0..4).map(|j| m[i][j] * qdd[j]).sum();
        let c = v["coriolis_torque"][i].as_f64().unwrap();
        assert!((mq + c + g[i] - tau[i]).abs() < 1e-9 * (1.0 + tau[i].abs()));
    }
}

#[test]
fn text_output_defaults_to_mid_range() {
    let out = hydrac(&["inspect", RIG4]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in ["swing", "bucket", "M(q) =", "τ (RNEA)", "kinetic energy"] {
        assert!(text.contains(needle), "missing {needle} in\n{text}");
    }
}

#[test]
fn wrong_count_or_unit_exits_2() {
    let out = hydrac(&["inspect", RIG4, "--q", "0.1, 0.2"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("expected 4 comma-separated values"));
    let out = hydrac(&[
        "inspect",
        RIG4,
        "--q",
        "0, 0, 0, 0",
        "--qd",
        "1 m/s, 0, 0, 0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = hydrac(&["inspect", "no/such/file.yaml"]);
    assert_eq!(out.status.code(), Some(2));
}

/// `hydrac mount --json`: rig4's triangle and four-bar cylinders each get a
/// proposal that fits with the asked margin, in SI units; a bad margin is
/// an error naming the flag.
#[test]
fn mount_json_proposes_fitting_triangles() {
    let out = hydrac(&["mount", RIG4, "--margin", "8 mm", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["margin"].as_f64(), Some(0.008));
    let cylinders = v["cylinders"].as_array().unwrap();
    let names: Vec<&str> = cylinders
        .iter()
        .map(|c| c["joint"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["boom", "arm", "bucket"]);
    for c in cylinders {
        let p = &c["proposal"];
        assert_eq!(p["mounting"]["kind"], "triangle", "{c}");
        assert_eq!(p["fits"], true, "{c}");
        assert!(p["clearance"].as_f64().unwrap() >= 0.008 - 1e-9, "{c}");
        assert_eq!(c["current"]["fits"], true, "{c}");
    }
    let bad = hydrac(&["mount", RIG4, "--margin", "5 bar"]);
    assert_eq!(bad.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--margin"));
}

/// `hydrac mount` reads a spec whose mount misses the stroke (the one that
/// needs a new mount; `hydrac check` refuses it): the miss is a warning
/// with the pivot to move, and the proposal fits.
#[test]
fn mount_proposes_for_a_spec_whose_mount_misses_the_stroke() {
    let dir = std::env::temp_dir().join(format!("hydrac-mount-miss-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/examples/crane2.yaml"
    ))
    .unwrap()
    .replace(
        "a: 0.301 m, b: 0.80 m, phi: 35 deg",
        "a: 0.35 m, b: 0.80 m, phi: 35 deg",
    );
    let spec = dir.join("crane2_miss.yaml");
    std::fs::write(&spec, text).unwrap();
    let spec = spec.to_str().unwrap();
    let check = hydrac(&["check", spec]);
    assert_eq!(check.status.code(), Some(1));
    let out = hydrac(&["mount", spec, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("warning")
            && err.contains("the cylinder must be 486.1 mm long, shorter than its"),
        "{err}"
    );
    assert!(err.contains("move the base pivot: a = "), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let lift = &v["cylinders"][0];
    assert_eq!(lift["joint"], "lift");
    assert_eq!(lift["current"]["fits"], false, "{lift}");
    assert_eq!(lift["proposal"]["fits"], true, "{lift}");
    let _ = std::fs::remove_dir_all(&dir);
}
