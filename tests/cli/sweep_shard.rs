//! `hydrac sweep --shard K/N --out DIR` and `hydrac sweep merge`: shards run
//! as separate `hydrac` processes merge to the unsharded report number for
//! number (stdout compared byte for byte, the wall time aside), K taken from
//! a batch engine's environment, and every kind of bad shard set refused
//! with exit 2 and a message naming the file and what is wrong.
//!
//! The spec is the smallest shipped one, planar2 (one experiment); the
//! 200-plant sweep runs pid, c1 and c2 (600 simulations per sweep, a few
//! seconds on 2 cores).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use crate::common::hydrac;

const PLANAR2: &str = "spec/manipulators/planar2.yaml";

/// A fresh, empty temporary directory for one test.
fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hydrac-shard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// stdout without the wall time (the one number that differs between two
/// runs of the same sweep): the JSON's `wall_time` line, the text's `, N s
/// wall` of its first line.
fn without_wall_time(stdout: &[u8]) -> String {
    text(stdout)
        .lines()
        .filter(|l| !l.trim_start().starts_with("\"wall_time\""))
        .map(|l| match l.find(" simulations, ") {
            Some(i) if l.ends_with(" s wall") => &l[..i],
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Runs shards `0..n` of a sweep (`args` then `--shard K/N --out dir`) as
/// `n` concurrent `hydrac` processes; asserts each wrote its file.
fn run_shards(args: &[&str], n: usize, dir: &Path) {
    let children: Vec<_> = (0..n)
        .map(|k| {
            Command::new(env!("CARGO_BIN_EXE_hydrac"))
                .args(args)
                .args(["--shard", &format!("{k}/{n}"), "--out"])
                .arg(dir)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .expect("spawn hydrac")
        })
        .collect();
    for (k, child) in children.into_iter().enumerate() {
        let out = child.wait_with_output().expect("wait");
        assert!(out.status.success(), "shard {k}: {}", text(&out.stderr));
        assert!(out.stdout.is_empty(), "a shard prints no report");
        assert!(
            text(&out.stderr).contains(&format!("shard-{k}-of-{n}.json")),
            "{}",
            text(&out.stderr)
        );
    }
}

fn merge(dirs: &[&Path], json: bool) -> Output {
    let mut args: Vec<&str> = vec!["sweep", "merge"];
    let dirs: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    args.extend(dirs.iter().map(String::as_str));
    if json {
        args.push("--json");
    }
    hydrac(&args)
}

/// Asserts exit 2, no panic, and every needle in stderr.
fn refused(out: &Output, needles: &[&str]) {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.stdout.is_empty(), "{}", text(&out.stdout));
    for n in needles {
        assert!(err.contains(n), "`{n}` not in: {err}");
    }
}

/// 200 plants as 8 shards in 8 processes, merged: the same JSON as the
/// unsharded sweep, byte for byte but the wall time, and the same exit code.
#[test]
fn eight_shards_of_200_plants_merge_to_the_unsharded_json() {
    let dir = temp_dir("200");
    let args = [
        "sweep",
        PLANAR2,
        "--runs",
        "200",
        "--seed",
        "7",
        "--controllers",
        "pid,c1,c2",
    ];
    let whole = hydrac(&[&args[..], &["--json"]].concat());
    assert!(whole.status.success(), "{}", text(&whole.stderr));
    run_shards(&args, 8, &dir);
    let files = std::fs::read_dir(&dir).expect("dir").count();
    assert_eq!(files, 8, "8 shard files and no temporary one");
    let merged = merge(&[&dir], true);
    assert_eq!(
        merged.status.code(),
        whole.status.code(),
        "{}",
        text(&merged.stderr)
    );
    let (a, b) = (
        without_wall_time(&whole.stdout),
        without_wall_time(&merged.stdout),
    );
    assert!(a.contains("\"simulations\": 600"), "{a}");
    assert!(a == b, "merged JSON differs from the unsharded one");
    // The shard files name the files' sweep and runs.
    let shard: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("shard-3-of-8.json")).expect("shard 3"),
    )
    .expect("JSON");
    assert_eq!(shard["kind"], "hydrac-sweep-shard");
    assert_eq!(shard["format_version"], 1);
    assert_eq!(shard["hydrac_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(
        (shard["shard"].as_u64(), shard["shards"].as_u64()),
        (Some(3), Some(8))
    );
    assert_eq!(shard["total_runs"], 200);
    assert_eq!(shard["partition"], "contiguous");
    let runs: Vec<u64> = (75..100).collect();
    assert_eq!(shard["run_indices"], serde_json::json!(runs));
    assert_eq!(shard["fingerprint"].as_str().map(str::len), Some(64));
    let _ = std::fs::remove_dir_all(&dir);
}

/// The text report of a merge is the unsharded one; K comes from Slurm's
/// (1-based array) and Kubernetes' environment as from `--shard`.
#[test]
fn text_report_and_k_from_the_environment() {
    let dir = temp_dir("env");
    let args = ["sweep", PLANAR2, "--runs", "9", "--controllers", "c1,c2"];
    let whole = hydrac(&args);
    assert!(whole.status.success(), "{}", text(&whole.stderr));
    let with_env = |vars: &[(&str, &str)], extra: &[&str]| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_hydrac"));
        cmd.args(args).args(extra).arg("--out").arg(&dir);
        for v in [
            "SLURM_ARRAY_TASK_ID",
            "SLURM_ARRAY_TASK_MIN",
            "SLURM_ARRAY_TASK_COUNT",
            "SLURM_ARRAY_TASK_STEP",
            "JOB_COMPLETION_INDEX",
        ] {
            cmd.env_remove(v);
        }
        cmd.envs(vars.iter().copied())
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("run hydrac")
    };
    // Shard 0 of 3: Slurm array 1-3, task 1.
    let slurm = [
        ("SLURM_ARRAY_TASK_ID", "1"),
        ("SLURM_ARRAY_TASK_MIN", "1"),
        ("SLURM_ARRAY_TASK_COUNT", "3"),
    ];
    let out = with_env(&slurm, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        dir.join("shard-0-of-3.json").is_file(),
        "{}",
        text(&out.stderr)
    );
    // Shard 1 of 3: an Indexed Job's pod 1.
    let out = with_env(&[("JOB_COMPLETION_INDEX", "1")], &["--shard-count", "3"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Shard 2 of 3: --shard wins over the environment (which says 0).
    let out = with_env(&[("JOB_COMPLETION_INDEX", "0")], &["--shard", "2/3"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let merged = merge(&[&dir], false);
    assert!(merged.status.success(), "{}", text(&merged.stderr));
    let (a, b) = (
        without_wall_time(&whole.stdout),
        without_wall_time(&merged.stdout),
    );
    assert!(a.contains("C1 beats C2 on shoulder"), "{a}");
    assert_eq!(a, b);
    // Both print the engine line on stderr.
    assert_eq!(
        text(&whole.stderr).lines().next(),
        text(&merged.stderr).lines().next()
    );
    // Environments that give no shard are refused.
    refused(&with_env(&[], &[]), &["--shard K/N", "SLURM_ARRAY_TASK_ID"]);
    refused(
        &with_env(&[("JOB_COMPLETION_INDEX", "1")], &[]),
        &["--shard-count"],
    );
    refused(
        &with_env(&slurm, &["--shard-count", "4"]),
        &["SLURM_ARRAY_TASK_COUNT=3"],
    );
    refused(
        &with_env(&[("JOB_COMPLETION_INDEX", "5")], &["--shard-count", "3"]),
        &["below N"],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Missing, doubled, foreign (other seed, other spec bytes), malformed,
/// truncated and other-version shard files: each refused, exit 2, naming
/// the file and what is wrong. A shard whose run diverged: exit 3.
#[test]
fn bad_shard_sets_are_refused() {
    let root = temp_dir("bad");
    let good = root.join("good");
    let args = ["sweep", PLANAR2, "--runs", "4", "--controllers", "c1"];
    run_shards(&args, 2, &good);
    let ok = merge(&[&good], true);
    assert!(ok.status.success(), "{}", text(&ok.stderr));
    let shard = |k: usize| good.join(format!("shard-{k}-of-2.json"));
    // A set in a directory of its own: shard 0 of the good set plus `file`
    // as shard 1.
    let set = |name: &str, file: &[u8]| -> PathBuf {
        let d = root.join(name);
        std::fs::create_dir_all(&d).expect("dir");
        std::fs::copy(shard(0), d.join("shard-0-of-2.json")).expect("copy");
        std::fs::write(d.join("shard-1-of-2.json"), file).expect("write");
        d
    };
    let shard1 = std::fs::read(shard(1)).expect("shard 1");

    // Missing shard 1: its command is suggested.
    let missing = root.join("missing");
    std::fs::create_dir_all(&missing).expect("dir");
    std::fs::copy(shard(0), missing.join("shard-0-of-2.json")).expect("copy");
    refused(
        &merge(&[&missing], false),
        &[
            "missing shard 1 of 2",
            "shard-1-of-2.json",
            "--shard 1/2 --out DIR",
        ],
    );

    // Shard 0 twice (the good set and a copy).
    refused(
        &merge(&[&good, &missing], false),
        &["shard 0 of 2 twice", "missing/shard-0-of-2.json"],
    );

    // Shard 1 of another seed.
    let other_seed = root.join("seed2");
    run_shards(&[&args[..], &["--seed", "2"]].concat(), 2, &other_seed);
    let d = set(
        "other-seed",
        &std::fs::read(other_seed.join("shard-1-of-2.json")).expect("read"),
    );
    refused(
        &merge(&[&d], false),
        &[
            "other-seed/shard-1-of-2.json",
            "another sweep",
            "fingerprint",
            "\"seed\":2",
        ],
    );

    // Shard 1 of another spec file (planar2 with one more comment line).
    let spec = root.join("planar2-edited.yaml");
    let mut yaml = std::fs::read(PLANAR2).expect("planar2");
    yaml.extend_from_slice(b"# edited\n");
    std::fs::write(&spec, yaml).expect("spec");
    let edited = root.join("edited");
    let spec_arg = spec.display().to_string();
    run_shards(
        &["sweep", &spec_arg, "--runs", "4", "--controllers", "c1"],
        2,
        &edited,
    );
    let d = set(
        "other-spec",
        &std::fs::read(edited.join("shard-1-of-2.json")).expect("read"),
    );
    refused(
        &merge(&[&d], false),
        &[
            "other-spec/shard-1-of-2.json",
            "another sweep",
            "another spec file",
        ],
    );

    // A shard of a sweep split in 3.
    let three = root.join("three");
    run_shards(&args, 3, &three);
    refused(
        &merge(&[&missing, &three.join("shard-2-of-3.json")], false),
        &["shard-2-of-3.json", "shard 2 of 3, the other of 2"],
    );

    // Malformed and truncated JSON.
    let d = set("malformed", b"{ not json");
    refused(
        &merge(&[&d], false),
        &["malformed/shard-1-of-2.json", "not valid JSON"],
    );
    let d = set("truncated", &shard1[..shard1.len() / 2]);
    refused(
        &merge(&[&d], true),
        &["truncated/shard-1-of-2.json", "not valid JSON"],
    );

    // Another format version; JSON that is no shard file.
    let mut v: serde_json::Value = serde_json::from_slice(&shard1).expect("JSON");
    v["format_version"] = 99.into();
    let d = set("version", v.to_string().as_bytes());
    refused(
        &merge(&[&d], false),
        &["version/shard-1-of-2.json", "format version 99"],
    );
    let d = set("other-kind", b"{\"kind\": \"something else\"}");
    refused(
        &merge(&[&d], false),
        &["other-kind/shard-1-of-2.json", "kind"],
    );

    // Edited run indices (shard 1 claiming run 0).
    let mut v: serde_json::Value = serde_json::from_slice(&shard1).expect("JSON");
    v["run_indices"] = serde_json::json!([0, 3]);
    let d = set("indices", v.to_string().as_bytes());
    refused(
        &merge(&[&d], false),
        &["indices/shard-1-of-2.json", "runs 2..4"],
    );

    // No shard file at all; a path that does not exist.
    let empty = root.join("empty");
    std::fs::create_dir_all(&empty).expect("dir");
    refused(&merge(&[&empty], false), &["no shard file"]);
    refused(&merge(&[&root.join("nowhere")], false), &["nowhere"]);

    // A run that diverged: reported as the unsharded sweep would, exit 3.
    let mut v: serde_json::Value = serde_json::from_slice(&shard1).expect("JSON");
    v["sweep"]["runs"][0]["result"]["failure"] = "diverged at t = 1.0 s".into();
    let d = set("diverged", v.to_string().as_bytes());
    let out = merge(&[&d], true);
    assert_eq!(out.status.code(), Some(3), "{}", text(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(report["status"], "diverged");
    assert_eq!(report["flags"][0]["run"], 2);

    // Usage errors of the sharded sweep itself.
    refused(
        &hydrac(&[&args[..], &["--shard", "2/2", "--out", "x"]].concat()),
        &["0 ≤ K < N"],
    );
    refused(
        &hydrac(&[&args[..], &["--shard", "0/2"]].concat()),
        &["--out"],
    );
    let _ = std::fs::remove_dir_all(&root);
}
