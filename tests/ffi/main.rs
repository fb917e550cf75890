//! The C ABI of a generated controller (`generated/rig4-ffi/`), from C and
//! from Rust: `tests/ffi/rig4_c1.c` is compiled with the system C compiler
//! (`cc`, or `$CC`) against the generated header and linked with the static
//! library `libhydrac_rig4_ffi.a` that cargo built for this test (a
//! dev-dependency of `hydrac`); its 10,000 steps of C1 equal the generated
//! `hydrac_rig4::C1` stepped through `hydrac_core::Controller` on the same
//! inputs, and its error cases return their codes with the state unchanged
//! (also linked with the shared library `libhydrac_rig4_ffi.so`).
//! `ffi_step_time` (ignored; run it explicitly, in release) prints the C
//! step's time beside the Rust step's, measured in this one process.

use std::path::{Path, PathBuf};
use std::process::Command;

use hydrac_core::{Controller, Measurement, Reference};
use hydrac_rig4::DOF;
use hydrac_rig4_ffi as ffi;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `target/<profile>/deps`: where cargo put this test binary and the
/// static library of its dev-dependency.
fn deps_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    exe.parent().expect("deps dir").to_path_buf()
}

/// The newest `libhydrac_rig4_ffi*.a` cargo built for this profile.
fn static_library() -> PathBuf {
    library(".a")
}

/// The newest `libhydrac_rig4_ffi*<suffix>` cargo built for this profile.
fn library(suffix: &str) -> PathBuf {
    let mut found: Vec<(std::time::SystemTime, PathBuf)> = Vec::new();
    for dir in [deps_dir(), deps_dir().join("..")] {
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with("libhydrac_rig4_ffi") && name.ends_with(suffix) {
                let t = e.metadata().and_then(|m| m.modified()).expect("mtime");
                found.push((t, e.path()));
            }
        }
    }
    found.sort();
    found.pop().map(|(_, p)| p).unwrap_or_else(|| {
        panic!(
            "no libhydrac_rig4_ffi*{suffix} next to {}: build it with `cargo test --test ffi` \
             (hydrac-rig4-ffi is a dev-dependency of hydrac)",
            deps_dir().display()
        )
    })
}

/// `tests/ffi/rig4_c1.c` compiled and linked with the static library into
/// `dir/rig4_c1`.
fn c_program(dir: &Path) -> PathBuf {
    link(dir, "rig4_c1", |c| {
        c.arg(static_library())
            // Rust's std in a static library on Linux (`rustc --print native-static-libs`).
            .args([
                "-lgcc_s",
                "-lutil",
                "-lrt",
                "-lpthread",
                "-lm",
                "-ldl",
                "-lc",
            ]);
    })
}

/// The same program linked with the shared library (found by its rpath).
fn c_program_shared(dir: &Path) -> PathBuf {
    let so = library(".so");
    let so_dir = so.parent().expect("library dir").to_path_buf();
    link(dir, "rig4_c1_shared", |c| {
        c.arg(&so)
            .arg(format!("-Wl,-rpath,{}", so_dir.display()))
            .arg("-lm");
    })
}

fn link(dir: &Path, name: &str, libraries: impl FnOnce(&mut Command)) -> PathBuf {
    let exe = dir.join(name);
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let mut command = Command::new(&cc);
    command
        .args([
            "-std=c11",
            "-O2",
            "-Wall",
            "-Wextra",
            "-Wpedantic",
            "-Werror",
            "-I",
        ])
        .arg(root().join("generated/rig4-ffi/include"))
        .arg(root().join("tests/ffi/rig4_c1.c"));
    libraries(&mut command);
    let out = command.arg("-o").arg(&exe).output().unwrap_or_else(|e| {
        panic!(
            "cannot run the C compiler `{cc}` ({e}): install gcc (apt-get install -y gcc) or set CC"
        )
    });
    assert!(
        out.status.success(),
        "{cc} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    exe
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydrac-ffi-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// One step of the C trace: inputs, status, command.
struct Record {
    m: Measurement<DOF>,
    r: Reference<DOF>,
    status: f64,
    u_head: [f64; DOF],
    u_rod: [f64; DOF],
}

fn take<const K: usize>(w: &mut impl Iterator<Item = f64>) -> [f64; K] {
    core::array::from_fn(|_| w.next().expect("record"))
}

fn records(bytes: &[u8]) -> Vec<Record> {
    let per = 1 + 3 * DOF + 4 * DOF + 1 + 2 * DOF;
    assert_eq!(bytes.len() % (8 * per), 0, "trace length");
    bytes
        .chunks_exact(8 * per)
        .map(|c| {
            let mut w = c
                .chunks_exact(8)
                .map(|b| f64::from_ne_bytes(b.try_into().expect("8 bytes")));
            let time = take::<1>(&mut w)[0];
            let m = Measurement {
                time,
                q: take(&mut w),
                p_head: take(&mut w),
                p_rod: take(&mut w),
            };
            let r = Reference {
                q: take(&mut w),
                qd: take(&mut w),
                qdd: take(&mut w),
                qddd: take(&mut w),
            };
            Record {
                m,
                r,
                status: take::<1>(&mut w)[0],
                u_head: take(&mut w),
                u_rod: take(&mut w),
            }
        })
        .collect()
}

/// |a − b| within 1e-12 relative to the larger, or absolute below 1.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()).max(1.0)
}

#[test]
fn c_steps_of_c1_equal_the_rust_controller() {
    let dir = temp_dir("trace");
    let exe = c_program(&dir);
    let trace = dir.join("trace.bin");
    let steps = 10_000;
    let out = Command::new(&exe)
        .arg("trace")
        .arg(&trace)
        .arg(steps.to_string())
        .output()
        .expect("run the C program");
    assert!(
        out.status.success(),
        "C trace failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let recs = records(&std::fs::read(&trace).expect("trace"));
    assert_eq!(recs.len(), steps);
    let mut c1 = hydrac_rig4::c1::controller();
    c1.reset(&recs[0].m);
    let (mut worst, mut moving) = (0.0_f64, 0usize);
    for (k, rec) in recs.iter().enumerate() {
        assert_eq!(rec.status, 0.0, "step {k}: status {}", rec.status);
        let (u, _) = c1.step(&rec.m, &rec.r);
        for j in 0..DOF {
            for (c, rust) in [(rec.u_head[j], u.u_head[j]), (rec.u_rod[j], u.u_rod[j])] {
                assert!(
                    close(c, rust),
                    "step {k}, joint {j}: C {c:e}, Rust {rust:e}"
                );
                worst = worst.max((c - rust).abs());
                moving += usize::from(c.abs() > 1e-3);
            }
        }
    }
    // The inputs exercise the law (the valves move), not a closed rig.
    assert!(moving > steps, "only {moving} open commands");
    eprintln!("C vs Rust over {steps} steps: largest |Δu| = {worst:e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn c_errors_return_codes_and_leave_the_state_unchanged() {
    let dir = temp_dir("errors");
    let exe = c_program(&dir);
    let out = Command::new(&exe).arg("errors").output().expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for want in [
        "ok   step(m NULL): status 1",
        "ok   step(p_rod NaN): status 3",
        "ok   after non-finite inputs: state unchanged",
        "ok   after NULL pointers: state unchanged",
        "ok   step(uninitialized): status 4",
    ] {
        assert!(stdout.contains(want), "missing `{want}` in\n{stdout}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_shared_library_links_and_checks_too() {
    let dir = temp_dir("shared");
    let exe = c_program_shared(&dir);
    let out = Command::new(&exe).arg("errors").output().expect("run");
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// A state record, aligned, zeroed.
fn zeroed_state() -> Box<ffi::hydrac_rig4_c1_state> {
    // SAFETY: the record is an array of u64s; zero bits are a value.
    Box::new(unsafe { core::mem::zeroed() })
}

#[test]
fn misaligned_pointers_are_refused_from_rust() {
    let mut state = zeroed_state();
    // SAFETY: a valid record.
    assert_eq!(
        unsafe { ffi::hydrac_rig4_c1_init(&mut *state) },
        ffi::HYDRAC_OK
    );
    let mut bytes = vec![0u64; 2 * ffi::STATE_SIZE / 8 + 8];
    let base = bytes.as_mut_ptr().cast::<u8>();
    // One byte past an aligned address: never aligned for the record.
    let odd = base.wrapping_add(1).cast::<ffi::hydrac_rig4_c1_state>();
    // SAFETY: the functions check alignment before any access.
    assert_eq!(
        unsafe { ffi::hydrac_rig4_c1_init(odd) },
        ffi::HYDRAC_MISALIGNED
    );
    let m = ffi::hydrac_rig4_measurement {
        time: 0.0,
        q: hydrac_rig4::c1::REST_POSITION,
        p_head: [1e6; DOF],
        p_rod: [1e6; DOF],
    };
    let odd_m = base
        .wrapping_add(1)
        .cast::<ffi::hydrac_rig4_measurement>()
        .cast_const();
    // SAFETY: as above.
    assert_eq!(
        unsafe { ffi::hydrac_rig4_c1_reset(&mut *state, odd_m) },
        ffi::HYDRAC_MISALIGNED
    );
    // SAFETY: valid records.
    assert_eq!(
        unsafe { ffi::hydrac_rig4_c1_reset(&mut *state, &m) },
        ffi::HYDRAC_OK
    );
    assert_eq!(ffi::STATE_SIZE, size_of::<ffi::hydrac_rig4_c1_state>());
}

/// The C step's time against the Rust step's on the same inputs, in one
/// process (no assertion on either: a measurement, not a test). Run with
/// `cargo test --release --test ffi -- --ignored --nocapture ffi_step_time`.
#[test]
#[ignore = "a measurement: run explicitly, in release"]
fn ffi_step_time() {
    let dir = temp_dir("bench");
    let exe = c_program(&dir);
    let trace = dir.join("trace.bin");
    let steps = 100_000;
    let st = Command::new(&exe)
        .arg("trace")
        .arg(&trace)
        .arg("1000")
        .status()
        .expect("run");
    assert!(st.success());
    let recs = records(&std::fs::read(&trace).expect("trace"));
    for round in 0..5 {
        let out = Command::new(&exe)
            .args(["bench", &steps.to_string()])
            .output()
            .expect("run");
        let text = String::from_utf8_lossy(&out.stdout);
        let c_ns: f64 = text
            .lines()
            .find_map(|l| l.strip_prefix("c_step_ns "))
            .and_then(|v| v.trim().parse().ok())
            .expect("c_step_ns");
        let mut c1 = hydrac_rig4::c1::controller();
        c1.reset(&recs[0].m);
        let mut sink = 0.0;
        let t0 = std::time::Instant::now();
        for k in 0..steps {
            let rec = &recs[k % recs.len()];
            let (u, _) = c1.step(std::hint::black_box(&rec.m), std::hint::black_box(&rec.r));
            sink += u.u_head[0];
        }
        let rust_ns = t0.elapsed().as_secs_f64() * 1e9 / steps as f64;
        std::hint::black_box(sink);
        eprintln!(
            "round {round}: C step (via FFI) {c_ns:.1} ns, Rust step (Controller) {rust_ns:.1} ns, \
             C/Rust {:.3}",
            c_ns / rust_ns
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}
