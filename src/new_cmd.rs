//! `hydrac new <dir>`: scaffolds a manipulator of one's own — a YAML to edit
//! (a copy of the shipped two-joint `planar2`, renamed) and a small crate
//! that compiles its controllers in place with `hydrac_macros::controller!`
//! and runs them behind this very CLI ([`crate::main_with`]), so
//! `cargo run --release -- sim <name>.yaml --experiment set1 --controller c1`
//! simulates the user's arm with its own compiled C1 (and `rig`, `compare`,
//! `sweep` work the same).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The arguments of `hydrac new`.
#[derive(clap::Args, Debug)]
pub struct NewArgs {
    /// The directory to create; its last component names the manipulator
    /// and the crate (letters, digits, `_`, `-`; starting with a letter).
    pub dir: PathBuf,
}

/// The spec the scaffold starts from.
const TEMPLATE: &str = include_str!("../spec/manipulators/planar2.yaml");

/// The crates a scaffold builds at `opt-level = 0` in both profiles: the
/// spec language (hydrac-spec: YAML parsing, schema, validation,
/// diagnostics — serde code run once per command — and its parsers), the
/// code formatter of `hydrac generate` (syn, prettyplease) and the argument
/// parser. At the profiles' opt-level they were half of a scaffold's first
/// build (hydrac-spec alone 57 of 170 s, on the critical path); run time is
/// the controllers', the simulator's and the rest of the CLI's, which keep
/// it. docs/compiler.md, "Build time of a scaffolded crate".
const UNOPTIMIZED: [&str; 12] = [
    "hydrac-spec",
    "serde-saphyr",
    "annotate-snippets",
    "schemars",
    "miette",
    "can-dbc",
    "can-dbc-pest",
    "pest",
    "roxmltree",
    "syn",
    "prettyplease",
    "clap_builder",
];

/// The scaffold's `[profile.*.package.*]` tables for [`UNOPTIMIZED`].
fn unoptimized(root: &str) -> String {
    let mut s = format!(
        "# Built without optimization, which halves a first build: the spec language\n\
         # and its parsers (run once per command), the code formatter, the argument\n\
         # parser. The controllers, the simulator and the rest of the CLI keep the\n\
         # profile's opt-level. See {root}/docs/compiler.md (build time).\n"
    );
    for profile in ["release", "dev"] {
        for krate in UNOPTIMIZED {
            s.push_str(&format!(
                "[profile.{profile}.package.{krate}]\nopt-level = 0\n\n"
            ));
        }
    }
    s
}

/// This checkout, for the scaffold's path dependencies.
const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn valid_name(name: &str) -> bool {
    let mut c = name.chars();
    c.next().is_some_and(|f| f.is_ascii_alphabetic())
        && c.all(|x| x.is_ascii_alphanumeric() || x == '_' || x == '-')
}

fn files(name: &str) -> Vec<(PathBuf, String)> {
    let module = name.replace('-', "_");
    let root = ROOT.replace('\\', "/");
    let spec = TEMPLATE.replacen("name: planar2", &format!("name: {name}"), 1);
    let cargo = format!(
        "[package]\n\
         name = \"{name}\"\n\
         description = \"The controllers of the manipulator `{name}`, compiled from {name}.yaml by hydrac\"\n\
         version = \"0.1.0\"\n\
         edition = \"2024\"\n\
         publish = false\n\
         \n\
         [dependencies]\n\
         # hydrac's command line (sim, compare, sweep, rig, emulate, check, ...),\n\
         # without the controllers generated for hydrac's own shipped specs: this\n\
         # crate runs the ones it compiles from {name}.yaml (and the direct engine).\n\
         hydrac = {{ path = \"{root}\", default-features = false }}\n\
         # controller!(\"{name}.yaml\"): the compiler, at build time.\n\
         hydrac-macros = {{ path = \"{root}/codegen/macros\" }}\n\
         # What the compiled code calls.\n\
         hydrac-core = {{ path = \"{root}/core\" }}\n\
         libm = \"0.2\"\n\
         \n\
         # Closed-loop runs want optimized code even in debug builds; the compiled\n\
         # controller is one long straight-line function per variant, and full\n\
         # debug info for it can overflow rustc's stack (and is of no use).\n\
         [profile.dev]\n\
         opt-level = 2\n\
         debug = false\n\
         \n\
         {unoptimized}\
         # Not a member of any enclosing workspace.\n\
         [workspace]\n",
        unoptimized = unoptimized(&root),
    );
    let main = format!(
        "//! `{name}`: hydrac's command line with this manipulator's controllers\n\
         //! compiled in from `{name}.yaml`. Edit the YAML and rebuild: the controllers\n\
         //! are recompiled, and `sim`/`compare`/`sweep`/`rig` run them (the `engine:`\n\
         //! line says so) wherever the spec on the command line is this one.\n\
         \n\
         use hydrac::engines::Compiled;\n\
         use hydrac_core::arc::ArcVariant;\n\
         \n\
         /// The controllers and model functions of `{name}.yaml`.\n\
         #[allow(missing_docs)]\n\
         mod {module} {{\n\
         \x20   hydrac_macros::controller!(\"{name}.yaml\");\n\
         }}\n\
         \n\
         fn main() -> std::process::ExitCode {{\n\
         \x20   const N: usize = {module}::DOF;\n\
         \x20   let label = \"{name} (compiled in)\";\n\
         \x20   hydrac::main_with(vec![\n\
         \x20       Compiled::new::<N>(ArcVariant::C1Lugre, {module}::c1::FINGERPRINT, label, || {{\n\
         \x20           Box::new({module}::c1::controller())\n\
         \x20       }}),\n\
         \x20       Compiled::new::<N>(ArcVariant::C2CoulombViscous, {module}::c2::FINGERPRINT, label, || {{\n\
         \x20           Box::new({module}::c2::controller())\n\
         \x20       }}),\n\
         \x20       Compiled::new::<N>(ArcVariant::CoupledValve, {module}::coupled::FINGERPRINT, label, || {{\n\
         \x20           Box::new({module}::coupled::controller())\n\
         \x20       }}),\n\
         \x20   ])\n\
         }}\n"
    );
    let readme = format!(
        "# {name}\n\
         \n\
         A hydraulic manipulator described in `{name}.yaml` (start: a copy of hydrac's\n\
         two-joint `planar2`; see {root}/docs/spec-reference.md), with its adaptive\n\
         robust controllers compiled in by `hydrac_macros::controller!`.\n\
         \n\
         ```sh\n\
         cargo run --release -- check {name}.yaml                                       # validate the spec\n\
         cargo run --release -- sim {name}.yaml --experiment set1 --controller c1        # simulate with the compiled C1\n\
         cargo run --release -- compare {name}.yaml                                     # C1 vs C2 vs coupled vs PID\n\
         cargo run --release -- rig {name}.yaml --iface can0 --experiment set1 --dry-run # on the rig (see `rig --help`)\n\
         ```\n\
         \n\
         Edit the YAML and run again: the build recompiles the controllers from it.\n"
    );
    vec![
        (PathBuf::from("Cargo.toml"), cargo),
        (PathBuf::from(format!("{name}.yaml")), spec),
        (PathBuf::from("src/main.rs"), main),
        (PathBuf::from("README.md"), readme),
    ]
}

/// `hydrac new`: exit 0, 2 for a bad name, an existing non-empty directory
/// or an I/O error.
pub fn new(args: &NewArgs) -> ExitCode {
    let Some(name) = args.dir.file_name().and_then(|n| n.to_str()) else {
        eprintln!("error: `{}` names no directory", args.dir.display());
        return ExitCode::from(2);
    };
    if !valid_name(name) {
        eprintln!(
            "error: `{name}` is not a valid manipulator name: use letters, digits, `_` and `-`, starting with a letter"
        );
        return ExitCode::from(2);
    }
    if args.dir.read_dir().is_ok_and(|mut d| d.next().is_some()) {
        eprintln!(
            "error: {} exists and is not empty; choose a new directory",
            args.dir.display()
        );
        return ExitCode::from(2);
    }
    let mut all = files(name);
    // The workspace's lock file pins the same dependency versions.
    if let Ok(lock) = std::fs::read_to_string(Path::new(ROOT).join("Cargo.lock")) {
        all.push((PathBuf::from("Cargo.lock"), lock));
    }
    for (rel, text) in &all {
        let path = args.dir.join(rel);
        let written = path
            .parent()
            .map_or(Ok(()), std::fs::create_dir_all)
            .and_then(|()| std::fs::write(&path, text));
        if let Err(e) = written {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(2);
        }
    }
    crate::load::emit(&format!(
        "created {dir}: {name}.yaml (edit it), Cargo.toml, src/main.rs, README.md\n\
         next: cd {dir} && cargo run --release -- sim {name}.yaml --experiment set1 --controller c1\n",
        dir = args.dir.display()
    ));
    ExitCode::SUCCESS
}
