//! Diagnostics: located errors and warnings, rendered like rustc with the
//! source line and a caret (via miette), or as JSON for scripts.

use std::fmt::Write as _;

use miette::{GraphicalReportHandler, GraphicalTheme, LabeledSpan, MietteDiagnostic, NamedSource};
use serde_json::json;

use crate::located::Loc;

/// How bad a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// Suspicious but legal; the spec is accepted.
    Warning,
    /// The spec is rejected.
    Error,
}

/// One finding about a spec.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    /// Error or warning.
    pub severity: Severity,
    /// Which file (index into [`Sources`]); 0 is the spec itself.
    pub source: usize,
    /// Where in that file.
    pub loc: Loc,
    /// YAML path of the offending value, e.g. `cylinders[1].bore`.
    pub path: String,
    /// What is wrong, one sentence.
    pub message: String,
    /// What to do about it.
    pub hint: Option<String>,
}

impl Diagnostic {
    /// An error at `loc`.
    pub fn error(path: impl Into<String>, loc: Loc, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Error,
            source: loc.source,
            loc,
            path: clip_text(path.into()),
            message: clip_text(message.into()),
            hint: None,
        }
    }

    /// A warning at `loc`.
    pub fn warning(path: impl Into<String>, loc: Loc, message: impl Into<String>) -> Self {
        Diagnostic {
            severity: Severity::Warning,
            ..Diagnostic::error(path, loc, message)
        }
    }

    /// Adds a hint.
    pub fn hint(mut self, hint: impl Into<String>) -> Self {
        self.hint = Some(clip_text(hint.into()));
        self
    }

    /// Moves the diagnostic to another source file.
    pub fn in_source(mut self, source: usize) -> Self {
        self.source = source;
        self
    }
}

/// Messages quote user text; a pathological input must not make a
/// pathological message.
fn clip_text(text: String) -> String {
    const MAX: usize = 400;
    match text.char_indices().nth(MAX) {
        Some((i, _)) => format!("{}…", &text[..i]),
        None => text,
    }
}

/// How many findings are rendered with source excerpts; the rest get one
/// line each (excerpts cost a scan of the file each).
pub const MAX_RENDERED: usize = 50;

/// The files a spec was read from: the spec and any URDF/DBC/CSV it names.
#[derive(Debug, Clone, Default)]
pub struct Sources {
    /// (display name, contents); index 0 is the spec.
    pub files: Vec<(String, String)>,
}

impl Sources {
    /// Sources holding only the spec.
    pub fn new(name: impl Into<String>, text: impl Into<String>) -> Self {
        Sources {
            files: vec![(name.into(), text.into())],
        }
    }

    /// Adds a file and returns its index.
    pub fn add(&mut self, name: impl Into<String>, text: impl Into<String>) -> usize {
        self.files.push((name.into(), text.into()));
        self.files.len() - 1
    }
}

/// All findings of one check, errors and warnings.
#[derive(Debug, Clone, Default)]
pub struct Diagnostics {
    /// In the order found (sorted by [`Diagnostics::sort`]).
    pub items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// Adds a finding.
    pub fn push(&mut self, d: Diagnostic) {
        self.items.push(d);
    }

    /// True when any finding is an error.
    pub fn has_errors(&self) -> bool {
        self.items.iter().any(|d| d.severity == Severity::Error)
    }

    /// Number of errors.
    pub fn error_count(&self) -> usize {
        self.items
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .count()
    }

    /// Number of warnings.
    pub fn warning_count(&self) -> usize {
        self.items.len() - self.error_count()
    }

    /// Orders findings by file position, errors before warnings at one place,
    /// and drops exact repeats.
    pub fn sort(&mut self) {
        self.items.sort_by(|a, b| {
            (
                a.source,
                a.loc.line,
                a.loc.col,
                std::cmp::Reverse(a.severity),
            )
                .cmp(&(
                    b.source,
                    b.loc.line,
                    b.loc.col,
                    std::cmp::Reverse(b.severity),
                ))
        });
        self.items.dedup();
    }

    /// Renders every finding with source excerpts, without colour (stable for
    /// snapshots and logs).
    pub fn render(&self, sources: &Sources) -> String {
        self.render_with(sources, false)
    }

    /// Renders with ANSI colour when `color` is set.
    pub fn render_with(&self, sources: &Sources, color: bool) -> String {
        let theme = if color {
            GraphicalTheme::unicode()
        } else {
            GraphicalTheme::unicode_nocolor()
        };
        let handler = GraphicalReportHandler::new_themed(theme)
            .with_context_lines(1)
            .with_width(100);
        let mut out = String::new();
        for (n, d) in self.items.iter().enumerate() {
            if n >= MAX_RENDERED {
                let name = sources
                    .files
                    .get(d.source)
                    .map_or("<unknown>", |f| f.0.as_str());
                let _ = writeln!(
                    out,
                    "{}: {name}:{}:{}: {}: {}",
                    match d.severity {
                        Severity::Error => "error",
                        Severity::Warning => "warning",
                    },
                    d.loc.line,
                    d.loc.col,
                    d.path,
                    d.message
                );
                continue;
            }
            let (name, text) = sources
                .files
                .get(d.source)
                .cloned()
                .unwrap_or_else(|| ("<unknown>".into(), String::new()));
            let severity = match d.severity {
                Severity::Error => miette::Severity::Error,
                Severity::Warning => miette::Severity::Warning,
            };
            let headline = if d.path.is_empty() {
                d.message.clone()
            } else {
                format!("{}: {}", d.path, d.message)
            };
            let mut md = MietteDiagnostic::new(headline).with_severity(severity);
            if let Some(h) = &d.hint {
                md = md.with_help(h.clone());
            }
            if d.loc.is_known() && d.loc.offset <= text.len() {
                let len = d.loc.len.min(text.len() - d.loc.offset);
                md = md.with_label(LabeledSpan::at(d.loc.offset..d.loc.offset + len, "here"));
            }
            let report =
                miette::Report::new(md).with_source_code(NamedSource::new(name.clone(), text));
            let mut buf = String::new();
            if handler.render_report(&mut buf, report.as_ref()).is_err() {
                buf = format!("{name}:{}:{}: {}\n", d.loc.line, d.loc.col, d.message);
            }
            // A location line that grep and editors understand, before the excerpt.
            let _ = writeln!(
                out,
                "{}: {}:{}:{}",
                match d.severity {
                    Severity::Error => "error",
                    Severity::Warning => "warning",
                },
                name,
                d.loc.line,
                d.loc.col
            );
            out.push_str(&buf);
            out.push('\n');
        }
        let _ = writeln!(
            out,
            "{} error(s), {} warning(s)",
            self.error_count(),
            self.warning_count()
        );
        out
    }

    /// The findings as JSON objects with file, line and column.
    pub fn to_json(&self, sources: &Sources) -> serde_json::Value {
        serde_json::Value::Array(
            self.items
                .iter()
                .map(|d| {
                    json!({
                        "severity": match d.severity { Severity::Error => "error", Severity::Warning => "warning" },
                        "file": sources.files.get(d.source).map(|f| f.0.as_str()).unwrap_or(""),
                        "line": d.loc.line,
                        "column": d.loc.col,
                        "path": d.path,
                        "message": d.message,
                        "hint": d.hint,
                    })
                })
                .collect(),
        )
    }
}
