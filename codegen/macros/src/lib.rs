//! `controller!("path/to/spec.yaml")`: the hydrac controller compiler as a
//! proc-macro. It loads and checks the spec (path relative to the invoking
//! crate's `Cargo.toml`), traces the model functions and the adaptive
//! robust controllers (C1, C2, coupled valve) with hydrac-codegen, and
//! expands to the very items `hydrac generate` writes into
//! `generated/<name>/src/`: `NAME`, `DOF`, `JOINTS`, `model::*`, and the
//! modules `c1`, `c2`, `coupled` with their engine and controller types.
//!
//! ```ignore
//! mod arm {
//!     hydrac_macros::controller!("arm.yaml");
//! }
//! let mut c1 = arm::c1::controller(); // impl hydrac_core::Controller<{ arm::DOF }>
//! ```
//!
//! The invoking crate depends on `hydrac-core` and `libm` (what the code
//! calls). A spec with errors becomes a `compile_error!` carrying the
//! diagnostics (file:line:col, YAML path, help), and every file the spec
//! reads (the YAML, a URDF, a DBC) is `include_bytes!`'d, so editing it
//! rebuilds the crate.

use std::path::{Path, PathBuf};

use proc_macro2::{Span, TokenStream};
use quote::quote;

/// Expands to the generated controller code of the spec at the given path
/// (a string literal, relative to the invoking crate's manifest directory).
#[proc_macro]
pub fn controller(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    let lit = match syn::parse::<syn::LitStr>(input) {
        Ok(l) => l,
        Err(e) => return e.to_compile_error().into(),
    };
    let base = std::env::var_os("CARGO_MANIFEST_DIR").map_or_else(PathBuf::new, PathBuf::from);
    expand(&lit.value(), &base, lit.span()).into()
}

/// The expansion for `spec` (relative to `base`), errors located at `span`.
fn expand(spec: &str, base: &Path, span: Span) -> TokenStream {
    let path = base.join(spec);
    let error = |msg: String| quote::quote_spanned!(span=> compile_error!(#msg););
    let outcome = match hydrac_spec::load(&path) {
        Ok(o) => o,
        Err(e) => return error(format!("hydrac: {e}")),
    };
    // Rebuild when any file the spec reads changes.
    let spec_dir = path.parent().unwrap_or(base).to_path_buf();
    let tracked: Vec<String> = outcome
        .sources
        .files
        .iter()
        .filter_map(|(name, _)| {
            let p = Path::new(name);
            [p.to_path_buf(), base.join(p), spec_dir.join(p)]
                .into_iter()
                .find(|c| c.is_file())
        })
        .map(|p| p.canonicalize().unwrap_or(p).display().to_string())
        .collect();
    let track = quote! { #(const _: &[u8] = include_bytes!(#tracked);)* };
    let checked = match outcome.result {
        Ok(c) => c,
        Err(diags) => {
            let text = diags.render_with(&outcome.sources, false);
            let e = error(format!("hydrac: the spec {spec} is invalid:\n{text}"));
            return quote! { #track #e };
        }
    };
    let g = match hydrac_spec::controller_params::generator_input(&checked) {
        Ok(g) => g,
        Err(e) => return error(format!("hydrac: {spec}: {e}")),
    };
    let command = format!("hydrac_macros::controller!(\"{spec}\")");
    let input = hydrac_codegen::CrateInput {
        name: &g.name,
        description: g.description.as_deref(),
        command: &command,
        joints: &g.joints,
        controllers: &g.controllers,
        // Only `Cargo.toml` uses it; the macro expands to items.
        home: hydrac_codegen::krate::Home::GENERATED,
        plant: None,
    };
    match hydrac_codegen::krate::crate_tokens(&g.model, &input) {
        Ok(items) => quote! { #track #items },
        Err(e) => error(format!("hydrac: {spec}: {e}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn specs() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../spec")
    }

    #[test]
    fn a_valid_spec_expands_to_the_generated_items() {
        let out = expand("manipulators/planar2.yaml", &specs(), Span::call_site()).to_string();
        for item in [
            "pub mod model",
            "pub mod c1",
            "pub mod c2",
            "pub mod coupled",
            "pub const DOF : usize = 2",
            "include_bytes !",
        ] {
            assert!(out.contains(item), "missing `{item}`");
        }
        assert!(!out.contains("compile_error"));
    }

    #[test]
    fn an_invalid_spec_is_a_compile_error_with_the_diagnostic() {
        let out = expand(
            "tests/bad/05-unknown-top-level-key.yaml",
            &specs(),
            Span::call_site(),
        )
        .to_string();
        assert!(out.contains("compile_error"), "{out}");
        assert!(out.contains("05-unknown-top-level-key.yaml:8:1"), "{out}");
    }

    #[test]
    fn a_missing_spec_is_a_compile_error() {
        let out = expand("no/such.yaml", &specs(), Span::call_site()).to_string();
        assert!(
            out.contains("compile_error") && out.contains("no/such.yaml"),
            "{out}"
        );
    }
}
