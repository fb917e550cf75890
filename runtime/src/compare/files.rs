//! The comparison's files: per-run CSV logs, the figures (SVG) and the JSON.

use std::path::{Path, PathBuf};

use hydrac_core::arc::ArcVariant;

use super::json::*;
use super::study::*;
use crate::controllers::{C1, C2};
use crate::figures::{ErrorPanel, ErrorScale, PressurePanel, Series};

/// The figures of one experiment as (file name, SVG): the tracking error of
/// C1 against C2 per joint (paper Fig. 4) and, for each independent-metering
/// ARC run, its chamber pressures against `p_c` (Fig. 5). Runs without
/// traces are skipped.
pub fn figures(spec: &str, e: &ExperimentResult) -> Result<Vec<(String, String)>, CompareError> {
    let mut out = Vec::new();
    let fail = |err: crate::figures::FigureError| CompareError::Io {
        path: PathBuf::from(format!("{spec}_{} figure", e.name)),
        error: std::io::Error::other(err.to_string()),
    };
    let pair: Vec<&RunResult> = [C1.label, C2.label]
        .iter()
        .filter_map(|l| e.run(l))
        .filter(|r| r.traces.is_some())
        .collect();
    if !pair.is_empty() {
        let panels: Vec<ErrorPanel<'_>> = e
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| ErrorPanel {
                joint: j,
                prismatic: e.prismatic.get(k).copied().unwrap_or(false),
                traces: pair
                    .iter()
                    .filter_map(|r| {
                        let t = r.traces.as_ref()?;
                        Some(Series {
                            label: r.contender.label,
                            time: &t.time,
                            values: t.error.get(k).map_or(&[][..], |v| v.as_slice()),
                        })
                    })
                    .collect(),
            })
            .collect();
        let labels: Vec<&str> = pair.iter().map(|r| r.contender.label).collect();
        out.push((
            format!(
                "{}_error.svg",
                run_stem(spec, &e.name, &labels.join("_vs_"))
            ),
            crate::figures::tracking_error_svg(
                &format!("{spec} {}: tracking error, {}", e.name, labels.join(" vs ")),
                &panels,
                ErrorScale::Milli,
            )
            .map_err(fail)?,
        ));
    }
    for r in &e.runs {
        let Some(t) = &r.traces else { continue };
        let independent = ArcVariant::from_name(r.contender.controller)
            .is_some_and(|v| v.independent_metering() && r.contender.adaptation);
        if !independent {
            continue;
        }
        let panels: Vec<PressurePanel<'_>> = e
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| PressurePanel {
                cylinder: j,
                time: &t.time,
                p_head: t.p_head.get(k).map_or(&[][..], |v| v.as_slice()),
                p_rod: t.p_rod.get(k).map_or(&[][..], |v| v.as_slice()),
                p_c: e.offside_setpoint,
            })
            .collect();
        out.push((
            format!(
                "{}_pressure.svg",
                run_stem(spec, &e.name, r.contender.label)
            ),
            crate::figures::pressures_svg(
                &format!(
                    "{spec} {}: chamber pressures, {}",
                    e.name, r.contender.label
                ),
                &panels,
            )
            .map_err(fail)?,
        ));
    }
    Ok(out)
}

/// Writes the figures of every experiment and `<spec>_compare.json` into
/// `dir`; returns every file of the comparison (the CSV logs written during
/// the runs first).
pub fn write_outputs(c: &Comparison, dir: &Path) -> Result<Vec<PathBuf>, CompareError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| CompareError::Io { path, error }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let mut files: Vec<PathBuf> = c
        .experiments
        .iter()
        .flat_map(|e| e.runs.iter().filter_map(|r| r.log.clone()))
        .collect();
    for e in &c.experiments {
        for (name, svg) in figures(&c.spec, e)? {
            let p = dir.join(name);
            std::fs::write(&p, svg).map_err(io(&p))?;
            files.push(p);
        }
    }
    let p = dir.join(format!("{}_compare.json", c.spec));
    files.push(p.clone());
    let text = serde_json::to_string_pretty(&to_json(c, &files)).unwrap_or_default() + "\n";
    std::fs::write(&p, text).map_err(io(&p))?;
    Ok(files)
}
