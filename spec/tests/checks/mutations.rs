//! Mutation robustness: random edits of the shipped specs (and the corpus
//! base) must never make the checker panic, and every diagnostic it returns
//! must point inside the text it was given. Rendering must not panic either.
//!
//! 256 cases per spec by default; `PROPTEST_CASES` overrides, and
//! `HYDRAC_MUTATION_SPEC=<file name>` limits the run to one spec.

use std::path::{Path, PathBuf};

use hydrac_spec::{DirReader, Outcome};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{Config, TestCaseError, TestRunner};

/// Replacements for a number: other numbers, strings, units, YAML specials.
const NUMBER_REPLACEMENTS: &[&str] = &[
    "63 MPa",
    "63 mm",
    "-1",
    "0",
    "-0",
    "1e308",
    "-1e308",
    "1e-320",
    "1e999",
    "nan",
    ".nan",
    ".inf",
    "-.inf",
    "~",
    "null",
    "\"\"",
    "''",
    "true",
    "0x7FF",
    "0xFFFFFFFFFF",
    "18446744073709551616",
    "-9223372036854775809",
    "0o17",
    "1_000",
    "1/0 s",
    "1/3",
    "[]",
    "{}",
    "[1, 2]",
    "abc",
    "63 Mpa",
    "63 furlong",
    "63 m^9",
    "63 m/(s",
    "63 µm",
    "63 °",
    "300 Hz",
    "2 1/s",
];

/// Replacements for a unit after a number (`63 mm` → `63 MPa`).
const UNIT_REPLACEMENTS: &[&str] = &[
    "MPa",
    "mm",
    "m",
    "deg",
    "rad",
    "rad/s",
    "m/s",
    "L/min",
    "kg",
    "Hz",
    "N*m",
    "N",
    "s",
    "ms",
    "m^3/(s*Pa)",
    "kg*m^2",
    "N*m*s/rad",
    "N*m/rad",
    "1/s",
    "Mpa",
    "furlong",
    "µm",
    "°",
    "m^-4",
    "m^99",
    "(",
    "/",
    "*",
    "²",
    "kg m²",
    "rpm",
];

/// Text inserted at a random place.
const SNIPPETS: &[&str] = &[
    "[",
    "]",
    "{",
    "}",
    ":",
    ": ",
    "- ",
    ",",
    "&a ",
    "*a",
    "*undefined",
    "!!str ",
    "!!binary ",
    "!custom ",
    "\n---\n",
    "\n...\n",
    "#",
    "'",
    "\"",
    "µ",
    "°",
    "\u{FEFF}",
    "\r\n",
    "\r",
    "\t",
    "? ",
    "|\n",
    ">-\n",
    "<<: *a\n",
    "\0",
    "%YAML 1.2\n",
    "\u{1F600}",
    "\\",
    "@",
    "`",
];

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    SwapValues(Index, Index),
    ReplaceNumber(Index, Index),
    ReplaceUnit(Index, Index),
    Truncate(Index),
    Indent(Index, usize, bool),
    RenameKey(Index, String),
    Insert(Index, Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        any::<Index>().prop_map(Mutation::DeleteLine),
        any::<Index>().prop_map(Mutation::DuplicateLine),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapValues(a, b)),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::ReplaceNumber(a, b)),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::ReplaceUnit(a, b)),
        any::<Index>().prop_map(Mutation::Truncate),
        (any::<Index>(), 1usize..12, any::<bool>()).prop_map(|(a, n, t)| Mutation::Indent(a, n, t)),
        (any::<Index>(), "[a-z_][a-z0-9_]{0,11}").prop_map(|(a, w)| Mutation::RenameKey(a, w)),
        (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::Insert(a, b)),
    ]
}

/// Byte ranges of the lines, line endings included.
fn lines(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut start = 0;
    for l in text.split_inclusive('\n') {
        out.push(start..start + l.len());
        start += l.len();
    }
    out
}

fn is_word(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// Byte ranges of numeric tokens (`63`, `-9.81`, `1e-13`, `0x181`).
fn numbers(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        if starts && (i == 0 || !is_word(b[i - 1]) && b[i - 1] != b'.') {
            let start = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_alphanumeric()
                    || b[i] == b'.'
                    || b[i] == b'_'
                    || ((b[i] == b'-' || b[i] == b'+') && matches!(b[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            out.push(start..i);
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of units written after a number and a space (`mm` in `63 mm`).
fn units(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    numbers(text)
        .into_iter()
        .filter_map(|n| {
            let start = n.end + 1;
            if n.end < b.len()
                && b[n.end] == b' '
                && start < b.len()
                && b[start].is_ascii_alphabetic()
            {
                let mut end = start;
                while end < b.len() && !matches!(b[end], b',' | b'}' | b']' | b'\n' | b'#' | b' ') {
                    end += 1;
                }
                Some(start..end)
            } else {
                None
            }
        })
        .collect()
}

/// Byte ranges of mapping keys (`word:` followed by a space or line end).
fn keys(text: &str) -> Vec<std::ops::Range<usize>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if (b[i].is_ascii_alphabetic() || b[i] == b'_') && (i == 0 || !is_word(b[i - 1])) {
            let start = i;
            while i < b.len() && is_word(b[i]) {
                i += 1;
            }
            if i < b.len() && b[i] == b':' && (i + 1 == b.len() || matches!(b[i + 1], b' ' | b'\n'))
            {
                out.push(start..i);
            }
        } else {
            i += 1;
        }
    }
    out
}

/// Byte ranges of block values (`key: value` up to a comment or line end).
fn values(text: &str) -> Vec<std::ops::Range<usize>> {
    lines(text)
        .into_iter()
        .filter_map(|r| {
            let line = &text[r.clone()];
            let colon = line.find(": ")?;
            let start = r.start + colon + 2;
            let rest = &text[start..r.end];
            let end = start
                + rest
                    .find(" #")
                    .unwrap_or(rest.trim_end_matches(['\n', '\r']).len());
            (end > start && !text[start..end].trim().is_empty()).then_some(start..end)
        })
        .collect()
}

fn floor_char_boundary(text: &str, mut i: usize) -> usize {
    i = i.min(text.len());
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn splice(text: &str, range: std::ops::Range<usize>, with: &str) -> String {
    format!("{}{with}{}", &text[..range.start], &text[range.end..])
}

/// Exchanges two non-overlapping ranges.
fn swap(text: &str, mut x: std::ops::Range<usize>, mut y: std::ops::Range<usize>) -> String {
    if x.start > y.start {
        std::mem::swap(&mut x, &mut y);
    }
    if x.end > y.start {
        return text.to_string();
    }
    format!(
        "{}{}{}{}{}",
        &text[..x.start],
        &text[y.clone()],
        &text[x.end..y.start],
        &text[x],
        &text[y.end..]
    )
}

fn apply(text: &str, m: &Mutation) -> String {
    let pick = |v: Vec<std::ops::Range<usize>>, i: &Index| -> Option<std::ops::Range<usize>> {
        (!v.is_empty()).then(|| v[i.index(v.len())].clone())
    };
    match m {
        Mutation::DeleteLine(i) => match pick(lines(text), i) {
            Some(r) => splice(text, r, ""),
            None => text.to_string(),
        },
        Mutation::DuplicateLine(i) => match pick(lines(text), i) {
            Some(r) => {
                let mut line = text[r.clone()].to_string();
                if !line.ends_with('\n') {
                    line.push('\n');
                }
                splice(text, r.start..r.start, &line)
            }
            None => text.to_string(),
        },
        Mutation::SwapValues(a, b) => {
            let v = values(text);
            if v.len() < 2 {
                return text.to_string();
            }
            swap(
                text,
                v[a.index(v.len())].clone(),
                v[b.index(v.len())].clone(),
            )
        }
        Mutation::ReplaceNumber(i, j) => match pick(numbers(text), i) {
            Some(r) => splice(
                text,
                r,
                NUMBER_REPLACEMENTS[j.index(NUMBER_REPLACEMENTS.len())],
            ),
            None => text.to_string(),
        },
        Mutation::ReplaceUnit(i, j) => match pick(units(text), i) {
            Some(r) => splice(text, r, UNIT_REPLACEMENTS[j.index(UNIT_REPLACEMENTS.len())]),
            None => text.to_string(),
        },
        Mutation::Truncate(i) => {
            let at = floor_char_boundary(text, i.index(text.len() + 1));
            text[..at].to_string()
        }
        Mutation::Indent(i, n, tab) => match pick(lines(text), i) {
            Some(r) => {
                let pad = if *tab {
                    "\t".to_string()
                } else {
                    " ".repeat(*n)
                };
                splice(text, r.start..r.start, &pad)
            }
            None => text.to_string(),
        },
        Mutation::RenameKey(i, word) => match pick(keys(text), i) {
            Some(r) => splice(text, r, word),
            None => text.to_string(),
        },
        Mutation::Insert(i, j) => {
            let at = floor_char_boundary(text, i.index(text.len() + 1));
            splice(text, at..at, SNIPPETS[j.index(SNIPPETS.len())])
        }
    }
}

/// (line, col) of a byte offset, counting YAML line breaks (`\n`, `\r\n` and
/// a lone `\r`) and columns in characters.
fn line_col(text: &str, offset: usize) -> (u32, u32) {
    let (mut line, mut col) = (1u32, 1u32);
    for (i, c) in text[..offset].char_indices() {
        match c {
            '\n' => (line, col) = (line + 1, 1),
            // The `\n` of a `\r\n` is the break.
            '\r' if text[i + 1..].starts_with('\n') => {}
            '\r' => (line, col) = (line + 1, 1),
            _ => col += 1,
        }
    }
    (line, col)
}

/// Every located diagnostic points inside its source, with line and column
/// ≥ 1; rendering works. With `strict`, the byte offset must also be on a
/// character boundary and agree with the line and column.
fn check_invariants(outcome: &Outcome, strict: bool) -> Result<(), String> {
    let diags = match &outcome.result {
        Ok(checked) => &checked.warnings,
        Err(diags) => {
            if !diags.has_errors() {
                return Err("Err without any error diagnostic".into());
            }
            diags
        }
    };
    for d in &diags.items {
        if !d.loc.is_known() {
            continue;
        }
        let Some((name, text)) = outcome.sources.files.get(d.source) else {
            return Err(format!("source index {} out of range: {d:?}", d.source));
        };
        let loc = d.loc;
        if loc.line < 1 || loc.col < 1 {
            return Err(format!("{name}: line/col not 1-based: {d:?}"));
        }
        if loc.offset > text.len() {
            return Err(format!(
                "{name}: offset {} beyond the text ({} bytes): {d:?}",
                loc.offset,
                text.len()
            ));
        }
        if !strict {
            continue;
        }
        if !text.is_char_boundary(loc.offset) {
            return Err(format!(
                "{name}: offset {} splits a character: {d:?}",
                loc.offset
            ));
        }
        let (line, col) = line_col(text, loc.offset);
        if (line, col) != (loc.line, loc.col) {
            return Err(format!(
                "{name}: offset {} is at {line}:{col}, but the diagnostic says {}:{}: {d:?}",
                loc.offset, loc.line, loc.col
            ));
        }
    }
    let rendered = diags.render(&outcome.sources);
    if !rendered.contains("error(s)") {
        return Err(format!("rendering lacks the summary line:\n{rendered}"));
    }
    Ok(())
}

fn specs() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out: Vec<PathBuf> = std::fs::read_dir(root.join("manipulators"))
        .map(|dir| {
            dir.filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|x| x == "yaml"))
                .collect()
        })
        .unwrap_or_default();
    out.sort();
    out.push(root.join("tests/fixtures/base.yaml"));
    // `HYDRAC_MUTATION_SPEC=base.yaml` limits the run to one spec.
    if let Ok(only) = std::env::var("HYDRAC_MUTATION_SPEC") {
        out.retain(|p| p.file_name().is_some_and(|n| n.to_string_lossy() == only));
    }
    out
}

fn excerpt(text: &str) -> String {
    if text.len() <= 3000 {
        text.to_string()
    } else {
        let end = floor_char_boundary(text, 3000);
        format!("{}… ({} bytes)", &text[..end], text.len())
    }
}

/// Runs 256 (or `PROPTEST_CASES`) random mutation sets on every spec.
fn run_mutations(strict: bool) {
    let started = std::time::Instant::now();
    // `HYDRAC_MUTATION_ASCII=1` skips mutated texts that are not pure ASCII
    // (the character-offset bug only shows after non-ASCII text).
    let ascii_only = std::env::var_os("HYDRAC_MUTATION_ASCII").is_some();
    let specs = specs();
    assert!(!specs.is_empty());
    for path in &specs {
        let text = std::fs::read_to_string(path).expect("readable spec");
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let dir = path.parent().unwrap().to_path_buf();
        // The unmutated spec is the sanity baseline.
        let outcome = hydrac_spec::check(&name, &text, &DirReader(&dir));
        check_invariants(&outcome, strict).unwrap_or_else(|e| panic!("{name} unmutated: {e}"));

        let config = Config {
            failure_persistence: None,
            max_shrink_iters: 2_000,
            ..Config::default()
        };
        let mut runner = TestRunner::new(config);
        let result = runner.run(&prop::collection::vec(mutation(), 1..=3), |muts| {
            let mut mutated = text.clone();
            for m in &muts {
                mutated = apply(&mutated, m);
            }
            if ascii_only && !mutated.is_ascii() {
                return Ok(());
            }
            let outcome = hydrac_spec::check(&name, &mutated, &DirReader(&dir));
            check_invariants(&outcome, strict).map_err(|e| {
                TestCaseError::fail(format!(
                    "{e}\n--- mutated {name} ---\n{}",
                    excerpt(&mutated)
                ))
            })
        });
        if let Err(e) = result {
            panic!("{name}: {e}");
        }
    }
    eprintln!(
        "mutations (strict: {strict}): {} specs × {} cases in {:.2?}",
        specs.len(),
        Config::default().cases,
        started.elapsed()
    );
}

#[test]
fn mutated_specs_never_panic_and_locate_inside_the_text() {
    run_mutations(false);
}

#[test]
fn mutated_specs_locate_consistently() {
    run_mutations(true);
}

/// Minimal reproduction: after non-ASCII text, a YAML syntax error's
/// `Loc.offset` is a character index, not a byte offset, so the rendered
/// caret lands before the reported line:col (here on line 1 or 2).
#[test]
fn yaml_error_offsets_are_byte_offsets() {
    for text in [
        "# ééééé\nname: [x\nb: 1\n",
        "# €€€€€€€€€€\na: b: c\n",
        "# °°°°°°°°°°°éé\nname: x\nx: [1,\n",
    ] {
        let outcome = hydrac_spec::check("t.yaml", text, &DirReader(Path::new(".")));
        let diags = outcome.result.as_ref().expect_err("invalid YAML");
        let loc = diags.items[0].loc;
        assert!(text.is_char_boundary(loc.offset), "{text:?}: {loc:?}");
        assert_eq!(
            line_col(text, loc.offset),
            (loc.line, loc.col),
            "{text:?}: {loc:?}"
        );
    }
}

#[test]
fn line_col_counts_yaml_line_breaks() {
    let t = "a\nb\r\nc\rd";
    assert_eq!(line_col(t, 0), (1, 1));
    assert_eq!(line_col(t, 2), (2, 1));
    assert_eq!(line_col(t, 3), (2, 2));
    assert_eq!(line_col(t, 5), (3, 1));
    assert_eq!(line_col(t, 7), (4, 1));
    assert_eq!(line_col("é: x", 2), (1, 2));
}

#[test]
fn mutation_helpers_find_their_targets() {
    let text = "a: 63 mm\nb: [1, -9.81, 1e-13]\nc: { x: 0x181 }\n";
    let nums: Vec<&str> = numbers(text).into_iter().map(|r| &text[r]).collect();
    assert_eq!(nums, ["63", "1", "-9.81", "1e-13", "0x181"]);
    let u: Vec<&str> = units(text).into_iter().map(|r| &text[r]).collect();
    assert_eq!(u, ["mm"]);
    let k: Vec<&str> = keys(text).into_iter().map(|r| &text[r]).collect();
    assert_eq!(k, ["a", "b", "c", "x"]);
    let v: Vec<&str> = values(text).into_iter().map(|r| &text[r]).collect();
    assert_eq!(v, ["63 mm", "[1, -9.81, 1e-13]", "{ x: 0x181 }"]);
    let swapped = swap(text, values(text)[1].clone(), values(text)[0].clone());
    assert!(
        swapped.starts_with("a: [1, -9.81, 1e-13]\nb: 63 mm\n"),
        "{swapped}"
    );
}
