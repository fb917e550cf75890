//! What every command shares: loading and checking a spec (with or without
//! its nominal model), the model capacity a spec runs at, the `--latency`
//! value, the unknown-controller message and writing to stdout.

use std::io::IsTerminal;
use std::process::ExitCode;

/// The model capacity the commands run a spec of `joints` joints at: the
/// smallest of 2, 4, 6, 12 that holds them (12 beyond, where loading the
/// model reports the excess).
pub fn capacity(joints: usize) -> usize {
    match joints {
        0..=2 => 2,
        3..=4 => 4,
        5..=6 => 6,
        _ => hydrac_core::MAX_DOF,
    }
}

/// The checked result of a load, or the exit code after printing why not:
/// 2 when the file could not be read, 1 (with the rendered diagnostics) for
/// an invalid spec.
pub(crate) fn checked_or_exit<T>(
    loaded: Result<hydrac_spec::Outcome<T>, String>,
) -> Result<T, ExitCode> {
    let outcome = loaded.map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })?;
    outcome.result.map_err(|diags| {
        let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
        eprint!("{}", diags.render_with(&outcome.sources, color));
        ExitCode::from(1)
    })
}

/// Loads and checks a spec; prints the diagnostics and returns the exit code
/// on failure (2 for I/O, 1 for an invalid spec).
pub(crate) fn load_checked(path: &std::path::Path) -> Result<hydrac_spec::Checked, ExitCode> {
    checked_or_exit(hydrac_spec::load(path))
}

/// Loads and checks a spec for its dynamics alone (`generate --only
/// model`: a full spec or one with only the kinematic tree); prints the
/// diagnostics and returns the exit code on failure, like [`load_checked`].
pub(crate) fn load_dynamics(
    path: &std::path::Path,
) -> Result<hydrac_spec::dynamics::CheckedDynamics, ExitCode> {
    checked_or_exit(hydrac_spec::dynamics::load_dynamics(path))
}

/// Loads and checks a spec and builds its nominal model. On failure the
/// diagnostics are printed and the exit code returned: 2 for I/O errors, 1
/// for an invalid spec.
pub(crate) fn load_model(
    path: &std::path::Path,
) -> Result<(hydrac_spec::Checked, hydrac_core::model::Model), ExitCode> {
    let checked = load_checked(path)?;
    let model = hydrac_spec::model::model_from_checked(&checked).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(1)
    })?;
    Ok((checked, model))
}

/// A `--latency` value: a time with its unit (`5 ms`, `1/300 s`) or a bare
/// number in seconds, at least 0.
pub fn parse_latency(text: &str) -> Result<f64, String> {
    parse_non_negative(
        text,
        "latency",
        hydrac_spec::units::Dimension::TIME,
        "time",
        "`5 ms` or `0`",
    )
}

/// A command-line quantity `name` of dimension `dim` (a bare number is
/// SI), at least 0: `what` names the dimension and `example` shows how to
/// write it in the messages.
pub(crate) fn parse_non_negative(
    text: &str,
    name: &str,
    dim: hydrac_spec::units::Dimension,
    what: &str,
    example: &str,
) -> Result<f64, String> {
    let q = hydrac_spec::units::parse_quantity(text).map_err(|e| e.to_string())?;
    if let Some(d) = q.dim
        && d != dim
    {
        return Err(format!("`{text}` is not a {what} (write e.g. {example})"));
    }
    if !(q.si.is_finite() && q.si >= 0.0) {
        return Err(format!("{name} `{text}` must be a {what} ≥ 0"));
    }
    Ok(q.si)
}

/// Says that `name` is no controller and lists those there are; exit 2.
pub(crate) fn unknown_controller(name: &str) -> ExitCode {
    eprintln!(
        "error: no controller `{name}`; available: {}",
        hydrac_runtime::controllers::CONTROLLERS.join(", ")
    );
    ExitCode::from(2)
}

/// Writes to stdout; a closed pipe (`hydrac schema | head`) is not an error.
pub(crate) fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}
