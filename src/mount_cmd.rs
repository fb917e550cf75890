//! `hydrac mount`: triangle-mount proposals for a spec's cylinders.

use std::process::ExitCode;

use hydrac_spec::mount::{MountReport, mount_json, mount_reports, render_mounts};

use std::io::IsTerminal;

use crate::load::{checked_or_exit, emit};

/// `hydrac mount`: exit 0, 1 for an invalid spec or margin, 2 for I/O errors.
pub(crate) fn mount(path: &std::path::Path, margin: Option<&str>, as_json: bool) -> ExitCode {
    let margin = match margin.map(parse_margin).transpose() {
        Ok(m) => m.unwrap_or(hydrac_spec::mount::DEFAULT_MARGIN),
        Err(e) => {
            eprintln!("error: --margin: {e}");
            return ExitCode::from(1);
        }
    };
    // A mount that misses the stroke is what this command is for: it
    // warns (on stderr, with the pivot to move) instead of failing.
    let loaded = hydrac_spec::load_with(path, hydrac_spec::check_for_mount_design, |c, dir| {
        c.dir = dir
    });
    let sources = loaded.as_ref().ok().map(|o| o.sources.clone());
    let checked = match checked_or_exit(loaded) {
        Ok(c) => c,
        Err(code) => return code,
    };
    if let Some(sources) = sources
        && checked
            .warnings
            .items
            .iter()
            .any(|d| d.path.ends_with(".mounting"))
    {
        let color = std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none();
        let mut reach = checked.warnings.clone();
        reach.items.retain(|d| d.path.ends_with(".mounting"));
        eprint!("{}", reach.render_with(&sources, color));
    }
    let reports: Vec<MountReport> = mount_reports(&checked, margin);
    if as_json {
        let out = mount_json(&checked, margin, &reports);
        emit(&format!(
            "{}\n",
            serde_json::to_string_pretty(&out).unwrap_or_default()
        ));
    } else {
        emit(&render_mounts(&checked, margin, &reports));
    }
    ExitCode::SUCCESS
}

/// A `--margin` value: a length with its unit (`5 mm`) or a bare number in
/// metres, at least 0.
fn parse_margin(text: &str) -> Result<f64, String> {
    crate::load::parse_non_negative(
        text,
        "margin",
        hydrac_spec::units::Dimension::LENGTH,
        "length",
        "`5 mm`",
    )
}
