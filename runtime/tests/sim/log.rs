//! The CSV log: header, values read back, determinism, flushing.

use hydrac_core::{Command, Measurement, Reference, Telemetry};
use hydrac_runtime::log::{FloatFormat, LogTable, RunLog, SIGNALS, column_names};

/// Three rows of a 2-joint run with values that exercise the formatter.
fn rows() -> Vec<(
    Measurement<2>,
    Reference<2>,
    Command<2>,
    Telemetry<2>,
    [f64; 1],
)> {
    (0..3)
        .map(|i| {
            let t = i as f64 / 300.0;
            let m = Measurement {
                time: t,
                q: [0.2 + 1e-4 * i as f64, -1.4],
                p_head: [5.1e6, 1e7 / 3.0],
                p_rod: [1e6, 0.0],
            };
            let r = Reference {
                q: [0.2, -1.4 + 0.1 * t],
                qd: [0.43, -0.0],
                qdd: [0.6, 1e-300],
                qddd: [1.5, -2.5e-4],
            };
            let c = Command {
                u_head: [0.25, -1.0],
                u_rod: [1.0, -0.125],
            };
            let mut tel = Telemetry::ZERO;
            tel.mode = [1, -1];
            tel.qd_est = [0.4299, f64::MIN_POSITIVE];
            tel.force_desired = [12_345.678, -9e3];
            tel.theta = [[4e4, 60.0, 120.0, -3.0], [1.0, 2.0, 3.0, 4.0]];
            (m, r, c, tel, [0.1 * i as f64])
        })
        .collect()
}

fn write(format: FloatFormat) -> Vec<u8> {
    let mut log = RunLog::new(Vec::new(), &["swing", "boom"], &["p_supply"], format).unwrap();
    for (m, r, c, t, x) in rows() {
        log.write_row(&m, &r, &c, &t, &x).unwrap();
    }
    assert_eq!(log.rows(), 3);
    log.finish().unwrap()
}

#[test]
fn header_is_plain_and_starts_with_time() {
    let bytes = write(FloatFormat::Shortest);
    let text = String::from_utf8(bytes).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.is_ascii());
    assert!(header.starts_with("time,q_swing,q_boom,q_d_swing,q_d_boom,qd_d_swing,qd_d_boom,e_swing,e_boom,p_head_swing,p_head_boom,p_rod_swing,p_rod_boom,u_head_swing,u_head_boom,u_rod_swing,u_rod_boom,mode_swing,mode_boom,qd_est_swing,qd_est_boom,"));
    assert!(header.ends_with(
        ",dfn_est_swing,dfn_est_boom,offside_setpoint_swing,offside_setpoint_boom,p_supply"
    ));
    assert_eq!(header.split(',').count(), 1 + SIGNALS.len() * 2 + 1);
    assert_eq!(column_names(&["a-b c"], &["x.y"]), {
        let mut v = vec!["time".to_string()];
        v.extend(SIGNALS.iter().map(|s| format!("{s}_a_b_c")));
        v.push("x_y".into());
        v
    });
}

#[test]
fn values_read_back_exactly() {
    let text = String::from_utf8(write(FloatFormat::Shortest)).unwrap();
    let table = LogTable::parse(&text).unwrap();
    assert_eq!(table.rows.len(), 3);
    let rows = rows();
    let col = |name: &str| table.column(name).unwrap();
    for (i, (m, r, c, t, x)) in rows.iter().enumerate() {
        assert_eq!(col("time")[i], m.time);
        assert_eq!(col("q_swing")[i], m.q[0]);
        assert_eq!(col("q_d_boom")[i], r.q[1]);
        assert_eq!(col("e_swing")[i], m.q[0] - r.q[0]);
        assert_eq!(col("p_head_boom")[i], 1e7 / 3.0);
        assert_eq!(col("u_rod_boom")[i], c.u_rod[1]);
        assert_eq!(col("mode_boom")[i], -1.0);
        assert_eq!(col("qd_est_boom")[i], f64::MIN_POSITIVE);
        assert_eq!(col("force_desired_swing")[i], 12_345.678);
        assert_eq!(col("sigma0_est_swing")[i], 4e4);
        assert_eq!(col("dfn_est_boom")[i], t.theta[1][3]);
        assert_eq!(col("p_supply")[i], x[0]);
    }
    // Shortest round-trip, exponent form; modes are integers.
    let first = text.lines().nth(1).unwrap();
    assert!(
        first.starts_with("0e0,2e-1,-1.4e0,2e-1,-1.4e0,4.3e-1,-0e0,"),
        "{first}"
    );
    assert!(first.contains(",1,-1,"), "{first}");
}

#[test]
fn same_inputs_give_byte_identical_files() {
    assert_eq!(write(FloatFormat::Shortest), write(FloatFormat::Shortest));
    assert_eq!(
        write(FloatFormat::Significant(6)),
        write(FloatFormat::Significant(6))
    );
    let text = String::from_utf8(write(FloatFormat::Significant(6))).unwrap();
    let row = text.lines().nth(2).unwrap();
    // 1e7/3 with 6 significant digits.
    assert!(row.contains(",3.33333e6,"), "{row}");
    let t = LogTable::parse(&text).unwrap();
    assert!((t.column("p_head_boom").unwrap()[0] - 1e7 / 3.0).abs() < 10.0);
}

#[test]
fn non_finite_values_are_written_so_pandas_reads_them() {
    let mut log = RunLog::new(Vec::new(), &["j"], &["a", "b", "c"], FloatFormat::Shortest).unwrap();
    let m = Measurement::<1>::ZERO;
    log.write_row(
        &m,
        &Reference::ZERO,
        &Command::CLOSED,
        &Telemetry::ZERO,
        &[f64::NAN, f64::INFINITY, f64::NEG_INFINITY],
    )
    .unwrap();
    let text = String::from_utf8(log.finish().unwrap()).unwrap();
    assert!(text.trim_end().ends_with(",NaN,inf,-inf"), "{text}");
    let t = LogTable::parse(&text).unwrap();
    assert!(t.column("a").unwrap()[0].is_nan() && t.column("c").unwrap()[0] == f64::NEG_INFINITY);
}

#[test]
fn dropping_the_log_flushes_it() {
    let dir = std::env::temp_dir().join(format!("hydrac-log-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.csv");
    {
        let mut log = RunLog::create(&path, &["swing"], &[] as &[&str]).unwrap();
        for i in 0..1000 {
            let m = Measurement {
                time: i as f64 * 1e-3,
                ..Measurement::<1>::ZERO
            };
            log.write_row(
                &m,
                &Reference::ZERO,
                &Command::CLOSED,
                &Telemetry::ZERO,
                &[],
            )
            .unwrap();
        }
        // dropped without finish()
    }
    let table = LogTable::parse(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(table.rows.len(), 1000);
    assert_eq!(table.column("time").unwrap()[999], 0.999);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn mismatches_are_errors() {
    let e = RunLog::new(
        Vec::new(),
        &["a-b", "a_b"],
        &[] as &[&str],
        FloatFormat::Shortest,
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("q_a_b"), "{e}");
    assert!(
        RunLog::new(
            Vec::new(),
            &["a"],
            &[] as &[&str],
            FloatFormat::Significant(0)
        )
        .is_err()
    );
    let mut log = RunLog::new(Vec::new(), &["a", "b"], &["x"], FloatFormat::Shortest).unwrap();
    let m = Measurement::<1>::ZERO;
    assert!(
        log.write_row(
            &m,
            &Reference::ZERO,
            &Command::CLOSED,
            &Telemetry::ZERO,
            &[0.0]
        )
        .is_err()
    );
    let m = Measurement::<2>::ZERO;
    assert!(
        log.write_row(
            &m,
            &Reference::ZERO,
            &Command::CLOSED,
            &Telemetry::ZERO,
            &[]
        )
        .is_err()
    );
    assert_eq!(log.rows(), 0);
}
