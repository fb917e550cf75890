//! Files a spec names (URDF, CSV trajectory, DBC) and the spec file itself
//! get the spec's limits: regular files only, the size checked before
//! reading, a bounded read. `/dev/zero`, a named pipe, a directory, a
//! dangling symbolic link and a 50 MB (sparse) file in every file-typed
//! field are refused with an error at the YAML value naming the file, each
//! within 1 s; the process's peak memory stays under 100 MB (this binary
//! holds this one test, so `VmHWM` measures it alone).
//!
//! Before the bounded reader, `/dev/zero` as the URDF or CSV read until
//! memory ran out and a named pipe blocked `check` forever.

#![cfg(unix)]

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use hydrac_spec::{DirReader, Loc};

const BOUND: Duration = Duration::from_secs(1);

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// A scratch directory removed on drop.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The hostile files, by name, in a scratch directory (`/dev/zero` by its
/// absolute path).
fn hostile_files() -> (Scratch, Vec<(&'static str, String)>) {
    let dir = std::env::temp_dir().join(format!("hydrac-named-files-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("a-directory")).expect("mkdir");
    let status = std::process::Command::new("mkfifo")
        .arg(dir.join("a-fifo"))
        .status()
        .expect("mkfifo runs");
    assert!(status.success(), "mkfifo failed");
    std::os::unix::fs::symlink(dir.join("missing-target"), dir.join("a-dangling-link"))
        .expect("symlink");
    let big = std::fs::File::create(dir.join("fifty-mb")).expect("create");
    big.set_len(50 * 1024 * 1024).expect("sparse 50 MB");
    drop(big);
    let files = vec![
        ("/dev/zero", "/dev/zero".to_string()),
        ("a named pipe", "a-fifo".to_string()),
        ("a directory", "a-directory".to_string()),
        ("a dangling symlink", "a-dangling-link".to_string()),
        ("a 50 MB sparse file", "fifty-mb".to_string()),
    ];
    (Scratch(dir), files)
}

fn base() -> String {
    std::fs::read_to_string(fixtures().join("base.yaml")).expect("base.yaml")
}

/// The spec with `file` in each file-typed field, and the YAML path of it.
fn specs(file: &str) -> Vec<(&'static str, String)> {
    let urdf = std::fs::read_to_string(fixtures().join("urdf/planar2_urdf.yaml"))
        .expect("planar2_urdf.yaml")
        .replacen("file: planar2.urdf", &format!("file: {file}"), 1);
    let csv = base().replacen(
        "point_to_point: { from: 0 rad, to: 0.8 rad, v_max: 0.3 rad/s, a_max: 0.6 rad/s^2 }",
        &format!("csv: {{ file: {file}, column: q }}"),
        1,
    );
    let b = base();
    let frames = b.find("  frames:\n").expect("frames");
    let dbc = format!(
        "{}  dbc:\n    file: {file}\n    bindings: {{ shoulder.position: Sensors.Shoulder }}\n",
        &b[..frames]
    );
    vec![("urdf.file", urdf), ("csv", csv), ("rig.dbc.file", dbc)]
}

/// Runs `f` on a thread and gives up (failing) after `BOUND`, so a read
/// that blocks or never ends fails the test instead of hanging it.
fn within_bound<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    let started = Instant::now();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(BOUND) {
        Ok(r) => {
            let elapsed = started.elapsed();
            eprintln!("{what:<50} {elapsed:>10.2?}");
            r
        }
        Err(_) => panic!("{what}: no answer within {BOUND:?} (a blocking or unbounded read)"),
    }
}

/// Peak resident memory of this process (Linux), in bytes.
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[test]
fn hostile_named_files_are_refused_at_their_value() {
    let (scratch, files) = hostile_files();
    for (what, file) in &files {
        for (field, text) in specs(file) {
            let dir = scratch.0.clone();
            let t = text.clone();
            let outcome = within_bound(&format!("{what} as {field}"), move || {
                hydrac_spec::check("named.yaml", &t, &DirReader(&dir))
            });
            let diags = outcome
                .result
                .as_ref()
                .expect_err("a hostile named file must be refused");
            // The YAML value naming the file.
            let at = text.find(&format!("file: {file}")).expect("file value") + "file: ".len();
            let want = Loc::at_offset(&text, at, 0);
            let d = diags
                .items
                .iter()
                .find(|d| d.loc.line == want.line && d.loc.col == want.col)
                .unwrap_or_else(|| {
                    panic!(
                        "{what} as {field}: no error at {}:{}:\n{}",
                        want.line,
                        want.col,
                        diags.render(&outcome.sources)
                    )
                });
            assert_eq!(d.severity, hydrac_spec::Severity::Error);
            assert!(
                d.message.contains(file.as_str()),
                "{what} as {field}: the message names the file: {}",
                d.message
            );
            let expected = match *what {
                "/dev/zero" => "a character device",
                "a named pipe" => "a named pipe",
                "a directory" => "a directory",
                "a dangling symlink" => "symbolic link",
                _ => "52428800 bytes (50.0 MiB)",
            };
            assert!(
                d.message.contains(expected),
                "{what} as {field}: {}",
                d.message
            );
            assert!(d.hint.as_deref().is_some_and(|h| h.contains("4.0 MiB")));
        }
    }

    // The spec file itself: refused with the file's name (and for size, its
    // size and the limit), never a position `0:0`.
    for (what, file) in &files {
        let path = scratch.0.join(file);
        let loaded = within_bound(&format!("{what} as the spec"), move || {
            hydrac_spec::load(&path)
        });
        let rendered = match loaded {
            Ok(outcome) => {
                let diags = outcome.result.expect_err("refused");
                diags.render(&outcome.sources)
            }
            Err(message) => message,
        };
        assert!(rendered.contains(file.as_str()), "{what}: {rendered}");
        assert!(!rendered.contains(":0:0"), "{what}: {rendered}");
    }
    let oversized = scratch.0.join("five-mb.yaml");
    let f = std::fs::File::create(&oversized).expect("create");
    f.set_len(5 * 1024 * 1024).expect("5 MB");
    drop(f);
    let outcome = hydrac_spec::load(&oversized).expect("an outcome");
    let diags = outcome.result.expect_err("refused");
    let rendered = diags.render(&outcome.sources);
    let message = &diags.items[0].message;
    let name = oversized.display().to_string();
    assert!(
        rendered.contains(&format!("error: {name}\n")),
        "names the file, no position: {rendered}"
    );
    assert!(
        message.contains(&name)
            && message.contains("5242880 bytes (5.0 MiB)")
            && message.contains("4194304 bytes (4.0 MiB)"),
        "file, size and limit: {message}"
    );

    if let Some(peak) = peak_rss() {
        eprintln!("peak resident memory: {:.1} MB", peak as f64 / 1e6);
        assert!(peak < 100_000_000, "peak memory {peak} bytes");
    }
}
