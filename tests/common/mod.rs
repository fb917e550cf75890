//! Helpers shared by the tests that run the `hydrac` binary.

use std::process::{Command, Output};

/// Runs the built `hydrac` with `args` from the workspace root.
pub fn hydrac(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hydrac"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run hydrac")
}

/// The paper's rig, the default spec of the CLI tests.
#[allow(dead_code)] // not every test binary runs rig4
pub const RIG4: &str = "spec/manipulators/rig4.yaml";
