//! `hydrac compare` and `hydrac sweep` from the command line: the default
//! spec (rig4), the JSON fields of Table 1 and of every run, the files of
//! `--out`, the text report, and the exit codes. The closed-loop claims
//! themselves are asserted in `runtime/tests/arc_rig4.rs`.

use crate::common;

use crate::common::hydrac;

#[test]
fn compare_json_has_table1_and_writes_logs_and_figures() {
    let dir = std::env::temp_dir().join(format!("hydrac-compare-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    // No spec argument: rig4 is the default.
    let out = hydrac(&["compare", "--json", "--out", dir.to_str().expect("utf-8")]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "nothing on stderr with --json");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["spec"], "rig4");
    assert_eq!(v["status"], "ok");
    for set in ["set1", "set2"] {
        let t = &v["table1"][set];
        assert_eq!(t["joint"], "swing", "{set}");
        let (c1, c2) = (&t["c1"], &t["c2"]);
        for key in ["e_max", "itae", "rms"] {
            let (a, b) = (c1[key].as_f64().unwrap(), c2[key].as_f64().unwrap());
            assert!(a > 0.0 && b > 0.0, "{set} {key}");
            // Table 1's improvement is exactly 100·(C2 − C1)/C2.
            let imp = t["improvement"][key].as_f64().unwrap();
            assert!((imp - 100.0 * (b - a) / b).abs() < 1e-9, "{set} {key}");
        }
        assert!(t["paper"]["e_max_improvement"].as_f64().unwrap() > 0.0);
        let e = &v["experiments"][set];
        assert_eq!(e["focus_joint"], "swing");
        for label in ["pid", "c1", "c2", "coupled", "c1_noadapt"] {
            let r = &e["runs"][label];
            assert_eq!(r["status"], "ok", "{set} {label}");
            assert_eq!(r["end_stop_contacts"], 0, "{set} {label}");
            for joint in ["swing", "boom", "arm", "bucket"] {
                let j = &r["joints"][joint];
                assert!(j["e_max"].as_f64().unwrap() > 0.0, "{set} {label} {joint}");
                assert!(j["itae"].as_f64().unwrap() > 0.0);
            }
            assert!(r["energy"]["load_sensing"].as_f64().unwrap() > 0.0);
        }
        assert_eq!(e["runs"]["c1_noadapt"]["adaptation"], false);
        // The PID has no parameter adaptation.
        assert_eq!(e["runs"]["pid"]["adaptation"], false);
        assert_eq!(e["runs"]["c1"]["adaptation"], true);
        assert!(e["runs"]["coupled"]["joints"]["swing"]["offside"].is_null());
        assert!(
            e["runs"]["c1"]["joints"]["swing"]["offside"]["within_band"]
                .as_f64()
                .unwrap()
                > 0.9
        );
        assert!(e["energy_saving"]["load_sensing"].as_f64().unwrap() > 0.0);
        assert!(e["c1_over_c2"]["bucket"]["itae"].is_number());
        assert!(e["adaptation_gain"]["swing"]["itae"].is_number());
    }
    // Every file the JSON lists exists; the expected ones are among them.
    let files: Vec<String> = v["files"]
        .as_array()
        .expect("files")
        .iter()
        .map(|f| f.as_str().unwrap_or_default().to_string())
        .collect();
    assert_eq!(files.len(), 10 + 2 * 3 + 1, "{files:?}");
    for f in &files {
        let len = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
        assert!(len > 1000, "{f}: {len} bytes");
    }
    for set in ["set1", "set2"] {
        for label in ["pid", "c1", "c2", "coupled", "c1_noadapt"] {
            let csv = std::fs::read_to_string(dir.join(format!("rig4_{set}_{label}.csv")))
                .expect("csv log");
            assert_eq!(csv.lines().count(), 6002, "{set} {label}");
            assert!(csv.starts_with("time,q_swing,q_boom,q_arm,q_bucket"));
        }
        let error = std::fs::read_to_string(dir.join(format!("rig4_{set}_c1_vs_c2_error.svg")))
            .expect("Fig. 4");
        assert!(error.starts_with("<svg") && error.contains("c1") && error.contains("c2"));
        for label in ["c1", "c2"] {
            let p = std::fs::read_to_string(dir.join(format!("rig4_{set}_{label}_pressure.svg")))
                .expect("Fig. 5");
            assert!(p.contains("p_c"), "{set} {label}");
        }
    }
    let written: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("rig4_compare.json")).expect("json file"),
    )
    .expect("JSON file");
    assert_eq!(written["table1"], v["table1"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_text_report() {
    let out = hydrac(&["compare", common::RIG4]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    for needle in [
        "Table 1 — swing joint",
        "77.73 %",
        "set1 — all joints",
        "set2 — all joints",
        "c1_noadapt",
        // The band is ±20 % of p_c (at least 0.1 MPa), and the header says so.
        "offside chamber within ±0.30 MPa of its set-point (the law's, raised from p_c = 1.50 MPa where a metering-out valve needs the drop; p_c for the PID; the band: ±20 % of p_c, at least 0.10 MPa) after 1.0 s",
        "independent metering (c1) against the coupled valve",
    ] {
        assert!(text.contains(needle), "{needle}:\n{text}");
    }
    assert!(!text.contains("UNHEALTHY"), "{text}");
    // Not a terminal: no progress bar, only the engine line on stderr.
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("comparing"), "{err}");
    assert!(err.starts_with("engine: "), "{err}");
}

#[test]
fn sweep_json_and_exit_codes() {
    let out = hydrac(&[
        "sweep",
        "--runs",
        "2",
        "--seed",
        "5",
        "--controllers",
        "c1,c2",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "no progress bar with --json");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(v["status"], "ok");
    assert_eq!(v["runs"], 2);
    assert_eq!(v["simulations"], 2 * 2 * 2);
    assert_eq!(v["plants"][1]["seed"], 6);
    let d = &v["experiments"]["set1"]["controllers"]["c1"]["swing"]["e_max"];
    assert_eq!(d["n"], 2);
    let (lo, med, hi) = (
        d["min"].as_f64().unwrap(),
        d["median"].as_f64().unwrap(),
        d["max"].as_f64().unwrap(),
    );
    assert!(0.0 < lo && lo <= med && med <= hi, "{d}");
    assert!(v["flags"].as_array().expect("flags").is_empty());

    let out = hydrac(&["sweep", "--runs", "1", "--controllers", "lqr"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no controller `lqr`"));
    let out = hydrac(&["compare", "does/not/exist.yaml"]);
    assert_eq!(out.status.code(), Some(2));
}

/// On a terminal (a pseudo-terminal from util-linux `script`), `compare`
/// shows its progress on stderr, as `sim` and `sweep` do.
#[test]
fn compare_shows_progress_on_a_terminal() {
    let command = format!(
        "{} compare spec/manipulators/planar2.yaml",
        env!("CARGO_BIN_EXE_hydrac")
    );
    let run = std::process::Command::new("script")
        .args(["-qec", &command, "/dev/null"])
        .env("TERM", "xterm")
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output();
    let Ok(out) = run else {
        eprintln!("SKIP: no `script` (util-linux) to give hydrac a terminal");
        return;
    };
    let tty = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{tty}");
    assert!(tty.contains("comparing ["), "no progress bar:\n{tty}");
    assert!(tty.contains("of 5 runs"), "{tty}");
    // The report itself is still there.
    assert!(
        tty.contains("planar2 · hydrac compare: 5 closed-loop runs"),
        "{tty}"
    );
}

/// rig4 with a load-sensing supply (the pump at the highest pressure any
/// valve needs plus 2 MPa, at most 10 MPa) in closed loop beside rig4 at
/// its 10 MPa constant supply, same gains: every run stays healthy, C1
/// still tracks better than the PID on every joint, and the supply energy
/// of C1 falls by more than 40 % on both experiments.
#[test]
fn load_sensing_supply_runs_closed_loop_and_saves_supply_energy() {
    let rig4 = std::fs::read_to_string(common::RIG4).expect("rig4.yaml");
    let constant = "  supply: { constant_pressure: 10 MPa }";
    assert!(
        rig4.contains(constant),
        "rig4's supply line moved: update this test"
    );
    let text = rig4.replacen(
        constant,
        "  supply: { load_sensing: { margin: 2 MPa, max_pressure: 10 MPa } }",
        1,
    );
    let dir = std::env::temp_dir().join(format!("hydrac-load-sensing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("rig4_load_sensing.yaml");
    std::fs::write(&spec, text).unwrap();
    let run = |path: &str| {
        let out = hydrac(&["compare", path, "--json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        assert_eq!(v["status"], "ok", "{path}");
        v
    };
    let ls = run(spec.to_str().unwrap());
    let cp = run(common::RIG4);
    for set in ["set1", "set2"] {
        let runs = &ls["experiments"][set]["runs"];
        for c in ["pid", "c1", "c2", "coupled"] {
            assert!(
                runs[c]["failure"].is_null(),
                "{set} {c}: {}",
                runs[c]["failure"]
            );
            assert_eq!(runs[c]["end_stop_contacts"], 0, "{set} {c}");
        }
        let joints = runs["c1"]["joints"].as_object().unwrap();
        for (j, m) in joints {
            let c1 = m["e_max"].as_f64().unwrap();
            let pid = runs["pid"]["joints"][j]["e_max"].as_f64().unwrap();
            assert!(
                c1 < pid,
                "{set} {j}: C1 {c1} vs PID {pid} under load sensing"
            );
        }
        let e_ls = runs["c1"]["energy"]["supply"].as_f64().unwrap();
        let e_cp = cp["experiments"][set]["runs"]["c1"]["energy"]["supply"]
            .as_f64()
            .unwrap();
        assert!(
            e_ls < 0.6 * e_cp,
            "{set}: supply energy {e_ls} J vs {e_cp} J at constant pressure"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
