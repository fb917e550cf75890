//! Wording of findings from issue 12 (a new user's traps): each names what
//! is wrong in the user's terms, at the value. The corpus (`tests/bad`)
//! pins the locations and full renderings; these assert the words that
//! were wrong before.

use std::path::Path;

use hydrac_spec::{DirReader, Severity};

fn bad(name: &str) -> (String, Vec<hydrac_spec::Diagnostic>) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad");
    let text = std::fs::read_to_string(dir.join(name)).expect("corpus file");
    let outcome = hydrac_spec::check(name, &text, &DirReader(&dir));
    let diags = outcome.result.expect_err("rejected");
    (diags.render(&outcome.sources), diags.items)
}

fn errors(items: &[hydrac_spec::Diagnostic]) -> Vec<&hydrac_spec::Diagnostic> {
    items
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .collect()
}

#[test]
fn nan_and_infinity_are_not_quantities() {
    let (rendered, items) = bad("66-nan-as-quantity.yaml");
    let errors = errors(&items);
    // Both, each at its value, not only the first one the parser met.
    assert_eq!(errors.len(), 2, "{rendered}");
    for d in errors {
        assert!(
            d.message.contains("NaN and infinity are not quantities"),
            "{}",
            d.message
        );
    }
    assert!(!rendered.contains("policy"), "{rendered}");
    assert!(!rendered.contains("indentation"), "{rendered}");
}

#[test]
fn joint_names_are_said_to_be_ascii() {
    let (rendered, items) = bad("67-non-ascii-joint-name.yaml");
    let d = errors(&items)[0];
    assert!(d.message.contains("ASCII identifier"), "{rendered}");
    assert!(d.message.contains("`ö` is not ASCII"), "{rendered}");
    assert!(
        d.hint.as_deref().unwrap_or("").contains("ASCII letters"),
        "{rendered}"
    );
    let reference = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../docs/spec-reference.md"
    ))
    .expect("reference");
    assert!(
        reference.contains("Unique joint name, used by every other section: an ASCII identifier")
    );
}

#[test]
fn absurd_control_rates_are_errors_with_the_reason() {
    let (rendered, items) = bad("68-control-rate-absurd.yaml");
    let errors = errors(&items);
    assert_eq!(errors.len(), 1, "no cascade: {rendered}");
    assert!(errors[0].message.contains("1000 kHz"), "{rendered}");
    assert!(errors[0].message.contains("at most 20 kHz"), "{rendered}");
    assert!(
        errors[0].hint.as_deref().unwrap_or("").contains("CAN bus"),
        "{rendered}"
    );
}

#[test]
fn implausible_bare_numbers_are_read_back_in_the_meant_unit() {
    for (file, said) in [
        (
            "69-bare-bore-meant-mm.yaml",
            "reads as 50 m, implausible for `bore`; did you mean 50 mm?",
        ),
        (
            "70-bare-supply-meant-bar.yaml",
            "reads as 100 Pa, implausible for `constant_pressure`; did you mean 100 bar?",
        ),
        (
            "71-bare-phi-meant-deg.yaml",
            "reads as 80 rad, implausible for `phi`; did you mean 80 deg?",
        ),
        (
            "72-bare-flow-meant-l-per-min.yaml",
            "reads as 25 m^3/s, implausible for `rated_flow`; did you mean 25 L/min?",
        ),
        (
            "73-bare-limits-meant-deg.yaml",
            "reads as -20 rad, implausible for a revolute joint's limit; did you mean -20 deg?",
        ),
    ] {
        let (rendered, items) = bad(file);
        let errors = errors(&items);
        assert!(errors[0].message.contains(said), "{file}: {rendered}");
        // No cascade (geometry, trajectories) after the one mistake.
        assert!(
            errors.iter().all(|d| d.message.contains("has no unit")),
            "{file}: {rendered}"
        );
    }
    let (rendered, _) = bad("74-inverted-limits-in-deg.yaml");
    assert!(
        rendered.contains("lower limit 60 deg ≥ upper limit -20 deg"),
        "{rendered}"
    );
    assert!(rendered.contains("1 error(s)"), "{rendered}");
}

#[test]
fn rack_pinion_hint_says_x0_and_names_the_urdf() {
    let (rendered, items) = bad("75-rack-pinion-without-x0.yaml");
    let hint = errors(&items)[0].hint.clone().unwrap_or_default();
    assert!(
        hint.contains("set `x0`") && hint.contains("125.7 mm"),
        "{rendered}"
    );
    assert!(!hint.contains("retracted_length"), "{rendered}");
    assert!(hint.contains("planar2.urdf line 15"), "{rendered}");
}

/// Serves the shipped planar2 URDF with the shoulder's range widened to
/// ±3.2 rad (past a turn), as a URDF exported with generous limits.
struct WideUrdf;

impl hydrac_spec::FileReader for WideUrdf {
    fn read(&self, _: &str) -> Result<String, String> {
        let urdf = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/urdf/planar2.urdf"
        ))
        .map_err(|e| e.to_string())?;
        Ok(urdf.replacen(
            r#"lower="-1.5708" upper="1.5708""#,
            r#"lower="-3.2" upper="3.2""#,
            1,
        ))
    }
}

#[test]
fn the_spec_narrows_urdf_joint_limits() {
    let spec = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/urdf/planar2_urdf.yaml"
    ))
    .expect("fixture");
    // Without narrowing: the URDF's range is out of stroke and over a turn.
    let outcome = hydrac_spec::check("wide.yaml", &spec, &WideUrdf);
    let rendered = outcome
        .result
        .expect_err("rejected")
        .render(&outcome.sources);
    assert!(
        rendered.contains("revolute range exceeds one turn"),
        "{rendered}"
    );
    assert!(
        rendered.contains("urdf.joints.shoulder.limits"),
        "{rendered}"
    );
    // Narrowed next to `urdf:`: accepted without those findings, and the
    // checked joint carries the spec's limits.
    let narrowed = spec.replacen(
        "  file: planar2.urdf",
        "  joints:\n    shoulder: { limits: [-90 deg, 90 deg] }\n    elbow: { passive: false }\n  file: planar2.urdf",
        1,
    );
    let outcome = hydrac_spec::check("narrowed.yaml", &narrowed, &WideUrdf);
    let checked = match outcome.result {
        Ok(c) => c,
        Err(d) => panic!("{}", d.render(&outcome.sources)),
    };
    assert!(
        checked.warnings.items.is_empty(),
        "{}",
        checked.warnings.render(&outcome.sources)
    );
    let shoulder = &checked.joints[0];
    assert_eq!(shoulder.name.value, "shoulder");
    assert!((shoulder.limits.value[1].si - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    assert_eq!(shoulder.limits.loc.source, 0, "located in the spec");
    // `passive: true` there is the same as listing the joint in `passive`.
    let passive = spec.replacen(
        "  file: planar2.urdf",
        "  joints: { elbow: { passive: true } }\n  file: planar2.urdf",
        1,
    );
    let outcome = hydrac_spec::check(
        "passive.yaml",
        &passive,
        &DirReader(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/urdf"
        ))),
    );
    // The elbow has a cylinder, so marking it passive is refused: proof that
    // the setting reached the joint.
    let rendered = outcome
        .result
        .expect_err("a passive joint with a cylinder")
        .render(&outcome.sources);
    assert!(rendered.contains("joint `elbow` is marked"), "{rendered}");
}
