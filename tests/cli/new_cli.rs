//! `hydrac new`: the scaffold's files, a spec that checks clean under its
//! new name, and refusals (bad name, non-empty directory). `.ci/run` builds
//! and runs a scaffolded crate (its compiled C1 in `hydrac sim`).

use crate::common::hydrac;

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hydrac-new-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn scaffolds_a_spec_and_a_crate() {
    let dir = temp_dir("ok").join("my_arm");
    let out = hydrac(&["new", dir.to_str().expect("utf-8 path")]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for f in [
        "Cargo.toml",
        "my_arm.yaml",
        "src/main.rs",
        "README.md",
        "Cargo.lock",
    ] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    let main = std::fs::read_to_string(dir.join("src/main.rs")).expect("main.rs");
    assert!(main.contains("hydrac_macros::controller!(\"my_arm.yaml\")"));
    assert!(main.contains("hydrac::main_with"));
    let cargo = std::fs::read_to_string(dir.join("Cargo.toml")).expect("Cargo.toml");
    assert!(cargo.contains("name = \"my_arm\"") && cargo.contains("[workspace]"));
    // Build time (docs/compiler.md): the shipped specs' generated crates are
    // not compiled into the user's crate, and the spec language is built
    // without optimization.
    assert!(
        cargo.contains("default-features = false }"),
        "hydrac with its shipped controllers:\n{cargo}"
    );
    for profile in ["release", "dev"] {
        let table = format!("[profile.{profile}.package.hydrac-spec]\nopt-level = 0\n");
        assert!(cargo.contains(&table), "no {table} in\n{cargo}");
    }
    let spec = dir.join("my_arm.yaml");
    let check = hydrac(&["check", spec.to_str().expect("utf-8 path")]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    let text = std::fs::read_to_string(&spec).expect("spec");
    assert!(text.contains("\nname: my_arm\n"));
    // A second time into the same, now non-empty, directory is refused.
    let again = hydrac(&["new", dir.to_str().expect("utf-8 path")]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("not empty"));
    let _ = std::fs::remove_dir_all(dir.parent().expect("parent"));
}

#[test]
fn refuses_a_name_that_is_no_identifier() {
    let dir = temp_dir("bad").join("9lives");
    let out = hydrac(&["new", dir.to_str().expect("utf-8 path")]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a valid manipulator name"));
    assert!(!dir.exists());
}
