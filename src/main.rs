//! The `hydrac` command line: check a manipulator spec, inspect its dynamics
//! at a pose, print the language's schema. Exit codes: 0 valid, 1 invalid spec, 2 usage or I/O error.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use serde_json::json;

use hydrac_spec::{reference, schema, summary};

#[derive(Parser)]
#[command(
    name = "hydrac",
    version,
    about = "Compiler for hydraulic manipulator controllers"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a manipulator spec and print an engineering summary.
    Check {
        /// The spec file (YAML).
        spec: PathBuf,
        /// Print the summary and diagnostics as JSON.
        #[arg(long)]
        json: bool,
    },
    /// Evaluate the model at one pose: cylinder lengths x, J_h, chamber
    /// volumes, M(q), C(q,q̇)·q̇, G(q) and the RNEA torque.
    Inspect {
        /// The spec file (YAML).
        spec: PathBuf,
        /// Joint positions, comma-separated in joint order; units allowed
        /// (`"20 deg, -0.3, 0.1 m"`). Default: mid-range.
        #[arg(long, allow_hyphen_values = true)]
        q: Option<String>,
        /// Joint velocities (rad/s or m/s; units allowed). Default: 0.
        #[arg(long, allow_hyphen_values = true)]
        qd: Option<String>,
        /// Joint accelerations (rad/s² or m/s²; units allowed). Default: 0.
        #[arg(long, allow_hyphen_values = true)]
        qdd: Option<String>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Print the JSON Schema of the spec language (for editors).
    Schema {
        /// Print the Markdown reference (docs/spec-reference.md) instead.
        #[arg(long)]
        markdown: bool,
    },
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    match cli.command {
        Command::Check { spec, json } => check(&spec, json),
        Command::Inspect {
            spec,
            q,
            qd,
            qdd,
            json,
        } => inspect(&spec, [q, qd, qdd], json),
        Command::Schema { markdown } => {
            let schema = schema::json_schema();
            if markdown {
                emit(&reference::markdown(schema));
            } else {
                emit(&format!(
                    "{}\n",
                    serde_json::to_string_pretty(schema).unwrap_or_default()
                ));
            }
            ExitCode::SUCCESS
        }
    }
}

fn check(path: &std::path::Path, as_json: bool) -> ExitCode {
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

/// `hydrac inspect`: exit 0, 1 for an invalid spec, 2 for I/O or argument errors.
fn inspect(path: &std::path::Path, lists: [Option<String>; 3], as_json: bool) -> ExitCode {
    use hydrac_spec::model::{JointQuantity, model_from_checked, parse_joint_values};
    let outcome = match hydrac_spec::load(path) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    let checked = match &outcome.result {
        Ok(c) => c,
        Err(diags) => {
            let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
            eprint!("{}", diags.render_with(&outcome.sources, color));
            return ExitCode::from(1);
        }
    };
    let model = match model_from_checked(checked) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let kinds: Vec<_> = checked.joints.iter().map(|j| j.kind.value).collect();
    let mut values: Vec<Vec<f64>> = Vec::new();
    let what = [
        ("--q", JointQuantity::Position),
        ("--qd", JointQuantity::Velocity),
        ("--qdd", JointQuantity::Acceleration),
    ];
    for (list, (flag, quantity)) in lists.iter().zip(what) {
        let v = match list {
            Some(text) => match parse_joint_values(text, &kinds, quantity) {
                Ok(v) => v,
                Err(e) => {
                    eprintln!("error: {flag}: {e}");
                    return ExitCode::from(2);
                }
            },
            None if quantity == JointQuantity::Position => {
                model.mid_range()[..model.dof()].to_vec()
            }
            None => vec![0.0; model.dof()],
        };
        values.push(v);
    }
    let r = summary::inspect(checked, &model, &values[0], &values[1], &values[2]);
    let name = &checked.spec.name.value;
    if as_json {
        let out = summary::inspection_json(name, &r);
        emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&out).unwrap_or_default()
        ));
    } else {
        emit(&summary::render_inspection(name, &r));
    }
    ExitCode::SUCCESS
}

/// Writes to stdout; a closed pipe (`hydrac schema | head`) is not an error.
fn emit(text: &str) {
    use std::io::Write;
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
}
