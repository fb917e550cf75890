//! The paper's claims on rig4, closed loop, as issue 5 states them: the true
//! plant deviates from the nominal model as `uncertainty.plant` says
//! (unmodelled 8 kg payload, β × 0.85, friction × 1.2, +50 % leakage),
//! encoder noise 1e-4 rad, 300 Hz, sets 1 and 2 (20 s each).
//!
//! One comparison (every controller on both sets, as `hydrac compare` runs
//! it) is computed once and shared by the tests. Thresholds are the values
//! measured when the test was written plus the margin stated next to them,
//! so a regression of the controller fails the test.
//!
//! The measured values come from
//! `cargo run --release -- compare spec/manipulators/rig4.yaml`.

use std::path::Path;
use std::sync::OnceLock;

use hydrac_core::Model;
use hydrac_runtime::compare::{CompareOptions, Comparison, compare_with_progress, runs};
use hydrac_runtime::controllers::{C1, C1_NO_ADAPTATION, C2, COUPLED, DirectControllers};
use hydrac_runtime::sweep::{SweepOptions, sweep};
use hydrac_spec::Checked;

fn rig4() -> (Checked, std::path::PathBuf) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators");
    let checked = hydrac_spec::load(&dir.join("rig4.yaml"))
        .expect("read rig4")
        .result
        .expect("rig4 is valid");
    (checked, dir)
}

/// The comparison, and the thousandths of runs its progress reported
/// against `1000 ×` the runs it announced.
fn compared() -> &'static (Comparison, u64, u64) {
    static C: OnceLock<(Comparison, u64, u64)> = OnceLock::new();
    C.get_or_init(|| {
        let (checked, dir) = rig4();
        let nominal: Model<4> =
            hydrac_spec::model::model_with_capacity(&checked).expect("rig4 model");
        let engine = DirectControllers::new(&checked, &nominal);
        let options = CompareOptions::default();
        let done = std::sync::atomic::AtomicU64::new(0);
        let tick = |n: u64| {
            done.fetch_add(n, std::sync::atomic::Ordering::Relaxed);
        };
        let c = compare_with_progress::<4, _>(&checked, &dir, &engine, &options, &tick)
            .expect("compare");
        (c, done.into_inner(), 1000 * runs(&checked, &options) as u64)
    })
}

fn comparison() -> &'static Comparison {
    &compared().0
}

/// `hydrac compare`'s progress bar: every run reports its simulated time
/// in thousandths, and they add up to what [`runs`] announced.
#[test]
fn progress_adds_up_to_the_runs() {
    let (c, done, total) = compared();
    let made: usize = c.experiments.iter().map(|e| e.runs.len()).sum();
    assert_eq!(*total, 1000 * made as u64);
    assert_eq!(done, total);
}

/// Measured swing-joint values (Table 1) per set: C1 e_max [rad], C1 ITAE,
/// improvement of C1 over C2 in e_max and ITAE [%].
struct Table1Measured {
    set: &'static str,
    c1_e_max: f64,
    c1_itae: f64,
    e_max_improvement: f64,
    itae_improvement: f64,
}

const TABLE1: [Table1Measured; 2] = [
    Table1Measured {
        set: "set1",
        c1_e_max: 0.288e-3,
        c1_itae: 0.01876,
        e_max_improvement: 47.7,
        itae_improvement: 37.7,
    },
    Table1Measured {
        set: "set2",
        c1_e_max: 0.545e-3,
        c1_itae: 0.02176,
        e_max_improvement: 29.7,
        itae_improvement: 27.0,
    },
];

/// Margins: absolute C1 e_max/ITAE may grow by 15 %, the improvements may
/// shrink by 8 percentage points (a regression of C1 or a C2 that got
/// better both show).
const ABS_MARGIN: f64 = 1.15;
const IMPROVEMENT_MARGIN: f64 = 8.0;

#[test]
fn c1_beats_c2_on_the_swing_joint_in_both_sets() {
    let c = comparison();
    for m in &TABLE1 {
        let e = c.experiment(m.set).expect("experiment");
        let row = e.table1().expect("c1 and c2 ran");
        assert_eq!(row.joint, "swing");
        let i = row.improvement;
        println!(
            "{}: C1 e_max {:.4e} ITAE {:.5}, C2 {:.4e} {:.5}, improvement {:.1} % / {:.1} %",
            m.set, row.c1.e_max, row.c1.itae, row.c2.e_max, row.c2.itae, i.e_max, i.itae
        );
        assert!(
            row.c1.e_max < row.c2.e_max && row.c1.itae < row.c2.itae,
            "{}",
            m.set
        );
        assert!(
            i.e_max >= m.e_max_improvement - IMPROVEMENT_MARGIN,
            "{}: e_max improvement {:.1} % < {:.1} − {IMPROVEMENT_MARGIN}",
            m.set,
            i.e_max,
            m.e_max_improvement
        );
        assert!(
            i.itae >= m.itae_improvement - IMPROVEMENT_MARGIN,
            "{}: ITAE improvement {:.1} % < {:.1} − {IMPROVEMENT_MARGIN}",
            m.set,
            i.itae,
            m.itae_improvement
        );
        assert!(
            row.c1.e_max <= m.c1_e_max * ABS_MARGIN,
            "{}: C1 e_max {:.4e} > {:.4e} × {ABS_MARGIN}",
            m.set,
            row.c1.e_max,
            m.c1_e_max
        );
        assert!(
            row.c1.itae <= m.c1_itae * ABS_MARGIN,
            "{}: C1 ITAE {:.5} > {:.5} × {ABS_MARGIN}",
            m.set,
            row.c1.itae,
            m.c1_itae
        );
    }
}

/// Every independent-metering run (c1, c2, c1 without adaptation) keeps the
/// offside chamber within ±0.3 MPa of its set-point (p_c, raised where a
/// metering-out valve needs the drop) after the first second. Measured
/// lowest fraction over all cylinders, runs and sets: 97.2 %; threshold
/// 95 % (the claim is 90 %).
const OFFSIDE_MIN: f64 = 0.95;

#[test]
fn offside_chamber_stays_at_p_c() {
    let c = comparison();
    let mut lowest = 1.0_f64;
    for e in &c.experiments {
        assert!((e.offside_band - 0.3e6).abs() < 1.0, "band ±0.3 MPa");
        assert_eq!(e.offside_start, 1.0);
        for label in [C1.label, C2.label, C1_NO_ADAPTATION.label] {
            let r = e.run(label).expect("ran");
            for (joint, j) in e.joints.iter().zip(&r.metrics.joints) {
                let o = j.offside.expect("offside scored");
                assert!(o.samples > 5000, "{} {label} {joint}", e.name);
                lowest = lowest.min(o.within_band);
                assert!(
                    o.within_band >= OFFSIDE_MIN,
                    "{} {label} {joint}: {:.1} % within ±0.3 MPa",
                    e.name,
                    100.0 * o.within_band
                );
            }
        }
    }
    println!("lowest offside fraction: {:.1} %", 100.0 * lowest);
}

/// C1 with adaptation against C1 with every estimate fixed at its nominal
/// value, as measured with the shipped gains, the integral surface, the
/// friction compensation along q̇_d, γ_m = 0 and one period of latency
/// (`hydrac compare --json`, `adaptation_gain`, %, swing / boom / arm /
/// bucket). Only D_Fn adapts now (β adaptation broke the sweep's soft-oil
/// plants), and its effect on the true plant is within a few percent:
/// ITAE set1 −4.5 / −3.0 / −0.3 / −0.6, set2 −3.1 / −1.0 / −2.4 / −0.8;
/// the swing's e_max −2.0 % (set1), +1.6 % (set2).
const ADAPTATION_ITAE_GAIN: [[f64; 4]; 2] = [[-4.5, -3.0, -0.3, -0.6], [-3.1, -1.0, -2.4, -0.8]];
/// The swing's e_max gain per set, %.
const ADAPTATION_SWING_E_MAX_GAIN: [f64; 2] = [-2.0, 1.6];
/// Margin on those gains, percentage points.
const ADAPTATION_MARGIN: f64 = 8.0;

#[test]
fn adaptation_effect_stays_as_measured() {
    let c = comparison();
    for ((e, want), want_swing) in c
        .experiments
        .iter()
        .zip(ADAPTATION_ITAE_GAIN)
        .zip(ADAPTATION_SWING_E_MAX_GAIN)
    {
        let gains = e
            .improvement(C1.label, C1_NO_ADAPTATION.label)
            .expect("both ran");
        let swing = gains[e.focus].e_max;
        println!("{} swing: e_max gain {swing:.1} %", e.name);
        assert!(
            swing >= want_swing - ADAPTATION_MARGIN,
            "{}: adaptation swing e_max gain {swing:.1} % < {want_swing} − {ADAPTATION_MARGIN}",
            e.name
        );
        for ((joint, g), w) in e.joints.iter().zip(&gains).zip(want) {
            println!("{} {joint}: ITAE gain {:.1} %", e.name, g.itae);
            assert!(
                g.itae >= w - ADAPTATION_MARGIN,
                "{} {joint}: adaptation ITAE gain {:.1} % < {w} − {ADAPTATION_MARGIN}",
                e.name,
                g.itae
            );
        }
    }
}

/// Independent metering against the coupled 4-way valve with the same force
/// design: energy of an ideal load-sensing pump for the same flows. Measured
/// saving: set1 53.2 %, set2 54.4 %; margin 5 percentage points. (At the
/// rig's constant 10 MPa supply the pump energy and the throttling loss are
/// within 1.5 % of each other: the flows are set by the motion, the pressure
/// by the supply.)
const LS_SAVING: [f64; 2] = [53.2, 54.4];
const LS_MARGIN: f64 = 5.0;

#[test]
fn independent_metering_needs_less_load_sensing_energy() {
    let c = comparison();
    for (e, want) in c.experiments.iter().zip(LS_SAVING) {
        let s = e.energy_saving(C1.label, COUPLED.label).expect("both ran");
        println!(
            "{}: load-sensing saving {:.1} %, throttling {:.1} %, supply {:.1} %",
            e.name, s.load_sensing, s.throttling_loss, s.supply
        );
        assert!(
            s.load_sensing >= want - LS_MARGIN,
            "{}: saving {:.1} % < {want} − {LS_MARGIN}",
            e.name,
            s.load_sensing
        );
        assert!(s.throttling_loss.abs() < 3.0 && s.supply.abs() < 3.0);
    }
}

#[test]
fn every_run_is_healthy() {
    let c = comparison();
    assert!(c.unhealthy().is_empty(), "{:?}", c.unhealthy());
    assert_eq!(c.experiments.len(), 2);
    assert!(c.experiments.iter().all(|e| e.runs.len() == 5));
}

/// A small Monte-Carlo sweep (4 plants drawn in the uncertainty boxes, every
/// controller, both sets): nothing diverges, hits an end stop or produces a
/// non-finite error, and the same seed gives the same numbers.
#[test]
fn sweep_of_four_plants_has_no_divergence() {
    let (checked, dir) = rig4();
    let nominal: Model<4> = hydrac_spec::model::model_with_capacity(&checked).expect("model");
    let engine = DirectControllers::new(&checked, &nominal);
    let options = SweepOptions {
        runs: 4,
        seed: 1,
        ..SweepOptions::default()
    };
    let count = std::sync::atomic::AtomicUsize::new(0);
    let tick = || {
        count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    };
    let s = sweep::<4, _>(&checked, &dir, &engine, &options, &tick).expect("sweep");
    assert_eq!(count.into_inner(), 4 * 2 * 5);
    assert_eq!(s.runs.len(), 40);
    assert!(s.flags().is_empty(), "{:#?}", s.flags());
    // The plants differ, and the draws are inside the boxes.
    let betas: Vec<f64> = s.draws.iter().filter_map(|d| d.bulk_modulus).collect();
    assert_eq!(betas.len(), 4);
    assert!(betas.iter().all(|b| (0.4e9..=1.4e9).contains(b)));
    assert!(betas.windows(2).all(|w| w[0] != w[1]));
    // Run 2 of seed 1 is run 0 of seed 3.
    let again = sweep::<4, _>(
        &checked,
        &dir,
        &engine,
        &SweepOptions {
            runs: 1,
            seed: 3,
            contenders: vec![C1],
            experiments: vec!["set1".into()],
            ..SweepOptions::default()
        },
        &|| {},
    )
    .expect("sweep");
    let a = s
        .of(0, C1.label)
        .find(|r| r.run == 2)
        .expect("run 2")
        .result
        .clone();
    assert_eq!(again.runs[0].result, a);
    assert_eq!(again.draws[0], {
        let mut d = s.draws[2].clone();
        d.run = 0;
        d
    });
}
