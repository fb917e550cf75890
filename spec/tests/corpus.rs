//! The bad-spec corpus: every file in `tests/bad` is the valid
//! `tests/fixtures/base.yaml` with one concern. Each starts with
//!
//! ```yaml
//! # concern: <what is wrong>
//! # expect: <line>:<col>
//! ```
//!
//! where `<line>:<col>` (1-based) is the position of the value or key at
//! fault, determined by hand from the file. The checker must reject the file
//! and put its first error exactly there; the rendered diagnostics are
//! snapshotted (`tests/snapshots/bad@<file>.snap`).
//!
//! A file may carry a third header line `# known-bug: <what the checker does
//! wrong>`. Its `# expect:` still states the correct position; the location
//! test then requires the checker to still get it wrong (so the header is
//! removed when the bug is fixed), and `known_bugs_are_fixed` (ignored by
//! default) fails until it is. Run it with
//! `cargo test -p hydrac-spec --test corpus -- --ignored`.

use std::path::{Path, PathBuf};

use hydrac_spec::{DirReader, Outcome, Severity};

fn tests_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests")
}

fn bad_dir() -> PathBuf {
    tests_dir().join("bad")
}

/// One corpus file with its parsed header.
struct Case {
    /// File name only, also the source name (machine-independent snapshots).
    name: String,
    text: String,
    expect: (u32, u32),
    known_bug: Option<String>,
}

fn header<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    text.lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.strip_prefix(&format!("# {key}:")))
        .map(str::trim)
}

fn corpus() -> Vec<Case> {
    let mut names: Vec<String> = std::fs::read_dir(bad_dir())
        .expect("tests/bad exists")
        .map(|e| {
            e.expect("readable entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.ends_with(".yaml"))
        .collect();
    names.sort();
    names
        .into_iter()
        .map(|name| {
            let text =
                std::fs::read_to_string(bad_dir().join(&name)).expect("readable corpus file");
            let mut lines = text.lines();
            let first = lines.next().unwrap_or("");
            let second = lines.next().unwrap_or("");
            assert!(
                first.starts_with("# concern: ") && first.len() > "# concern: ".len(),
                "{name}: line 1 must be `# concern: <what is wrong>`, found {first:?}"
            );
            let expect = second
                .strip_prefix("# expect: ")
                .and_then(|s| s.trim().split_once(':'))
                .and_then(|(l, c)| Some((l.parse().ok()?, c.parse().ok()?)))
                .unwrap_or_else(|| {
                    panic!("{name}: line 2 must be `# expect: <line>:<col>`, found {second:?}")
                });
            let known_bug = header(&text, "known-bug").map(str::to_string);
            Case {
                name,
                text,
                expect,
                known_bug,
            }
        })
        .collect()
}

fn run(case: &Case) -> Outcome {
    hydrac_spec::check(&case.name, &case.text, &DirReader(&bad_dir()))
}

/// (line, col) of the first error and the rendering, or a description of why
/// there is none.
fn first_error(case: &Case) -> Result<((u32, u32), String), String> {
    let outcome = run(case);
    match &outcome.result {
        Ok(_) => Err(format!("{}: accepted, but it must be rejected", case.name)),
        Err(diags) => {
            let rendered = diags.render(&outcome.sources);
            let first = diags
                .items
                .iter()
                .find(|d| d.severity == Severity::Error)
                .ok_or_else(|| format!("{}: Err without any error diagnostic", case.name))?;
            Ok(((first.loc.line, first.loc.col), rendered))
        }
    }
}

#[test]
fn base_is_valid_without_any_diagnostic() {
    let path = tests_dir().join("fixtures/base.yaml");
    let text = std::fs::read_to_string(&path).expect("base.yaml");
    let outcome = hydrac_spec::check(
        "base.yaml",
        &text,
        &DirReader(&tests_dir().join("fixtures")),
    );
    match &outcome.result {
        Ok(checked) => {
            assert_eq!(checked.warnings.error_count(), 0);
            assert!(
                checked.warnings.items.is_empty(),
                "base.yaml should be clean:\n{}",
                checked.warnings.render(&outcome.sources)
            );
            assert_eq!(checked.joints.len(), 2);
        }
        Err(d) => panic!("base.yaml is invalid:\n{}", d.render(&outcome.sources)),
    }
}

#[test]
fn corpus_is_large_enough() {
    let n = corpus().len();
    assert!(n >= 45, "only {n} bad specs");
}

#[test]
fn bad_specs_are_rejected_at_the_expected_location() {
    let mut failures = Vec::new();
    for case in corpus() {
        let (got, rendered) = match first_error(&case) {
            Ok(found) => found,
            Err(why) => {
                failures.push(why);
                continue;
            }
        };
        // The grep/editor location line of the first error.
        let marker = format!("{}:{}:{}", case.name, got.0, got.1);
        if !rendered.contains(&marker) {
            failures.push(format!(
                "{}: rendering lacks `{marker}`:\n{rendered}",
                case.name
            ));
        }
        match (&case.known_bug, got == case.expect) {
            (None, true) => {}
            (None, false) => failures.push(format!(
                "{}: first error at {}:{}, expected {}:{}\n{rendered}",
                case.name, got.0, got.1, case.expect.0, case.expect.1
            )),
            (Some(_), true) => failures.push(format!(
                "{}: the known bug is fixed (first error at the expected {}:{}); \
                 remove its `# known-bug:` line",
                case.name, got.0, got.1
            )),
            (Some(bug), false) => eprintln!(
                "known bug {}: first error at {}:{}, expected {}:{} ({bug})",
                case.name, got.0, got.1, case.expect.0, case.expect.1
            ),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn known_bugs_are_fixed() {
    let mut failures = Vec::new();
    for case in corpus().into_iter().filter(|c| c.known_bug.is_some()) {
        match first_error(&case) {
            Ok((got, _)) if got == case.expect => {}
            Ok((got, rendered)) => failures.push(format!(
                "{}: first error at {}:{}, expected {}:{}\n{rendered}",
                case.name, got.0, got.1, case.expect.0, case.expect.1
            )),
            Err(why) => failures.push(why),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn bad_specs_render_as_snapshotted() {
    for case in corpus() {
        let outcome = run(&case);
        let rendered = match &outcome.result {
            Ok(_) => panic!("{}: accepted", case.name),
            Err(diags) => diags.render(&outcome.sources),
        };
        let suffix = case.name.trim_end_matches(".yaml").to_string();
        insta::with_settings!({
            snapshot_suffix => suffix,
            prepend_module_to_snapshot => false,
            description => header(&case.text, "concern").unwrap_or("").to_string(),
            omit_expression => true,
        }, {
            insta::assert_snapshot!("bad", rendered);
        });
    }
}
