//! Which engine computes the adaptive robust law: the generated crates the
//! CLI ships (`generated/<name>/`, compiled straight-line code) or the
//! direct engine (hydrac-core's `arc_step` over `f64`, any spec).
//!
//! A generated controller is used only when it was traced for exactly the
//! model and parameters the spec gives now: its `FINGERPRINT` must equal
//! `hydrac_codegen::controller_fns::fingerprint` of the spec's nominal model
//! and the variant's parameters. An edited spec (other gains, another
//! mounting) therefore falls back to the direct engine until
//! `hydrac generate` is run and the CLI rebuilt — it never runs stale code.

use std::any::Any;
use std::sync::OnceLock;

use hydrac_codegen::controller_fns::exact_fingerprint;
use hydrac_core::arc::ArcVariant;
use hydrac_core::arc::adaptation::AdaptationSettings;
use hydrac_core::{Command, Controller, MAX_DOF, Measurement, Model, Reference, Telemetry};
use hydrac_runtime::controllers::UnknownController;
use hydrac_runtime::controllers::{Contender, ControllerFactory, DirectControllers};
use hydrac_runtime::sim::{CompiledPlant, PlantCatalog, SimOptions, SimSetup};
use hydrac_spec::Checked;
use hydrac_spec::controller_params::arc_params;

/// `--engine`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineChoice {
    /// The generated controller where one exists for this spec (same
    /// fingerprint), the direct engine otherwise (PID, edited specs).
    Generated,
    /// Always the direct engine.
    Direct,
}

/// A controller compiled into the CLI (the shipped `generated/<name>/`
/// crates) or into a user's crate (by `hydrac_macros::controller!`,
/// offered to the CLI by [`crate::main_with`]).
///
/// Compiled code has the exact joint count `DOF` of its spec, while the
/// commands run a spec at the model capacity [`crate::capacity`] of its
/// joint count (2, 4, 6 or 12); a controller of `DOF` joints is therefore
/// offered at every capacity ≥ `DOF`, its I/O records narrowed to and
/// widened from the first `DOF` slots (see [`Widened`]).
pub struct Compiled {
    label: &'static str,
    variant: ArcVariant,
    fingerprint: u64,
    /// Builds `Box<dyn Controller<cap>>` for the capacity `cap`, boxed as
    /// `Any` so a caller generic over `N` can take it; `None` for a
    /// capacity below `DOF` or one the commands never run at.
    build: Box<dyn Fn(usize) -> Option<Box<dyn Any>> + Send + Sync>,
}

impl Compiled {
    /// The controller `variant` whose generated module has `fingerprint`
    /// (its `FINGERPRINT`), built by `build`; `label` names it in the
    /// `engine:` lines, e.g. `"my_arm (compiled in)"`.
    pub fn new<const N: usize>(
        variant: ArcVariant,
        fingerprint: u64,
        label: &'static str,
        build: fn() -> Box<dyn Controller<N>>,
    ) -> Self {
        Compiled {
            label,
            variant,
            fingerprint,
            build: Box::new(move |cap| at_capacity::<N>(build, cap)),
        }
    }

    /// The controller for a run at capacity `N`, if it has at most `N` joints.
    fn build_at<const N: usize>(&self) -> Option<Box<dyn Controller<N>>> {
        (self.build)(N)?
            .downcast::<Box<dyn Controller<N>>>()
            .ok()
            .map(|b| *b)
    }
}

/// `build`'s controller (`D` joints) for a run at capacity `cap`, boxed as
/// `Box<dyn Controller<cap>>` in `Any`: itself when `cap == D`, wrapped in
/// [`Widened`] for a larger capacity of the commands' dispatch, `None`
/// otherwise.
fn at_capacity<const D: usize>(
    build: fn() -> Box<dyn Controller<D>>,
    cap: usize,
) -> Option<Box<dyn Any>> {
    fn at<const D: usize, const C: usize>(
        build: fn() -> Box<dyn Controller<D>>,
    ) -> Option<Box<dyn Any>> {
        if C == D {
            // `Box<dyn Controller<D>>` is `Box<dyn Controller<C>>` here.
            Some(Box::new(build()))
        } else if C > D {
            let wide: Box<dyn Controller<C>> = Box::new(Widened::<D, C> { inner: build() });
            Some(Box::new(wide))
        } else {
            None
        }
    }
    match cap {
        2 => at::<D, 2>(build),
        4 => at::<D, 4>(build),
        6 => at::<D, 6>(build),
        MAX_DOF => at::<D, MAX_DOF>(build),
        // Not a capacity the commands run at (see `crate::capacity`).
        _ => None,
    }
}

/// A controller of exactly `D` joints run in a model of capacity `C > D`:
/// it sees the first `D` slots of the measurement and the reference; the
/// unused slots get closed valves and zero telemetry, as the direct
/// engine gives them.
pub struct Widened<const D: usize, const C: usize> {
    /// The controller of `D` joints.
    pub inner: Box<dyn Controller<D>>,
}

impl<const D: usize, const C: usize> Widened<D, C> {
    fn narrow(m: &Measurement<C>) -> Measurement<D> {
        Measurement {
            time: m.time,
            q: core::array::from_fn(|k| m.q[k]),
            p_head: core::array::from_fn(|k| m.p_head[k]),
            p_rod: core::array::from_fn(|k| m.p_rod[k]),
        }
    }
}

impl<const D: usize, const C: usize> Controller<C> for Widened<D, C> {
    fn reset(&mut self, m: &Measurement<C>) {
        self.inner.reset(&Self::narrow(m));
    }

    fn step(&mut self, m: &Measurement<C>, r: &Reference<C>) -> (Command<C>, Telemetry<C>) {
        let r = Reference::<D> {
            q: core::array::from_fn(|k| r.q[k]),
            qd: core::array::from_fn(|k| r.qd[k]),
            qdd: core::array::from_fn(|k| r.qdd[k]),
            qddd: core::array::from_fn(|k| r.qddd[k]),
        };
        let (u, t) = self.inner.step(&Self::narrow(m), &r);
        let mut command = Command::<C>::CLOSED;
        let mut telemetry = Telemetry::<C>::ZERO;
        command.u_head[..D].copy_from_slice(&u.u_head);
        command.u_rod[..D].copy_from_slice(&u.u_rod);
        telemetry.mode[..D].copy_from_slice(&t.mode);
        telemetry.qd_est[..D].copy_from_slice(&t.qd_est);
        telemetry.force_desired[..D].copy_from_slice(&t.force_desired);
        telemetry.friction_est[..D].copy_from_slice(&t.friction_est);
        telemetry.disturbance_est[..D].copy_from_slice(&t.disturbance_est);
        telemetry.theta[..D].copy_from_slice(&t.theta);
        telemetry.offside_setpoint[..D].copy_from_slice(&t.offside_setpoint);
        (command, telemetry)
    }

    fn name(&self) -> &'static str {
        self.inner.name()
    }
}

static COMPILED: OnceLock<Vec<Compiled>> = OnceLock::new();

/// Offers `compiled` controllers besides the shipped ones (the first call
/// wins; the CLI calls it once at start).
pub fn register(compiled: Vec<Compiled>) {
    let _ = COMPILED.set(compiled);
}

/// The shipped specs' generated crates as `(crate, directory under
/// generated/, joints)`: the one list both [`shipped`] (feature
/// `shipped-controllers`) and `SHIPPED_FINGERPRINTS` (without it) are made
/// from.
macro_rules! each_shipped {
    ($m:ident) => {
        $m!(hydrac_planar2, planar2, 2);
        $m!(hydrac_rig4, rig4, 4);
        $m!(hydrac_subsea6, subsea6, 6);
        $m!(hydrac_dual12, dual12, 12);
    };
}

/// The generated controllers the CLI ships.
#[cfg(feature = "shipped-controllers")]
fn shipped() -> &'static [Compiled] {
    static SHIPPED: OnceLock<Vec<Compiled>> = OnceLock::new();
    SHIPPED.get_or_init(|| {
        let mut all = Vec::new();
        macro_rules! push {
            ($krate:ident, $dir:ident, $n:literal) => {
                all.extend([
                    Compiled::new::<$n>(
                        ArcVariant::C1Lugre,
                        $krate::c1::FINGERPRINT,
                        stringify!($krate),
                        || Box::new($krate::c1::controller()),
                    ),
                    Compiled::new::<$n>(
                        ArcVariant::C2CoulombViscous,
                        $krate::c2::FINGERPRINT,
                        stringify!($krate),
                        || Box::new($krate::c2::controller()),
                    ),
                    Compiled::new::<$n>(
                        ArcVariant::CoupledValve,
                        $krate::coupled::FINGERPRINT,
                        stringify!($krate),
                        || Box::new($krate::coupled::controller()),
                    ),
                ])
            };
        }
        each_shipped!(push);
        all
    })
}

/// Without the feature `shipped-controllers` (a `hydrac new` crate) the
/// shipped generated crates are not compiled in.
#[cfg(not(feature = "shipped-controllers"))]
fn shipped() -> &'static [Compiled] {
    &[]
}

/// The `FINGERPRINT` a generated module's source declares (its
/// `pub const FINGERPRINT: u64 = <digits>;`), read at compile time, so a
/// binary without the shipped crates still knows which specs they were
/// traced for (and says so on the `engine:` line). A source without one is
/// a compile error.
#[cfg(any(test, not(feature = "shipped-controllers")))]
const fn declared_fingerprint(src: &str) -> u64 {
    let s = src.as_bytes();
    let key = b"pub const FINGERPRINT: u64 = ";
    let mut i = 0;
    while i + key.len() <= s.len() {
        let mut k = 0;
        while k < key.len() && s[i + k] == key[k] {
            k += 1;
        }
        if k == key.len() {
            let (mut j, mut v) = (i + k, 0u64);
            while j < s.len() && s[j].is_ascii_digit() {
                v = v * 10 + (s[j] - b'0') as u64;
                j += 1;
            }
            assert!(
                j > i + k && j < s.len() && s[j] == b';',
                "malformed FINGERPRINT"
            );
            return v;
        }
        i += 1;
    }
    panic!("a generated module without FINGERPRINT")
}

/// How many shipped generated crates there are.
#[cfg(any(test, not(feature = "shipped-controllers")))]
const SHIPPED_CRATES: usize = {
    let mut n = 0;
    macro_rules! one {
        ($krate:ident, $dir:ident, $n:literal) => {
            n += 1;
        };
    }
    each_shipped!(one);
    n
};

/// Every shipped generated controller as `(crate, variant, fingerprint)`,
/// from the committed sources (`generated/<name>/src/{c1,c2,coupled}.rs`)
/// without compiling them.
#[cfg(any(test, not(feature = "shipped-controllers")))]
const SHIPPED_FINGERPRINTS: [(&str, ArcVariant, u64); 3 * SHIPPED_CRATES] = {
    let mut all = [("", ArcVariant::C1Lugre, 0u64); 3 * SHIPPED_CRATES];
    let mut k = 0;
    macro_rules! push {
        ($krate:ident, $dir:ident, $n:literal) => {
            all[k] = (
                stringify!($krate),
                ArcVariant::C1Lugre,
                declared_fingerprint(include_str!(concat!(
                    "../generated/",
                    stringify!($dir),
                    "/src/c1.rs"
                ))),
            );
            all[k + 1] = (
                stringify!($krate),
                ArcVariant::C2CoulombViscous,
                declared_fingerprint(include_str!(concat!(
                    "../generated/",
                    stringify!($dir),
                    "/src/c2.rs"
                ))),
            );
            all[k + 2] = (
                stringify!($krate),
                ArcVariant::CoupledValve,
                declared_fingerprint(include_str!(concat!(
                    "../generated/",
                    stringify!($dir),
                    "/src/coupled.rs"
                ))),
            );
            k += 3;
        };
    }
    each_shipped!(push);
    assert!(k == all.len());
    all
};

/// The `engine:` text of a law variant the direct engine runs under
/// `choice`: `direct`, and — in a binary built without the shipped
/// controllers (`hydrac new` crates) — why, when a shipped crate was
/// traced for exactly this spec (`shipped`: that crate's name).
fn direct_label(shipped: Option<&str>) -> String {
    match shipped {
        Some(krate) => format!(
            "direct ({krate} is not compiled into this binary: hydrac's feature `shipped-controllers` is off)"
        ),
        None => "direct".to_string(),
    }
}

/// A shipped generated plant (`generated/<name>/src/plant.rs`).
macro_rules! shipped_plant {
    ($name:ident, $krate:ident, $n:literal) => {
        #[cfg(feature = "shipped-controllers")]
        static $name: CompiledPlant<$n> = CompiledPlant {
            label: stringify!($krate),
            fingerprint: $krate::plant::FINGERPRINT,
            evaluate: $krate::plant::evaluate_into,
            rates: $krate::plant::rates_into,
            frozen: $krate::plant::frozen_jacobian_into,
        };
    };
}

shipped_plant!(PLANAR2_PLANT, hydrac_planar2, 2);
shipped_plant!(RIG4_PLANT, hydrac_rig4, 4);
shipped_plant!(SUBSEA6_PLANT, hydrac_subsea6, 6);
shipped_plant!(DUAL12_PLANT, hydrac_dual12, 12);

/// The generated plants the CLI ships, for [`SimOptions::plants`](hydrac_runtime::sim::SimOptions::plants).
#[cfg(feature = "shipped-controllers")]
static SHIPPED_PLANTS: [&(dyn Any + Send + Sync); 4] =
    [&PLANAR2_PLANT, &RIG4_PLANT, &SUBSEA6_PLANT, &DUAL12_PLANT];

/// Without the feature `shipped-controllers` no generated plant is compiled in.
#[cfg(not(feature = "shipped-controllers"))]
static SHIPPED_PLANTS: [&(dyn Any + Send + Sync); 0] = [];

/// The generated plants a run may use under `choice`: the shipped ones
/// (each runs only for the spec's plant it was traced for, by
/// fingerprint), none under `direct`.
pub fn plants(choice: EngineChoice) -> PlantCatalog {
    match choice {
        EngineChoice::Generated => PlantCatalog(&SHIPPED_PLANTS),
        EngineChoice::Direct => PlantCatalog::DIRECT,
    }
}

/// Which plant a run of `setup` integrates under `choice`, for the
/// `plant:` line: `generated (<crate>)` or `direct`.
pub fn plant_label<const N: usize>(choice: EngineChoice, setup: &SimSetup<N>) -> String {
    let options = SimOptions {
        plants: plants(choice),
        ..SimOptions::default()
    };
    plant_text(hydrac_runtime::sim::plant_code(setup, &options))
}

/// The `plant:` text of the generated plant `found`, or of the direct one.
fn plant_text<const N: usize>(found: Option<&CompiledPlant<N>>) -> String {
    match found {
        Some(p) => format!("generated ({})", p.label),
        None => "direct".to_string(),
    }
}

/// [`plant_label`] for runs on the true plant of the spec `plant` (the
/// spec itself, or `compare --plant`'s), without a setup.
pub fn plant_label_of<const N: usize>(choice: EngineChoice, plant: &Checked) -> String {
    let found = hydrac_spec::model::model_with_capacity::<N>(plant)
        .ok()
        .and_then(|m| {
            hydrac_core::plant::exact_plant_fingerprint(
                &m,
                &hydrac_spec::controller_params::plant_structure(plant),
            )
        })
        .and_then(|fp| plants(choice).find::<N>(fp));
    plant_text(found)
}

/// The shipped crate traced for fingerprint `fp` and `variant` that this
/// binary lacks (always `None` with the feature `shipped-controllers`).
fn missing_shipped(variant: ArcVariant, fp: u64) -> Option<&'static str> {
    #[cfg(not(feature = "shipped-controllers"))]
    {
        SHIPPED_FINGERPRINTS
            .iter()
            .find(|(_, v, f)| *v == variant && *f == fp)
            .map(|(krate, _, _)| *krate)
    }
    #[cfg(feature = "shipped-controllers")]
    {
        let _ = (variant, fp);
        None
    }
}

/// The variant of a controller name (`c1`, `c2`, `coupled`), if it is one
/// of the adaptive robust law's.
pub fn variant_of(controller: &str) -> Option<ArcVariant> {
    hydrac_spec::controller_params::GENERATED_VARIANTS
        .into_iter()
        .find(|v| v.name() == controller)
}

/// The fingerprint compiled code of `variant` records for this spec (with
/// its adaptation on or off): of the model and parameters at the exact
/// joint count.
fn fingerprint_of<const N: usize>(
    checked: &Checked,
    nominal: &Model<N>,
    variant: ArcVariant,
    adaptation: bool,
) -> Option<u64> {
    let mut params = arc_params(checked, nominal, variant);
    if !adaptation {
        params.adaptation = AdaptationSettings::OFF;
    }
    exact_fingerprint(nominal, &params)
}

/// The compiled controller of `variant` traced for fingerprint `fp` (a
/// user crate's first, then the shipped ones), and its crate.
fn compiled_with<const N: usize>(
    variant: ArcVariant,
    fp: u64,
) -> Option<(Box<dyn Controller<N>>, &'static str)> {
    COMPILED
        .get()
        .into_iter()
        .flatten()
        .chain(shipped())
        .filter(|c| c.variant == variant && c.fingerprint == fp)
        .find_map(|c| c.build_at::<N>().map(|b| (b, c.label)))
}

/// The generated controller for `variant` on this spec (with its
/// adaptation on or off), and the crate it comes from, if one was traced
/// for exactly these model and parameters.
pub fn generated_controller<const N: usize>(
    checked: &Checked,
    nominal: &Model<N>,
    variant: ArcVariant,
    adaptation: bool,
) -> Option<(Box<dyn Controller<N>>, &'static str)> {
    compiled_with(
        variant,
        fingerprint_of(checked, nominal, variant, adaptation)?,
    )
}

/// What runs the controller `name` under `choice`: the compiled controller
/// and its crate, or (`Err`) the direct engine, with its `engine:` text
/// ([`direct_label`]).
fn lookup<const N: usize>(
    choice: EngineChoice,
    checked: &Checked,
    nominal: &Model<N>,
    controller: &str,
    adaptation: bool,
) -> Result<(Box<dyn Controller<N>>, &'static str), String> {
    let variant = match variant_of(controller) {
        Some(v) if choice == EngineChoice::Generated => v,
        _ => return Err(direct_label(None)),
    };
    let Some(fp) = fingerprint_of(checked, nominal, variant, adaptation) else {
        return Err(direct_label(None));
    };
    compiled_with(variant, fp).ok_or_else(|| direct_label(missing_shipped(variant, fp)))
}

/// The generated controller (and its crate) for the controller `name`
/// under `choice`, if `name` is a variant of the law and code compiled from
/// exactly this spec exists; `None` means the direct engine runs it.
pub fn generated_for<const N: usize>(
    choice: EngineChoice,
    checked: &Checked,
    nominal: &Model<N>,
    controller: &str,
    adaptation: bool,
) -> Option<(Box<dyn Controller<N>>, &'static str)> {
    lookup(choice, checked, nominal, controller, adaptation).ok()
}

/// The controller `name` (adaptation as the spec says) under `choice`: the
/// generated one where it exists, else the direct engine's; with the
/// engine that runs it, for the `engine:` line: `generated (<crate>)` or
/// `direct` ([`direct_label`]).
pub fn build_named<const N: usize>(
    choice: EngineChoice,
    name: &str,
    checked: &Checked,
    nominal: &Model<N>,
) -> Result<(Box<dyn Controller<N>>, String), UnknownController> {
    match lookup(choice, checked, nominal, name, true) {
        Ok((c, krate)) => Ok((c, format!("generated ({krate})"))),
        Err(direct) => {
            let c = hydrac_runtime::controllers::build::<N>(name, checked, nominal)?;
            Ok((c, direct))
        }
    }
}

/// A [`ControllerFactory`] that builds generated controllers where they
/// exist (under [`EngineChoice::Generated`]) and direct ones otherwise.
pub struct Engines<'a, const N: usize> {
    /// The choice on the command line.
    pub choice: EngineChoice,
    /// The direct engine (fallback, and everything under `direct`).
    pub direct: DirectControllers<'a, N>,
}

impl<'a, const N: usize> Engines<'a, N> {
    /// The factory for a spec and its nominal model.
    pub fn new(choice: EngineChoice, checked: &'a Checked, nominal: &'a Model<N>) -> Self {
        Engines {
            choice,
            direct: DirectControllers::new(checked, nominal),
        }
    }

    /// Which engine runs each contender: `(label, "generated (crate)" or
    /// "direct")`.
    pub fn engines(&self, contenders: &[Contender]) -> Vec<(&'static str, String)> {
        contenders
            .iter()
            .map(|c| {
                let e = lookup(
                    self.choice,
                    self.direct.checked,
                    self.direct.nominal,
                    c.controller,
                    c.adaptation,
                );
                (
                    c.label,
                    e.map_or_else(|direct| direct, |(_, k)| format!("generated ({k})")),
                )
            })
            .collect()
    }

    /// The same as JSON: `{label: engine}`.
    pub fn engines_json(&self, contenders: &[Contender]) -> serde_json::Value {
        serde_json::Value::Object(
            self.engines(contenders)
                .into_iter()
                .map(|(l, e)| (l.to_string(), serde_json::Value::String(e)))
                .collect(),
        )
    }

    /// One line saying which engine runs each contender.
    pub fn describe(&self, contenders: &[Contender]) -> String {
        let parts: Vec<String> = self
            .engines(contenders)
            .into_iter()
            .map(|(l, e)| format!("{l} {e}"))
            .collect();
        format!("engine: {}", parts.join(", "))
    }
}

impl<const N: usize> ControllerFactory<N> for Engines<'_, N> {
    fn build(&self, c: &Contender) -> Result<Box<dyn Controller<N>>, UnknownController> {
        match generated_for(
            self.choice,
            self.direct.checked,
            self.direct.nominal,
            c.controller,
            c.adaptation,
        ) {
            Some((ctl, _)) => Ok(ctl),
            None => self.direct.build(c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Echoes its measured positions as head commands and records what it got.
    struct Echo;

    impl<const D: usize> Controller<D> for Echo {
        fn reset(&mut self, _m: &Measurement<D>) {}
        fn step(&mut self, m: &Measurement<D>, r: &Reference<D>) -> (Command<D>, Telemetry<D>) {
            let mut u = Command::CLOSED;
            let mut t = Telemetry::ZERO;
            for k in 0..D {
                u.u_head[k] = m.q[k];
                u.u_rod[k] = r.qd[k];
                t.mode[k] = 1;
                t.theta[k] = [m.p_head[k], m.p_rod[k], r.qddd[k], m.time];
            }
            (u, t)
        }
        fn name(&self) -> &'static str {
            "echo"
        }
    }

    /// The table a binary without the shipped crates names them by is
    /// what those crates declare.
    #[cfg(feature = "shipped-controllers")]
    #[test]
    fn shipped_fingerprints_read_from_the_sources_are_the_crates() {
        let table: Vec<(&str, ArcVariant, u64)> = SHIPPED_FINGERPRINTS.to_vec();
        let crates: Vec<(&str, ArcVariant, u64)> = shipped()
            .iter()
            .map(|c| (c.label, c.variant, c.fingerprint))
            .collect();
        assert_eq!(table, crates);
    }

    #[test]
    fn the_direct_engine_says_when_a_shipped_controller_is_left_out() {
        assert_eq!(direct_label(None), "direct");
        let line = direct_label(Some("hydrac_rig4"));
        assert!(
            line.starts_with("direct (hydrac_rig4 is not compiled into this binary")
                && line.contains("shipped-controllers"),
            "{line}"
        );
        // The shipped rig4 C1's fingerprint: named only where it is missing.
        let (_, _, fp) = SHIPPED_FINGERPRINTS[3];
        let missing = missing_shipped(ArcVariant::C1Lugre, fp);
        if cfg!(feature = "shipped-controllers") {
            assert_eq!(missing, None);
        } else {
            assert_eq!(missing, Some("hydrac_rig4"));
        }
        assert_eq!(missing_shipped(ArcVariant::C2CoulombViscous, fp), None);
    }

    #[test]
    fn a_controller_runs_at_every_capacity_that_holds_it() {
        fn offered<const D: usize>() {
            let c = Compiled::new::<D>(ArcVariant::C1Lugre, 0, "t", || Box::new(Echo));
            assert!(
                c.build_at::<2>().is_some() == (D <= 2),
                "D = {D}, capacity 2"
            );
            assert!(
                c.build_at::<4>().is_some() == (D <= 4),
                "D = {D}, capacity 4"
            );
            assert!(
                c.build_at::<6>().is_some() == (D <= 6),
                "D = {D}, capacity 6"
            );
            assert!(c.build_at::<MAX_DOF>().is_some(), "D = {D}, capacity 12");
            // The capacity the commands choose for D joints always works.
            assert!((c.build)(crate::capacity(D)).is_some(), "D = {D}");
            // Not a capacity of the commands.
            assert!(c.build_at::<3>().is_none());
        }
        macro_rules! each {
            ($($d:literal)*) => { $(offered::<$d>();)* };
        }
        each!(1 2 3 4 5 6 7 8 9 10 11 12);
    }

    #[test]
    fn widened_sees_its_slots_and_closes_the_rest() {
        let c = Compiled::new::<3>(ArcVariant::C1Lugre, 0, "t", || Box::new(Echo));
        let mut w = c.build_at::<6>().expect("3 joints fit capacity 6");
        assert_eq!(w.name(), "echo");
        let m = Measurement::<6> {
            time: 0.5,
            q: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            p_head: [10.0; 6],
            p_rod: [20.0; 6],
        };
        let mut r = Reference::<6>::hold([0.0; 6]);
        r.qd = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        r.qddd = [7.0; 6];
        w.reset(&m);
        let (u, t) = w.step(&m, &r);
        assert_eq!(u.u_head, [1.0, 2.0, 3.0, 0.0, 0.0, 0.0]);
        assert_eq!(u.u_rod, [0.1, 0.2, 0.3, 0.0, 0.0, 0.0]);
        assert_eq!(t.mode, [1, 1, 1, 0, 0, 0]);
        assert_eq!(t.theta[2], [10.0, 20.0, 7.0, 0.5]);
        assert_eq!(t.theta[3], [0.0; 4]);
    }
}
