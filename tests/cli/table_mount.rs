//! A mounting given as a table of (q, x) or (q, J_h) points: sampled from
//! planar2's triangle mounts, its closed loop is within 1 % of the
//! geometric mounts' (C1's e_max and ITAE per joint, every experiment); bad
//! tables are located at the offending point.

use hydrac_core::mounting::Mounting;

use crate::common::hydrac;

const PLANAR2: &str = "spec/manipulators/planar2.yaml";
const SHOULDER: &str = "mounting: { triangle: { a: 0.17 m, b: 0.67 m, phi: 76 deg } }";
const ELBOW: &str = "mounting: { triangle: { a: 0.49 m, b: 0.145 m, phi: 40 deg } }";

/// `table: { q: [...], x: [...] }` sampling `m` at `n` points over `[lo, hi]` (deg).
fn table(m: &Mounting, lo: f64, hi: f64, n: usize) -> String {
    let q: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    let qs: Vec<String> = q.iter().map(|d| format!("{d} deg")).collect();
    let xs: Vec<String> = q
        .iter()
        .map(|d| format!("{} m", m.length(d.to_radians())))
        .collect();
    format!(
        "mounting: {{ table: {{ q: [{}], x: [{}] }} }}",
        qs.join(", "),
        xs.join(", ")
    )
}

/// `table: { q: [...], jacobian: [...], x0 }` sampling J_h of `m` at `n`
/// points over `[lo, hi]` (deg), x0 its length at `lo`.
fn jacobian_table(m: &Mounting, lo: f64, hi: f64, n: usize) -> String {
    let q: Vec<f64> = (0..n)
        .map(|k| lo + (hi - lo) * k as f64 / (n - 1) as f64)
        .collect();
    let qs: Vec<String> = q.iter().map(|d| format!("{d} deg")).collect();
    let js: Vec<String> = q
        .iter()
        .map(|d| format!("{} m", m.jacobian(d.to_radians())))
        .collect();
    format!(
        "mounting: {{ table: {{ q: [{}], jacobian: [{}], x0: {} m }} }}",
        qs.join(", "),
        js.join(", "),
        m.length(lo.to_radians())
    )
}

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_string_lossy().into_owned()
}

#[test]
fn a_table_sampled_from_a_triangle_tracks_within_one_percent() {
    let text = std::fs::read_to_string(PLANAR2).unwrap();
    assert!(
        text.contains(SHOULDER) && text.contains(ELBOW),
        "planar2's mounts moved"
    );
    let shoulder = Mounting::Triangle {
        a: 0.17,
        b: 0.67,
        phi: 76f64.to_radians(),
    };
    let elbow = Mounting::Triangle {
        a: 0.49,
        b: 0.145,
        phi: 40f64.to_radians(),
    };
    // A point every 5° over the joint limits (−55…55°, 0…110°).
    let tabled = text
        .replacen(SHOULDER, &table(&shoulder, -55.0, 55.0, 23), 1)
        .replacen(ELBOW, &table(&elbow, 0.0, 110.0, 23), 1);
    let dir = std::env::temp_dir().join(format!("hydrac-table-mount-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = write(&dir, "planar2_table.yaml", &tabled);
    let run = |path: &str| {
        let out = hydrac(&["compare", path, "--json"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    // The same mounts as J_h tables with the length at the first point.
    let jacobians = text
        .replacen(SHOULDER, &jacobian_table(&shoulder, -55.0, 55.0, 23), 1)
        .replacen(ELBOW, &jacobian_table(&elbow, 0.0, 110.0, 23), 1);
    let jspec = write(&dir, "planar2_jacobian.yaml", &jacobians);
    let geo = run(PLANAR2);
    let experiments = geo["experiments"].as_object().unwrap();
    assert!(!experiments.is_empty());
    for (what, tab) in [("x table", run(&spec)), ("J_h table", run(&jspec))] {
        for (set, e) in experiments {
            for joint in ["shoulder", "elbow"] {
                for key in ["e_max", "itae"] {
                    let g = e["runs"]["c1"]["joints"][joint][key].as_f64().unwrap();
                    let t = tab["experiments"][set]["runs"]["c1"]["joints"][joint][key]
                        .as_f64()
                        .unwrap();
                    let rel = (t - g).abs() / g;
                    assert!(
                        rel < 0.01,
                        "{what} {set} {joint} {key}: {t} vs triangle {g} ({rel:.2e})"
                    );
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_tables_are_located() {
    let text = std::fs::read_to_string(PLANAR2).unwrap();
    let dir = std::env::temp_dir().join(format!("hydrac-table-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        (
            "mounting: { table: { q: [-55 deg, 0 deg, 55 deg], x: [0.55 m, 0.65 m, 0.75 m] } }",
            "3 points; a table needs 4 to 32",
        ),
        (
            "mounting: { table: { q: [-55 deg, 0 deg, -10 deg, 55 deg], x: [0.55 m, 0.6 m, 0.65 m, 0.75 m] } }",
            "q does not increase here",
        ),
        (
            "mounting: { table: { q: [-55 deg, 0 deg, 20 deg, 55 deg], x: [0.55 m, 0.65 m, 0.6 m, 0.75 m] } }",
            "x turns back here",
        ),
        (
            "mounting: { table: { q: [-40 deg, 0 deg, 20 deg, 55 deg], x: [0.55 m, 0.6 m, 0.65 m, 0.75 m] } }",
            "the table spans",
        ),
        (
            "mounting: { table: { q: [-55 deg, 0 deg, 20 deg, 55 deg], jacobian: [0.2 m, 0.25 m, -0.1 m, 0.2 m], x0: 0.55 m } }",
            "J_h changes sign or vanishes here",
        ),
        (
            "mounting: { table: { q: [-55 deg, 0 deg, 20 deg, 55 deg], jacobian: [0.2 m, 0.25 m, 0.25 m, 0.2 m] } }",
            "needs `x0`",
        ),
    ];
    for (k, (mount, what)) in cases.iter().enumerate() {
        let spec = write(
            &dir,
            &format!("bad{k}.yaml"),
            &text.replacen(SHOULDER, mount, 1),
        );
        let out = hydrac(&["check", &spec]);
        assert_eq!(out.status.code(), Some(1), "case {k}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(what), "case {k}: {err}");
        // Located on line 59 (the shoulder cylinder's mounting), in the table.
        assert!(err.contains(&format!("bad{k}.yaml:59:")), "case {k}: {err}");
        assert!(
            err.contains("cylinders[0].mounting.table"),
            "case {k}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
