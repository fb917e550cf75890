//! Diagnostics: located errors and warnings, rendered like rustc with the
//! source line and a caret (via miette), or as JSON for scripts.

use std::fmt::Write as _;

use miette::{
    GraphicalReportHandler, GraphicalTheme, LabeledSpan, MietteDiagnostic, MietteError,
    MietteSpanContents, NamedSource, SourceCode, SourceSpan, SpanContents,
};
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

/// Longest source line (bytes) shown whole in an excerpt. Longer lines near
/// a finding are cut to `WINDOW_BEFORE` + `WINDOW_AFTER` characters
/// around it: miette pads to the caret's column with a `format!` width,
/// which panics past 65,535, and a megabyte of excerpt helps nobody.
pub const MAX_EXCERPT_LINE: usize = 400;
/// Characters kept before the finding on a cut line.
const WINDOW_BEFORE: usize = 60;
/// Characters kept from the finding on, on a cut line.
const WINDOW_AFTER: usize = 100;

/// The excerpt of a finding on (or next to) a long line: the finding's
/// line and its neighbours, each cut to a window, as a miette source whose
/// line numbers and primary column are those of the real file.
struct Window {
    name: String,
    /// The cut lines, joined by `\n`.
    text: String,
    /// The finding's span in `text`.
    label: std::ops::Range<usize>,
    /// 0-based line number of `text`'s first line in the file.
    first_line: usize,
    /// Index (in `text`) of the finding's line.
    label_line: usize,
    /// Byte column in the file of `text`'s finding line start, minus the
    /// bytes of the `…` prefix put in front of it.
    column_shift: isize,
}

/// The line holding `offset` as (start, end) without its break, under
/// YAML's line breaks: `\n`, `\r\n`, lone `\r`.
fn line_at(text: &str, offset: usize) -> (usize, usize) {
    let bytes = text.as_bytes();
    let start = bytes[..offset]
        .iter()
        .rposition(|b| *b == b'\n' || *b == b'\r')
        .map_or(0, |i| i + 1);
    let end = bytes[offset..]
        .iter()
        .position(|b| *b == b'\n' || *b == b'\r')
        .map_or(text.len(), |i| offset + i);
    (start, end)
}

/// The line before the one starting at `start`, if any.
fn previous_line(text: &str, start: usize) -> Option<(usize, usize)> {
    if start == 0 {
        return None;
    }
    let bytes = text.as_bytes();
    // Step over the break (`\r\n` counts once).
    let mut end = start - 1;
    if bytes[end] == b'\n' && end > 0 && bytes[end - 1] == b'\r' {
        end -= 1;
    }
    Some(line_at(text, end))
}

/// The line after the one ending at `end`, if any.
fn next_line(text: &str, end: usize) -> Option<(usize, usize)> {
    let bytes = text.as_bytes();
    if end >= bytes.len() {
        return None;
    }
    let mut start = end + 1;
    if bytes[end] == b'\r' && bytes.get(start) == Some(&b'\n') {
        start += 1;
    }
    if start >= bytes.len() {
        return None;
    }
    Some(line_at(text, start))
}

/// Byte index `n` characters before `i` (not before `floor`).
fn chars_back(text: &str, i: usize, n: usize, floor: usize) -> usize {
    text[floor..i]
        .char_indices()
        .rev()
        .nth(n.saturating_sub(1))
        .map_or(floor, |(j, _)| floor + j)
        .min(i)
}

/// Byte index `n` characters after `i` (not past `ceil`).
fn chars_on(text: &str, i: usize, n: usize, ceil: usize) -> usize {
    text[i..ceil]
        .char_indices()
        .nth(n)
        .map_or(ceil, |(j, _)| i + j)
}

impl Window {
    /// A window when any line of the excerpt is longer than
    /// [`MAX_EXCERPT_LINE`]; `None` when the file can be shown as it is.
    fn around(name: &str, text: &str, offset: usize, len: usize) -> Option<Window> {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = line_at(text, offset);
        let before = previous_line(text, line.0);
        let after = next_line(text, line.1);
        // Where the finding ends: its own line, or further for multi-line spans.
        let span_end = (offset + len).min(text.len());
        let last = if span_end > line.1 {
            let mut e = span_end;
            while !text.is_char_boundary(e) {
                e -= 1;
            }
            line_at(text, e)
        } else {
            line
        };
        let last_after = next_line(text, last.1);
        let long = |r: Option<(usize, usize)>| r.is_some_and(|(s, e)| e - s > MAX_EXCERPT_LINE);
        let span_lines_long = text[line.0..last.1]
            .split(['\n', '\r'])
            .any(|l| l.len() > MAX_EXCERPT_LINE);
        if !(span_lines_long || long(before) || long(after) || long(last_after)) {
            return None;
        }
        // The finding's line, cut around it; its label stays on that line.
        let from = chars_back(text, offset, WINDOW_BEFORE, line.0);
        let to = chars_on(text, offset, WINDOW_AFTER, line.1);
        let mut out = String::new();
        let mut label_line = 0;
        if let Some((s, e)) = before {
            let to = chars_on(text, s, WINDOW_BEFORE + WINDOW_AFTER, e);
            out.push_str(&text[s..to]);
            if to < e {
                out.push('…');
            }
            out.push('\n');
            label_line = 1;
        }
        let prefix = if from > line.0 { "…" } else { "" };
        out.push_str(prefix);
        let label_start = out.len() + (offset - from);
        out.push_str(&text[from..to]);
        let label_end = (label_start + len).min(out.len()).max(label_start);
        if to < line.1 {
            out.push('…');
        }
        if let Some((s, e)) = after {
            out.push('\n');
            let to = chars_on(text, s, WINDOW_BEFORE + WINDOW_AFTER, e);
            out.push_str(&text[s..to]);
            if to < e {
                out.push('…');
            }
        }
        let first_line = text[..line.0]
            .bytes()
            .enumerate()
            .filter(|&(i, b)| {
                b == b'\n' || (b == b'\r' && text.as_bytes().get(i + 1) != Some(&b'\n'))
            })
            .count()
            - label_line;
        Some(Window {
            name: name.to_string(),
            text: out,
            label: label_start..label_end,
            first_line,
            label_line,
            column_shift: (from - line.0) as isize - prefix.len() as isize,
        })
    }
}

impl SourceCode for Window {
    fn read_span<'a>(
        &'a self,
        span: &SourceSpan,
        context_lines_before: usize,
        context_lines_after: usize,
    ) -> Result<Box<dyn SpanContents<'a> + 'a>, MietteError> {
        let inner = self
            .text
            .read_span(span, context_lines_before, context_lines_after)?;
        // Only the primary span's own read (no context) reports a column.
        let column = if context_lines_before == 0 && inner.line() == self.label_line {
            inner.column().saturating_add_signed(self.column_shift)
        } else {
            inner.column()
        };
        Ok(Box::new(MietteSpanContents::new_named(
            self.name.clone(),
            inner.data(),
            *inner.span(),
            inner.line() + self.first_line,
            column,
            inner.line_count() + self.first_line,
        )))
    }
}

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
            let report = if d.loc.is_known() && d.loc.offset <= text.len() {
                let len = d.loc.len.min(text.len() - d.loc.offset);
                match Window::around(&name, &text, d.loc.offset, len) {
                    Some(window) => {
                        let label = window.label.clone();
                        miette::Report::new(md.with_label(LabeledSpan::at(label, "here")))
                            .with_source_code(window)
                    }
                    None => miette::Report::new(
                        md.with_label(LabeledSpan::at(d.loc.offset..d.loc.offset + len, "here")),
                    )
                    .with_source_code(NamedSource::new(name.clone(), text)),
                }
            } else {
                miette::Report::new(md).with_source_code(NamedSource::new(name.clone(), text))
            };
            let mut buf = String::new();
            if handler.render_report(&mut buf, report.as_ref()).is_err() {
                buf = format!("{name}:{}:{}: {}\n", d.loc.line, d.loc.col, d.message);
            }
            // A location line that grep and editors understand, before the
            // excerpt; a finding about a whole file (too large, not a
            // regular file) names the file alone, not a position `0:0`.
            let severity = match d.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            let _ = if d.loc.is_known() {
                writeln!(out, "{severity}: {name}:{}:{}", d.loc.line, d.loc.col)
            } else {
                writeln!(out, "{severity}: {name}")
            };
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
