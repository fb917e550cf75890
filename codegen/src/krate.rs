//! A whole generated crate for one spec: `Cargo.toml`, `src/lib.rs` and
//! `src/model.rs`, as strings (this crate writes no files).

use core::fmt;

use hydrac_core::{MAX_DOF, Model};
use quote::quote;

use hydrac_core::arc::ArcParams;

use crate::controller_emit::{controller_module, variant_names};
use crate::controller_fns::{
    ControllerStats, TracedController, controller_stats, trace_controller,
};
use crate::emit::{StageMarkers, format_file, function_item, stage_comments, stage_texts, wrap};
use crate::model_fns::{self, FunctionStats, ModelFunction, TracedFunction};
use crate::plant_fns::{TracedPlant, plant_module, trace_plant};
use hydrac_core::plant::PlantStructure;

/// What the generator needs to know besides the model.
#[derive(Clone, Debug, PartialEq)]
pub struct CrateInput<'a, const M: usize = MAX_DOF> {
    /// The spec's `name` (letters, digits, `_`, `-`): names the crate
    /// `hydrac-<name>`.
    pub name: &'a str,
    /// The spec's free-text description, if any.
    pub description: Option<&'a str>,
    /// The command that regenerates the crate, for the `@generated` header
    /// and the stale-crate message (e.g. `hydrac generate spec/manipulators/rig4.yaml`).
    pub command: &'a str,
    /// Joint names in model order.
    pub joints: &'a [String],
    /// The controllers to generate, one per variant, with the parameters
    /// the spec gives them (`hydrac_spec::controller_params::arc_params`).
    pub controllers: &'a [ArcParams<M>],
    /// Where the crate is written, for its `Cargo.toml` (unused by
    /// [`crate_tokens`]).
    pub home: Home<'a>,
    /// The simulated plant's structure, when a plant is generated
    /// (`src/plant.rs`; not by [`crate_tokens`]): `None` for a
    /// dynamics-only spec.
    pub plant: Option<PlantStructure>,
}

/// Where a generated crate lives, so it builds there: how its
/// `Cargo.toml` finds hydrac-core (which is not published) and whose
/// profiles apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Home<'a> {
    /// A member of hydrac's workspace with hydrac-core at `core`, relative
    /// to the crate ([`Home::GENERATED`]); the workspace root's profiles
    /// apply.
    Workspace {
        /// Path of hydrac-core's directory, relative to the crate's.
        core: &'a str,
    },
    /// Anywhere else, with hydrac-core at `core` (a hydrac checkout's
    /// `core/`, absolute); the crate carries the profile a build of its
    /// long straight-line functions needs (no debug info: rustc's stack
    /// overflows emitting it for large specs).
    Standalone {
        /// Path of hydrac-core's directory.
        core: &'a str,
    },
}

impl Home<'_> {
    /// `generated/<name>/` in hydrac's workspace.
    pub const GENERATED: Home<'static> = Home::Workspace { core: "../../core" };
}

/// One file of a generated crate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct GeneratedFile {
    /// Path relative to the crate directory, `/`-separated.
    pub path: &'static str,
    /// The file's text.
    pub contents: String,
}

/// A generated crate.
#[derive(Clone, Debug, PartialEq)]
pub struct GeneratedCrate {
    /// The Cargo package name (`hydrac-<name>`).
    pub package: String,
    /// The files, in a fixed order.
    pub files: Vec<GeneratedFile>,
    /// The traced model functions, as emitted.
    pub functions: Vec<TracedFunction>,
    /// The traced controllers, as emitted.
    pub controllers: Vec<TracedController>,
    /// The traced plant, if one was generated.
    pub plant: Option<TracedPlant>,
}

impl GeneratedCrate {
    /// The file at `path`, if generated.
    pub fn file(&self, path: &str) -> Option<&str> {
        self.files
            .iter()
            .find(|f| f.path == path)
            .map(|f| f.contents.as_str())
    }
}

/// Why no crate could be generated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GenerateError {
    /// The model has no joints or more than [`MAX_DOF`].
    UnsupportedDof(usize),
    /// Two controllers of the same variant were requested.
    DuplicateVariant(&'static str),
    /// The joint name list does not match the model.
    JointNames {
        /// Joints in the model.
        dof: usize,
        /// Names given.
        names: usize,
    },
}

impl fmt::Display for GenerateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GenerateError::UnsupportedDof(n) => {
                write!(f, "cannot generate code for {n} joints (1 to {MAX_DOF})")
            }
            GenerateError::DuplicateVariant(v) => {
                write!(f, "controller `{v}` requested twice")
            }
            GenerateError::JointNames { dof, names } => {
                write!(f, "{names} joint names for a model of {dof} joints")
            }
        }
    }
}

impl std::error::Error for GenerateError {}

/// Calls `$f::<N, M>(&exact, $arg)` with `N` = the model's `dof()` and
/// `exact` the model copied into capacity `N`.
macro_rules! with_exact_dof {
    ($model:expr, $f:ident, $arg:expr, $($n:literal)*) => {{
        let m = $model;
        match m.dof() {
            $($n => match m.to_capacity::<$n>() {
                Some(exact) => Ok($f::<$n, M>(&exact, $arg)),
                None => Err(GenerateError::UnsupportedDof(m.dof())),
            },)*
            n => Err(GenerateError::UnsupportedDof(n)),
        }
    }};
}

/// Traces every model function of `model` (any capacity; the code uses the
/// exact number of joints).
pub fn trace_all<const M: usize>(model: &Model<M>) -> Result<Vec<TracedFunction>, GenerateError> {
    fn go<const N: usize, const M: usize>(m: &Model<N>, (): ()) -> Vec<TracedFunction> {
        ModelFunction::ALL
            .iter()
            .map(|&f| model_fns::trace(m, f))
            .collect()
    }
    with_exact_dof!(model, go, (), 1 2 3 4 5 6 7 8 9 10 11 12)
}

/// Operation counts of every model function at each optimizer stage.
pub fn stats_all<const M: usize>(model: &Model<M>) -> Result<Vec<FunctionStats>, GenerateError> {
    fn go<const N: usize, const M: usize>(m: &Model<N>, (): ()) -> Vec<FunctionStats> {
        ModelFunction::ALL
            .iter()
            .map(|&f| model_fns::stats(m, f))
            .collect()
    }
    with_exact_dof!(model, go, (), 1 2 3 4 5 6 7 8 9 10 11 12)
}

/// Traces every requested controller of `model` (any capacity; the code
/// uses the exact number of joints).
pub fn trace_controllers<const M: usize>(
    model: &Model<M>,
    controllers: &[ArcParams<M>],
) -> Result<Vec<TracedController>, GenerateError> {
    fn go<const N: usize, const M: usize>(
        m: &Model<N>,
        controllers: &[ArcParams<M>],
    ) -> Vec<TracedController> {
        controllers
            .iter()
            .filter_map(|p| p.to_capacity::<N>())
            .map(|p| trace_controller(m, &p))
            .collect()
    }
    with_exact_dof!(model, go, controllers, 1 2 3 4 5 6 7 8 9 10 11 12)
}

/// Operation counts of every requested controller's functions at each
/// optimizer stage.
pub fn controller_stats_all<const M: usize>(
    model: &Model<M>,
    controllers: &[ArcParams<M>],
) -> Result<Vec<ControllerStats>, GenerateError> {
    fn go<const N: usize, const M: usize>(
        m: &Model<N>,
        controllers: &[ArcParams<M>],
    ) -> Vec<ControllerStats> {
        controllers
            .iter()
            .filter_map(|p| p.to_capacity::<N>())
            .flat_map(|p| controller_stats(m, &p))
            .collect()
    }
    with_exact_dof!(model, go, controllers, 1 2 3 4 5 6 7 8 9 10 11 12)
}

/// Traces the simulated plant of `model` (any capacity; the code uses the
/// exact number of joints) with `structure`.
pub fn trace_plant_all<const M: usize>(
    model: &Model<M>,
    structure: &PlantStructure,
) -> Result<TracedPlant, GenerateError> {
    fn go<const N: usize, const M: usize>(m: &Model<N>, s: &PlantStructure) -> TracedPlant {
        trace_plant(m, s)
    }
    with_exact_dof!(model, go, structure, 1 2 3 4 5 6 7 8 9 10 11 12)
}

/// The `@generated` header of every file, as `#`-comment (TOML) or
/// `//`-comment (Rust) lines.
/// The generated-file banner, one line per `comment` marker (`#`, `//`).
pub(crate) fn header(command: &str, comment: &str) -> String {
    format!(
        "{comment} @generated by `{command}`.\n\
         {comment} Do not edit: change the spec or hydrac-codegen and run that command again.\n"
    )
}

/// The traced model functions and controllers of a crate, after checking
/// `input` against `model`: what [`generate_crate`] formats into files and
/// [`crate_tokens`] expands to.
fn trace_crate<const M: usize>(
    model: &Model<M>,
    input: &CrateInput<'_, M>,
) -> Result<(Vec<TracedFunction>, Vec<TracedController>), GenerateError> {
    if input.joints.len() != model.dof() {
        return Err(GenerateError::JointNames {
            dof: model.dof(),
            names: input.joints.len(),
        });
    }
    for (k, c) in input.controllers.iter().enumerate() {
        if input.controllers[..k]
            .iter()
            .any(|d| d.variant == c.variant)
        {
            return Err(GenerateError::DuplicateVariant(c.variant.name()));
        }
    }
    Ok((
        trace_all(model)?,
        trace_controllers(model, input.controllers)?,
    ))
}

/// Generates the crate `generated/<name>/` for `model`.
pub fn generate_crate<const M: usize>(
    model: &Model<M>,
    input: &CrateInput<'_, M>,
) -> Result<GeneratedCrate, GenerateError> {
    let (functions, controllers) = trace_crate(model, input)?;
    let plant = match &input.plant {
        Some(s) => Some(trace_plant_all(model, s)?),
        None => None,
    };
    let package = format!(
        "hydrac-{}",
        input.name.to_ascii_lowercase().replace('_', "-")
    );
    let mut files = vec![
        GeneratedFile {
            path: "Cargo.toml",
            contents: cargo_toml(&package, input),
        },
        GeneratedFile {
            path: "src/lib.rs",
            contents: lib_rs(input),
        },
        GeneratedFile {
            path: "src/model.rs",
            contents: model_rs(input, &functions),
        },
    ];
    if let Some(p) = &plant {
        files.push(GeneratedFile {
            path: "src/plant.rs",
            contents: plant_rs(input, p),
        });
    }
    for c in &controllers {
        let path = match variant_names(c.variant).0 {
            "c1" => "src/c1.rs",
            "c2" => "src/c2.rs",
            _ => "src/coupled.rs",
        };
        files.push(GeneratedFile {
            path,
            contents: controller_rs(input, c),
        });
    }
    Ok(GeneratedCrate {
        package,
        files,
        functions,
        controllers,
        plant,
    })
}

fn plant_rs<const M: usize>(input: &CrateInput<'_, M>, p: &TracedPlant) -> String {
    let mut s = header(input.command, "//");
    s.push('\n');
    s.push_str(&spaced(&format_file(plant_module(p, input.name))));
    s
}

fn controller_rs<const M: usize>(input: &CrateInput<'_, M>, c: &TracedController) -> String {
    let mut s = header(input.command, "//");
    s.push('\n');
    let module = format_file(controller_module(c, input.name, StageMarkers::Comments));
    s.push_str(&spaced(&stage_comments(
        &module,
        &stage_texts(&c.step().graph),
    )));
    s
}

fn cargo_toml<const M: usize>(package: &str, input: &CrateInput<'_, M>) -> String {
    // No `workspace = true` keys, so the crate builds where it is written:
    // inside hydrac's workspace (as a member) or outside it.
    let (core, profile) = match input.home {
        Home::Workspace { core } => (core, String::new()),
        Home::Standalone { core } => (
            core,
            format!(
                "\n\
                 # Built on its own. As a dependency, put the same in the root Cargo.toml\n\
                 # as `[profile.dev.package.{package}]`: full debug info for the long\n\
                 # straight-line functions overflows rustc's stack (and is of no use).\n\
                 [profile.dev]\n\
                 debug = false\n"
            ),
        ),
    };
    format!(
        "{header}\n\
         [package]\n\
         name = \"{package}\"\n\
         description = \"Generated controllers and model functions of the manipulator `{name}` (hydrac)\"\n\
         edition = \"2024\"\n\
         version = \"{version}\"\n\
         license = \"{license}\"\n\
         rust-version = \"{rust}\"\n\
         publish = false\n\
         \n\
         [dependencies]\n\
         hydrac-core = {{ path = {core} }}\n\
         libm = \"0.2\"\n\
         {profile}",
        header = header(input.command, "#"),
        name = input.name,
        version = env!("CARGO_PKG_VERSION"),
        license = env!("CARGO_PKG_LICENSE"),
        rust = env!("CARGO_PKG_RUST_VERSION"),
        core = toml_string(core),
    )
}

/// `s` as a TOML basic string (quotes, backslashes and controls escaped).
pub(crate) fn toml_string(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() => out.push_str(&format!("\\u{:04X}", u32::from(c))),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn lib_rs<const M: usize>(input: &CrateInput<'_, M>) -> String {
    let mut s = header(input.command, "//");
    s.push('\n');
    let mut about = format!("Generated code for the manipulator `{}`", input.name);
    match input.description {
        Some(d) if !d.trim().is_empty() => {
            about.push_str(": ");
            about.push_str(d.trim());
        }
        _ => about.push('.'),
    }
    for line in wrap(&about, 96) {
        s.push_str(&format!("//! {line}\n"));
    }
    s.push_str(
        "//!
//! Straight-line `f64` code traced from hydrac-core's generic equations by
//! hydrac-codegen (constants folded, common subexpressions shared, dead code
//! removed): `no_std`, no allocation, no `unsafe`, no operation that can
//! panic. The direct engine (hydrac-core over `f64`) computes the same
//! numbers to rounding; the workspace's differential tests check it.
//!
//! - [`model`]: RNEA, Slotine–Li, `M(q)`, `G(q)`, `x(q)` and `J_h(q)` for
//!   exactly [`DOF`] joints, in the order of [`JOINTS`].
",
    );
    if input.plant.is_some() {
        s.push_str(
            "//! - [`plant`]: the simulated plant (`evaluate_into`, `rates_into`) and its
//!   integrator's frozen Jacobian (`frozen_jacobian_into`), every parameter a sweep
//!   varies an input.
",
        );
    }
    for c in input.controllers {
        let (module, _, ty) = variant_names(c.variant);
        s.push_str(&format!(
            "//! - [`{module}`]: the controller [`{ty}`] (`hydrac_core::Controller<{}>`), its `init` and `step`.\n",
            input.joints.len()
        ));
    }
    s.push_str(
        "#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// Straight-line generated code: the model's exact f64 values are literals
// (an angle of 90° is π/2 to the last bit, not an approximation of it), and
// a function is as long as its unrolled equations. prettyplease formats it,
// not rustfmt.
#[allow(clippy::approx_constant, clippy::too_many_lines)]
#[rustfmt::skip]
pub mod model;
",
    );
    if input.plant.is_some() {
        s.push_str(
            "#[allow(clippy::approx_constant, clippy::too_many_lines, clippy::excessive_precision)]
#[rustfmt::skip]
pub mod plant;
",
        );
    }
    for c in input.controllers {
        let (module, _, _) = variant_names(c.variant);
        s.push_str(&format!(
            "#[allow(clippy::approx_constant, clippy::too_many_lines, clippy::excessive_precision)]\n\
             #[rustfmt::skip]\n\
             pub mod {module};\n"
        ));
    }
    // rustfmt's order: modules alphabetically (c1, c2, coupled, model).
    s.push('\n');
    for c in input.controllers {
        let (module, engine, ty) = variant_names(c.variant);
        s.push_str(&format!("pub use {module}::{{{ty}, {engine}}};\n"));
    }
    s.push_str(
        "pub use model::{cylinder_jacobians, cylinder_lengths, gravity, mass_matrix, passivity_rnea, rnea};\n\n",
    );
    s.push_str(&format!(
        "/// The spec's name.\npub const NAME: &str = \"{}\";\n\n",
        input.name
    ));
    s.push_str(&format!(
        "/// Number of joints: the length of every array argument and result.\n\
         pub const DOF: usize = {};\n\n",
        input.joints.len()
    ));
    s.push_str("/// Joint names, in the order of every array.\n");
    let names: Vec<String> = input.joints.iter().map(|j| format!("\"{j}\"")).collect();
    let one_line = format!(
        "pub const JOINTS: [&str; {}] = [{}];",
        names.len(),
        names.join(", ")
    );
    if one_line.chars().count() <= 100 {
        s.push_str(&one_line);
        s.push('\n');
    } else {
        s.push_str(&format!("pub const JOINTS: [&str; {}] = [\n", names.len()));
        for n in &names {
            s.push_str(&format!("    {n},\n"));
        }
        s.push_str("];\n");
    }
    s
}

fn model_tokens<const M: usize>(
    input: &CrateInput<'_, M>,
    functions: &[TracedFunction],
) -> proc_macro2::TokenStream {
    let doc = format!(
        "Model functions of `{}`: rigid-body dynamics and cylinder kinematics, traced from \
         hydrac-core for exactly {} joints.",
        input.name,
        input.joints.len()
    );
    let docs = wrap(&doc, 96).into_iter().map(|l| {
        let l = format!(" {l}");
        quote!(#![doc = #l])
    });
    let items = functions.iter().map(|f| function_item(f, input.name));
    quote! {
        #(#docs)*
        #(#items)*
    }
}

fn model_rs<const M: usize>(input: &CrateInput<'_, M>, functions: &[TracedFunction]) -> String {
    let mut s = header(input.command, "//");
    s.push('\n');
    s.push_str(&spaced(&format_file(model_tokens(input, functions))));
    s
}

/// The same code as [`generate_crate`]'s `src/` files as one token stream of
/// items, for `hydrac_macros::controller!`: `NAME`, `DOF`, `JOINTS`, the
/// module `model` and one module per controller (`c1`, `c2`, `coupled`)
/// with their re-exports. The expanding crate needs `hydrac-core` and
/// `libm` as dependencies.
pub fn crate_tokens<const M: usize>(
    model: &Model<M>,
    input: &CrateInput<'_, M>,
) -> Result<proc_macro2::TokenStream, GenerateError> {
    // Traced only: formatting the files (syn + prettyplease over every
    // function) is for `hydrac generate`, and was most of the macro's time.
    let (functions, controllers) = trace_crate(model, input)?;
    let model_items = model_tokens(input, &functions);
    let modules = controllers.iter().map(|c| {
        let (module, engine, ty) = variant_names(c.variant);
        let (module, engine, ty) = (
            quote::format_ident!("{module}"),
            quote::format_ident!("{engine}"),
            quote::format_ident!("{ty}"),
        );
        let body = controller_module(c, input.name, StageMarkers::Omit);
        quote! {
            #[allow(clippy::approx_constant, clippy::too_many_lines, clippy::excessive_precision)]
            pub mod #module { #body }
            pub use #module::{#ty, #engine};
        }
    });
    let name = input.name;
    let dof = proc_macro2::Literal::usize_unsuffixed(input.joints.len());
    let joints = input.joints.iter();
    Ok(quote! {
        /// The spec's name.
        pub const NAME: &str = #name;
        /// Number of joints: the length of every array argument and result.
        pub const DOF: usize = #dof;
        /// Joint names, in the order of every array.
        pub const JOINTS: [&str; #dof] = [#(#joints),*];
        #[allow(clippy::approx_constant, clippy::too_many_lines, clippy::excessive_precision)]
        pub mod model { #model_items }
        pub use model::{cylinder_jacobians, cylinder_lengths, gravity, mass_matrix, passivity_rnea, rnea};
        #(#modules)*
    })
}

/// prettyplease's output with a blank line between top-level items (after
/// the module docs and after each closing brace at column 0).
fn spaced(code: &str) -> String {
    let mut out = String::with_capacity(code.len() + 64);
    let mut prev: Option<&str> = None;
    for line in code.lines() {
        if let Some(p) = prev {
            let item_start = !line.starts_with(' ') && !line.starts_with("//!") && !line.is_empty();
            let item_end = !p.starts_with(' ')
                && !p.starts_with("//")
                && (p.ends_with('}') || p.ends_with(';'));
            let uses = p.starts_with("use ") && line.starts_with("use ");
            if item_start && !uses && (item_end || p.starts_with("//!")) {
                out.push('\n');
            }
        }
        out.push_str(line);
        out.push('\n');
        prev = Some(line);
    }
    out
}
