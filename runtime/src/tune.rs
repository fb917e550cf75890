//! `hydrac tune`: refines the rule's gains (DESIGN §6.8) numerically.
//!
//! **Search space.** Per actuated joint five log₂ multipliers on the gains
//! C1 gets from the spec (the rule's, or the spec's own where it gives
//! them): the motion-loop damping `K2` and `K2s` together, the fast
//! compensation `γ_F`, the force loop `k_F` (a given `γ_m` scales with
//! `k_F²`; the rule's is 0), the position gain `K1` and the coupling weight
//! `w1/w2`; each multiplier is clamped to `[2⁻³, 2³]`.
//!
//! **Cost.** Every experiment of the spec on [`TuneOptions::plants`]
//! plants: the true plant and plants drawn in the uncertainty boxes as
//! `hydrac sweep` draws them (run seeds `seed + 1 …`), with the spec's
//! latency. Per (plant, experiment, joint) the ITAE and e_max of C1 as
//! ratios to the starting gains' (so the start costs 1 plus its
//! penalties), `(ITAE/ITAE₀ + e_max/e_max₀)/2` for a joint that moves and
//! `e_max/e_max₀` for a held one, averaged. Penalties, added per
//! (plant, experiment, joint) and averaged: [`CHATTER_WEIGHT`] × the
//! valve travel beyond the start's (ratio − 1, if positive), [`SWITCH_WEIGHT`]
//! × mode switches per second, [`SATURATION_WEIGHT`] × the share of time a
//! spool is saturated, [`OFFSIDE_WEIGHT`] × how far the share of time the
//! offside pressure is in its band falls below [`OFFSIDE_TARGET`]. A run that
//! diverges, hits an end stop or has a non-finite error costs
//! [`FAILED_COST`].
//!
//! **Optimizer.** argmin's Nelder–Mead from the starting gains (initial
//! simplex: each multiplier moved by one octave), at most
//! [`TuneOptions::budget`] iterations; the runs of one cost evaluation go in
//! parallel (rayon). Deterministic for a seed: the plants and the noise
//! streams depend on the seed only, and runs are collected in order.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::neldermead::NelderMead;
use hydrac_core::Model;
use hydrac_core::arc::{ArcController, ArcParams, ArcVariant, JointGains};
use hydrac_spec::Checked;
use hydrac_spec::controller_params::{arc_params, softest_oil};
use rayon::prelude::*;

use crate::compare::{CompareError, experiment_setups, run_one};
use crate::controllers::C1;
use crate::metrics::JointMetrics;
use crate::sim::{SimOptions, SimSetup};
use crate::sweep::{draw_plants, drawn_setup};

/// Multipliers per joint (see the [module docs](self)).
pub const KNOBS: usize = 5;
/// Names of the multipliers, in order.
pub const KNOB_NAMES: [&str; KNOBS] = ["k2+k2s", "gamma_force", "k_force", "k1", "coupling_weight"];
/// Largest |log₂ multiplier|.
pub const MAX_OCTAVES: f64 = 3.0;
/// Largest |log₂ multiplier| per knob: K2 + K2s stays inside the 4× band
/// and k_F within 1 rad at D_F (from the rule's 0.15) — the bounds
/// `hydrac check` warns outside of, so a tuned spec from the rule checks
/// clean.
pub const KNOB_OCTAVES: [f64; KNOBS] = [1.9, MAX_OCTAVES, 2.5, MAX_OCTAVES, MAX_OCTAVES];
/// Weight of valve travel beyond the start's.
pub const CHATTER_WEIGHT: f64 = 0.2;
/// Weight of mode switches per second.
pub const SWITCH_WEIGHT: f64 = 0.05;
/// Weight of the share of time a spool is saturated.
pub const SATURATION_WEIGHT: f64 = 2.0;
/// Offside share in band below which the cost rises.
pub const OFFSIDE_TARGET: f64 = 0.95;
/// Weight of the offside shortfall.
pub const OFFSIDE_WEIGHT: f64 = 10.0;
/// Cost of a failed run.
pub const FAILED_COST: f64 = 100.0;

/// How to tune.
#[derive(Debug, Clone)]
pub struct TuneOptions {
    /// Nelder–Mead iterations at most.
    pub budget: u64,
    /// Plants: the true plant plus `plants − 1` drawn ones (≥ 1).
    pub plants: usize,
    /// Base seed of the drawn plants and noise.
    pub seed: u64,
    /// Simulator options (latency, substeps).
    pub sim: SimOptions,
}

impl Default for TuneOptions {
    fn default() -> Self {
        TuneOptions {
            budget: 120,
            plants: 3,
            seed: 1,
            sim: SimOptions::default(),
        }
    }
}

/// One joint's tracking on the true plant, per experiment.
#[derive(Debug, Clone, PartialEq)]
pub struct JointOutcome {
    /// Experiment name.
    pub experiment: String,
    /// Joint name.
    pub joint: String,
    /// The joint moves in the experiment.
    pub moves: bool,
    /// Metrics with the starting gains.
    pub before: JointMetrics,
    /// Metrics with the tuned gains.
    pub after: JointMetrics,
}

/// What a tuning found.
#[derive(Debug, Clone)]
pub struct TuneResult {
    /// Cost of the starting gains (1 plus their penalties).
    pub cost_before: f64,
    /// Cost of the tuned gains.
    pub cost_after: f64,
    /// Cost evaluations done.
    pub evaluations: usize,
    /// Nelder–Mead iterations done.
    pub iterations: u64,
    /// Wall-clock time, s.
    pub wall_time: f64,
    /// Per actuated joint (model slot, name): gains before and after.
    pub gains: Vec<(usize, String, JointGains, JointGains)>,
    /// Per experiment and tracked joint, the true plant's tracking.
    pub outcomes: Vec<JointOutcome>,
}

/// One plant and experiment to evaluate on.
struct Case<const N: usize> {
    setup: SimSetup<N>,
    sim: SimOptions,
    moves: Vec<bool>,
}

impl<const N: usize> Case<N> {
    /// The case of `setup` run with `sim`, with which joints move in it.
    fn new(setup: SimSetup<N>, sim: SimOptions) -> Self {
        let moves = setup
            .experiment
            .joints
            .iter()
            .map(|p| p.moves(setup.experiment.duration))
            .collect();
        Case { setup, sim, moves }
    }
}

/// Applies log₂ multipliers `x` to the actuated joints of `base`.
fn apply<const N: usize>(base: &ArcParams<N>, joints: &[usize], x: &[f64]) -> ArcParams<N> {
    let mut p = base.clone();
    for (k, &i) in joints.iter().enumerate() {
        let m: [f64; KNOBS] = core::array::from_fn(|j| {
            let v = x.get(k * KNOBS + j).copied().unwrap_or(0.0);
            (if v.is_finite() { v } else { 0.0 })
                .clamp(-KNOB_OCTAVES[j], KNOB_OCTAVES[j])
                .exp2()
        });
        let g = &mut p.joints[i].gains;
        g.k2 *= m[0];
        g.k2s *= m[0];
        g.gamma_force *= m[1];
        g.k_force *= m[2];
        g.gamma_mismatch *= m[2] * m[2];
        g.k1 *= m[3];
        // The integral surface keeps its double zero at K1/2.
        g.k_integral *= m[3] * m[3];
        g.coupling_weight *= m[4];
    }
    p
}

struct Problem<'a, const N: usize> {
    nominal: &'a Model<N>,
    base: &'a ArcParams<N>,
    joints: &'a [usize],
    cases: &'a [Case<N>],
    reference: Vec<Vec<JointMetrics>>,
    evaluations: AtomicUsize,
    progress: &'a (dyn Fn(usize, f64) + Sync),
    best: Mutex<f64>,
}

impl<const N: usize> Problem<'_, N> {
    /// Per case the joint metrics, `None` for a failed run.
    fn runs(&self, params: &ArcParams<N>) -> Vec<Option<Vec<JointMetrics>>> {
        let factory = |_: &crate::controllers::Contender| {
            Ok(
                Box::new(ArcController::new(self.nominal.clone(), params.clone()))
                    as Box<dyn hydrac_core::Controller<N>>,
            )
        };
        self.cases
            .par_iter()
            .map(|c| {
                run_one(&c.setup, &factory, &C1, &c.sim, false, None)
                    .ok()
                    .filter(|r| r.healthy())
                    .map(|r| r.metrics.joints)
            })
            .collect()
    }

    fn cost_of(&self, runs: &[Option<Vec<JointMetrics>>]) -> f64 {
        let mut total = 0.0;
        let mut terms = 0usize;
        for ((case, run), reference) in self.cases.iter().zip(runs).zip(&self.reference) {
            let Some(run) = run else {
                total += FAILED_COST * case.moves.len() as f64;
                terms += case.moves.len();
                continue;
            };
            let duration = case.setup.experiment.duration.max(1e-9);
            for ((j, r), &moves) in run.iter().zip(reference).zip(&case.moves) {
                let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 1.0 };
                let mut c = if moves {
                    0.5 * (ratio(j.itae, r.itae) + ratio(j.e_max, r.e_max))
                } else {
                    ratio(j.e_max, r.e_max)
                };
                let travel = ratio(j.chatter.valve_travel, r.chatter.valve_travel);
                c += CHATTER_WEIGHT * (travel - 1.0).max(0.0);
                c += SWITCH_WEIGHT * j.chatter.mode_switches as f64 / duration;
                c += SATURATION_WEIGHT * j.chatter.saturated;
                if let Some(o) = &j.offside {
                    c += OFFSIDE_WEIGHT * (OFFSIDE_TARGET - o.within_band).max(0.0);
                }
                total += if c.is_finite() { c } else { FAILED_COST };
                terms += 1;
            }
        }
        total / terms.max(1) as f64
    }
}

/// The cost function argmin owns: a borrow of the problem, which the
/// tuner keeps for the reports after the search.
struct Cost<'p, 'a, const N: usize>(&'p Problem<'a, N>);

impl<const N: usize> CostFunction for Cost<'_, '_, N> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> Result<f64, ArgminError> {
        let p = self.0;
        let runs = p.runs(&apply(p.base, p.joints, x));
        let c = p.cost_of(&runs);
        let n = p.evaluations.fetch_add(1, Ordering::SeqCst) + 1;
        let best = {
            let mut b = p.best.lock().unwrap_or_else(|e| e.into_inner());
            *b = b.min(c);
            *b
        };
        (p.progress)(n, best);
        Ok(c)
    }
}

/// Tunes C1's gains for `checked` (model capacity `N`); `progress` gets the
/// number of cost evaluations and the best cost so far.
pub fn tune<const N: usize>(
    checked: &Checked,
    spec_dir: &Path,
    nominal: &Model<N>,
    options: &TuneOptions,
    progress: &(dyn Fn(usize, f64) + Sync),
) -> Result<TuneResult, CompareError> {
    let started = Instant::now();
    let (names, setups) = experiment_setups::<N>(checked, spec_dir, &[])?;
    // The true plant, then sweep runs 1, 2, … (run 0 is the sweep's first
    // drawn plant; the tuner uses the true one in its place).
    let drawn = draw_plants::<N>(checked, &names, 1..options.plants.max(1), options.seed)?;
    let mut cases = Vec::new();
    for k in 0..options.plants.max(1) {
        for s in &setups {
            let (setup, sim) = match k.checked_sub(1).and_then(|d| drawn.get(d)) {
                Some((plant, dist, draw)) => drawn_setup(s, plant, dist, draw.seed, &options.sim),
                None => (s.clone(), options.sim),
            };
            cases.push(Case::new(setup, sim));
        }
    }
    // The true plant once more with the softest oil the spec's boxes admit:
    // gains tuned on the true plant and two draws alone ran K1 up to
    // ω_h/2 there, and the sweep's low-β plants went unstable.
    let soft = softest_oil(checked, nominal);
    if soft < nominal.hydraulics.bulk_modulus {
        for s in &setups {
            let mut setup = s.clone();
            setup.plant.hydraulics.bulk_modulus = soft;
            cases.push(Case::new(setup, options.sim));
        }
    }
    let base = arc_params(checked, nominal, ArcVariant::C1Lugre);
    let joints: Vec<usize> = nominal
        .joints()
        .iter()
        .enumerate()
        .filter(|(_, j)| j.actuator.is_some())
        .map(|(i, _)| i)
        .collect();
    let mut problem = Problem {
        nominal,
        base: &base,
        joints: &joints,
        cases: &cases,
        reference: Vec::new(),
        evaluations: AtomicUsize::new(0),
        progress,
        best: Mutex::new(f64::INFINITY),
    };
    let start_runs = problem.runs(&base);
    // Failed reference runs score against themselves as 1 (and cost
    // FAILED_COST until the tuner finds gains that complete).
    problem.reference = start_runs
        .iter()
        .zip(&cases)
        .map(|(r, c)| {
            r.clone()
                .unwrap_or_else(|| vec![JointMetrics::unit(); c.moves.len()])
        })
        .collect();
    let cost_before = problem.cost_of(&start_runs);
    let dims = joints.len() * KNOBS;
    let x0 = vec![0.0; dims];
    let mut simplex = vec![x0.clone()];
    for d in 0..dims {
        let mut x = x0.clone();
        x[d] = 1.0;
        simplex.push(x);
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(1e-3)
        .map_err(|e| CompareError::Tune(e.to_string()))?;
    let result = Executor::new(Cost(&problem), solver)
        .configure(|state| state.max_iters(options.budget))
        .run()
        .map_err(|e| CompareError::Tune(e.to_string()))?;
    let state = result.state();
    let best_x = state.get_best_param().cloned().unwrap_or(x0);
    let mut cost_after = state.get_best_cost();
    let iterations = state.get_iter();
    let mut tuned = apply(&base, &joints, &best_x);
    let improved = cost_after.is_finite() && cost_after < cost_before;
    if !improved {
        // Nothing better found (or a NaN cost): keep the start.
        tuned = base.clone();
        cost_after = cost_before;
    }
    let after_runs = problem.runs(&tuned);
    let evaluations = problem.evaluations.load(Ordering::SeqCst);
    let gains = joints
        .iter()
        .map(|&i| {
            (
                i,
                checked.joints[i].name.value.clone(),
                base.joints[i].gains,
                tuned.joints[i].gains,
            )
        })
        .collect();
    let mut outcomes = Vec::new();
    for (e, (name, setup)) in names.iter().zip(&setups).enumerate() {
        let (Some(Some(b)), Some(Some(a))) = (start_runs.get(e), after_runs.get(e)) else {
            continue;
        };
        for (k, joint) in setup.joint_names().iter().enumerate() {
            outcomes.push(JointOutcome {
                experiment: name.clone(),
                joint: joint.to_string(),
                moves: cases[e].moves[k],
                before: b[k],
                after: a[k],
            });
        }
    }
    Ok(TuneResult {
        cost_before,
        cost_after,
        evaluations,
        iterations,
        wall_time: started.elapsed().as_secs_f64(),
        gains,
        outcomes,
    })
}

/// The tuned gains as a `joint_gains:` block of the `controller` section
/// (two-space indent), every value with its unit.
pub fn joint_gains_yaml(r: &TuneResult, prismatic: &[bool]) -> String {
    let mut s = format!(
        "  joint_gains:                    # hydrac tune: cost {:.3} → {:.3} ({} evaluations)\n",
        r.cost_before, r.cost_after, r.evaluations
    );
    for (i, name, before, g) in &r.gains {
        let damping = if prismatic.get(*i).copied().unwrap_or(false) {
            "N*s/m"
        } else {
            "N*m*s/rad"
        };
        s.push_str(&format!("    {name}:\n"));
        let pick = |g: &JointGains| {
            [
                ("k1", g.k1, "1/s"),
                ("k2", g.k2, damping),
                ("k2s", g.k2s, damping),
                ("k_force", g.k_force, "1/s"),
                ("k_pressure", g.k_pressure, "1/s"),
                ("gamma1", g.gamma1, ""),
                ("gamma2", g.gamma2, ""),
                ("gamma_force", g.gamma_force, ""),
                ("gamma_pressure", g.gamma_pressure, ""),
                ("gamma_mismatch", g.gamma_mismatch, ""),
                ("coupling_weight", g.coupling_weight, ""),
                ("k_integral", g.k_integral, ""),
            ]
        };
        for ((key, v, unit), (_, b, _)) in pick(g).into_iter().zip(pick(before)) {
            let value = if unit.is_empty() {
                format!("{v:.4e}")
            } else {
                format!("{v:.4e} {unit}")
            };
            // Where the value came from: the start (the rule or the spec's
            // own gain) and the factor the tuner applied.
            let origin = if b != 0.0 && (v / b - 1.0).abs() > 1e-9 {
                format!("start {b:.3e} × {:.2}", v / b)
            } else {
                format!("start {b:.3e}, kept")
            };
            let line = format!("      {key}: {value}");
            s.push_str(&format!("{line:<46}# {origin}\n"));
        }
    }
    s
}

/// `yaml` with the `controller` section's `joint_gains` block replaced by
/// `block` (or inserted before `offside_pressure` when there is none);
/// every other line, comments included, is kept. `None` when the text has
/// no top-level `controller:` section.
pub fn replace_joint_gains(yaml: &str, block: &str) -> Option<String> {
    let lines: Vec<&str> = yaml.lines().collect();
    let start = lines.iter().position(|l| l.starts_with("controller:"))?;
    let end = lines[start + 1..]
        .iter()
        .position(|l| !l.is_empty() && !l.starts_with(' ') && !l.starts_with('#'))
        .map_or(lines.len(), |p| start + 1 + p);
    let indent = |l: &str| l.len() - l.trim_start().len();
    let is_key = |l: &str, key: &str| indent(l) == 2 && l.trim_start().starts_with(key);
    let mut out: Vec<String> = lines[..start + 1].iter().map(|s| s.to_string()).collect();
    let mut i = start + 1;
    let mut placed = false;
    while i < end {
        let l = lines[i];
        if is_key(l, "joint_gains:") {
            out.extend(block.lines().map(str::to_string));
            placed = true;
            i += 1;
            // The old block: every following line indented deeper than 2
            // (or blank / a comment indented deeper).
            while i < end && (lines[i].trim().is_empty() || indent(lines[i]) > 2) {
                i += 1;
            }
            continue;
        }
        if !placed && is_key(l, "offside_pressure:") {
            out.extend(block.lines().map(str::to_string));
            placed = true;
        }
        out.push(l.to_string());
        i += 1;
    }
    if !placed {
        out.extend(block.lines().map(str::to_string));
    }
    out.extend(lines[end..].iter().map(|s| s.to_string()));
    let mut text = out.join("\n");
    if yaml.ends_with('\n') {
        text.push('\n');
    }
    Some(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_gains_block_is_replaced_and_comments_kept() {
        let yaml = "name: x\ncontroller:\n  variant: c1_lugre   # the law\n  joint_gains:\n    a:\n      k1: 3 1/s   # old\n\n  offside_pressure: 1.5 MPa # p_c\nexperiments: {}\n";
        let out = replace_joint_gains(yaml, "  joint_gains:\n    a:\n      k1: 5 1/s\n").unwrap();
        assert_eq!(
            out,
            "name: x\ncontroller:\n  variant: c1_lugre   # the law\n  joint_gains:\n    a:\n      k1: 5 1/s\n  offside_pressure: 1.5 MPa # p_c\nexperiments: {}\n"
        );
        let none = "controller:\n  variant: c1_lugre\n  offside_pressure: 1 MPa\n";
        let out = replace_joint_gains(none, "  joint_gains: {}\n").unwrap();
        assert_eq!(
            out,
            "controller:\n  variant: c1_lugre\n  joint_gains: {}\n  offside_pressure: 1 MPa\n"
        );
        assert!(replace_joint_gains("name: x\n", "").is_none());
    }
}
