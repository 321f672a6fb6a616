//! The vsc pipeline: a `plant!` declaration becomes a [`PlantSpec`], is checked
//! ([`check`]), sent to CasADi through the [`bridge`], comes back as instruction
//! [`tape`]s and is emitted as straight-line Rust ([`emit`]).
//!
//! `vsc-derive` is a thin wrapper around [`expand`]; a build script or a command-line
//! tool can drive the same pipeline with [`expand_spec`].
#![deny(missing_docs)]

pub mod bridge;
pub mod check;
pub mod emit;
pub mod items;
mod parse;
pub mod spec;
pub mod tape;

use proc_macro2::TokenStream;
use syn::Error;

pub use bridge::Settings;
pub use spec::PlantSpec;

use crate::items::Item;
use crate::spec::FieldName;
use crate::tape::{Diagnostic, Response};

/// Expands the tokens inside `plant! { ... }` with the settings of the environment.
pub fn expand(input: TokenStream) -> TokenStream {
    match syn::parse2::<PlantSpec>(input) {
        Ok(spec) => expand_spec(&spec, &Settings::from_env()),
        Err(error) => error.into_compile_error(),
    }
}

/// Expands a spec: the generated items, or compile errors at the spans at fault
/// together with the plant's struct, so that code using it still type-checks.
pub fn expand_spec(spec: &PlantSpec, settings: &Settings) -> TokenStream {
    match generate(spec, settings) {
        Ok(tokens) => tokens,
        Err(error) => {
            // A parameter declared twice is already an error; the stub gets each
            // parameter once so that rustc does not add "field declared twice".
            let mut stub = spec.clone();
            let mut seen = std::collections::BTreeSet::new();
            stub.parameters
                .value
                .retain(|parameter| seen.insert(parameter.name.to_string()));
            let mut tokens = emit::definition(&stub);
            tokens.extend(error.into_compile_error());
            tokens
        }
    }
}

/// Parses the tokens of a declaration.
///
/// # Errors
///
/// A syntax error at its span.
pub fn parse(input: TokenStream) -> syn::Result<PlantSpec> {
    syn::parse2(input)
}

/// Runs the whole pipeline on `spec`.
///
/// # Errors
///
/// As [`derive`].
pub fn generate(spec: &PlantSpec, settings: &Settings) -> syn::Result<TokenStream> {
    let programs = derive(spec, settings)?;
    Ok(emit::plant(spec, &programs))
}

/// Checks `spec` and derives every item it gets as a straight-line program.
///
/// # Errors
///
/// Everything [`check::check`] finds, the bridge's failures (at the struct's name),
/// and the model checks CasADi's evaluation finds (at the field or entry at fault).
pub fn derive(
    spec: &PlantSpec,
    settings: &Settings,
) -> syn::Result<Vec<(&'static Item, tape::Program)>> {
    check::check(spec)?;
    let items: Vec<&Item> = items::for_plant(spec.tangent.is_some()).collect();
    let request = bridge::request(spec, &items);
    let response =
        bridge::derive(&request, settings).map_err(|e| Error::new(spec.name.span(), e))?;
    diagnostics(spec, &response.diagnostics)?;
    programs(spec, &items, &response)
}

/// The model checks' findings as errors at the fields and entries at fault.
fn diagnostics(spec: &PlantSpec, diagnostics: &[Diagnostic]) -> syn::Result<()> {
    let mut errors: Option<Error> = None;
    for diagnostic in diagnostics {
        let field = FieldName::from_name(&diagnostic.field);
        let origin = match (field, diagnostic.entry.as_deref()) {
            (Some(FieldName::Inertia), Some(&[i, j])) => spec
                .inertia
                .value
                .get(i)
                .and_then(|row| row.get(j))
                .map(|e| e.origin.clone()),
            (Some(field), Some(&[i])) => spec.entries(field).get(i).map(|e| e.origin.clone()),
            _ => None,
        }
        .or_else(|| field.map(|f| spec.origin(f)))
        .filter(|origin| !origin.is_empty());
        let error = match origin {
            Some(origin) => Error::new_spanned(origin, &diagnostic.message),
            None => Error::new(spec.name.span(), &diagnostic.message),
        };
        match &mut errors {
            Some(first) => first.combine(error),
            None => errors = Some(error),
        }
    }
    errors.map_or(Ok(()), Err)
}

/// Pairs each item with its decoded tape, checking the tape is the one asked for.
fn programs<'a>(
    spec: &PlantSpec,
    items: &[&'a Item],
    response: &Response,
) -> syn::Result<Vec<(&'a Item, tape::Program)>> {
    let fail = |message: String| Error::new(spec.name.span(), message);
    if response.functions.len() != items.len() {
        return Err(fail(format!(
            "the CasADi bridge returned {} functions for {} requested; this is a bug in vsc",
            response.functions.len(),
            items.len()
        )));
    }
    items
        .iter()
        .zip(&response.functions)
        .map(|(item, tape)| {
            let groups: Vec<&str> = tape.inputs.iter().map(|i| i.group.as_str()).collect();
            let expected: Vec<&str> = item.inputs.iter().map(|i| i.group()).collect();
            if tape.name != item.name || groups != expected {
                return Err(fail(format!(
                    "the CasADi bridge returned `{}({})` where `{}({})` was requested; this is a bug in vsc",
                    tape.name,
                    groups.join(", "),
                    item.name,
                    expected.join(", ")
                )));
            }
            let program = tape.program().map_err(|e| fail(e.to_string()))?;
            Ok((*item, program))
        })
        .collect()
}
