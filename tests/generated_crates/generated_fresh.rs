//! The committed `generated/<name>/` crates are what the generator makes of
//! the shipped specs today (regenerated in memory), every shipped spec has
//! one, and `hydrac generate --check` agrees.

use std::path::{Path, PathBuf};
use std::process::Command;

use hydrac_codegen::{CrateInput, GeneratedCrate, generate_crate};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shipped specs, as paths relative to the workspace root.
fn shipped() -> Vec<String> {
    let mut specs: Vec<String> = std::fs::read_dir(root().join("spec/manipulators"))
        .expect("spec/manipulators")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".yaml"))
        .map(|n| format!("spec/manipulators/{n}"))
        .collect();
    specs.sort();
    specs
}

/// What `hydrac generate <rel>` would write, and the command.
fn regenerate(rel: &str) -> (String, GeneratedCrate, String) {
    let outcome = hydrac_spec::load(&root().join(rel)).expect("read spec");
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
    let krate = generate_crate(&g.model, &input).expect("generate");
    (g.name.clone(), krate, command)
}

#[test]
fn committed_crates_are_fresh() {
    let mut stale = Vec::new();
    for rel in shipped() {
        let (name, krate, command) = regenerate(&rel);
        for f in &krate.files {
            let path = Path::new("generated").join(&name).join(f.path);
            let committed = std::fs::read_to_string(root().join(&path)).unwrap_or_default();
            if committed != f.contents {
                stale.push(format!("{}: run `{command}` and commit", path.display()));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "generated code is stale:\n{}",
        stale.join("\n")
    );
}

/// What `hydrac generate <rel>` writes to `generated/<name>-ffi/` (the
/// committed FFI crates are kept fresh without `--ffi`).
fn regenerate_ffi(rel: &str) -> (String, hydrac_codegen::ffi::GeneratedFfi, String) {
    let outcome = hydrac_spec::load(&root().join(rel)).expect("read spec");
    let checked = outcome.result.expect("shipped spec is valid");
    let g = hydrac_spec::controller_params::generator_input(&checked).expect("model");
    let command = format!("hydrac generate {rel} --ffi");
    let variants: Vec<_> = g.controllers.iter().map(|c| c.variant).collect();
    let main_crate = format!("../{}", g.name);
    let input = hydrac_codegen::ffi::FfiInput {
        name: &g.name,
        description: g.description.as_deref(),
        command: &command,
        joints: &g.joints,
        variants: &variants,
        main_crate: &main_crate,
        core: "../../core",
        standalone: false,
    };
    let krate = hydrac_codegen::ffi::generate_ffi_crate(&input).expect("generate");
    (g.name.clone(), krate, command)
}

#[test]
fn committed_ffi_crates_are_fresh() {
    let mut stale = Vec::new();
    for rel in shipped() {
        let (name, krate, command) = regenerate_ffi(&rel);
        for f in &krate.files {
            let path = Path::new("generated")
                .join(format!("{name}-ffi"))
                .join(&f.path);
            let committed = std::fs::read_to_string(root().join(&path)).unwrap_or_default();
            if committed != f.contents {
                stale.push(format!("{}: run `{command}` and commit", path.display()));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "generated FFI code is stale:\n{}",
        stale.join("\n")
    );
}

#[test]
fn check_fails_when_the_ffi_header_is_stale() {
    let dir = std::env::temp_dir().join(format!("hydrac-fresh-ffi-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("planar2");
    let out_s = out.to_string_lossy().into_owned();
    let wrote = hydrac(&[
        "generate",
        "spec/manipulators/planar2.yaml",
        "-o",
        &out_s,
        "--ffi",
    ]);
    assert!(
        wrote.status.success(),
        "{}",
        String::from_utf8_lossy(&wrote.stderr)
    );
    // Stand-alone: its own profiles, the sibling crate by a relative path.
    let cargo = std::fs::read_to_string(dir.join("planar2-ffi/Cargo.toml")).expect("Cargo.toml");
    assert!(
        cargo.contains("hydrac-planar2 = { path = \"../planar2\" }")
            && cargo.contains("[profile.release]\npanic = \"abort\"\n"),
        "{cargo}"
    );
    // Without --ffi the existing FFI crate is checked too.
    let ok = hydrac(&[
        "generate",
        "--check",
        "spec/manipulators/planar2.yaml",
        "-o",
        &out_s,
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let header = dir.join("planar2-ffi/include/hydrac_planar2.h");
    let text = std::fs::read_to_string(&header).expect("header");
    std::fs::write(&header, text.replace("double q[2];", "double q[3];")).expect("edit");
    let stale = hydrac(&[
        "generate",
        "--check",
        "spec/manipulators/planar2.yaml",
        "-o",
        &out_s,
    ]);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(stale.status.code(), Some(1));
    let err = String::from_utf8_lossy(&stale.stderr);
    assert!(
        err.contains("include/hydrac_planar2.h")
            && err.contains(&format!(
                "run `hydrac generate spec/manipulators/planar2.yaml -o {out_s} --ffi` and commit"
            )),
        "{err}"
    );
}

#[test]
fn every_generated_crate_is_a_workspace_member() {
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).expect("Cargo.toml");
    for rel in shipped() {
        let (name, _, _) = regenerate(&rel);
        assert!(
            manifest.contains(&format!("\"generated/{name}\"")),
            "generated/{name} is not in the workspace members"
        );
        assert!(
            manifest.contains(&format!("\"generated/{name}-ffi\"")),
            "generated/{name}-ffi is not in the workspace members"
        );
    }
}

fn hydrac(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_hydrac"))
        .args(args)
        .current_dir(root())
        .output()
        .expect("run hydrac")
}

#[test]
fn check_passes_on_the_committed_crate_and_names_the_command_when_stale() {
    let ok = hydrac(&["generate", "--check", "spec/manipulators/planar2.yaml"]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );

    // A copy with one file edited is stale.
    let dir = std::env::temp_dir().join(format!("hydrac-fresh-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let dir_s = dir.to_string_lossy().into_owned();
    let wrote = hydrac(&["generate", "spec/manipulators/planar2.yaml", "-o", &dir_s]);
    assert!(
        wrote.status.success(),
        "{}",
        String::from_utf8_lossy(&wrote.stderr)
    );
    // Stand-alone outside the workspace (`.ci/run` builds one there): no
    // `workspace = true` keys, this checkout's hydrac-core by absolute path,
    // its own dev profile.
    let cargo = std::fs::read_to_string(dir.join("Cargo.toml")).expect("Cargo.toml");
    assert!(!cargo.contains("workspace"), "{cargo}");
    let core = root().join("core").canonicalize().expect("core");
    assert!(
        cargo.contains(&format!(
            "hydrac-core = {{ path = \"{}\" }}",
            core.display()
        )),
        "{cargo}"
    );
    assert!(cargo.contains("[profile.dev]\ndebug = false\n"), "{cargo}");
    // Inside the workspace: the member's relative path, the root's profiles.
    let member = std::fs::read_to_string(root().join("generated/planar2/Cargo.toml"))
        .expect("generated/planar2/Cargo.toml");
    assert!(
        member.contains("hydrac-core = { path = \"../../core\" }") && !member.contains("[profile"),
        "{member}"
    );
    let again = hydrac(&[
        "generate",
        "--check",
        "spec/manipulators/planar2.yaml",
        "-o",
        &dir_s,
    ]);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    let model = dir.join("src/model.rs");
    let text = std::fs::read_to_string(&model).expect("model.rs");
    std::fs::write(&model, text.replace("libm::sin", "libm::cos")).expect("edit");
    let stale = hydrac(&[
        "generate",
        "--check",
        "spec/manipulators/planar2.yaml",
        "-o",
        &dir_s,
    ]);
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(stale.status.code(), Some(1));
    let err = String::from_utf8_lossy(&stale.stderr);
    assert!(
        err.contains("src/model.rs")
            && err.contains(&format!(
                "run `hydrac generate spec/manipulators/planar2.yaml -o {dir_s}` and commit"
            )),
        "{err}"
    );
}

#[test]
fn stats_print_counts_before_and_after() {
    let out = hydrac(&[
        "generate",
        "--check",
        "--stats",
        "spec/manipulators/subsea6.yaml",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let rnea = text
        .lines()
        .find(|l| l.starts_with("rnea "))
        .expect("an rnea row");
    let numbers: Vec<usize> = rnea
        .split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect();
    let (traced, folded, emitted) = (numbers[0], numbers[1], numbers[2]);
    assert!(
        traced > folded && folded >= emitted && emitted <= 900,
        "{rnea}"
    );
}

/// Every committed step marks the law's stages (DESIGN §9) in stage order:
/// 1–6 once, 7 once per actuated joint in joint order, then 8.
#[test]
fn committed_steps_mark_every_stage_in_order() {
    for dir in ["planar2", "rig4", "subsea6", "dual12"] {
        for module in ["c1", "c2", "coupled"] {
            let path = root().join(format!("generated/{dir}/src/{module}.rs"));
            let code = std::fs::read_to_string(&path).expect("generated module");
            let marks: Vec<&str> = code
                .lines()
                .filter_map(|l| l.trim().strip_prefix("// Stage "))
                .collect();
            let numbers: Vec<u32> = marks
                .iter()
                .map(|m| {
                    let n = m.split([' ', ':']).next().unwrap_or("");
                    n.parse()
                        .unwrap_or_else(|_| panic!("{}: mark `{m}`", path.display()))
                })
                .collect();
            let joints = marks.iter().filter(|m| m.starts_with("7 [joint ")).count();
            let mut want: Vec<u32> = (1..=6).collect();
            want.extend(std::iter::repeat_n(7, joints));
            want.push(8);
            assert!(joints >= 2, "{}: {marks:?}", path.display());
            assert_eq!(numbers, want, "{}: {marks:?}", path.display());
            let order: Vec<usize> = marks
                .iter()
                .filter_map(|m| m.strip_prefix("7 [joint "))
                .filter_map(|m| m.split(']').next()?.parse().ok())
                .collect();
            assert!(order.is_sorted(), "{}: {marks:?}", path.display());
        }
    }
}
