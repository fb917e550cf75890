//! The baseline PID in closed loop on the shipped specs: it tracks rig4's
//! set1 and set2 without instability, within bounds set at the measured
//! level plus a margin (a regression fails them); planar2, subsea6 and dual12
//! stay stable; passive joints and diverged runs are handled.

use std::io;
use std::path::{Path, PathBuf};

use hydrac_runtime::controllers;
use hydrac_runtime::log::{FloatFormat, LogTable};
use hydrac_runtime::metrics::Metrics;
use hydrac_runtime::sim::observers::CsvLog;
use hydrac_runtime::sim::{
    Method, Observer, RunReport, SimError, SimInstant, SimOptions, SimSetup, simulate,
};
use hydrac_spec::{Checked, DirReader};

fn manipulators() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators")
}

fn load(name: &str) -> Checked {
    hydrac_spec::load(&manipulators().join(format!("{name}.yaml")))
        .unwrap()
        .result
        .unwrap()
}

/// Largest true chamber pressure seen at the control instants.
struct PeakPressure(f64);

impl<const N: usize> Observer<N> for PeakPressure {
    fn period(&mut self, r: &SimInstant<'_, N>) -> io::Result<()> {
        for &i in &r.setup.tracked {
            self.0 = self.0.max(r.state.p_head[i]).max(r.state.p_rod[i]);
        }
        Ok(())
    }
}

fn run<const N: usize>(c: &Checked, experiment: &str) -> (RunReport<N>, f64) {
    let setup = SimSetup::<N>::from_checked(c, experiment, &manipulators()).unwrap();
    let mut pid = controllers::build::<N>("pid", c, &setup.nominal).unwrap();
    let mut peak = PeakPressure(0.0);
    let r = simulate(&setup, &mut *pid, &SimOptions::default(), &mut peak).unwrap();
    (r, peak.0)
}

/// Checks a run against per-joint `(e_max, ITAE)` bounds.
fn check(name: &str, m: &Metrics, bounds: &[(f64, f64)]) {
    assert_eq!(m.joints.len(), bounds.len());
    assert_eq!(m.duration, 20.0);
    for (k, (j, &(e_max, itae))) in m.joints.iter().zip(bounds).enumerate() {
        eprintln!(
            "{name} joint {k}: e_max {:.6} rad (bound {e_max}), ITAE {:.5} (bound {itae}), RMS {:.6}",
            j.e_max, j.itae, j.rms
        );
        assert_eq!(j.non_finite, 0);
        assert!(
            j.e_max.is_finite() && j.e_max <= e_max,
            "{name} joint {k}: e_max {}",
            j.e_max
        );
        assert!(j.itae <= itae, "{name} joint {k}: ITAE {}", j.itae);
        assert!(j.rms > 0.0 && j.rms < j.e_max);
    }
    assert!(m.supply_energy > m.throttling_loss && m.throttling_loss > 0.0);
    assert!(m.mechanical_work.is_finite());
}

#[test]
fn pid_tracks_rig4_set1() {
    let (r, peak) = run::<4>(&load("rig4"), "set1");
    // Measured (default step, one period of latency, K1 as the law gets
    // it): e_max 2.46, 0.79, 0.50, 0.39 mrad; ITAE 0.162, 0.057, 0.035,
    // 0.012 rad·s². Bounds: +25 %.
    check(
        "rig4 set1",
        &r.metrics,
        &[
            (3.07e-3, 0.202),
            (0.991e-3, 0.0706),
            (0.627e-3, 0.0435),
            (0.481e-3, 0.0149),
        ],
    );
    assert_eq!(r.end_stop_contacts, 0);
    assert!(
        peak < 10.5e6,
        "pressures stay at or below supply: {peak} Pa"
    );
    // The meter-out edges keep the offside near p_c most of the time.
    for j in &r.metrics.joints {
        assert!(j.offside.unwrap().within_band > 0.6, "{:?}", j.offside);
    }
}

#[test]
fn pid_tracks_rig4_set2() {
    let (r, peak) = run::<4>(&load("rig4"), "set2");
    // Measured: e_max 4.73, 0.44, 0.41, 0.43 mrad; ITAE 0.463, 0.029, 0.023,
    // 0.014 rad·s². Bounds: +25 %.
    check(
        "rig4 set2",
        &r.metrics,
        &[
            (5.91e-3, 0.578),
            (0.547e-3, 0.0366),
            (0.509e-3, 0.0289),
            (0.535e-3, 0.017),
        ],
    );
    assert_eq!(r.end_stop_contacts, 0);
    assert!(peak < 10.5e6, "{peak} Pa");
}

#[test]
fn pid_is_stable_on_planar2_and_subsea6() {
    let (r, _) = run::<2>(&load("planar2"), "set1");
    // Measured: e_max 9.8, 1.4 mrad; ITAE 0.245, 0.073.
    check(
        "planar2 set1",
        &r.metrics,
        &[(12.3e-3, 0.306), (1.7e-3, 0.0916)],
    );
    let (r, _) = run::<6>(&load("subsea6"), "set1");
    // Measured: e_max 3.6, 1.0, 0.48, 3.8, 0.91, 6.4 mrad (+25 %).
    check(
        "subsea6 set1",
        &r.metrics,
        &[
            (4.49e-3, 0.169),
            (1.31e-3, 0.078),
            (0.596e-3, 0.0227),
            (4.77e-3, 0.159),
            (1.14e-3, 0.0328),
            (8.02e-3, 0.07),
        ],
    );
}

#[test]
fn pid_is_stable_on_dual12() {
    // Twelve joints on a branched tree (slew, torso, two 5-DOF arms).
    let (r, _) = run::<12>(&load("dual12"), "set1");
    // Measured: e_max 2.42, 4.16, 1.89, 0.89, 0.33, 1.66, 5.26, 3.22, 1.05, 0.46, 1.29, 5.40 mrad;
    // ITAE 0.099, 0.250, 0.135, 0.048, 0.014, 0.074, 0.046, 0.122, 0.035, 0.017, 0.037, 0.053 rad·s² (+25 %).
    check(
        "dual12 set1",
        &r.metrics,
        &[
            (3.019e-03, 0.1232), // slew
            (5.204e-03, 0.3127), // torso
            (2.357e-03, 0.1690), // l_shoulder_yaw
            (1.106e-03, 0.0601), // l_shoulder_pitch
            (4.163e-04, 0.0171), // l_elbow
            (2.076e-03, 0.0925), // l_wrist_pitch
            (6.575e-03, 0.0581), // l_wrist_roll
            (4.021e-03, 0.1529), // r_shoulder_yaw
            (1.314e-03, 0.0442), // r_shoulder_pitch
            (5.713e-04, 0.0216), // r_elbow
            (1.609e-03, 0.0457), // r_wrist_pitch
            (6.746e-03, 0.0664), // r_wrist_roll
        ],
    );
    assert_eq!(r.end_stop_contacts, 0);
}

#[test]
fn passive_joints_get_no_command_and_are_not_tracked() {
    // planar2 with a passive 3 kg wrist link hanging from the elbow.
    let text = std::fs::read_to_string(manipulators().join("planar2.yaml")).unwrap();
    let wrist = "
  - name: wrist
    parent: elbow
    kind: revolute
    axis: [0, 1, 0]
    origin: { xyz: [0.8 m, 0, 0] }
    limits: [-30 deg, 30 deg]
    actuated: false
    link: { mass: 3 kg, com: [0.1 m, 0, 0], inertia: { ixx: 0.01, iyy: 0.01, izz: 0.01 } }
";
    let at = text.find("\ncylinders:").unwrap();
    let text = format!("{}{wrist}{}", &text[..at], &text[at..]);
    let outcome = hydrac_spec::check("planar2+wrist.yaml", &text, &DirReader(&manipulators()));
    let c = outcome
        .result
        .expect("the spec with a passive wrist checks");
    // Capacity 4 for 3 joints: one unused slot as well.
    let setup = SimSetup::<4>::from_checked(&c, "set1", &manipulators()).unwrap();
    assert_eq!(setup.tracked, [0, 1]);
    struct Closed(bool);
    impl Observer<4> for Closed {
        fn period(&mut self, r: &SimInstant<'_, 4>) -> io::Result<()> {
            self.0 &= r.command.u_head[2] == 0.0 && r.command.u_rod[2] == 0.0;
            self.0 &= r.state.q[2].abs() <= 30f64.to_radians() + 1e-12;
            Ok(())
        }
    }
    let mut pid = controllers::build::<4>("pid", &c, &setup.nominal).unwrap();
    let mut closed = (
        Closed(true),
        CsvLog::new(Vec::new(), &setup.joint_names(), FloatFormat::Shortest).unwrap(),
    );
    let options = SimOptions {
        duration: Some(5.0),
        ..SimOptions::default()
    };
    let r = simulate(&setup, &mut *pid, &options, &mut closed).unwrap();
    assert!(
        closed.0.0,
        "the passive joint got a command or left its limits"
    );
    // The free wrist swings onto its stops; the arm still tracks.
    assert!(r.end_stop_contacts > 0);
    assert_eq!(r.metrics.joints.len(), 2);
    assert!(r.metrics.joints.iter().all(|j| j.e_max < 0.05));
    let log = String::from_utf8(closed.1.into_inner().unwrap()).unwrap();
    let header = log.lines().next().unwrap();
    assert!(
        header.contains("e_elbow") && !header.contains("wrist"),
        "{header}"
    );
}

#[test]
fn a_diverged_run_says_so_and_keeps_its_log() {
    // Explicit RK4 at the control period (h = 3.3 ms) on a plant whose oil is
    // 10⁴ times stiffer (hydraulic modes ×100, ω·h ≫ 2.8) blows up.
    let c = load("rig4");
    let mut setup = SimSetup::<4>::from_checked(&c, "set1", &manipulators()).unwrap();
    setup.plant.hydraulics.bulk_modulus *= 1e4;
    let mut pid = controllers::build::<4>("pid", &c, &setup.nominal).unwrap();
    let mut log = CsvLog::new(Vec::new(), &setup.joint_names(), FloatFormat::Shortest).unwrap();
    let options = SimOptions {
        substeps: 1,
        method: Method::Rk4,
        ..SimOptions::default()
    };
    let err = simulate(&setup, &mut *pid, &options, &mut log).unwrap_err();
    let SimError::Diverged { time, what, report } = &err else {
        panic!("{err}")
    };
    eprintln!("{err}");
    assert!(*time > 0.0 && *time < 20.0, "{time}");
    assert!(!what.is_empty());
    assert!(err.to_string().contains("diverged"));
    assert!(report.periods > 0 && report.metrics.samples == report.periods);
    // The log holds every control instant up to the failure, complete rows.
    let rows = log.rows();
    let text = String::from_utf8(log.into_inner().unwrap()).unwrap();
    let table = LogTable::parse(&text).unwrap();
    assert_eq!(table.rows.len(), rows);
    assert_eq!(rows, report.periods);
}
