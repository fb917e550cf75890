//! The renderer on long source lines: miette pads to a caret's column with
//! a `format!` width, which panics past 65,535 characters, so a finding far
//! into a long line (10,000 joints in one flow list, a 70 kB line with an
//! unknown key) used to end `hydrac check` with exit 101. Long lines are now
//! shown as a window around the finding; the property test throws lines up
//! to 1 MB at the renderer with findings anywhere on them.

use hydrac_spec::{Diagnostic, Diagnostics, Loc, Sources};
use proptest::prelude::*;

fn render_one(text: &str, offset: usize, len: usize) -> String {
    let loc = Loc {
        len,
        ..Loc::at_offset(text, offset, 0)
    };
    let d = Diagnostics {
        items: vec![Diagnostic::error("x", loc, "a finding").hint("a hint")],
    };
    d.render(&Sources::new("t.yaml", text.to_string()))
}

/// The location line and miette's header agree, and the excerpt is small.
fn assert_sane(text: &str, offset: usize, len: usize) {
    let loc = Loc::at_offset(text, offset, 0);
    let r = render_one(text, offset, len);
    let marker = format!("error: t.yaml:{}:{}", loc.line, loc.col);
    assert!(r.contains(&marker), "lacks {marker}:\n{r}");
    assert!(r.contains("a finding") && r.contains("a hint"), "{r}");
    let longest = r.lines().map(|l| l.chars().count()).max().unwrap_or(0);
    assert!(longest <= 1_000, "a {longest}-character line rendered");
    assert!(r.len() < 8_000, "{} bytes rendered:\n{r}", r.len());
}

#[test]
fn finding_past_column_65535_renders() {
    // A flow list of 10 000 joints' worth of numbers on one line, the
    // finding near its end (the case that panicked).
    let text = format!("name: x\nflows: [{}]\nrate: 1\n", "12.5, ".repeat(12_000));
    let at = text.find("rate").unwrap() - 10;
    assert_sane(&text, at, 4);
    let r = render_one(&text, at, 4);
    // The header column is the file's byte column, as for short lines.
    assert!(r.contains(&format!("[t.yaml:2:{}]", at - 8 + 1)), "{r}");
    assert!(r.contains('…'), "{r}");
    // An unknown key near the start of a 70 kB line.
    let text = format!("{{gx: 1, a: [{}]}}\n", "0, ".repeat(23_000));
    assert_sane(&text, 1, 2);
}

/// Through `check`: a 70 kB line in a spec with an unknown key near its
/// start, and a 10 000-entry flow list with a bad entry at its end.
#[test]
fn check_renders_long_spec_lines() {
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/base.yaml"
    ))
    .expect("base.yaml");
    let pad = "0, ".repeat(23_000);
    let specs = [
        base.replacen(
            "gravity: [0, 0, -9.81]",
            &format!("gravity: [0, 0, -9.81]\nx: {{gx: 1, a: [{pad}]}}"),
            1,
        ),
        base.replacen(
            "gravity: [0, 0, -9.81]",
            &format!("gravity: [{pad}0, 0, -9.81 MPa]"),
            1,
        ),
    ];
    for text in specs {
        let outcome = hydrac_spec::check(
            "long.yaml",
            &text,
            &hydrac_spec::DirReader(std::path::Path::new(".")),
        );
        let diags = outcome.result.expect_err("rejected");
        let r = diags.render(&outcome.sources);
        assert!(r.contains("error: long.yaml:"), "{r}");
        assert!(r.len() < 20_000, "{} bytes", r.len());
    }
}

#[test]
fn short_lines_render_as_before() {
    let text = "a: 1\nbore: 10 MPa\nc: 3\n";
    let r = render_one(text, 6, 4);
    assert!(!r.contains('…'), "{r}");
    assert!(r.contains("2 │ bore: 10 MPa"), "{r}");
    assert!(r.contains("[t.yaml:2:2]"), "{r}");
}

/// A line of `n` characters from a small alphabet with multi-byte ones.
fn line(n: usize, seed: u64) -> String {
    const ALPHABET: [char; 8] = ['a', '1', ' ', ',', 'ä', '€', '𝄞', ':'];
    let mut x = seed | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            ALPHABET[(x % 8) as usize]
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Up to three lines, each up to 1 MB, breaks of every YAML kind, and a
    /// finding of any length at any byte (also inside a character or past
    /// the end): the renderer returns a small, located excerpt.
    #[test]
    fn renderer_survives_long_lines(
        lens in proptest::collection::vec(0usize..1_000_000, 1..4),
        breaks in proptest::collection::vec(0usize..3, 3),
        seed in any::<u64>(),
        at in 0.0f64..1.05,
        len in 0usize..2_000_000,
    ) {
        let mut text = String::new();
        for (i, n) in lens.iter().enumerate() {
            text.push_str(&line(*n, seed.wrapping_add(i as u64)));
            text.push_str(["\n", "\r\n", "\r"][breaks[i]]);
        }
        let offset = (at * text.len() as f64) as usize;
        assert_sane(&text, offset, len);
    }
}
