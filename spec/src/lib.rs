//! hydrac-spec: the manipulator description language.
//!
//! [`parse`] is the single entry point from YAML text to a typed [`Spec`]; it
//! runs the structural pass (every unknown key, type and unit problem at once)
//! and then serde. [`check`] adds the engineering validation and returns a
//! [`Checked`] spec with its resolved kinematic tree. [`load`] does the same
//! from a file, reading any URDF the spec names. File I/O lives only in
//! [`load`] so tests and the proc-macro can feed text directly.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod can_map;
pub mod controller_params;
pub mod diag;
pub mod dynamics;
pub mod files;
pub mod inspection;
pub mod located;
pub mod model;
pub mod mount;
pub mod node;
pub mod reference;
pub mod resolve;
pub mod schema;
pub mod structure;
pub mod summary;
pub mod units;
pub mod urdf;
pub mod validate;

use std::path::Path;

pub use diag::{Diagnostic, Diagnostics, Severity, Sources};
pub use located::{Loc, Located, Q};
pub use schema::Spec;

/// Parses spec text into a typed [`Spec`]; on failure every structural
/// problem found is returned.
pub fn parse(file: &str, text: &str) -> Result<Spec, Diagnostics> {
    let tree = node::parse_tree(text, file).map_err(|d| Diagnostics { items: vec![d] })?;
    parse_tree_as(&tree, file, text, schema::json_schema())
}

/// The typed value of a parsed YAML tree whose structure `schema` checks
/// first (every unknown key, missing key and wrong type at once).
pub fn parse_tree_as<T: serde::de::DeserializeOwned>(
    tree: &node::Node,
    file: &str,
    text: &str,
    schema: &serde_json::Value,
) -> Result<T, Diagnostics> {
    let mut diags = Diagnostics::default();
    let mut found = Vec::new();
    structure::check(tree, schema, &mut found);
    if !found.is_empty() {
        diags.items = found;
        diags.sort();
        return Err(diags);
    }
    match node::parse_typed::<T>(text, file) {
        Ok(spec) => Ok(spec),
        Err(d) => {
            diags.push(d);
            Err(diags)
        }
    }
}

/// A spec that passed validation, with its resolved joints (from `joints` or
/// the URDF) and any warnings.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The typed spec.
    pub spec: Spec,
    /// The kinematic tree in topological order (parents before children).
    pub joints: Vec<schema::Joint>,
    /// Warnings (no errors).
    pub warnings: Diagnostics,
    /// The directory the spec's relative file names (URDF, CSV, DBC)
    /// resolve against: the spec file's for [`load`], `.` for a spec
    /// checked from text.
    pub dir: std::path::PathBuf,
}

/// The result of checking: the sources read (for rendering) and either the
/// checked spec or the diagnostics.
#[derive(Debug)]
pub struct Outcome<T = Checked> {
    /// Every file read: the spec and any URDF.
    pub sources: Sources,
    /// The checked spec, or all findings.
    pub result: Result<T, Diagnostics>,
}

/// Reads extra files a spec names (URDF); the CLI reads from disk, tests may
/// serve text from memory.
pub trait FileReader {
    /// Returns the file's text or an error message.
    fn read(&self, path: &str) -> Result<String, String>;
}

/// Reads files relative to a directory, with the spec's limits
/// ([`files::read_text`]: regular files of at most
/// [`files::MAX_FILE_BYTES`], size checked before reading, bounded read).
pub struct DirReader<'a>(pub &'a Path);

impl FileReader for DirReader<'_> {
    fn read(&self, path: &str) -> Result<String, String> {
        files::read_text(&self.0.join(path), files::MAX_FILE_BYTES).map_err(|e| e.to_string())
    }
}

/// Parses and validates spec text; `files` resolves paths the spec names.
pub fn check(file: &str, text: &str, files: &dyn FileReader) -> Outcome {
    let mut sources = Sources::new(file, text);
    let result = parse(file, text).and_then(|spec| validate::validate(spec, &mut sources, files));
    Outcome { sources, result }
}

/// [`check`] for designing mounts: a mount that misses the stroke is a
/// warning, so `hydrac mount` can propose a mount for the spec it fails.
pub fn check_for_mount_design(file: &str, text: &str, files: &dyn FileReader) -> Outcome {
    let mut sources = Sources::new(file, text);
    let result = parse(file, text)
        .and_then(|spec| validate::validate_for_mount_design(spec, &mut sources, files));
    Outcome { sources, result }
}

/// Reads a spec file and checks it. Returns `Err` only when the file cannot
/// be read (missing, unreadable); an oversized or non-UTF-8 file is an
/// [`Outcome`] with a located diagnostic like any other bad spec.
pub fn load(path: &Path) -> Result<Outcome, String> {
    load_with(path, check, |c, dir| c.dir = dir)
}

/// Reads a spec file (bounded, UTF-8) and checks it with `check`; `set_dir`
/// gives the checked result the spec's directory. See [`load`].
pub fn load_with<T>(
    path: &Path,
    check: impl FnOnce(&str, &str, &dyn FileReader) -> Outcome<T>,
    set_dir: impl FnOnce(&mut T, std::path::PathBuf),
) -> Result<Outcome<T>, String> {
    let name = path.display().to_string();
    // Refusals that are about the file, not a position in it, have no
    // location; the renderer then names the file alone.
    let refuse = |message: String, hint: &str| Outcome {
        sources: Sources::new(name.clone(), String::new()),
        result: Err(Diagnostics {
            items: vec![Diagnostic::error("", Loc::default(), message).hint(hint)],
        }),
    };
    let text = match files::read_text(path, node::MAX_INPUT_BYTES as u64) {
        Ok(text) => text,
        Err(files::FileError::Io(e)) => return Err(format!("cannot read {name}: {e}")),
        Err(e @ (files::FileError::TooLarge { .. } | files::FileError::Grew { .. })) => {
            return Ok(refuse(
                format!("{name} is too large for a manipulator spec: {e}"),
                "a spec is a few kB; check that the path names the spec and not a log or data file",
            ));
        }
        Err(e @ files::FileError::NotRegular(_)) => {
            return Ok(refuse(
                format!("{name} is not a spec file: {e}"),
                "name the spec's YAML file",
            ));
        }
        Err(files::FileError::NotUtf8 {
            valid_up_to,
            prefix,
        }) => {
            let line = prefix.matches('\n').count() + 1;
            let col = prefix.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            let loc = Loc::at_line_col(&prefix, line, col, 0);
            return Ok(Outcome {
                sources: Sources::new(name.clone(), prefix),
                result: Err(Diagnostics {
                    items: vec![
                        Diagnostic::error(
                            "",
                            loc,
                            format!("byte {valid_up_to} is not valid UTF-8"),
                        )
                        .hint("save the spec as UTF-8 text"),
                    ],
                }),
            });
        }
    };
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut outcome = check(&name, &text, &DirReader(dir));
    if let Ok(c) = &mut outcome.result {
        set_dir(c, dir.to_path_buf());
    }
    Ok(outcome)
}
