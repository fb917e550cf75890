//! The pieces together, without a plant: rig4 set1 tracked by a pure 10 ms
//! delay, logged, read back, scored and drawn.

use std::path::Path;

use hydrac_core::controller::MODE_HEAD_WORKING;
use hydrac_core::{Command, Measurement, Telemetry};
use hydrac_runtime::figures::{ErrorPanel, ErrorScale, Series, tracking_error_svg};
use hydrac_runtime::log::{FloatFormat, LogTable, RunLog};
use hydrac_runtime::metrics::{MetricsConfig, MetricsRecorder, Sample};
use hydrac_runtime::trajectory::Experiment;

#[test]
fn a_delayed_follower_scores_as_expected() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../spec/manipulators");
    let checked = hydrac_spec::load(&dir.join("rig4.yaml"))
        .unwrap()
        .result
        .unwrap();
    let e = Experiment::from_checked(&checked, "set1", &dir).unwrap();
    let names = e.joint_names();
    let delay = 0.01;
    let rate = 300.0;
    let n = (e.duration * rate) as usize;

    let mut log = RunLog::new(Vec::new(), &names, &[] as &[&str], FloatFormat::Shortest).unwrap();
    for i in 0..=n {
        let t = i as f64 / rate;
        let r = e.reference::<4>(t).unwrap();
        let q = e.reference::<4>(t - delay).unwrap().q;
        let m = Measurement {
            time: t,
            q,
            p_head: [4e6; 4],
            p_rod: [1e6; 4],
        };
        let tel = Telemetry {
            mode: [MODE_HEAD_WORKING; 4],
            ..Telemetry::ZERO
        };
        log.write_row(&m, &r, &Command::CLOSED, &tel, &[]).unwrap();
    }
    let text = String::from_utf8(log.finish().unwrap()).unwrap();

    // Score from the log alone.
    let table = LogTable::parse(&text).unwrap();
    let time = table.column("time").unwrap();
    let cols = |sig: &str| -> Vec<Vec<f64>> {
        names
            .iter()
            .map(|j| table.column(&format!("{sig}_{j}")).unwrap())
            .collect()
    };
    let (err, ph, pr, mode) = (cols("e"), cols("p_head"), cols("p_rod"), cols("mode"));
    let mut rec = MetricsRecorder::new(MetricsConfig::uniform(4, 1e6, 0.2e6, 1.0, 1.5e6));
    for (i, &t) in time.iter().enumerate() {
        let at = |c: &Vec<Vec<f64>>| c.iter().map(|v| v[i]).collect::<Vec<f64>>();
        let modes: Vec<i8> = at(&mode).iter().map(|&m| m as i8).collect();
        rec.record(&Sample {
            time: t,
            error: &at(&err),
            p_head: &at(&ph),
            p_rod: &at(&pr),
            mode: &modes,
            offside_setpoint: &[],
            velocity: &[],
            torque: &[],
            edge_flow: &[],
            edge_drop: &[],
            supply_pressure: 10e6,
            supply_flow: 0.0,
            demand_pressure: 0.0,
            spool: &[],
        });
    }
    let m = rec.finish();
    assert_eq!((m.duration, m.samples), (20.0, 6001));
    // A delay δ lags by ≈ q̇·δ, so e_max ≈ v_max·δ (to within q̈·δ²/2).
    for (k, v_max) in [0.43, 0.25, 0.25, 0.4].into_iter().enumerate() {
        let j = &m.joints[k];
        assert!(
            (j.e_max - v_max * delay).abs() < 0.01 * v_max * delay,
            "{}: e_max {}",
            names[k],
            j.e_max
        );
        assert!(j.itae > 0.0 && j.rms < j.e_max);
        assert_eq!(j.offside.unwrap().within_band, 1.0);
    }

    // And draw it.
    let traces: Vec<ErrorPanel> = names
        .iter()
        .zip(&err)
        .map(|(j, e)| ErrorPanel {
            joint: j,
            prismatic: false,
            traces: vec![Series {
                label: "delay",
                time: &time,
                values: e,
            }],
        })
        .collect();
    let svg = tracking_error_svg("rig4 set1, 10 ms delay", &traces, ErrorScale::Milli).unwrap();
    assert!(roxmltree::Document::parse(&svg).is_ok());
}
