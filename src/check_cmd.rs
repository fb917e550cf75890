//! `hydrac check`: the diagnostics, and on a valid spec its engineering summary (text or `--json`).

use std::io::IsTerminal;
use std::process::ExitCode;

use hydrac_spec::summary;
use serde_json::json;

use crate::load::emit;

/// `hydrac check`.
pub(crate) fn check(path: &std::path::Path, as_json: bool) -> ExitCode {
    let outcome = match hydrac_spec::load(path) {
        Ok(o) => o,
        Err(e) => {
            if as_json {
                emit(&format!("{}\n", json!({ "valid": false, "io_error": e })));
            } else {
                eprintln!("error: {e}");
            }
            return ExitCode::from(2);
        }
    };
    let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
    match &outcome.result {
        Ok(checked) => {
            let rows = summary::summarize(checked);
            if as_json {
                let out = json!({
                    "valid": true,
                    "name": checked.spec.name.value,
                    "diagnostics": checked.warnings.to_json(&outcome.sources),
                    "joints": summary::to_json(&rows),
                });
                emit(&format!(
                    "{}\n",
                    serde_json::to_string_pretty(&out).unwrap_or_default()
                ));
            } else {
                if !checked.warnings.items.is_empty() {
                    eprint!("{}", checked.warnings.render_with(&outcome.sources, color));
                }
                emit(&summary::render(checked, &rows));
                emit(&format!("\n{}: valid\n", path.display()));
            }
            ExitCode::SUCCESS
        }
        Err(diags) => {
            if as_json {
                let out = json!({ "valid": false, "diagnostics": diags.to_json(&outcome.sources) });
                emit(&format!(
                    "{}\n",
                    serde_json::to_string_pretty(&out).unwrap_or_default()
                ));
            } else {
                eprint!("{}", diags.render_with(&outcome.sources, color));
            }
            ExitCode::from(1)
        }
    }
}
