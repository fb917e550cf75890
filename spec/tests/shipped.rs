//! The shipped manipulators and the URDF fixture check clean: no errors and
//! no warnings, so a warning added to them is a decision, not an accident.

use std::path::Path;

fn assert_clean(path: &str) {
    let outcome = hydrac_spec::load(Path::new(path)).expect("spec file is readable");
    match &outcome.result {
        Ok(checked) => assert!(
            checked.warnings.items.is_empty(),
            "{path} has warnings:\n{}",
            checked.warnings.render(&outcome.sources)
        ),
        Err(d) => panic!("{path} is invalid:\n{}", d.render(&outcome.sources)),
    }
}

#[test]
fn shipped_specs_check_clean() {
    for name in ["planar2", "rig4", "subsea6"] {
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
