//! The vsc pipeline: a `plant!` declaration becomes a [`PlantSpec`], is checked
//! ([`check`](fn@check)), sent to CasADi through the bridge (docs/BRIDGE.md), comes back as
//! instruction tapes decoded into [`Program`]s, and is emitted as straight-line Rust
//! ([`emit`](fn@emit)).
//!
//! `vsc-derive` is a thin wrapper around [`expand`]; a build script or a command-line
//! tool can drive the same pipeline with [`parse`](fn@parse), [`generate`] (or [`expand_spec`],
//! which also emits the struct after an error) and [`Settings`]. [`derive`](fn@derive) and
//! [`emit`](fn@emit) are the two halves of [`generate`], for tools that report on the derived
//! programs (`vsc-expand --stats`, the scaling study). The declaration's syntax tree is
//! [`spec`]; everything else is internal.
#![deny(missing_docs)]

pub(crate) mod bridge;
mod cache;
#[cfg(feature = "bench")]
pub mod chain;
pub(crate) mod check;
pub(crate) mod emit;
mod errors;
mod expansion;
pub(crate) mod functions;
pub(crate) mod items;
mod parse;
pub mod spec;
mod stack;
pub(crate) mod tape;
mod urdf;

use proc_macro2::TokenStream;
use syn::Error;

pub use bridge::{DEFAULT_MAX_OPERATIONS, Settings, VARIABLES};
pub use items::Item;
pub use spec::PlantSpec;
pub use stack::MAX_TOKENS;
pub use tape::Program;

use crate::bridge::{Diagnostic, Response};
use crate::errors::Errors;

use crate::spec::FieldName;

/// What `plant!` expands to.
pub enum Expansion {
    /// Tokens: compile errors at their spans, or the code of a declaration that is
    /// not cached.
    Tokens(TokenStream),
    /// Rust source text for rustc to lex: the code of a declaration from the
    /// expansion cache, or just stored in it. rustc lexes it in one call, where
    /// tokens would cross the proc-macro bridge one by one (`proc_macro2`'s `FromStr`
    /// lexes twice, the first time to check, so the macro calls rustc's own).
    Source(String),
}

impl std::fmt::Display for Expansion {
    /// The expansion as Rust source.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Expansion::Tokens(tokens) => write!(f, "{tokens}"),
            Expansion::Source(source) => f.write_str(source),
        }
    }
}

/// Expands the tokens inside `plant! { ... }` with the settings of the environment.
pub fn expand(input: TokenStream) -> Expansion {
    expand_with(input, &Settings::from_env())
}

/// Expands the tokens inside `plant! { ... }` with `settings`, from the expansion
/// cache (`<cache_dir>/expansions`) when this declaration expanded before without
/// errors.
pub fn expand_with(input: TokenStream, settings: &Settings) -> Expansion {
    let survey = stack::survey(&input);
    let key = if survey.invisible_group {
        None
    } else {
        expansion::key(&input.to_string(), settings)
    };
    let tracked = tracked_environment();
    if let Some(source) = key
        .as_deref()
        .and_then(|key| expansion::load(key, settings))
    {
        return Expansion::Source(format!("{source}\n{tracked}"));
    }
    let output = stack::with_room(survey.count, || {
        let spec = match parse_counted(input, survey.count) {
            Ok(spec) => spec,
            Err(error) => return Expansion::Tokens(error.into_compile_error()),
        };
        match (generate(&spec, settings), &key) {
            (Ok(tokens), Some(key)) => {
                Expansion::Source(expansion::store(key, &spec, &tokens, settings))
            }
            (Ok(tokens), None) => Expansion::Tokens(tokens),
            (Err(error), _) => Expansion::Tokens(with_stub(&spec, error)),
        }
    });
    match output {
        Expansion::Tokens(mut tokens) => {
            tokens.extend(tracked);
            Expansion::Tokens(tokens)
        }
        Expansion::Source(source) => Expansion::Source(format!("{source}\n{tracked}")),
    }
}

/// `const _: () = { let _ = option_env!("VSC_PYTHON"); ... };` for every variable
/// vsc reads: rustc records the variables an `option_env!` reads in the crate's
/// dep-info, so cargo recompiles the crate, and so re-runs the macro, when one of them
/// changes (a proc-macro cannot declare that itself on stable Rust).
fn tracked_environment() -> TokenStream {
    let variables = bridge::VARIABLES;
    quote::quote! {
        const _: () = {
            #(let _ = ::core::option_env!(#variables);)*
        };
    }
}

/// Expands a spec: the generated items, or compile errors at the spans at fault
/// together with the plant's struct, so that code using it still type-checks.
pub fn expand_spec(spec: &PlantSpec, settings: &Settings) -> TokenStream {
    stack::with_room(stack::node_count(spec), || expand_checked(spec, settings))
}

/// [`expand_spec`] on a stack with room for `spec`.
fn expand_checked(spec: &PlantSpec, settings: &Settings) -> TokenStream {
    generate(spec, settings).unwrap_or_else(|error| with_stub(spec, error))
}

/// The compile errors of `error` at the spans at fault, together with the plant's
/// struct, so that code using it still type-checks.
fn with_stub(spec: &PlantSpec, error: Error) -> TokenStream {
    // A parameter declared twice is already an error; the stub gets each parameter
    // once so that rustc does not add "field declared twice".
    let mut stub = spec.clone();
    let mut seen = std::collections::BTreeSet::new();
    stub.parameters
        .value
        .retain(|parameter| seen.insert(parameter.name.to_string()));
    let mut tokens = emit::definition(&stub);
    tokens.extend(error.into_compile_error());
    tokens
}

/// Parses the tokens of a declaration.
///
/// # Errors
///
/// A syntax error at its span, or a declaration of more than [`MAX_TOKENS`] tokens.
pub fn parse(input: TokenStream) -> syn::Result<PlantSpec> {
    let size = stack::survey(&input).count;
    parse_counted(input, size)
}

/// [`parse`](fn@parse) of `input`, which has `size` tokens.
fn parse_counted(input: TokenStream, size: usize) -> syn::Result<PlantSpec> {
    if size > MAX_TOKENS {
        return Err(Error::new(
            input
                .into_iter()
                .next()
                .map_or_else(proc_macro2::Span::call_site, |t| t.span()),
            format!(
                "this declaration has {size} tokens, more than the {MAX_TOKENS} a `plant!` may have; \
                 split the plant, or move large subexpressions into `definitions` used more than once"
            ),
        ));
    }
    stack::with_room(size, || syn::parse2(input))
}

/// Runs the whole pipeline on `spec`.
///
/// # Errors
///
/// As [`derive`](fn@derive).
pub fn generate(spec: &PlantSpec, settings: &Settings) -> syn::Result<TokenStream> {
    stack::with_room(stack::node_count(spec), || {
        let programs = derive(spec, settings)?;
        Ok(emit::plant(&spec.inlined(), &programs))
    })
}

/// Checks the declaration itself (names, shapes, which fields may use velocities),
/// before anything is derived.
///
/// # Errors
///
/// Every problem, each at its span.
pub fn check(spec: &PlantSpec) -> syn::Result<()> {
    stack::with_room(stack::node_count(spec), || check::check(spec))
}

/// The names of the items a plant gets (its methods, which are also the CasADi
/// functions), in the order they are derived and emitted; with `tangent`, the
/// transformed model's and the laws on it too.
pub fn item_names(tangent: bool) -> impl Iterator<Item = &'static str> {
    items::for_plant(tangent).map(|item| item.name)
}

/// The plant's Rust from its derived programs: the second half of [`generate`].
pub fn emit(spec: &PlantSpec, programs: &[(&Item, Program)]) -> TokenStream {
    stack::with_room(stack::node_count(spec), || {
        emit::plant(&spec.inlined(), programs)
    })
}

/// The length of the formatted source of one generated method, for size reports.
pub fn method_source_len(spec: &PlantSpec, item: &Item, program: &Program) -> usize {
    emit::method_source_len(spec, item, program)
}

/// How many statements of `item`'s program depend on nothing but the parameters and
/// constants ([`Program::parameter_only`]), for size reports.
pub fn parameter_only_statements(item: &Item, program: &Program) -> usize {
    program.parameter_only(|position| item.inputs.get(position) == Some(&items::Input::P))
}

/// Checks `spec` and derives every item it gets as a straight-line program.
///
/// # Errors
///
/// Everything [`check`](fn@check) finds, the bridge's failures (at the struct's name),
/// the model checks CasADi's evaluation finds (at the field or entry at fault), and
/// every function whose straight-line program is longer than
/// [`Settings::max_operations`] (at the struct's name, see [`budget`]).
pub fn derive(
    spec: &PlantSpec,
    settings: &Settings,
) -> syn::Result<Vec<(&'static Item, tape::Program)>> {
    stack::with_room(stack::node_count(spec), || derive_checked(spec, settings))
}

/// [`derive`] on a stack with room for `spec`.
fn derive_checked(
    spec: &PlantSpec,
    settings: &Settings,
) -> syn::Result<Vec<(&'static Item, tape::Program)>> {
    check::check(spec)?;
    // Definitions are inlined: the bridge and the emitter see plain expressions.
    let spec = &spec.inlined();
    let items: Vec<&Item> = items::for_plant(spec.tangent.is_some()).collect();
    let request = bridge::request(spec, &items);
    let response =
        bridge::derive(&request, settings).map_err(|e| Error::new(spec.name.span(), e))?;
    diagnostics(spec, &response.diagnostics)?;
    let programs = programs(spec, &items, &response)?;
    budget(spec, &programs, settings.max_operations)?;
    Ok(programs)
}

/// The instruction budget: one error at the struct's name for each function whose
/// program has more than `max_operations` operations (statements after dead-code
/// elimination, as `vsc-expand --stats` counts them), with its size and what to do.
///
/// Emitting such a function would silently put megabytes of Rust into the user's
/// build (and minutes into rustc); a symbolic blow-up in a declaration is far more
/// often a mistake than an intent, so it is refused unless asked for with
/// `VSC_MAX_OPERATIONS`.
///
/// # Errors
///
/// Every function over the budget, combined into one error.
pub fn budget(
    spec: &PlantSpec,
    programs: &[(&Item, tape::Program)],
    max_operations: usize,
) -> syn::Result<()> {
    let mut errors = Errors::default();
    for (item, program) in programs {
        let operations = program.statements.len();
        if operations <= max_operations {
            continue;
        }
        errors.push(Error::new(
            spec.name.span(),
            format!(
                "the generated `{}` of `{}` has {operations} operations, more than the budget of {max_operations}; \
                 declare fewer coordinates or simpler expressions, or raise the budget with \
                 VSC_MAX_OPERATIONS=<operations> if code this large is intended",
                item.name, spec.name
            ),
        ));
    }
    errors.finish()
}

/// CasADi's own C code generation (`casadi.CodeGenerator`) of every function the macro
/// emits for `spec`, built from the very CasADi Functions whose tapes the macro turns
/// into Rust: one C translation unit, for comparing the two (`benches/casadi-c`).
///
/// The exported C functions are named as the Rust methods are (`contact_force`,
/// `ns_vsc`, ...) and take CasADi's `(arg, res, iw, w, mem)` calling convention; their
/// inputs are the groups of docs/BRIDGE.md in the order of its function table.
///
/// # Errors
///
/// As [`derive`](fn@derive).
#[cfg(feature = "bench")]
pub fn casadi_c_source(spec: &PlantSpec, settings: &Settings) -> syn::Result<String> {
    stack::with_room(stack::node_count(spec), || c_source_checked(spec, settings))
}

/// [`casadi_c_source`] on a stack with room for `spec`.
#[cfg(feature = "bench")]
fn c_source_checked(spec: &PlantSpec, settings: &Settings) -> syn::Result<String> {
    check::check(spec)?;
    let spec = &spec.inlined();
    let items: Vec<&Item> = items::for_plant(spec.tangent.is_some()).collect();
    let mut request = bridge::request(spec, &items);
    request.c_source = true;
    let (response, c_source) = bridge::derive_with_c_source(&request, settings)
        .map_err(|e| Error::new(spec.name.span(), e))?;
    diagnostics(spec, &response.diagnostics)?;
    c_source.ok_or_else(|| {
        Error::new(
            spec.name.span(),
            "the CasADi bridge returned no `c_source`; this is a bug in vsc",
        )
    })
}

/// The model checks' findings as errors at the fields and entries at fault.
fn diagnostics(spec: &PlantSpec, diagnostics: &[Diagnostic]) -> syn::Result<()> {
    let mut errors = Errors::default();
    for diagnostic in diagnostics {
        let field = FieldName::from_name(&diagnostic.field);
        let origin = match (field, diagnostic.entry.as_deref()) {
            (Some(FieldName::Inertia), Some(&[i, j])) => spec
                .entries(FieldName::Inertia)
                .get(i * spec.n() + j)
                .map(|e| e.origin.clone()),
            (Some(field), Some(&[i])) => spec.entries(field).get(i).map(|e| e.origin.clone()),
            _ => None,
        }
        .or_else(|| field.map(|f| spec.origin(f)))
        .filter(|origin| !origin.is_empty());
        errors.push(match origin {
            Some(origin) => Error::new_spanned(origin, &diagnostic.message),
            None => Error::new(spec.name.span(), &diagnostic.message),
        });
    }
    errors.finish()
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
            // The catalogue's output shapes, which the emitted signature promises.
            let shapes = |rows: usize, cols: usize| format!("{rows} x {cols}");
            let returned: Vec<String> =
                tape.outputs.iter().map(|o| shapes(o.rows, o.cols)).collect();
            let promised: Vec<String> = item
                .outputs
                .iter()
                .map(|o| shapes(o.rows.of(spec), o.cols.map_or(1, |c| c.of(spec))))
                .collect();
            if returned != promised {
                return Err(fail(format!(
                    "the CasADi bridge returned `{}` with outputs of shape {} where {} was requested; this is a bug in vsc",
                    item.name,
                    returned.join(", "),
                    promised.join(", ")
                )));
            }
            let program = tape.program().map_err(|e| fail(e.to_string()))?;
            Ok((*item, program))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use crate::bridge::response::{TapeInput, TapeOutput};
    use crate::bridge::{Response, Tape};

    #[test]
    fn a_tape_whose_outputs_are_not_the_catalogues_shapes_is_refused() {
        let spec = super::parse(quote::quote! {
            pub struct P {
                coordinates: [x, y],
                velocities: [dx, dy],
                parameters: { m: 1.0 },
                inertia: [[m, 0.0], [0.0, m]],
                bias: [0.0, 0.0],
                constraint: [y - x],
            }
        })
        .unwrap();
        let inertia = crate::items::for_plant(false).next().unwrap();
        assert_eq!(inertia.name, "inertia");
        let response = |rows, cols| Response {
            diagnostics: Vec::new(),
            functions: vec![Tape {
                name: "inertia".into(),
                inputs: vec![
                    TapeInput {
                        group: "q".into(),
                        size: 2,
                    },
                    TapeInput {
                        group: "p".into(),
                        size: 1,
                    },
                ],
                outputs: vec![TapeOutput {
                    rows,
                    cols,
                    nonzeros: Vec::new(),
                }],
                instructions: Vec::new(),
            }],
        };
        assert!(super::programs(&spec, &[inertia], &response(2, 2)).is_ok());
        let error = super::programs(&spec, &[inertia], &response(2, 1))
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("outputs of shape 2 x 1 where 2 x 2 was requested"),
            "{error}"
        );
    }
    #[test]
    fn every_expansion_names_every_variable_for_cargo_to_track() {
        // Even an expansion that is only an error: fixing a variable must re-expand it.
        let tokens = super::expand(quote::quote!(not a plant)).to_string();
        assert!(tokens.contains("compile_error"), "{tokens}");
        for variable in super::bridge::VARIABLES {
            let call = format!(":: core :: option_env ! (\"{variable}\")");
            assert!(tokens.contains(&call), "no {call} in {tokens}");
        }
    }
}
