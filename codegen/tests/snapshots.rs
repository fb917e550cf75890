//! insta snapshots of the emitted code: the whole planar2 crate and the
//! rig4 crate (model functions, plant and C1), as `hydrac generate` writes them.

use hydrac_codegen::{CrateInput, GeneratedCrate, generate_crate};

/// The crate of a shipped spec, with the header `hydrac generate` writes.
fn generated(name: &str) -> GeneratedCrate {
    let rel = format!("spec/manipulators/{name}.yaml");
    let path = format!("{}/../{rel}", env!("CARGO_MANIFEST_DIR"));
    let outcome = hydrac_spec::load(std::path::Path::new(&path)).expect("read spec");
    let checked = outcome.result.expect("shipped spec is valid");
    let g = hydrac_spec::controller_params::generator_input(&checked).expect("model");
    let command = format!("hydrac generate {rel}");
    let input = CrateInput {
        name: &g.name,
        description: g.description.as_deref(),
        command: &command,
        joints: &g.joints,
        controllers: &g.controllers,
        home: hydrac_codegen::krate::Home::GENERATED,
        plant: g.plant,
    };
    generate_crate(&g.model, &input).expect("generate")
}

#[test]
fn planar2_crate() {
    let k = generated("planar2");
    assert_eq!(k.package, "hydrac-planar2");
    let paths: Vec<&str> = k.files.iter().map(|f| f.path).collect();
    assert_eq!(
        paths,
        [
            "Cargo.toml",
            "src/lib.rs",
            "src/model.rs",
            "src/plant.rs",
            "src/c1.rs",
            "src/c2.rs",
            "src/coupled.rs"
        ]
    );
    for f in &k.files {
        insta::assert_snapshot!(format!("planar2__{}", f.path.replace('/', "_")), f.contents);
    }
}

/// rig4: everything but C2 and the coupled baseline, whose code has the
/// same structure as C1's (the freshness test covers their text).
#[test]
fn rig4_crate() {
    let k = generated("rig4");
    for f in k
        .files
        .iter()
        .filter(|f| !matches!(f.path, "src/c2.rs" | "src/coupled.rs"))
    {
        insta::assert_snapshot!(format!("rig4__{}", f.path.replace('/', "_")), f.contents);
    }
}

#[test]
fn generation_is_deterministic() {
    assert_eq!(generated("subsea6"), generated("subsea6"));
    assert_eq!(generated("dual12"), generated("dual12"));
}

/// rig4's C ABI crate: the FFI wrapper and the C header.
#[test]
fn rig4_ffi_crate() {
    let rel = "spec/manipulators/rig4.yaml";
    let path = format!("{}/../{rel}", env!("CARGO_MANIFEST_DIR"));
    let outcome = hydrac_spec::load(std::path::Path::new(&path)).expect("read spec");
    let checked = outcome.result.expect("shipped spec is valid");
    let g = hydrac_spec::controller_params::generator_input(&checked).expect("model");
    let command = format!("hydrac generate {rel} --ffi");
    let variants: Vec<_> = g.controllers.iter().map(|c| c.variant).collect();
    let input = hydrac_codegen::ffi::FfiInput {
        name: &g.name,
        description: g.description.as_deref(),
        command: &command,
        joints: &g.joints,
        variants: &variants,
        main_crate: "../rig4",
        core: "../../core",
        standalone: false,
    };
    let k = hydrac_codegen::ffi::generate_ffi_crate(&input).expect("generate");
    assert_eq!(k.package, "hydrac-rig4-ffi");
    let paths: Vec<&str> = k.files.iter().map(|f| f.path.as_str()).collect();
    assert_eq!(
        paths,
        [
            "Cargo.toml",
            "src/lib.rs",
            "src/abi.rs",
            "include/hydrac_rig4.h"
        ]
    );
    for f in &k.files {
        insta::assert_snapshot!(
            format!("rig4_ffi__{}", f.path.replace('/', "_")),
            f.contents
        );
    }
}
