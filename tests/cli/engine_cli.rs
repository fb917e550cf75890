//! `--engine`: the shipped generated C1 runs for the shipped rig4, an
//! edited copy of rig4 (another gain) falls back to the direct engine and
//! says so, `--engine direct` never runs generated code, and both engines
//! print the same metrics for the shipped spec.

use crate::common::{RIG4, hydrac};

/// The JSON of a `sim --json` run of C1, and the engine it says ran it.
fn sim(spec: &str, engine: &str) -> (String, String) {
    let out = hydrac(&[
        "sim",
        spec,
        "--experiment",
        "set1",
        "--controller",
        "c1",
        "--json",
        "--engine",
        engine,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // With --json, stderr stays empty and the JSON names the engine.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json = String::from_utf8_lossy(&out.stdout).into_owned();
    let v: serde_json::Value = serde_json::from_str(&json).expect("json");
    let engine = format!("engine: {}", v["engine"].as_str().unwrap_or("(none)"));
    (json, engine)
}

#[test]
fn generated_only_for_the_spec_it_was_compiled_from() {
    let (generated, err) = sim(RIG4, "generated");
    assert!(err.contains("engine: generated (hydrac_rig4)"), "{err}");
    let (direct, err) = sim(RIG4, "direct");
    assert_eq!(err, "engine: direct");
    // Same metrics either way (the JSON has no wall-clock fields that differ
    // in the metrics; compare e_max and ITAE numerically).
    let g: serde_json::Value = serde_json::from_str(&generated).expect("json");
    let d: serde_json::Value = serde_json::from_str(&direct).expect("json");
    let pick = |v: &serde_json::Value, what: &str| {
        v["metrics"]["set1"]["c1"]["joints"]["swing"][what]
            .as_f64()
            .unwrap_or(f64::NAN)
    };
    for what in ["e_max", "itae", "rms"] {
        let (a, b) = (pick(&g, what), pick(&d, what));
        assert!(
            (a - b).abs() <= 1e-9 * b.abs(),
            "swing {what}: generated {a}, direct {b}"
        );
    }

    // An edited spec: the compiled code is stale for it, so the direct engine runs.
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(RIG4))
        .expect("rig4");
    let edited = text.replacen("  mode_dwell: 0.05 s", "  mode_dwell: 0.06 s", 1);
    assert_ne!(edited, text, "the mode_dwell line moved");
    let dir = std::env::temp_dir().join(format!("hydrac-engine-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("rig4_edited.yaml");
    std::fs::write(&path, edited).expect("write");
    let (_, err) = sim(path.to_str().expect("utf-8"), "generated");
    assert_eq!(err, "engine: direct", "stale code ran");
    let _ = std::fs::remove_dir_all(&dir);
}
