//! Metrics against signals with known answers.

use std::f64::consts::PI;

use hydrac_runtime::metrics::{MetricsConfig, MetricsRecorder, Sample};

/// Inputs of one joint at one instant (everything else zero).
#[derive(Default, Clone, Copy)]
struct In {
    e: f64,
    p_head: f64,
    p_rod: f64,
    mode: i8,
    /// The controller's offside set-point (0: none reported).
    setpoint: f64,
    v: f64,
    tau: f64,
    flow: [f64; 2],
    drop: [f64; 2],
}

struct Supply {
    p: f64,
    q: f64,
    demand: f64,
}

const NO_SUPPLY: Supply = Supply {
    p: 0.0,
    q: 0.0,
    demand: 0.0,
};

fn feed(rec: &mut MetricsRecorder, t: f64, joints: &[In], s: &Supply) {
    let col = |f: fn(&In) -> f64| joints.iter().map(f).collect::<Vec<f64>>();
    let (e, ph, pr, v, tau) = (
        col(|j| j.e),
        col(|j| j.p_head),
        col(|j| j.p_rod),
        col(|j| j.v),
        col(|j| j.tau),
    );
    let mode: Vec<i8> = joints.iter().map(|j| j.mode).collect();
    let setpoint = col(|j| j.setpoint);
    let flow: Vec<[f64; 2]> = joints.iter().map(|j| j.flow).collect();
    let drop: Vec<[f64; 2]> = joints.iter().map(|j| j.drop).collect();
    rec.record(&Sample {
        time: t,
        error: &e,
        p_head: &ph,
        p_rod: &pr,
        mode: &mode,
        offside_setpoint: &setpoint,
        velocity: &v,
        torque: &tau,
        edge_flow: &flow,
        edge_drop: &drop,
        supply_pressure: s.p,
        supply_flow: s.q,
        demand_pressure: s.demand,
        spool: &[],
    });
}

fn recorder(joints: usize) -> MetricsRecorder {
    MetricsRecorder::new(MetricsConfig::uniform(joints, 1e6, 0.1e6, 1.0, 1.5e6))
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn constant_error_gives_itae_c_t_squared_over_two() {
    let (c, t_end, n) = (0.003, 20.0, 6000);
    let mut rec = recorder(2);
    for i in 0..=n {
        let t = t_end * i as f64 / n as f64;
        feed(
            &mut rec,
            t,
            &[
                In {
                    e: c,
                    ..In::default()
                },
                In {
                    e: -2.0 * c,
                    ..In::default()
                },
            ],
            &NO_SUPPLY,
        );
    }
    let m = rec.finish();
    assert_eq!(
        (m.t_start, m.t_end, m.duration, m.samples),
        (0.0, 20.0, 20.0, 6001)
    );
    // t·c is linear, so the trapezoidal rule is exact.
    assert!(
        close(m.joints[0].itae, c * t_end * t_end / 2.0, 1e-12),
        "{}",
        m.joints[0].itae
    );
    assert!(close(
        m.joints[1].itae,
        2.0 * c * t_end * t_end / 2.0,
        1e-12
    ));
    assert!(close(m.joints[0].rms, c, 1e-12) && close(m.joints[1].rms, 2.0 * c, 1e-12));
    assert_eq!(m.joints[0].e_max, c);
    assert_eq!((m.joints[1].e_max, m.joints[1].e_max_time), (2.0 * c, 0.0));
}

#[test]
fn sine_error_gives_known_rms_e_max_and_itae() {
    // e = A·sin(ωt) over 10 full periods at 300 Hz.
    let (a, w) = (0.002, 1.5);
    let t_end = 10.0 * 2.0 * PI / w;
    let n = (t_end * 300.0).round() as usize;
    let mut rec = recorder(1);
    for i in 0..=n {
        let t = t_end * i as f64 / n as f64;
        feed(
            &mut rec,
            t,
            &[In {
                e: a * (w * t).sin(),
                ..In::default()
            }],
            &NO_SUPPLY,
        );
    }
    let m = rec.finish();
    let j = m.joints[0];
    assert!(close(j.rms, a / 2f64.sqrt(), 1e-9), "rms {}", j.rms);
    assert!(close(j.e_max, a, 1e-4), "e_max {}", j.e_max);
    // ∫₀ᵀ t·|sin ωt| dt = T²/π when T is a whole number of half periods.
    assert!(
        close(j.itae, a * t_end * t_end / PI, 1e-5),
        "itae {} vs {}",
        j.itae,
        a * t_end * t_end / PI
    );
}

#[test]
fn itae_uses_uneven_sampling_correctly() {
    // e = t on a non-uniform grid: ∫₀² t·t dt = 8/3; trapezoid error h²/12·∫f''.
    let mut rec = recorder(1);
    let mut t = 0.0;
    let mut i = 0;
    while t < 2.0 {
        feed(
            &mut rec,
            t,
            &[In {
                e: t,
                ..In::default()
            }],
            &NO_SUPPLY,
        );
        t = (t + if i % 2 == 0 { 1e-3 } else { 3e-3 }).min(2.0);
        i += 1;
    }
    feed(
        &mut rec,
        2.0,
        &[In {
            e: 2.0,
            ..In::default()
        }],
        &NO_SUPPLY,
    );
    let m = rec.finish();
    assert!(
        close(m.joints[0].itae, 8.0 / 3.0, 1e-5),
        "{}",
        m.joints[0].itae
    );
    assert!(close(m.joints[0].rms, (8.0f64 / 3.0 / 2.0).sqrt(), 1e-5));
}

#[test]
fn offside_statistics_pick_the_offside_chamber_after_the_start() {
    // p_c = 1 MPa, band ±0.1 MPa, scored from t = 1 s.
    let mut rec = recorder(1);
    let samples = [
        // before the start: ignored however bad
        (
            0.5,
            In {
                mode: 1,
                p_rod: 9e6,
                ..In::default()
            },
        ),
        // head works → rod is the offside
        (
            1.0,
            In {
                mode: 1,
                p_rod: 1.05e6,
                p_head: 7e6,
                ..In::default()
            },
        ),
        (
            1.1,
            In {
                mode: 1,
                p_rod: 1.3e6,
                p_head: 7e6,
                ..In::default()
            },
        ),
        // rod works → head is the offside
        (
            1.2,
            In {
                mode: -1,
                p_head: 0.92e6,
                p_rod: 8e6,
                ..In::default()
            },
        ),
        (
            1.3,
            In {
                mode: -1,
                p_head: 0.8e6,
                p_rod: 8e6,
                ..In::default()
            },
        ),
        // no mode: not scored
        (
            1.4,
            In {
                mode: 0,
                p_head: 5e6,
                p_rod: 5e6,
                ..In::default()
            },
        ),
    ];
    for (t, s) in samples {
        feed(&mut rec, t, &[s], &NO_SUPPLY);
    }
    let o = rec.finish().joints[0].offside.unwrap();
    assert_eq!(o.samples, 4);
    assert_eq!(o.within_band, 0.5);
    let devs: [f64; 4] = [0.05e6, 0.3e6, -0.08e6, -0.2e6];
    assert!(close(o.max_abs_deviation, 0.3e6, 1e-12));
    assert!(close(
        o.mean_abs_deviation,
        devs.iter().map(|d| d.abs()).sum::<f64>() / 4.0,
        1e-12
    ));
    assert!(
        close(o.mean_deviation, devs.iter().sum::<f64>() / 4.0, 1e-9),
        "{}",
        o.mean_deviation
    );
    // Where the controller reports its (raised) set-point, the offside is
    // scored against it, not against p_c.
    let mut rec = recorder(1);
    for (t, p, sp) in [(1.0, 3.0e6, 3.05e6), (1.1, 3.0e6, 0.0), (1.2, 1.02e6, 0.0)] {
        let s = In {
            mode: 1,
            p_rod: p,
            setpoint: sp,
            ..In::default()
        };
        feed(&mut rec, t, &[s], &NO_SUPPLY);
    }
    let o = rec.finish().joints[0].offside.unwrap();
    assert_eq!(o.samples, 3);
    assert!(close(o.within_band, 2.0 / 3.0, 1e-12), "{}", o.within_band);
    assert!(close(o.max_abs_deviation, 2.0e6, 1e-12));
    // No mode ever selected: no statistics.
    let mut rec = recorder(1);
    feed(&mut rec, 2.0, &[In::default()], &NO_SUPPLY);
    assert!(rec.finish().joints[0].offside.is_none());
}

#[test]
fn energies_integrate_power() {
    // 10 s at P_s = 10 MPa, Q_s = 6 L/min = 1e-4 m³/s: 10 kJ from the pump.
    // Load sensing at demand 5 MPa + 1.5 MPa margin: 6.5 kJ.
    // Throttling: head edge 1e-4 m³/s across −2 MPa (sign convention ignored),
    // rod edge 0.5e-4 m³/s across 1 MPa: 250 W → 2.5 kJ.
    // Mechanical: τ = 100·sin t, q̇ = cos t → ∫ 50·sin 2t dt.
    let (t_end, n) = (10.0, 100_000);
    let mut rec = recorder(1);
    for i in 0..=n {
        let t = t_end * i as f64 / n as f64;
        let j = In {
            tau: 100.0 * t.sin(),
            v: t.cos(),
            flow: [1e-4, -0.5e-4],
            drop: [-2e6, 1e6],
            ..In::default()
        };
        feed(
            &mut rec,
            t,
            &[j],
            &Supply {
                p: 10e6,
                q: 1e-4,
                demand: 5e6,
            },
        );
    }
    let m = rec.finish();
    assert!(close(m.supply_energy, 1e4, 1e-12), "{}", m.supply_energy);
    assert!(
        close(m.load_sensing_energy, 6.5e3, 1e-12),
        "{}",
        m.load_sensing_energy
    );
    assert!(
        close(m.throttling_loss, 2.5e3, 1e-12) && m.joints[0].throttling_loss == m.throttling_loss
    );
    // ∫₀¹⁰ 50 sin 2t dt = 25·(1 − cos 20).
    let work = 25.0 * (1.0 - 20f64.cos());
    assert!(
        close(m.mechanical_work, work, 1e-6),
        "{} vs {work}",
        m.mechanical_work
    );
    // Positive part: ∫ max(50 sin 2t, 0) dt over [0, 10], summed over the
    // half-waves [kπ, kπ + π/2] where sin 2t ≥ 0 (the last one cut at 10 s).
    let mut positive = 0.0;
    let mut k = 0.0;
    while k * PI < 10.0 {
        let (a, b) = (k * PI, (k * PI + PI / 2.0).min(10.0));
        positive += 25.0 * ((2.0 * a).cos() - (2.0 * b).cos());
        k += 1.0;
    }
    assert!(
        close(m.joints[0].work_positive, positive, 1e-6),
        "{} vs {positive}",
        m.joints[0].work_positive
    );
}

#[test]
fn load_sensing_pressure_is_capped() {
    let mut cfg = MetricsConfig::uniform(1, 1e6, 1e5, 0.0, 1.5e6);
    cfg.load_sensing_max = 5.5e6;
    let mut rec = MetricsRecorder::new(cfg);
    for t in [0.0, 10.0] {
        feed(
            &mut rec,
            t,
            &[In::default()],
            &Supply {
                p: 10e6,
                q: 1e-4,
                demand: 5e6,
            },
        );
    }
    assert!(close(rec.finish().load_sensing_energy, 5.5e3, 1e-12));
}

#[test]
fn a_diverged_run_reports_nan_not_a_small_error() {
    let mut rec = recorder(1);
    for (t, e) in [(0.0, 0.001), (0.1, f64::NAN), (0.2, 0.002)] {
        feed(&mut rec, t, &[In { e, ..In::default() }], &NO_SUPPLY);
    }
    let m = rec.finish();
    assert!(m.joints[0].e_max.is_nan());
    assert_eq!(m.joints[0].non_finite, 1);
    // serde_json writes NaN as null: the JSON carries no fake number.
    let json = serde_json::to_value(&m).unwrap();
    assert!(json["joints"][0]["e_max"].is_null());
    assert!(json["joints"][0]["itae"].is_null());
}

#[test]
fn metrics_serialize_with_stable_keys() {
    let mut rec = recorder(1);
    feed(
        &mut rec,
        0.0,
        &[In {
            e: 0.001,
            ..In::default()
        }],
        &NO_SUPPLY,
    );
    feed(
        &mut rec,
        1.0,
        &[In {
            e: 0.001,
            ..In::default()
        }],
        &NO_SUPPLY,
    );
    let json = serde_json::to_value(rec.finish()).unwrap();
    let j = &json["joints"][0];
    assert_eq!(j["e_max"], 0.001);
    assert!((j["itae"].as_f64().unwrap() - 0.0005).abs() < 1e-15);
    assert!((j["rms"].as_f64().unwrap() - 0.001).abs() < 1e-15);
    assert_eq!(json["duration"], 1.0);
    for key in [
        "supply_energy",
        "load_sensing_energy",
        "throttling_loss",
        "mechanical_work",
    ] {
        assert!(json[key].is_number(), "{key}");
    }
}
