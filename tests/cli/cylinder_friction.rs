//! Friction given per cylinder, from the command line: the crane example of
//! docs/examples, and `hydrac compare --plant` (the joint-space
//! approximation's controllers on the crane's true plant).

use crate::common::hydrac;

fn compare_json(args: &[&str]) -> serde_json::Value {
    let out = hydrac(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

/// The crane's controllers built from its cylinder friction track the slow
/// sines (reversals across the leverage range) better than those built
/// from the hand conversion at mid-range J_h, on the same plant: the fold
/// joint, whose J_h changes 3.8× over its range, by more than 15 % in ITAE
/// (measured 27.5 % for C1 and 35.0 % without adaptation when written;
/// docs/simulation.md has the table). The lift joint (1.9×) is not worse.
#[test]
fn cylinder_friction_beats_its_joint_space_approximation_on_the_same_plant() {
    let cylinder = compare_json(&[
        "compare",
        "docs/examples/crane2.yaml",
        "--engine",
        "direct",
        "--json",
    ]);
    let approx = compare_json(&[
        "compare",
        "docs/examples/crane2_joint_friction.yaml",
        "--plant",
        "docs/examples/crane2.yaml",
        "--engine",
        "direct",
        "--json",
    ]);
    assert_eq!(approx["plant_spec"], "crane2");
    assert!(cylinder.get("plant_spec").is_none());
    let itae = |v: &serde_json::Value, label: &str, joint: &str| {
        let r = &v["experiments"]["slow"]["runs"][label];
        assert_eq!(r["status"], "ok", "{label}");
        r["joints"][joint]["itae"].as_f64().expect("itae")
    };
    for label in ["c1", "c1_noadapt"] {
        let (c, a) = (itae(&cylinder, label, "fold"), itae(&approx, label, "fold"));
        assert!(
            c < 0.85 * a,
            "{label} fold ITAE {c} (cylinder) vs {a} (joint approx.)"
        );
        let (c, a) = (itae(&cylinder, label, "lift"), itae(&approx, label, "lift"));
        assert!(c <= a, "{label} lift ITAE {c} vs {a}");
    }
    // The PID does not use a friction model: the same on both.
    assert_eq!(itae(&cylinder, "pid", "fold"), itae(&approx, "pid", "fold"));
}

/// A plant spec with other joints is refused with both joint lists.
#[test]
fn plant_of_another_machine_is_refused() {
    let out = hydrac(&[
        "compare",
        "docs/examples/crane2.yaml",
        "--plant",
        "spec/manipulators/planar2.yaml",
        "--engine",
        "direct",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the plant of `planar2` cannot stand in for this spec's")
            && err.contains("[shoulder, elbow]")
            && err.contains("[lift, fold]"),
        "{err}"
    );
}
