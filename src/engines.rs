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

use hydrac_codegen::controller_fns::fingerprint;
use hydrac_core::arc::ArcVariant;
use hydrac_core::arc::adaptation::AdaptationSettings;
use hydrac_core::{Controller, Model};
use hydrac_runtime::compare::{Contender, ControllerFactory, DirectEngine};
use hydrac_runtime::controllers::UnknownController;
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

/// One generated controller the CLI links.
struct Shipped {
    krate: &'static str,
    variant: ArcVariant,
    fingerprint: u64,
    /// Builds `Box<dyn Controller<DOF>>`, boxed as `Any` so a caller generic
    /// over `N` can take it when `N == DOF`.
    build: fn() -> Box<dyn Any>,
}

/// A controller compiled into a user's crate (by
/// `hydrac_macros::controller!`), offered to the CLI by [`crate::main_with`].
pub struct Compiled {
    label: &'static str,
    variant: ArcVariant,
    fingerprint: u64,
    build: Box<dyn Fn() -> Box<dyn Any> + Send + Sync>,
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
            build: Box::new(move || Box::new(build()) as Box<dyn Any>),
        }
    }
}

static COMPILED: OnceLock<Vec<Compiled>> = OnceLock::new();

/// Offers `compiled` controllers besides the shipped ones (the first call
/// wins; the CLI calls it once at start).
pub fn register(compiled: Vec<Compiled>) {
    let _ = COMPILED.set(compiled);
}

macro_rules! shipped {
    ($krate:ident, $n:literal) => {
        [
            Shipped {
                krate: stringify!($krate),
                variant: ArcVariant::C1Lugre,
                fingerprint: $krate::c1::FINGERPRINT,
                build: || Box::new(Box::new($krate::c1::controller()) as Box<dyn Controller<$n>>),
            },
            Shipped {
                krate: stringify!($krate),
                variant: ArcVariant::C2CoulombViscous,
                fingerprint: $krate::c2::FINGERPRINT,
                build: || Box::new(Box::new($krate::c2::controller()) as Box<dyn Controller<$n>>),
            },
            Shipped {
                krate: stringify!($krate),
                variant: ArcVariant::CoupledValve,
                fingerprint: $krate::coupled::FINGERPRINT,
                build: || {
                    Box::new(Box::new($krate::coupled::controller()) as Box<dyn Controller<$n>>)
                },
            },
        ]
    };
}

fn shipped() -> impl Iterator<Item = Shipped> {
    shipped!(hydrac_planar2, 2)
        .into_iter()
        .chain(shipped!(hydrac_rig4, 4))
        .chain(shipped!(hydrac_subsea6, 6))
}

/// The variant of a controller name (`c1`, `c2`, `coupled`), if it is one
/// of the adaptive robust law's.
pub fn variant_of(controller: &str) -> Option<ArcVariant> {
    hydrac_spec::controller_params::GENERATED_VARIANTS
        .into_iter()
        .find(|v| v.name() == controller)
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
    let mut params = arc_params(checked, nominal, variant);
    if !adaptation {
        params.adaptation = AdaptationSettings::OFF;
    }
    let fp = fingerprint(nominal, &params);
    let take = |b: Box<dyn Any>| b.downcast::<Box<dyn Controller<N>>>().ok().map(|b| *b);
    COMPILED
        .get()
        .into_iter()
        .flatten()
        .filter(|c| c.variant == variant && c.fingerprint == fp)
        .find_map(|c| take((c.build)()).map(|b| (b, c.label)))
        .or_else(|| {
            shipped()
                .filter(|s| s.variant == variant && s.fingerprint == fp)
                .find_map(|s| take((s.build)()).map(|b| (b, s.krate)))
        })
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
    if choice == EngineChoice::Direct {
        return None;
    }
    generated_controller(checked, nominal, variant_of(controller)?, adaptation)
}

/// The controller `name` (adaptation as the spec says) under `choice`: the
/// generated one where it exists (announced by an `engine:` line on
/// stderr), else the direct engine's.
pub fn build_named<const N: usize>(
    choice: EngineChoice,
    name: &str,
    checked: &Checked,
    nominal: &Model<N>,
) -> Result<Box<dyn Controller<N>>, UnknownController> {
    if let Some((c, krate)) = generated_for(choice, checked, nominal, name, true) {
        eprintln!("engine: generated ({krate})");
        return Ok(c);
    }
    hydrac_runtime::controllers::build::<N>(name, checked, nominal)
}

/// A [`ControllerFactory`] that builds generated controllers where they
/// exist (under [`EngineChoice::Generated`]) and direct ones otherwise.
pub struct Engines<'a, const N: usize> {
    /// The choice on the command line.
    pub choice: EngineChoice,
    /// The direct engine (fallback, and everything under `direct`).
    pub direct: DirectEngine<'a, N>,
}

impl<'a, const N: usize> Engines<'a, N> {
    /// The factory for a spec and its nominal model.
    pub fn new(choice: EngineChoice, checked: &'a Checked, nominal: &'a Model<N>) -> Self {
        Engines {
            choice,
            direct: DirectEngine::new(checked, nominal),
        }
    }

    /// Which engine runs each contender: `(label, "generated (crate)" or
    /// "direct")`.
    pub fn engines(&self, contenders: &[Contender]) -> Vec<(&'static str, String)> {
        contenders
            .iter()
            .map(|c| {
                let e = generated_for(
                    self.choice,
                    self.direct.checked,
                    self.direct.nominal,
                    c.controller,
                    c.adaptation,
                );
                (
                    c.label,
                    e.map_or("direct".to_string(), |(_, k)| format!("generated ({k})")),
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
