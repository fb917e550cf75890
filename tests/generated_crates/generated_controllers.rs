//! Differential test of the controller compiler: the generated C1, C2 and
//! coupled-valve engines of every shipped spec (compiled
//! `generated/<name>/src/{c1,c2,coupled}.rs`, their `step_into` writing
//! into an output filled with NaN, so a number left unwritten fails)
//! against the direct engine (`hydrac_core::arc::arc_step` over `f64`),
//! 10,000 steps each.
//!
//! Inputs: a random walk of the measurement and reference through the
//! joint ranges and chamber pressures from tank to above supply, with the
//! state carried from step to step by the direct engine and, every few
//! steps, pushed to the edges the law must handle: modes and mode timers at
//! random, estimates and observer states beyond their boxes (projection),
//! large tracking errors (spool saturation). Each run asserts that those
//! cases were actually reached.
//!
//! Tolerance: every output number `g` of the generated engine against the
//! direct engine's `d`: `|g − d| ≤ 1e-12 · max(|d|, s)` with `s` the largest
//! magnitude of that output field (e.g. all of `state.cov_mech`) at that
//! step — the normwise relative error per field. Folding reassociates
//! constant offsets, so an entry formed by cancellation is judged against
//! its field's scale, as in the model functions' test.

use hydrac_codegen::controller_fns::{Numbers, fingerprint};
use hydrac_core::Model;
use hydrac_core::arc::{
    ArcMeasurement, ArcOutput, ArcParams, ArcReference, ArcState, ArcVariant, arc_init, arc_step,
};

const STEPS: usize = 10_000;
const TOLERANCE: f64 = 1e-12;

fn checked(name: &str) -> hydrac_spec::Checked {
    let path = format!(
        "{}/spec/manipulators/{name}.yaml",
        env!("CARGO_MANIFEST_DIR")
    );
    let outcome = hydrac_spec::load(std::path::Path::new(&path)).expect("read spec");
    outcome.result.expect("shipped spec is valid")
}

/// splitmix64, enough for test inputs and the same on every platform.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }

    fn chance(&mut self, p: f64) -> bool {
        self.uniform(0.0, 1.0) < p
    }
}

type StepOut<const N: usize> = ArcOutput<f64, N>;

/// The worst normwise error per output field over a run.
struct Errors {
    /// Place of every output number, and the field it belongs to.
    places: Vec<String>,
    field: Vec<usize>,
    fields: usize,
    worst: f64,
    place: String,
    generated: f64,
    direct: f64,
}

impl Errors {
    fn new(places: Vec<(String, f64)>) -> Self {
        let mut names: Vec<String> = Vec::new();
        let mut field = Vec::new();
        for (p, _) in &places {
            // The field of a place: up to its first index.
            let f = p.split('[').next().unwrap_or(p).to_string();
            let k = names.iter().position(|n| *n == f).unwrap_or_else(|| {
                names.push(f);
                names.len() - 1
            });
            field.push(k);
        }
        Errors {
            places: places.into_iter().map(|(p, _)| p).collect(),
            field,
            fields: names.len(),
            worst: 0.0,
            place: String::new(),
            generated: 0.0,
            direct: 0.0,
        }
    }

    fn compare(&mut self, generated: &[f64], direct: &[f64]) {
        assert_eq!(generated.len(), self.places.len());
        assert_eq!(direct.len(), self.places.len());
        let mut scale = vec![0.0_f64; self.fields];
        for (d, &f) in direct.iter().zip(&self.field) {
            scale[f] = scale[f].max(d.abs());
        }
        for (k, (g, d)) in generated.iter().zip(direct).enumerate() {
            assert!(
                g.is_finite() == d.is_finite(),
                "{}: generated {g} vs direct {d}",
                self.places[k]
            );
            if !d.is_finite() {
                continue;
            }
            let s = scale[self.field[k]].max(d.abs());
            let e = if s > 0.0 {
                (g - d).abs() / s
            } else {
                (g - d).abs()
            };
            if e > self.worst {
                self.worst = e;
                self.place = self.places[k].clone();
                self.generated = *g;
                self.direct = *d;
            }
        }
    }
}

fn places<const N: usize>(out: &StepOut<N>) -> Vec<(String, f64)> {
    let mut v = Vec::new();
    out.numbers("out", &mut v);
    v
}

fn values<const N: usize>(out: &StepOut<N>, v: &mut Vec<f64>) {
    v.clear();
    out.values(v);
}

/// How often the law's edge cases were reached.
#[derive(Default, Debug)]
struct Coverage {
    head_working: usize,
    rod_working: usize,
    saturated: usize,
    projected: usize,
    observer_clamped: usize,
}

#[allow(clippy::too_many_arguments)]
fn run<const N: usize>(
    spec: &str,
    variant: ArcVariant,
    generated_fingerprint: u64,
    init: fn(&ArcMeasurement<f64, N>) -> ArcState<f64, N>,
    step_into: fn(
        &ArcState<f64, N>,
        &ArcMeasurement<f64, N>,
        &ArcReference<f64, N>,
        &mut StepOut<N>,
    ),
) {
    let c = checked(spec);
    let model: Model<N> = hydrac_spec::model::model_with_capacity::<N>(&c).expect("model");
    assert_eq!(model.dof(), N);
    let params: ArcParams<N> = hydrac_spec::controller_params::arc_params(&c, &model, variant);
    assert_eq!(
        fingerprint(&model, &params),
        generated_fingerprint,
        "{spec} {variant:?}: the committed generated crate was traced for other parameters"
    );
    let supply = model.hydraulics.supply.max_pressure();
    let tank = model.hydraulics.tank;
    let (lo, hi): (Vec<f64>, Vec<f64>) = model
        .joints()
        .iter()
        .map(|j| (j.limits[0], j.limits[1]))
        .unzip();
    let mut rng = Rng(0x5eed ^ (N as u64) << 8 ^ variant as u64);
    let mut m = ArcMeasurement::<f64, N> {
        q: model.mid_range(),
        p_head: [0.4 * supply; N],
        p_rod: [0.5 * supply; N],
    };
    // init: generated ≡ direct.
    let mut cov = Coverage::default();
    let mut state = arc_init(&model, &params, &m);
    let mut init_places = Vec::new();
    state.numbers("state", &mut init_places);
    let mut init_errors = Errors::new(init_places);
    let (mut g, mut d) = (Vec::new(), Vec::new());
    init(&m).values(&mut g);
    state.values(&mut d);
    init_errors.compare(&g, &d);
    let mut errors: Option<Errors> = None;
    for k in 0..STEPS {
        // Measurement: a random walk through the range, sometimes a jump.
        for i in 0..N {
            let span = hi[i] - lo[i];
            m.q[i] = if rng.chance(0.05) {
                rng.uniform(lo[i], hi[i])
            } else {
                (m.q[i] + rng.uniform(-0.002, 0.002) * span).clamp(lo[i], hi[i])
            };
            m.p_head[i] = rng.uniform(tank, 1.05 * supply);
            m.p_rod[i] = rng.uniform(tank, 1.05 * supply);
        }
        // Reference near the measurement; sometimes far (saturation).
        let far = if rng.chance(0.1) { 20.0 } else { 1.0 };
        let r = ArcReference::<f64, N> {
            q: core::array::from_fn(|i| m.q[i] + far * rng.uniform(-0.02, 0.02)),
            qd: core::array::from_fn(|_| far * rng.uniform(-0.3, 0.3)),
            qdd: core::array::from_fn(|_| rng.uniform(-2.0, 2.0)),
            qddd: core::array::from_fn(|_| rng.uniform(-10.0, 10.0)),
        };
        // The state at the edges, now and then.
        if k % 7 == 3 {
            for i in 0..N {
                let p = &params.joints[i];
                state.mode[i] = if rng.chance(0.5) { 1.0 } else { -1.0 };
                state.mode_timer[i] = rng.uniform(0.0, 2.0 * params.mode_dwell);
                for (t, b) in state.theta_mech[i].iter_mut().zip(&p.mech) {
                    if b.adapt {
                        let w = b.max - b.min;
                        *t = rng.uniform(b.min - 0.2 * w, b.max + 0.2 * w);
                    }
                }
                for (t, b) in state.theta_head[i]
                    .iter_mut()
                    .zip(&p.head)
                    .chain(state.theta_rod[i].iter_mut().zip(&p.rod))
                {
                    if b.adapt {
                        let w = b.max - b.min;
                        *t = rng.uniform(b.min - 0.2 * w, b.max + 0.2 * w);
                    }
                }
                let zmax = p.friction.z_max();
                state.z1[i] = rng.uniform(-1.2 * zmax, 1.2 * zmax);
                state.z2[i] = rng.uniform(-1.2 * zmax, 1.2 * zmax);
                let d = p.disturbance_bound;
                state.d1[i] = rng.uniform(-1.2 * d, 1.2 * d);
            }
        }
        // Filled with NaN: a number `step_into` does not write fails the
        // comparison (what `ArcController`'s reused buffers rely on).
        let mut gen_out: StepOut<N> = ArcOutput::splat(f64::NAN);
        step_into(&state, &m, &r, &mut gen_out);
        let direct_out = arc_step(&model, &params, &state, &m, &r);
        let errors = errors.get_or_insert_with(|| Errors::new(places(&direct_out)));
        values(&gen_out, &mut g);
        values(&direct_out, &mut d);
        errors.compare(&g, &d);
        let ArcOutput {
            state: next,
            command: cmd,
            telemetry: tel,
        } = direct_out;
        for i in 0..N {
            if model.joints()[i].actuator.is_none() {
                continue;
            }
            let p = &params.joints[i];
            if tel.mode[i] > 0.5 {
                cov.head_working += 1;
            } else if tel.mode[i] < -0.5 {
                cov.rod_working += 1;
            }
            if cmd.u_head[i].abs() >= 1.0 || cmd.u_rod[i].abs() >= 1.0 {
                cov.saturated += 1;
            }
            let at_bound = |t: f64, b: &hydrac_core::arc::adaptation::ParamBox| {
                b.adapt && b.max > b.min && (t == b.min || t == b.max)
            };
            if next.theta_mech[i]
                .iter()
                .zip(&p.mech)
                .chain(next.theta_head[i].iter().zip(&p.head))
                .chain(next.theta_rod[i].iter().zip(&p.rod))
                .any(|(&t, b)| at_bound(t, b))
            {
                cov.projected += 1;
            }
            let zmax = p.friction.z_max();
            if next.z1[i].abs() == zmax || next.z2[i].abs() == zmax {
                cov.observer_clamped += 1;
            }
        }
        state = next;
        // Keep the carried state bounded like a real run's.
        if state.velocity.iter().any(|v| !v.rate.is_finite()) {
            state = arc_init(&model, &params, &m);
        }
    }
    let errors = errors.expect("steps ran");
    eprintln!(
        "{spec} {variant:?}: init worst {:.2e} ({}); step worst {:.2e} at {} (generated {:e}, direct {:e}); {cov:?}",
        init_errors.worst,
        init_errors.place,
        errors.worst,
        errors.place,
        errors.generated,
        errors.direct
    );
    assert!(
        init_errors.worst <= TOLERANCE,
        "{spec} {variant:?} init: {:e} at {}",
        init_errors.worst,
        init_errors.place
    );
    assert!(
        errors.worst <= TOLERANCE,
        "{spec} {variant:?} step: {:e} at {} (generated {:e}, direct {:e})",
        errors.worst,
        errors.place,
        errors.generated,
        errors.direct
    );
    let actuated = model
        .joints()
        .iter()
        .filter(|j| j.actuator.is_some())
        .count();
    let min = STEPS * actuated / 50;
    if variant != ArcVariant::CoupledValve {
        assert!(cov.head_working > min, "{spec} {variant:?}: {cov:?}");
        assert!(cov.rod_working > min, "{spec} {variant:?}: {cov:?}");
    }
    assert!(cov.saturated > min, "{spec} {variant:?}: {cov:?}");
    if params.adaptation.enabled {
        assert!(cov.projected > min, "{spec} {variant:?}: {cov:?}");
    }
    // The observers run along q̇_d and observer 2 has γ2 = 0 in the rule:
    // its clamp binds less often than the other branches (subsea6 C1:
    // 1.8 % of joint-steps), so a quarter of the bar.
    if variant != ArcVariant::C2CoulombViscous {
        assert!(
            cov.observer_clamped > min / 4,
            "{spec} {variant:?}: {cov:?}"
        );
    }
}

macro_rules! spec_tests {
    ($name:ident, $krate:ident, $n:literal) => {
        mod $name {
            use super::*;

            #[test]
            fn c1() {
                run::<$n>(
                    stringify!($name),
                    ArcVariant::C1Lugre,
                    $krate::c1::FINGERPRINT,
                    $krate::c1::init,
                    $krate::c1::step_into,
                );
            }

            #[test]
            fn c2() {
                run::<$n>(
                    stringify!($name),
                    ArcVariant::C2CoulombViscous,
                    $krate::c2::FINGERPRINT,
                    $krate::c2::init,
                    $krate::c2::step_into,
                );
            }

            #[test]
            fn coupled() {
                run::<$n>(
                    stringify!($name),
                    ArcVariant::CoupledValve,
                    $krate::coupled::FINGERPRINT,
                    $krate::coupled::init,
                    $krate::coupled::step_into,
                );
            }
        }
    };
}

spec_tests!(planar2, hydrac_planar2, 2);
spec_tests!(rig4, hydrac_rig4, 4);
spec_tests!(subsea6, hydrac_subsea6, 6);
spec_tests!(dual12, hydrac_dual12, 12);
