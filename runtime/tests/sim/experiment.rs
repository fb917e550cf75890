//! Experiments built from the shipped specs and from spec text.

use std::path::{Path, PathBuf};

use hydrac_runtime::trajectory::{Experiment, JointTrajectory, TrajectoryError};
use hydrac_spec::{Checked, FileReader};

fn manipulators() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators")
}

fn load(name: &str) -> Checked {
    let path = manipulators().join(format!("{name}.yaml"));
    let outcome = hydrac_spec::load(&path).unwrap();
    match outcome.result {
        Ok(c) => c,
        Err(d) => panic!("{name} does not check: {d:?}"),
    }
}

/// Largest |q̇| and |q̈| sampled every ms over the run.
fn peaks(e: &Experiment, joint: usize) -> (f64, f64) {
    let n = (e.duration * 1000.0) as usize;
    (0..=n).fold((0.0f64, 0.0f64), |(v, a), i| {
        let s = e.joints[joint].trajectory.eval(i as f64 * 1e-3);
        (v.max(s[1].abs()), a.max(s[2].abs()))
    })
}

#[test]
fn rig4_set1_moves_all_joints_point_to_point() {
    let c = load("rig4");
    let e = Experiment::from_checked(&c, "set1", &manipulators()).unwrap();
    assert_eq!(e.joint_names(), ["swing", "boom", "arm", "bucket"]);
    assert_eq!((e.duration, e.seed), (20.0, 1));
    assert!(e.joints.iter().all(|j| !j.held_mid_range));
    // Everything starts at rest at `from`.
    let r0 = e.reference::<4>(0.0).unwrap();
    assert_eq!(r0.q, [0.2, 0.0, -1.4, -0.8]);
    assert_eq!([r0.qd, r0.qdd, r0.qddd], [[0.0; 4]; 3]);
    assert!(e.reference::<3>(0.0).is_none());
    // Limits per joint: (v_max, a_max) from the spec.
    let limits = [(0.43, 0.6), (0.25, 0.5), (0.25, 0.5), (0.4, 0.8)];
    for (k, (v, a)) in limits.into_iter().enumerate() {
        let (vp, ap) = peaks(&e, k);
        assert!(
            vp <= v * (1.0 + 1e-9) && vp > 0.9 * v,
            "joint {k}: peak speed {vp}, v_max {v}"
        );
        assert!(
            ap <= a * (1.0 + 1e-9) && ap > 0.999 * a,
            "joint {k}: peak acceleration {ap}, a_max {a}"
        );
    }
    // The swing arrives at 0.81 rad after the 1.5 s dwell and one move, and is
    // back at 0.2 rad one period later.
    let JointTrajectory::Piecewise(p) = &e.joints[0].trajectory else {
        panic!()
    };
    let period = p.period();
    let arrive = 0.5 * period;
    assert!((e.eval(arrive)[0][0] - 0.81).abs() < 1e-12);
    assert!((e.eval(period)[0][0] - 0.2).abs() < 1e-12);
    assert!(
        e.duration / period > 2.0,
        "at least two full cycles in 20 s (period {period} s)"
    );
}

#[test]
fn rig4_set2_sines_start_at_their_centres() {
    let c = load("rig4");
    let e = Experiment::from_checked(&c, "set2", &manipulators()).unwrap();
    let r0 = e.reference::<4>(0.0).unwrap();
    assert_eq!(r0.q, [0.5, 0.35, -1.15, -0.5]);
    assert_eq!([r0.qd, r0.qdd, r0.qddd], [[0.0; 4]; 3]);
    // After the 3 s ramp the swing is the paper's 20°·sin(1.5 t) around 0.5 rad.
    let amp = 20f64.to_radians();
    for t in [3.0, 7.5, 19.0] {
        let q = e.eval(t)[0][0];
        assert!((q - (0.5 + amp * (1.5 * t).sin())).abs() < 1e-12);
    }
    let (vp, _) = peaks(&e, 0);
    assert!(
        vp <= amp * 1.5 * (1.0 + 1e-9) && vp > 0.999 * amp * 1.5,
        "{vp}"
    );
}

/// Serves files from memory.
struct Files(Vec<(&'static str, String)>);

impl FileReader for Files {
    fn read(&self, path: &str) -> Result<String, String> {
        self.0
            .iter()
            .find(|(p, _)| *p == path)
            .map(|(_, t)| t.clone())
            .ok_or_else(|| format!("{path}: not found"))
    }
}

fn planar2_with(experiments: &str, files: &Files) -> Checked {
    let text = std::fs::read_to_string(manipulators().join("planar2.yaml")).unwrap();
    let cut = text
        .find("\nexperiments:")
        .expect("planar2 has experiments");
    // The experiments are the last section: replace them.
    assert!(
        text[cut + 1..]
            .lines()
            .skip(1)
            .all(|l| l.is_empty() || l.starts_with([' ', '#'])),
        "planar2.yaml has a section after `experiments`"
    );
    let spec = format!("{}\nexperiments:\n{experiments}", &text[..cut]);
    match hydrac_spec::check("planar2.yaml", &spec, files).result {
        Ok(c) => c,
        Err(d) => panic!("{d:?}\n{spec}"),
    }
}

#[test]
fn unlisted_joints_hold_mid_range_and_csv_is_splined() {
    let files = Files(vec![(
        "traj/shoulder.csv",
        "t,shoulder\n0,-0.2\n1,0.1\n2,0.3\n3,0.3\n".to_string(),
    )]);
    let c = planar2_with(
        "  replay:\n    duration: 4 s\n    seed: 7\n    joints:\n      shoulder:\n        csv: { file: traj/shoulder.csv, column: shoulder }\n",
        &files,
    );
    let e = Experiment::from_spec(&c.spec, &c.joints, "replay", &files).unwrap();
    assert_eq!(e.joint_names(), ["shoulder", "elbow"]);
    assert_eq!(e.seed, 7);
    assert!(!e.joints[0].held_mid_range && e.joints[1].held_mid_range);
    // elbow limits [0°, 110°] → holds 55°.
    let s = e.eval(2.5);
    assert!((s[1][0] - 55f64.to_radians()).abs() < 1e-12 && s[1][1..] == [0.0; 3]);
    // The spline reproduces the samples.
    for (t, q) in [(0.0, -0.2), (1.0, 0.1), (2.0, 0.3), (3.0, 0.3)] {
        assert!((e.eval(t)[0][0] - q).abs() < 1e-12);
    }
    let mut out = [[0.0; 4]; 2];
    e.eval_into(1.0, &mut out);
    assert_eq!(out.to_vec(), e.eval(1.0));
}

#[test]
fn errors_name_what_is_missing() {
    let c = load("planar2");
    let e = Experiment::from_checked(&c, "set9", &manipulators()).unwrap_err();
    assert_eq!(
        e,
        TrajectoryError::UnknownExperiment {
            name: "set9".into(),
            available: vec!["set1".into()]
        }
    );
    assert_eq!(
        e.to_string(),
        "no experiment `set9`; the spec defines: set1"
    );
    // A CSV file that disappeared after checking.
    let files = Files(vec![("a.csv", "t,q\n0,0.1\n1,0.2\n".to_string())]);
    let c = planar2_with(
        "  r:\n    duration: 2 s\n    joints:\n      elbow:\n        csv: { file: a.csv, column: q }\n",
        &files,
    );
    let e = Experiment::from_spec(&c.spec, &c.joints, "r", &Files(vec![])).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("joint `elbow`: trajectory file `a.csv`: cannot read"),
        "{e}"
    );
}
