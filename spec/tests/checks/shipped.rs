//! The shipped manipulators and the URDF fixture check clean: no errors and
//! no warnings, so a warning added to them is a decision, not an accident.

use std::path::Path;

fn assert_clean(path: &str) {
    assert_clean_but(path, &[]);
}

/// No warnings except at the YAML paths in `allowed`.
fn assert_clean_but(path: &str, allowed: &[&str]) {
    let outcome = hydrac_spec::load(Path::new(path)).expect("spec file is readable");
    match &outcome.result {
        Ok(checked) => assert!(
            checked
                .warnings
                .items
                .iter()
                .all(|d| allowed.contains(&d.path.as_str())),
            "{path} has warnings:\n{}",
            checked.warnings.render(&outcome.sources)
        ),
        Err(d) => panic!("{path} is invalid:\n{}", d.render(&outcome.sources)),
    }
}

#[test]
fn shipped_specs_check_clean() {
    // The shipped gains are the rule's, refined by `hydrac tune`: none
    // leaves what the rule allows for the one-period latency.
    for name in ["planar2", "rig4", "subsea6", "dual12"] {
        assert_clean(&format!("manipulators/{name}.yaml"));
    }
}

#[test]
fn urdf_fixture_checks_clean_and_takes_its_joints_from_the_urdf() {
    let path = "tests/fixtures/urdf/planar2_urdf.yaml";
    assert_clean(path);
    let outcome = hydrac_spec::load(Path::new(path)).unwrap();
    let checked = outcome.result.unwrap();
    let names: Vec<&str> = checked
        .joints
        .iter()
        .map(|j| j.name.value.as_str())
        .collect();
    assert_eq!(names, ["shoulder", "elbow"]);
    // Joint data is located in the URDF (source 1), not in the YAML.
    assert_eq!(checked.joints[0].name.loc.source, 1);
    assert!(outcome.sources.files[1].0.ends_with("planar2.urdf"));
}

#[test]
fn wide_scaled_integer_signals_are_warned_about() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("manipulators/rig4.yaml");
    let text = std::fs::read_to_string(&path).expect("rig4.yaml");
    let swing = "{ binds: swing.position, start_bit: 0, length: 24, signed: true, scale: 1e-6 }";
    assert!(text.contains(swing));
    let warnings = |replacement: &str| {
        let edited = text.replace(swing, replacement);
        let dir = path.parent().expect("dir");
        let outcome = hydrac_spec::check("rig4.yaml", &edited, &hydrac_spec::DirReader(dir));
        // A wider position overlaps the pressures (errors); only the warning matters.
        let items = match outcome.result {
            Ok(checked) => checked.warnings.items,
            Err(d) => d.items,
        };
        items
            .iter()
            .filter(|d| d.message.contains("f64 round trip"))
            .map(|d| (d.path.clone(), d.loc.line))
            .collect::<Vec<_>>()
    };
    let line = text.lines().position(|l| l.contains(swing)).expect("line") as u32 + 1;
    // 52 bits with scale 1e-6: a 52-bit count came back one off in the codec.
    let w =
        warnings("{ binds: swing.position, start_bit: 0, length: 52, signed: true, scale: 1e-6 }");
    assert_eq!(
        w,
        vec![("rig.frames[2].signals[0].length".to_string(), line)]
    );
    // 50 bits, or 53 unscaled bits, are exact.
    assert!(
        warnings("{ binds: swing.position, start_bit: 0, length: 50, signed: true, scale: 1e-6 }")
            .is_empty()
    );
    assert!(
        warnings("{ binds: swing.position, start_bit: 0, length: 53, signed: true }").is_empty()
    );
}
