//! `hydrac sim`: the summary, the JSON keyed by experiment, controller and
//! joint, the files of `--out`, and the exit code 2 with the valid names for
//! an unknown experiment or controller.

use crate::common::{RIG4, hydrac};

#[test]
fn json_is_keyed_by_experiment_controller_and_joint() {
    let out = hydrac(&[
        "sim",
        RIG4,
        "--experiment",
        "set1",
        "--controller",
        "pid",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "no progress bar with --json");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["spec"], "rig4");
    assert_eq!(v["status"], "ok");
    assert_eq!(v["engine"], "direct", "the PID runs on the direct engine");
    let run = &v["metrics"]["set1"]["pid"];
    assert_eq!(run["duration"], 20.0);
    assert_eq!(run["samples"], 6001);
    for joint in ["swing", "boom", "arm", "bucket"] {
        let j = &run["joints"][joint];
        let e_max = j["e_max"].as_f64().unwrap();
        assert!(e_max > 0.0 && e_max < 0.01, "{joint}: {e_max}");
        assert!(j["itae"].as_f64().unwrap() > 0.0);
        assert!(j["rms"].as_f64().unwrap() < e_max);
    }
    assert!(run["energy"]["supply"].as_f64().unwrap() > 0.0);
}

#[test]
fn summary_and_files() {
    let dir = std::env::temp_dir().join(format!("hydrac-sim-cli-{}", std::process::id()));
    let out = hydrac(&[
        "sim",
        RIG4,
        "--experiment",
        "set2",
        "--out",
        dir.to_str().unwrap(),
        "--seed",
        "7",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The engine line is there for the direct engine too (README).
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.lines().any(|l| l == "engine: direct"), "{err}");
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("rig4 · set2 · pid"), "{text}");
    assert!(text.contains("seed 7"), "{text}");
    assert!(
        text.contains("ITAE = ∫t·|e1|dt over T = 20.000 s"),
        "{text}"
    );
    for joint in ["swing", "boom", "arm", "bucket"] {
        assert!(
            text.lines().any(|l| l.starts_with(joint)),
            "{joint}: {text}"
        );
    }
    for f in [
        "rig4_set2_pid.csv",
        "rig4_set2_pid.json",
        "rig4_set2_pid_error.svg",
        "rig4_set2_pid_pressure.svg",
    ] {
        let p = dir.join(f);
        assert!(p.metadata().map(|m| m.len() > 1000).unwrap_or(false), "{f}");
    }
    let csv = std::fs::read_to_string(dir.join("rig4_set2_pid.csv")).unwrap();
    assert_eq!(csv.lines().count(), 6002);
    assert!(csv.starts_with("time,q_swing,q_boom,q_arm,q_bucket,q_d_swing"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn unknown_names_exit_2_with_the_valid_ones() {
    let out = hydrac(&["sim", RIG4, "--experiment", "set9"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no experiment `set9`") && err.contains("set1, set2"),
        "{err}"
    );
    let out = hydrac(&["sim", RIG4, "--experiment", "set1", "--controller", "lqr"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no controller `lqr`") && err.contains("pid"),
        "{err}"
    );
    let out = hydrac(&["sim", RIG4]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("set1, set2"));
}
