//! `hydrac generate --only model`: a spec with only the kinematic tree (a
//! URDF arm without hydraulics) gives a crate of the model functions alone,
//! whose RNEA, Slotine–Li, M and G are the full spec's statement for
//! statement; bad dynamics-only specs are located. (`.ci/run` builds the
//! written crate outside the workspace.)

use crate::common::hydrac;

const DYNAMICS: &str = "spec/tests/fixtures/urdf/planar2_dynamics.yaml";
const FULL: &str = "spec/tests/fixtures/urdf/planar2_urdf.yaml";

/// The text of `pub fn name(` … its closing brace at column 0.
fn function<'a>(code: &'a str, name: &str) -> &'a str {
    let start = code
        .find(&format!("pub fn {name}("))
        .unwrap_or_else(|| panic!("`{name}` in model.rs"));
    let end = code[start..].find("\n}\n").expect("closing brace") + start + 3;
    &code[start..end]
}

#[test]
fn a_urdf_arm_without_hydraulics_gives_the_full_specs_dynamics() {
    let dir = std::env::temp_dir().join(format!("hydrac-model-only-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = hydrac(&[
        "generate",
        "--only",
        "model",
        DYNAMICS,
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut files: Vec<String> = walk(&dir);
    files.sort();
    assert_eq!(files, ["Cargo.toml", "src/lib.rs", "src/model.rs"]);
    let model = std::fs::read_to_string(dir.join("src/model.rs")).unwrap();
    let lib = std::fs::read_to_string(dir.join("src/lib.rs")).unwrap();
    assert!(lib.contains("pub const DOF: usize = 2;"), "{lib}");
    assert!(!lib.contains("pub mod c1"), "{lib}");

    // The full spec (same URDF, with cylinders and hydraulics), generated in memory.
    let outcome = hydrac_spec::load(std::path::Path::new(FULL)).expect("read");
    let checked = outcome.result.expect("planar2_urdf is valid");
    let g = hydrac_spec::controller_params::generator_input(&checked).expect("model");
    let input = hydrac_codegen::CrateInput {
        name: &g.name,
        description: g.description.as_deref(),
        command: "x",
        joints: &g.joints,
        controllers: &g.controllers,
        home: hydrac_codegen::krate::Home::GENERATED,
        plant: g.plant,
    };
    let full = hydrac_codegen::generate_crate(&g.model, &input).expect("full crate");
    let full_model = full.file("src/model.rs").expect("model.rs");
    for f in ["rnea", "passivity_rnea", "mass_matrix", "gravity"] {
        assert_eq!(
            function(&model, f),
            function(full_model, f),
            "`{f}` differs"
        );
    }
    // `--check` agrees with what was written; a second spelling of the
    // command is the same crate.
    let check = hydrac(&[
        "generate",
        "--only",
        "model",
        DYNAMICS,
        "-o",
        dir.to_str().unwrap(),
        "--check",
    ]);
    assert!(
        check.status.success(),
        "{}",
        String::from_utf8_lossy(&check.stderr)
    );
    // Without --only the dynamics-only spec is not a full spec: located.
    let plain = hydrac(&["generate", DYNAMICS, "-o", dir.to_str().unwrap(), "--check"]);
    assert_eq!(plain.status.code(), Some(1));
    let err = String::from_utf8_lossy(&plain.stderr);
    assert!(err.contains("hydraulics"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn walk(dir: &std::path::Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(
                    p.strip_prefix(dir)
                        .unwrap()
                        .to_string_lossy()
                        .replace('\\', "/"),
                );
            }
        }
    }
    out
}

#[test]
fn bad_dynamics_only_specs_are_located() {
    let dir = std::env::temp_dir().join(format!("hydrac-model-only-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(
        "spec/tests/fixtures/urdf/planar2.urdf",
        dir.join("planar2.urdf"),
    )
    .unwrap();
    let cases = [
        (
            "name: arm\ngravty: [0, 0, -9.81]\nurdf: { file: planar2.urdf }\n",
            "2:1",
            "did you mean `gravity`",
        ),
        ("name: arm\n", "1:7", "neither `joints` nor `urdf`"),
        (
            "name: 9arm\nurdf: { file: planar2.urdf }\n",
            "1:7",
            "cannot name a crate",
        ),
        (
            "name: arm\nurdf: { file: planar2.urdf, joints: { elbw: { limits: [-1, 1] } } }\n",
            "2:39",
            "did you mean `elbow`",
        ),
    ];
    for (k, (text, at, what)) in cases.iter().enumerate() {
        let spec = dir.join(format!("bad{k}.yaml"));
        std::fs::write(&spec, text).unwrap();
        let out = hydrac(&[
            "generate",
            "--only",
            "model",
            spec.to_str().unwrap(),
            "--check",
        ]);
        assert_eq!(out.status.code(), Some(1), "case {k}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("bad{k}.yaml:{at}")),
            "case {k}: {err}"
        );
        assert!(err.contains(what), "case {k}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
