//! Mount design: `hydrac mount`'s proposals for every shipped cylinder on a
//! revolute joint land within the stroke with the requested margin, keep
//! the spec mount's direction and stay away from dead points; a triangle
//! mount that misses the stroke gets a message naming the pivot to move,
//! and moving it as told makes the spec valid.

use std::path::Path;

use hydrac_core::mount_design::{DEAD_POINT_CLEARANCE, DESIGN_SAMPLES};
use hydrac_core::mounting::{Mounting, sweep};
use hydrac_spec::mount::mount_reports;
use hydrac_spec::{DirReader, Outcome};

fn manipulators() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("manipulators")
}

fn check_text(name: &str, text: &str) -> Outcome {
    hydrac_spec::check(name, text, &DirReader(&manipulators()))
}

#[test]
fn proposals_for_shipped_cylinders_keep_the_margin() {
    let mut proposed = 0;
    for name in ["planar2", "rig4", "subsea6", "dual12"] {
        let path = manipulators().join(format!("{name}.yaml"));
        let text = std::fs::read_to_string(&path).expect("shipped spec");
        let outcome = check_text(&format!("{name}.yaml"), &text);
        let checked = outcome.result.as_ref().expect("shipped spec is valid");
        for margin in [0.002, 0.005, 0.010] {
            let reports = mount_reports(checked, margin);
            assert!(!reports.is_empty(), "{name}: no revolute cylinder");
            for r in &reports {
                let what = format!("{name} {} margin {margin}", r.cylinder);
                let p = r
                    .proposal
                    .as_ref()
                    .unwrap_or_else(|e| panic!("{what}: {e:?}"));
                let q = &r.requirement;
                let [lo, hi] = q.range;
                // Checked independently of the design's own sweep: 4× finer.
                let s = sweep(&p.mounting, lo, hi, 4 * DESIGN_SAMPLES);
                assert!(
                    s.min_length >= q.retracted_length + margin - 1e-9,
                    "{what}: {s:?}"
                );
                assert!(
                    s.max_length <= q.retracted_length + q.stroke - margin + 1e-9,
                    "{what}: {s:?}"
                );
                assert!(!s.jacobian_sign_changes, "{what}: {s:?}");
                assert_eq!(s.jacobian_min > 0.0, q.extend_raises, "{what}: direction");
                assert!(p.fits && p.clearance >= margin - 1e-9, "{what}");
                let Mounting::Triangle { phi, .. } = p.mounting else {
                    panic!("{what}: not a triangle");
                };
                // The arm angle stays clear of the dead points over the range.
                for qq in [lo, hi] {
                    let theta = (qq + phi).rem_euclid(std::f64::consts::TAU);
                    let from_dead = theta
                        .min((theta - std::f64::consts::PI).abs())
                        .min(std::f64::consts::TAU - theta);
                    assert!(
                        from_dead >= DEAD_POINT_CLEARANCE - 1e-9,
                        "{what}: θ {theta}"
                    );
                }
                proposed += 1;
            }
        }
    }
    // planar2's shoulder and elbow, rig4's boom, arm and bucket (swing is a
    // rack and pinion: no pivots), subsea6's shoulder and elbow, dual12's
    // torso and both arms' shoulder pitch and elbow; 3 margins.
    assert_eq!(proposed, 3 * 12, "{proposed} proposals");
}

/// The value after `key = ` in `text`, in metres or degrees.
fn value_after(text: &str, key: &str) -> f64 {
    let i = text
        .find(key)
        .unwrap_or_else(|| panic!("`{key}` in {text}"));
    let rest = &text[i + key.len()..];
    let end = rest.find([' ', '°']).unwrap_or(rest.len());
    rest[..end]
        .parse()
        .unwrap_or_else(|_| panic!("number after `{key}` in {text}"))
}

#[test]
fn a_mount_that_misses_the_stroke_names_the_pivot_to_move() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad/33-stroke-misses-lower-limit.yaml");
    let text = std::fs::read_to_string(&path).expect("bad spec");
    let outcome = check_text("33.yaml", &text);
    let diags = outcome.result.expect_err("the bad spec is invalid");
    let d = diags
        .items
        .iter()
        .find(|d| d.message.contains("shorter than its retracted length"))
        .expect("the stroke error");
    let hint = d.hint.as_deref().expect("a hint");
    let mount = "mounting: { triangle: { a: 0.5 m, b: 0.3 m, phi: 80 deg } }";
    assert!(text.contains(mount));
    let fixed = if hint.contains("move the base pivot: a = ") {
        let a = value_after(hint, "a = ");
        text.replacen(
            mount,
            &format!("mounting: {{ triangle: {{ a: {a} m, b: 0.3 m, phi: 80 deg }} }}"),
            1,
        )
    } else if hint.contains("move the rod-end pivot: b = ") {
        let b = value_after(hint, "b = ");
        text.replacen(
            mount,
            &format!("mounting: {{ triangle: {{ a: 0.5 m, b: {b} m, phi: 80 deg }} }}"),
            1,
        )
    } else if hint.contains("turn the arms: phi = ") {
        let phi = value_after(hint, "phi = ");
        text.replacen(
            mount,
            &format!("mounting: {{ triangle: {{ a: 0.5 m, b: 0.3 m, phi: {phi} deg }} }}"),
            1,
        )
    } else {
        panic!("the hint names no pivot: {hint}");
    };
    let outcome = check_text("33-fixed.yaml", &fixed);
    if let Err(diags) = &outcome.result {
        panic!(
            "moving the pivot as told ({hint}) left errors:\n{}",
            diags.render(&outcome.sources)
        );
    }
}
