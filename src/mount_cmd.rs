//! `hydrac mount`: triangle-mount proposals for a spec's cylinders.

use std::process::ExitCode;

use hydrac_spec::mount::{MountReport, mount_json, mount_reports, render_mounts};

use crate::load::{emit, load_checked};

/// `hydrac mount`: exit 0, 1 for an invalid spec or margin, 2 for I/O errors.
pub(crate) fn mount(path: &std::path::Path, margin: Option<&str>, as_json: bool) -> ExitCode {
    let margin = match margin.map(parse_margin).transpose() {
        Ok(m) => m.unwrap_or(hydrac_spec::mount::DEFAULT_MARGIN),
        Err(e) => {
            eprintln!("error: --margin: {e}");
            return ExitCode::from(1);
        }
    };
    let checked = match load_checked(path) {
        Ok(c) => c,
        Err(code) => return code,
    };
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
