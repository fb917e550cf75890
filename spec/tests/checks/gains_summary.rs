//! `hydrac check`'s summary shows the gains the controller uses — designed
//! by the rule or given in the spec, marked which — with the quantities the
//! rule read; gains given outside what the rule allows are warned about at
//! their YAML value.

use std::path::Path;

use hydrac_core::arc::ArcVariant;
use hydrac_spec::controller_params::{K_INTEGRAL, arc_params, designed_gains, gain_values};
use hydrac_spec::model::model_from_checked;
use hydrac_spec::{Checked, DirReader, Outcome, summary};

fn manipulators() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("manipulators")
}

/// rig4 as it shipped with hand-picked gains (before issue 11's rule and
/// tuning): gains given in both `controller.gains` and `joint_gains`, three
/// of them faster than the rule allows.
fn rig4_text() -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/rig4_hand_gains.yaml");
    std::fs::read_to_string(path).expect("rig4_hand_gains.yaml")
}

fn check(text: &str) -> Outcome {
    hydrac_spec::check("rig4.yaml", text, &DirReader(&manipulators()))
}

fn checked(outcome: &Outcome) -> &Checked {
    match &outcome.result {
        Ok(c) => c,
        Err(d) => panic!("invalid:\n{}", d.render(&outcome.sources)),
    }
}

/// The rendered summary of `text` and the checked spec's warnings.
fn summary_of(text: &str) -> (String, Vec<(String, u32, String)>) {
    let outcome = check(text);
    let c = checked(&outcome);
    let rows = summary::summarize(c);
    let warnings = c
        .warnings
        .items
        .iter()
        .map(|d| (d.path.clone(), d.loc.line, d.message.clone()))
        .collect();
    (summary::render(c, &rows), warnings)
}

/// 1-based line of the first line of `text` containing `needle`.
fn line_of(text: &str, needle: &str) -> u32 {
    text.lines()
        .position(|l| l.contains(needle))
        .unwrap_or_else(|| panic!("no line contains {needle:?}")) as u32
        + 1
}

#[test]
fn rig4_summary_prints_the_designed_gains() {
    let outcome = check(&rig4_text());
    let c = checked(&outcome);
    let model = model_from_checked(c).expect("model");
    let designed = designed_gains(c, &model);
    let used = arc_params(c, &model, ArcVariant::C1Lugre);
    let rows = summary::summarize(c);
    let text = summary::render(c, &rows);
    println!("{text}");
    assert_eq!(rows.len(), 4);
    for (i, row) in rows.iter().enumerate() {
        let d = designed[i].expect("actuated joint");
        let g = row.gains.as_ref().expect("gains in the summary");
        assert_eq!(g.designed, d);
        assert_eq!(g.used, gain_values(&used.joints[i].gains));
        // The fixture gives every gain but k_integral somewhere (the shared
        // section), so each is `spec`; K_I follows the given K1.
        for (k, given) in g.given.iter().enumerate() {
            assert_eq!(given.is_some(), k != K_INTEGRAL, "{} gain {k}", row.joint);
        }
        assert_eq!(g.used[K_INTEGRAL], g.used[0] * g.used[0] / 4.0);
    }
    // The swing block: dead times, ω_h, inertia, ω_m and the gains with the
    // rule's value beside the spec's.
    let swing = &text[text.find("joint swing").unwrap()..text.find("joint boom").unwrap()];
    let d = designed[0].unwrap();
    for part in [
        format!(
            "gain rule    D_F {:.1} ms, D_v {:.1} ms; ω_h,min {:.1} rad/s",
            d.force_dead_time * 1e3,
            d.motion_dead_time * 1e3,
            d.physics.omega_h
        ),
        format!(
            "inertia {} … {} kg·m²; ω_m {:.1} rad/s",
            summary::sig(d.physics.inertia[0]),
            summary::sig(d.physics.inertia[1]),
            d.motion_bandwidth
        ),
        format!("k_F 240 1/s (spec; rule {})", summary::sig(d.gains.k_force)),
        format!(
            "K2 2500 N·m·s/rad (spec; rule {})",
            summary::sig(d.gains.k2)
        ),
        format!("K1 20.0 1/s (spec; rule {})", summary::sig(d.gains.k1)),
        format!(
            "w1/w2 1.00e4 N/m (spec; rule {})",
            summary::sig(d.gains.coupling_weight)
        ),
        "γ_F 2500 N·m/rad (spec; rule".to_string(),
        "γ_m 1500 1/s² (spec; rule".to_string(),
    ] {
        assert!(swing.contains(&part), "missing {part:?} in\n{swing}");
    }
    // rig4: T = 1/300 s, one period of latency, 60 Hz valves with ζ 0.7.
    assert!(
        (d.force_dead_time - (0.5 / 300.0 + 1.0 / 300.0 + 1.4 / (120.0 * std::f64::consts::PI)))
            .abs()
            < 1e-12
    );
    assert_eq!(summary::sig(d.gains.k_force), "17.2");
}

#[test]
fn gains_the_spec_leaves_out_come_from_the_rule_and_say_so() {
    let text = rig4_text();
    // Drop every shared gain and the bucket's own: bucket then runs the rule.
    let start = text.find("  gains:\n    k1: 20 1/s").expect("shared gains");
    let end = text.find("  joint_gains:").expect("joint gains");
    let edited = format!("{}{}", &text[..start], &text[end..]);
    let jg = edited.find("  joint_gains:").expect("joint gains");
    let b0 = jg + edited[jg..].find("    bucket:").expect("bucket");
    let b1 = b0
        + edited[b0..]
            .find("  offside_pressure:")
            .expect("after joint_gains");
    let edited = format!("{}{}", &edited[..b0], &edited[b1..]);
    let (summary, warnings) = summary_of(&edited);
    let bucket =
        &summary[summary.find("joint bucket").unwrap()..summary.find("\n\ngravity check").unwrap()];
    for key in [
        "K1", "K_I", "K2", "K2s", "k_F", "k_p", "w1/w2", "γ_F", "γ1", "γ2", "γ_p", "γ_m",
    ] {
        let shown = bucket
            .split(", ")
            .flat_map(|s| s.split("  "))
            .find(|s| s.trim_start().starts_with(&format!("{key} ")))
            .unwrap_or_else(|| panic!("{key} missing in\n{bucket}"));
        assert!(shown.trim_end().ends_with("(rule)"), "{key}: {shown}");
    }
    assert!(bucket.contains("k_F 18.3 1/s (rule)"), "{bucket}");
    // The swing's own k_force 240 1/s is still given: marked and warned.
    assert!(summary.contains("k_F 240 1/s (spec; rule 17.2)"));
    let line = line_of(&edited, "k_force: 240 1/s");
    assert_eq!(
        warnings
            .iter()
            .map(|(p, l, _)| (p.as_str(), *l))
            .collect::<Vec<_>>(),
        [("controller.joint_gains.swing.k_force", line)]
    );
}

#[test]
fn a_force_loop_faster_than_the_dead_time_permits_is_warned_about_at_its_value() {
    let text = rig4_text();
    // 110 1/s: k_F·D_F = 0.96 rad on boom and arm (D_F 8.7 ms), inside the
    // 1 rad limit: no warning there.
    let slow = text.replace("    k_force: 120 1/s ", "    k_force: 110 1/s ");
    assert_ne!(slow, text);
    let (_, w) = summary_of(&slow);
    assert!(
        w.iter().all(|(p, _, _)| p != "controller.gains.k_force"),
        "{w:?}"
    );
    // 120 1/s: 1.05 rad on boom and arm, the joints the shared value reaches.
    let (_, w) = summary_of(&text);
    let line = line_of(&text, "    k_force: 120 1/s");
    let (_, l, msg) = w
        .iter()
        .find(|(p, _, _)| p == "controller.gains.k_force")
        .expect("warning at controller.gains.k_force");
    assert_eq!(*l, line);
    assert!(msg.contains("k_force = 120 1/s"), "{msg}");
    assert!(
        msg.contains("`boom` (1.05 rad at D_F = 8.7 ms; rule 17.2 1/s)")
            && msg.contains("`arm` (1.05 rad at D_F = 8.7 ms; rule 17.2 1/s)"),
        "{msg}"
    );
    assert!(
        !msg.contains("`swing`") && !msg.contains("`bucket`"),
        "{msg}"
    );
}

#[test]
fn pressure_loop_and_motion_gains_outside_the_rule_are_warned_about() {
    let text = rig4_text();
    // k_p 50 → 100 1/s: 0.87 rad at D_F (0.82 on the bucket), above 0.6.
    let edited = text
        .replace("    k_pressure: 50 1/s ", "    k_pressure: 100 1/s")
        // Arm: K2 + K2s = 12000 + 120 against the rule's 964: above 4×.
        .replace("      k2: 500 N*m*s/rad", "      k2: 12000 N*m*s/rad");
    let (_, w) = summary_of(&edited);
    let find = |path: &str| {
        w.iter()
            .find(|(p, _, _)| p == path)
            .unwrap_or_else(|| panic!("no warning at {path}: {w:?}"))
    };
    let (_, l, msg) = find("controller.gains.k_pressure");
    assert_eq!(*l, line_of(&edited, "k_pressure: 100 1/s"));
    assert!(msg.contains("`swing`") && msg.contains("`bucket`"), "{msg}");
    let (_, l, msg) = find("controller.joint_gains.arm.k2");
    assert_eq!(*l, line_of(&edited, "k2: 12000 N*m*s/rad"));
    assert!(msg.contains("`arm` (K2 + K2s = 1.21e4 N·m·s/rad"), "{msg}");
    // Bucket: K2 + K2s = 3 + 0.8 against the rule's 33.8: below 1/4.
    let edited = text
        .replace("      k2: 30 N*m*s/rad", "      k2: 3 N*m*s/rad  ")
        .replace("      k2s: 8 N*m*s/rad", "      k2s: 0.8 N*m*s/rad");
    let (_, w) = summary_of(&edited);
    assert!(
        w.iter()
            .any(|(p, l, m)| p == "controller.joint_gains.bucket.k2"
                && *l == line_of(&edited, "k2: 3 N*m*s/rad")
                && m.contains("`bucket` (K2 + K2s = 3.80 N·m·s/rad")),
        "{w:?}"
    );
}
