//! A fixed seed gives a byte-identical CSV log, and the simulator's log has
//! exactly `RunLog`'s layout for the standard columns.

use std::io;
use std::path::{Path, PathBuf};

use hydrac_runtime::controllers;
use hydrac_runtime::log::{FloatFormat, LogTable, RunLog};
use hydrac_runtime::sim::observers::{CsvLog, extra_columns, extra_values};
use hydrac_runtime::sim::{Observer, SimInstant, SimOptions, SimSetup, simulate};
use hydrac_spec::Checked;

fn manipulators() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators")
}

fn load(name: &str) -> Checked {
    hydrac_spec::load(&manipulators().join(format!("{name}.yaml")))
        .unwrap()
        .result
        .unwrap()
}

fn csv(c: &Checked, setup: &SimSetup<4>, seed: Option<u64>) -> Vec<u8> {
    let mut pid = controllers::build::<4>("pid", c, &setup.nominal).unwrap();
    let mut log = CsvLog::new(Vec::new(), &setup.joint_names(), FloatFormat::Shortest).unwrap();
    let options = SimOptions {
        duration: Some(3.0),
        seed,
        ..SimOptions::default()
    };
    simulate(setup, &mut *pid, &options, &mut log).unwrap();
    log.into_inner().unwrap()
}

#[test]
fn same_seed_same_bytes() {
    let c = load("rig4");
    let setup = SimSetup::<4>::from_checked(&c, "set2", &manipulators()).unwrap();
    let a = csv(&c, &setup, None);
    let b = csv(&c, &setup, None);
    assert!(a == b, "two runs with the experiment's seed differ");
    assert_eq!(csv(&c, &setup, Some(setup.experiment.seed)), a);
    let other = csv(&c, &setup, Some(12345));
    assert_ne!(other, a, "another seed gives other noise");
    // Only the noise differs: same header, same number of rows.
    let (ta, to) = (
        LogTable::parse(std::str::from_utf8(&a).unwrap()).unwrap(),
        LogTable::parse(std::str::from_utf8(&other).unwrap()).unwrap(),
    );
    assert_eq!(ta.columns, to.columns);
    assert_eq!((ta.rows.len(), to.rows.len()), (901, 901));
    // The measured position is the true one plus ~1e-4 rad noise.
    let q = ta.column("q_swing").unwrap();
    let truth = ta.column("true_q_swing").unwrap();
    let rms = (q
        .iter()
        .zip(&truth)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / q.len() as f64)
        .sqrt();
    assert!((0.7e-4..1.3e-4).contains(&rms), "encoder noise rms {rms}");
}

/// Writes every record with the reference `RunLog` as well.
struct Both(RunLog<Vec<u8>>, CsvLog<Vec<u8>>, Vec<f64>);

impl Observer<4> for Both {
    fn period(&mut self, r: &SimInstant<'_, 4>) -> io::Result<()> {
        extra_values(r, &mut self.2);
        self.0
            .write_row(r.measurement, r.reference, r.command, r.telemetry, &self.2)?;
        self.1.period(r)
    }
}

#[test]
fn the_log_has_runlog_layout() {
    let c = load("rig4");
    let setup = SimSetup::<4>::from_checked(&c, "set1", &manipulators()).unwrap();
    let names = setup.joint_names();
    let mut both = Both(
        RunLog::new(
            Vec::new(),
            &names,
            &extra_columns(&names),
            FloatFormat::Shortest,
        )
        .unwrap(),
        CsvLog::new(Vec::new(), &names, FloatFormat::Shortest).unwrap(),
        Vec::new(),
    );
    let mut pid = controllers::build::<4>("pid", &c, &setup.nominal).unwrap();
    let options = SimOptions {
        duration: Some(0.5),
        ..SimOptions::default()
    };
    simulate(&setup, &mut *pid, &options, &mut both).unwrap();
    let reference = both.0.finish().unwrap();
    let ours = both.1.into_inner().unwrap();
    assert_eq!(
        String::from_utf8(ours).unwrap(),
        String::from_utf8(reference).unwrap()
    );
}

/// rig4's run at capacity 6 (two slots past its joints) and at 4.
fn run_at<const N: usize>(c: &Checked) -> hydrac_runtime::sim::RunReport<N> {
    let setup = SimSetup::<N>::from_checked(c, "set1", &manipulators()).unwrap();
    let mut pid = controllers::build::<N>("pid", c, &setup.nominal).unwrap();
    let options = SimOptions {
        duration: Some(2.0),
        ..SimOptions::default()
    };
    simulate(&setup, &mut *pid, &options, &mut ()).unwrap()
}

#[test]
fn slots_past_the_joints_change_nothing() {
    // The integrator's loops run over every slot of the capacity: the
    // slots past the model's joints must stay at rest and leave the
    // joints' numbers bit for bit as at the exact capacity.
    let c = load("rig4");
    let (exact, wide) = (run_at::<4>(&c), run_at::<6>(&c));
    assert_eq!(exact.metrics, wide.metrics);
    assert_eq!(exact.steps, wide.steps);
    let (a, b) = (&exact.final_state, &wide.final_state);
    for (x, y) in [
        (&a.q[..], &b.q[..]),
        (&a.qd[..], &b.qd[..]),
        (&a.z[..], &b.z[..]),
        (&a.p_head[..], &b.p_head[..]),
        (&a.p_rod[..], &b.p_rod[..]),
        (&a.spool_head[..], &b.spool_head[..]),
        (&a.spool_rod[..], &b.spool_rod[..]),
    ] {
        assert_eq!(x, &y[..4]);
        assert!(y[4..].iter().all(|v| *v == 0.0), "{y:?}");
    }
}
