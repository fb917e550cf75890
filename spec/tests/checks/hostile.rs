//! Hostile inputs: alias bombs, absurd nesting, huge files, huge scalars,
//! huge key counts, invalid UTF-8. Each must be refused with a diagnostic —
//! never a panic, a stack overflow or a hang.
//!
//! Every input runs on its own thread; the 5 s bound on its elapsed time is a
//! hang detector, not a performance claim (a run that does not finish within
//! 60 s fails without waiting for it). Measured times are printed with
//! `eprintln!` (`cargo test -p hydrac-spec --test checks hostile -- --nocapture` shows them).

use std::path::PathBuf;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use hydrac_spec::{Diagnostics, FileReader, Outcome};

/// Hostile specs get no files.
struct NoFiles;

impl FileReader for NoFiles {
    fn read(&self, path: &str) -> Result<String, String> {
        Err(format!("{path}: no files in this test"))
    }
}

const BOUND: Duration = Duration::from_secs(5);
const GIVE_UP: Duration = Duration::from_secs(60);

/// Runs `f` on a fresh thread, prints and bounds its elapsed time.
fn timed<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    let started = Instant::now();
    std::thread::Builder::new()
        .name(what.to_string())
        .spawn(move || {
            let r = f();
            let _ = tx.send((r, started.elapsed()));
        })
        .expect("spawn");
    match rx.recv_timeout(GIVE_UP) {
        Ok((r, elapsed)) => {
            eprintln!("hostile: {what:<44} {elapsed:>10.2?}");
            assert!(
                elapsed < BOUND,
                "{what} took {elapsed:?} (hang detector: {BOUND:?})"
            );
            r
        }
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("{what}: no answer after {GIVE_UP:?}"),
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("{what}: the checker panicked"),
    }
}

/// The findings must contain an error; returns the rendering's first lines.
fn rejected(what: &str, diags: &Diagnostics) -> String {
    assert!(
        diags.has_errors(),
        "{what}: Err without an error diagnostic"
    );
    diags.items[0].message.clone()
}

/// How much of an input must be refused.
#[derive(Clone, Copy, PartialEq)]
enum Refused {
    /// `parse` and `check` (structurally broken or over a limit).
    ByParse,
    /// `check` only (well-formed YAML that breaks an engineering rule).
    ByCheck,
}

/// Diagnostics rendered per input. Rendering cost grows with the number of
/// diagnostics times their position (see `rendering_many_diagnostics_is_not_quadratic`),
/// so the bounded tests render a prefix.
const RENDERED: usize = 200;

/// Runs `parse` and `check` on `text` on worker threads; both must return
/// (and `check` must reject) within the bound. Returns the first message.
fn refuse(what: &str, text: String, how: Refused) -> String {
    let text = std::sync::Arc::new(text);
    let t = text.clone();
    let parsed = timed(&format!("{what} (parse)"), move || {
        hydrac_spec::parse("hostile.yaml", &t).err()
    });
    match (how, &parsed) {
        (Refused::ByParse, None) => panic!("{what}: parse accepted it"),
        (_, Some(diags)) => {
            rejected(what, diags);
        }
        (Refused::ByCheck, None) => {}
    }
    let t = text.clone();
    let (checked, rendered) = timed(&format!("{what} (check + render)"), move || {
        let outcome: Outcome = hydrac_spec::check("hostile.yaml", &t, &NoFiles);
        let rendered = outcome.result.as_ref().err().map(|d| {
            let prefix = Diagnostics {
                items: d.items.iter().take(RENDERED).cloned().collect(),
            };
            prefix.render(&outcome.sources)
        });
        (outcome.result.err(), rendered)
    });
    let diags = checked.unwrap_or_else(|| panic!("{what}: check accepted it"));
    let first = rejected(what, &diags);
    let rendered = rendered.unwrap_or_default();
    assert!(
        rendered.contains("error:"),
        "{what}: rendering lacks an error:\n{rendered}"
    );
    eprintln!(
        "         → {} diagnostic(s), {} bytes rendered; first: {}",
        diags.items.len(),
        rendered.len(),
        first.chars().take(100).collect::<String>()
    );
    first
}

/// A temp file that is removed when dropped.
struct TempFile(PathBuf);

impl TempFile {
    fn new(tag: &str, bytes: &[u8]) -> TempFile {
        let path =
            std::env::temp_dir().join(format!("hydrac-hostile-{}-{tag}.yaml", std::process::id()));
        std::fs::write(&path, bytes).expect("write temp file");
        TempFile(path)
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

fn base() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/base.yaml"
    ))
    .expect("base.yaml")
}

#[test]
fn billion_laughs() {
    // 9 levels of 9 aliases each: 9^9 ≈ 387 M strings if expanded.
    let mut text = String::from("lol0: &l0 [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n");
    for i in 1..9 {
        let refs = vec![format!("*l{}", i - 1); 9].join(", ");
        text.push_str(&format!("lol{i}: &l{i} [{refs}]\n"));
    }
    refuse("billion laughs (top level)", text.clone(), Refused::ByParse);
    // The same bomb hidden in a free-text field of an otherwise valid spec.
    let bomb: String = text.lines().map(|l| format!("  {l}\n")).collect();
    let spec = base().replacen(
        "description: Two revolute joints on triangle mountings, the corpus baseline.\n",
        &format!("x-anchors:\n{bomb}description: *l8\n"),
        1,
    );
    refuse("billion laughs (in a spec)", spec, Refused::ByParse);
    // Many small aliases, none of them large.
    let mut many = String::from("a: &a 1\nb: [");
    many.push_str(&vec!["*a"; 5_000].join(", "));
    many.push_str("]\n");
    refuse("5 000 aliases", many, Refused::ByParse);
}

#[test]
fn deep_flow_sequences() {
    let n = 10_000;
    let p = Refused::ByParse;
    refuse(
        "10 000-deep [[[…]]]",
        format!("{}{}", "[".repeat(n), "]".repeat(n)),
        p,
    );
    refuse("10 000-deep [[[… unclosed", "[".repeat(n), p);
    refuse(
        "10 000-deep {a: {a: …}}",
        format!("{}1{}", "{a: ".repeat(n), "}".repeat(n)),
        p,
    );
    refuse("10 000-deep - - - …", format!("{}x\n", "- ".repeat(n)), p);
    // Just past the documented limit: the message should say so.
    let first = refuse(
        "MAX_DEPTH + 1 nested lists",
        format!(
            "name: {}1{}",
            "[".repeat(hydrac_spec::node::MAX_DEPTH),
            "]".repeat(hydrac_spec::node::MAX_DEPTH)
        ),
        p,
    );
    assert!(
        first.contains("depth") || first.contains("nest"),
        "depth error should mention depth or nesting: {first}"
    );
}

#[test]
fn deep_block_mappings() {
    fn nested(depth: usize) -> String {
        let mut s = String::new();
        for i in 0..depth {
            s.push_str(&" ".repeat(i));
            s.push_str("a:\n");
        }
        s
    }
    // 10 000 levels at one space each is ~50 MB: refused by size.
    refuse(
        "10 000-deep block mapping (50 MB)",
        nested(10_000),
        Refused::ByParse,
    );
    // 2 500 levels (~3 MB) fit the size limit and reach the parser.
    refuse(
        "2 500-deep block mapping (3 MB)",
        nested(2_500),
        Refused::ByParse,
    );
}

#[test]
fn hundred_megabytes() {
    let mut big = String::with_capacity(100 * 1024 * 1024 + 64);
    big.push_str("name: big\n");
    while big.len() < 100 * 1024 * 1024 {
        big.push_str("# padding padding padding padding padding padding padding padding\n");
    }
    let first = refuse("100 MB text", big.clone(), Refused::ByParse);
    assert!(first.contains("bytes"), "{first}");

    let file = TempFile::new("100mb", big.as_bytes());
    drop(big);
    let path = file.0.clone();
    let loaded = timed("100 MB file (load)", move || hydrac_spec::load(&path));
    match loaded {
        Ok(outcome) => {
            let diags = outcome.result.expect_err("a 100 MB file must be refused");
            rejected("100 MB file", &diags);
            eprintln!("         → {}", diags.items[0].message);
        }
        Err(io) => eprintln!("         → {io}"),
    }
}

#[test]
fn huge_single_line_scalars() {
    let p = Refused::ByParse;
    refuse(
        "10 MB single-line scalar",
        format!("name: {}\n", "a".repeat(10 << 20)),
        p,
    );
    refuse(
        "10 MB single-line quoted scalar",
        format!("name: \"{}\"\n", "b".repeat(10 << 20)),
        p,
    );
    // Under the size limit: the scanner, the checker and the renderer all
    // see a 3.5 MB line.
    let long = "x".repeat(3_500_000);
    refuse(
        "3.5 MB spec name (not a crate name)",
        base().replacen("name: base2", &format!("name: 1{long}"), 1),
        Refused::ByCheck,
    );
    refuse(
        "3.5 MB unit string",
        base().replacen("bore: 50 mm", &format!("bore: 50 {long}"), 1),
        p,
    );
    refuse(
        "3.5 MB unknown key",
        base().replacen("gravity:", &format!("g{long}:"), 1),
        p,
    );
}

#[test]
fn huge_number_of_keys() {
    let keys = |n: usize| -> String { (0..n).map(|i| format!("k{i}: {i}\n")).collect() };
    // Over the size limit.
    refuse(
        "300 000 top-level keys (4.6 MB)",
        keys(300_000),
        Refused::ByParse,
    );
    // Within it: one "unknown key" per entry (first 200 rendered).
    let first = refuse("100 000 top-level keys", keys(100_000), Refused::ByParse);
    assert!(
        first.contains("unknown key") || first.contains("missing"),
        "{first}"
    );
    // Within a valid spec: a friction map over 20 000 unknown joints.
    let entries: String = (0..20_000)
        .map(|i| {
            format!("  j{i}: {{ coulomb_viscous: {{ coulomb: 1 N*m, viscous: 1 N*m*s/rad }} }}\n")
        })
        .collect();
    refuse(
        "20 000 friction entries on unknown joints",
        base().replacen("friction:\n", &format!("friction:\n{entries}"), 1),
        Refused::ByCheck,
    );
}

/// Rendering all diagnostics of a file with many problems. Each rendered
/// diagnostic costs time proportional to its position in the file (and the
/// source is cloned per diagnostic), so 20 000 unknown keys take well over
/// the bound and 100 000 (a 1 MB file) take minutes: `hydrac check` appears
/// to hang.
#[test]
fn rendering_many_diagnostics_is_not_quadratic() {
    let text: String = (0..20_000).map(|i| format!("k{i}: {i}\n")).collect();
    let rendered = timed("render 20 000 unknown keys", move || {
        let outcome = hydrac_spec::check("hostile.yaml", &text, &NoFiles);
        let diags = outcome.result.as_ref().expect_err("rejected");
        diags.render(&outcome.sources)
    });
    assert!(rendered.contains("error(s)"));
}

#[test]
fn invalid_utf8_and_control_bytes() {
    let file = TempFile::new("utf8", b"name: caf\xe9\ncontrol:\n  rate: 300 Hz\n");
    let path = file.0.clone();
    let loaded = timed("invalid UTF-8 (load)", move || hydrac_spec::load(&path));
    match loaded {
        Err(message) => {
            assert!(message.contains("UTF-8"), "{message}");
            assert!(
                message.contains("hydrac-hostile"),
                "names the file: {message}"
            );
            eprintln!("         → {message}");
        }
        Ok(outcome) => {
            let diags = outcome.result.expect_err("invalid UTF-8 must be refused");
            rejected("invalid UTF-8", &diags);
        }
    }
    // A NUL and other C0 controls are not allowed in YAML text.
    let p = Refused::ByParse;
    refuse(
        "NUL byte in a scalar",
        base().replacen("name: base2", "name: ba\0se2", 1),
        p,
    );
    refuse(
        "ESC byte in a key",
        base().replacen("name: base2", "na\u{1b}me: base2", 1),
        p,
    );
}
