//! Parsing a `plant!` declaration into a [`PlantSpec`].
//!
//! Parsing checks syntax only (which fields exist, which expression forms are
//! allowed); sizes and names are checked afterwards by [`crate::check`](mod@crate::check).

use proc_macro2::{Ident, TokenStream};
use quote::ToTokens;
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{Error, Token, braced, bracketed};

use crate::errors::Errors;
use crate::functions;
use crate::spec::{BinaryOp, Definition, Entry, Expr, Field, FieldName, Parameter, PlantSpec};

impl Parse for PlantSpec {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(syn::Attribute::parse_outer)?;
        let docs = doc_lines(&attrs)?;
        let vis: syn::Visibility = input.parse()?;
        input.parse::<Token![struct]>()?;
        let name: Ident = input.parse()?;
        let body;
        braced!(body in input);
        let mut fields = RawFields::default();
        let mut errors = Errors::default();
        while !body.is_empty() {
            let key: Ident = body.parse()?;
            body.parse::<Token![:]>()?;
            let Some(field) = FieldName::from_name(&key.to_string()) else {
                // Skip the value so every unknown field is reported, not just the first.
                let _: TokenStream = parse_until_comma(&body)?;
                errors.push(Error::new(
                    key.span(),
                    format!(
                        "unknown field `{key}`; expected one of coordinates, velocities, parameters, definitions, inertia, bias, constraint, tangent"
                    ),
                ));
                eat_comma(&body)?;
                continue;
            };
            if let Err(error) = fields.parse_value(field, &key, &body) {
                errors.push(error);
                let _: TokenStream = parse_until_comma(&body)?;
            }
            eat_comma(&body)?;
        }
        errors.finish()?;
        fields.finish(docs, vis, name)
    }
}

/// One field of the declaration as parsed: empty until given, and given once.
struct Slot<T>(Option<Field<T>>);

impl<T> Default for Slot<T> {
    fn default() -> Self {
        Slot(None)
    }
}

impl<T> Slot<T> {
    /// Parses the field's value with `parse` and keeps it, or reports at `key` that
    /// the field is given twice (the first value stands).
    fn fill(
        &mut self,
        key: &Ident,
        input: ParseStream,
        parse: impl FnOnce(ParseStream) -> syn::Result<T>,
    ) -> syn::Result<()> {
        let origin = input.fork().parse::<ValueTokens>()?.0;
        let value = parse(input)?;
        if self.0.is_some() {
            return Err(Error::new(
                key.span(),
                format!("field `{key}` is given twice; keep one"),
            ));
        }
        self.0 = Some(field_of(value, origin));
        Ok(())
    }
}

/// Field values as parsed, before the required ones are known to be present.
#[derive(Default)]
struct RawFields {
    coordinates: Slot<Vec<Ident>>,
    velocities: Slot<Vec<Ident>>,
    parameters: Slot<Vec<Parameter>>,
    definitions: Slot<Vec<Definition>>,
    inertia: Slot<Vec<Vec<Entry>>>,
    bias: Slot<Vec<Entry>>,
    constraint: Slot<Vec<Entry>>,
    tangent: Slot<Vec<Entry>>,
}

impl RawFields {
    fn parse_value(
        &mut self,
        field: FieldName,
        key: &Ident,
        input: ParseStream,
    ) -> syn::Result<()> {
        match field {
            FieldName::Coordinates => self.coordinates.fill(key, input, names),
            FieldName::Velocities => self.velocities.fill(key, input, names),
            FieldName::Parameters => self.parameters.fill(key, input, parameters),
            FieldName::Definitions => self.definitions.fill(key, input, definitions),
            FieldName::Inertia => self.inertia.fill(key, input, |i| matrix(i, field)),
            FieldName::Bias => self.bias.fill(key, input, |i| vector(i, field)),
            FieldName::Constraint => self.constraint.fill(key, input, |i| vector(i, field)),
            FieldName::Tangent => self.tangent.fill(key, input, |i| vector(i, field)),
        }
    }

    fn finish(
        self,
        docs: Vec<String>,
        vis: syn::Visibility,
        name: Ident,
    ) -> syn::Result<PlantSpec> {
        let missing = |field: &str| {
            let add = match field {
                "coordinates" => {
                    "`coordinates: [q1, q2]`, the names of the generalized coordinates q"
                }
                "velocities" => "`velocities: [dq1, dq2]`, one velocity name per coordinate",
                "inertia" => "`inertia: [[...], [...]]`, the inertia matrix M(q) row by row",
                "bias" => "`bias: [...]`, the bias F(q, q') with one entry per coordinate",
                "constraint" => "`constraint: [...]`, the constraints φ(q) = 0",
                _ => "it",
            };
            Error::new(
                name.span(),
                format!("missing field `{field}` in the declaration of `{name}`; add {add}"),
            )
        };
        let fields = (
            self.coordinates.0,
            self.velocities.0,
            self.inertia.0,
            self.bias.0,
            self.constraint.0,
        );
        let (coordinates, velocities, inertia, bias, constraint) = match fields {
            (Some(c), Some(v), Some(i), Some(b), Some(p)) => (c, v, i, b, p),
            (c, v, i, b, p) => {
                let mut errors = Errors::default();
                let present = [
                    (c.is_some(), "coordinates"),
                    (v.is_some(), "velocities"),
                    (i.is_some(), "inertia"),
                    (b.is_some(), "bias"),
                    (p.is_some(), "constraint"),
                ];
                for (_, field) in present.iter().filter(|(present, _)| !present) {
                    errors.push(missing(field));
                }
                return Err(errors
                    .finish()
                    .expect_err("one of the required fields is missing"));
            }
        };
        let mut spec = PlantSpec {
            docs,
            vis,
            name,
            coordinates,
            velocities,
            parameters: self
                .parameters
                .0
                .unwrap_or_else(|| Field::synthetic(Vec::new())),
            definitions: self
                .definitions
                .0
                .unwrap_or_else(|| Field::synthetic(Vec::new())),
            inertia,
            bias,
            constraint,
            tangent: self.tangent.0,
        };
        resolve_constants(&mut spec);
        Ok(spec)
    }
}

/// Replaces the names of [`functions::CONSTANTS`] (`PI`, `E`) by their values wherever
/// no coordinate, velocity or parameter of the declaration has the name: a declared
/// name wins, so a parameter called `E` (a Young's modulus, say) keeps working.
fn resolve_constants(spec: &mut PlantSpec) {
    let declared = spec.declared_names();
    fn resolve(expr: &mut Expr, declared: &std::collections::BTreeSet<String>) {
        match expr {
            Expr::Literal(_) => {}
            Expr::Name(name) => {
                let text = name.to_string();
                if let Some(value) =
                    functions::constant(&text).filter(|_| !declared.contains(&text))
                {
                    *expr = Expr::Literal(value);
                }
            }
            Expr::Neg(a) | Expr::Powi(a, _) => resolve(a, declared),
            Expr::Binary(_, a, b) | Expr::Powf(a, b) => {
                resolve(a, declared);
                resolve(b, declared);
            }
            Expr::Call(_, args) => args.iter_mut().for_each(|a| resolve(a, declared)),
        }
    }
    let entries = spec
        .inertia
        .value
        .iter_mut()
        .flatten()
        .chain(spec.bias.value.iter_mut())
        .chain(spec.constraint.value.iter_mut())
        .chain(spec.tangent.iter_mut().flat_map(|t| t.value.iter_mut()))
        .chain(spec.definitions.value.iter_mut().map(|d| &mut d.entry));
    for entry in entries {
        resolve(&mut entry.expr, &declared);
    }
}

fn field_of<T>(value: T, origin: TokenStream) -> Field<T> {
    Field { value, origin }
}

/// The tokens of one field value: everything up to the next top-level comma.
struct ValueTokens(TokenStream);

impl Parse for ValueTokens {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        parse_until_comma(input).map(ValueTokens)
    }
}

fn parse_until_comma(input: ParseStream) -> syn::Result<TokenStream> {
    let mut tokens = TokenStream::new();
    while !input.is_empty() && !input.peek(Token![,]) {
        let tt: proc_macro2::TokenTree = input.parse()?;
        tokens.extend([tt]);
    }
    Ok(tokens)
}

fn eat_comma(input: ParseStream) -> syn::Result<()> {
    if !input.is_empty() {
        input.parse::<Token![,]>()?;
    }
    Ok(())
}

fn doc_lines(attrs: &[syn::Attribute]) -> syn::Result<Vec<String>> {
    let mut lines = Vec::new();
    for attr in attrs {
        let syn::Meta::NameValue(meta) = &attr.meta else {
            return Err(not_doc(attr));
        };
        if !meta.path.is_ident("doc") {
            return Err(not_doc(attr));
        }
        match &meta.value {
            syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Str(text),
                ..
            }) => lines.push(text.value()),
            _ => return Err(not_doc(attr)),
        }
    }
    Ok(lines)
}

fn not_doc(attr: &syn::Attribute) -> Error {
    Error::new_spanned(
        attr,
        "only doc comments are allowed on a plant declaration; the generated struct derives Clone, Copy, Debug and PartialEq itself",
    )
}

/// `[a, b, c]`
fn names(input: ParseStream) -> syn::Result<Vec<Ident>> {
    let content;
    bracketed!(content in input);
    let list = Punctuated::<Ident, Token![,]>::parse_terminated(&content)?;
    Ok(list.into_iter().collect())
}

/// `{ alpha: 1.0, beta: -2 }`
fn parameters(input: ParseStream) -> syn::Result<Vec<Parameter>> {
    let content;
    braced!(content in input);
    let list = Punctuated::<ParameterDecl, Token![,]>::parse_terminated(&content)?;
    Ok(list.into_iter().map(|p| p.0).collect())
}

/// `{ name: expr, ... }`
fn definitions(input: ParseStream) -> syn::Result<Vec<Definition>> {
    let content;
    braced!(content in input);
    let list = Punctuated::<DefinitionDecl, Token![,]>::parse_terminated(&content)?;
    let mut definitions = Vec::new();
    let mut errors = Errors::default();
    for decl in list {
        match lower(&decl.value, FieldName::Definitions) {
            Ok(expr) => definitions.push(Definition {
                name: decl.name,
                entry: Entry {
                    expr,
                    origin: decl.value.to_token_stream(),
                },
            }),
            Err(error) => errors.push(error),
        }
    }
    errors.finish().map(|()| definitions)
}

struct DefinitionDecl {
    name: Ident,
    value: syn::Expr,
}

impl Parse for DefinitionDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let name: Ident = input.parse()?;
        input.parse::<Token![:]>()?;
        Ok(DefinitionDecl {
            name,
            value: input.parse()?,
        })
    }
}

struct ParameterDecl(Parameter);

impl Parse for ParameterDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let name: Ident = input.parse()?;
        input.parse::<Token![:]>()?;
        let value: syn::Expr = input.parse()?;
        let nominal = match number(&value) {
            Some(v) if v.is_finite() => v,
            _ => {
                return Err(Error::new_spanned(
                    &value,
                    format!(
                        "the nominal value of parameter `{name}` must be a number literal, like `{name}: 1.0`"
                    ),
                ));
            }
        };
        Ok(ParameterDecl(Parameter { name, nominal }))
    }
}

/// A number literal, possibly negated.
fn number(expr: &syn::Expr) -> Option<f64> {
    match expr {
        syn::Expr::Lit(syn::ExprLit { lit, .. }) => literal_value(lit),
        syn::Expr::Unary(syn::ExprUnary {
            op: syn::UnOp::Neg(_),
            expr,
            ..
        }) => number(expr).map(|v| -v),
        _ => None,
    }
}

fn literal_value(lit: &syn::Lit) -> Option<f64> {
    match lit {
        syn::Lit::Float(f) if matches!(f.suffix(), "" | "f64") => f.base10_parse().ok(),
        syn::Lit::Int(i) if matches!(i.suffix(), "" | "f64") => i.base10_parse::<f64>().ok(),
        _ => None,
    }
}

/// `[[a, b], [c, d]]`
fn matrix(input: ParseStream, field: FieldName) -> syn::Result<Vec<Vec<Entry>>> {
    let content;
    bracketed!(content in input);
    let mut rows = Vec::new();
    let mut errors = Errors::default();
    while !content.is_empty() {
        if !content.peek(syn::token::Bracket) {
            let stray: TokenStream = parse_until_comma(&content)?;
            errors.at(
                &stray,
                format!(
                    "`{}` must be a matrix written row by row, like `[[a, b], [c, d]]`",
                    field.as_str()
                ),
            );
        } else {
            match vector(&content, field) {
                Ok(row) => rows.push(row),
                Err(error) => errors.push(error),
            }
        }
        eat_comma(&content)?;
    }
    errors.finish().map(|()| rows)
}

/// `[a, b]`
fn vector(input: ParseStream, field: FieldName) -> syn::Result<Vec<Entry>> {
    let content;
    bracketed!(content in input);
    let list = Punctuated::<syn::Expr, Token![,]>::parse_terminated(&content)?;
    let mut entries = Vec::new();
    let mut errors = Errors::default();
    for expr in list {
        match lower(&expr, field) {
            Ok(lowered) => entries.push(Entry {
                expr: lowered,
                origin: expr.to_token_stream(),
            }),
            Err(error) => errors.push(error),
        }
    }
    errors.finish().map(|()| entries)
}

/// Turns a Rust expression into the declaration language, rejecting everything else
/// at its span.
fn lower(expr: &syn::Expr, field: FieldName) -> syn::Result<Expr> {
    let label = field.as_str();
    match expr {
        syn::Expr::Lit(syn::ExprLit { lit, .. }) => match literal_value(lit) {
            Some(v) if v.is_finite() => Ok(Expr::Literal(v)),
            _ => Err(Error::new_spanned(
                lit,
                format!(
                    "unsupported literal in `{label}`: only finite number literals (like `2.0`) are allowed"
                ),
            )),
        },
        syn::Expr::Path(path) if path.qself.is_none() => match path.path.get_ident() {
            Some(name) => Ok(Expr::Name(name.clone())),
            None => Err(Error::new_spanned(
                path,
                format!(
                    "unsupported path in `{label}`: use a declared coordinate, velocity or parameter name"
                ),
            )),
        },
        syn::Expr::Paren(paren) => lower(&paren.expr, field),
        syn::Expr::Group(group) => lower(&group.expr, field),
        syn::Expr::Unary(syn::ExprUnary {
            op: syn::UnOp::Neg(_),
            expr: inner,
            ..
        }) => Ok(Expr::Neg(Box::new(lower(inner, field)?))),
        syn::Expr::Binary(binary) => {
            let op = match binary.op {
                syn::BinOp::Add(_) => BinaryOp::Add,
                syn::BinOp::Sub(_) => BinaryOp::Sub,
                syn::BinOp::Mul(_) => BinaryOp::Mul,
                syn::BinOp::Div(_) => BinaryOp::Div,
                _ => {
                    return Err(Error::new_spanned(
                        binary.op,
                        format!(
                            "unsupported operator in `{label}`; allowed: {}",
                            functions::supported()
                        ),
                    ));
                }
            };
            let left = lower(&binary.left, field)?;
            let right = lower(&binary.right, field)?;
            Ok(Expr::Binary(op, Box::new(left), Box::new(right)))
        }
        syn::Expr::MethodCall(call) => {
            let receiver = lower(&call.receiver, field)?;
            let args: Vec<&syn::Expr> = call.args.iter().collect();
            apply(&call.method, receiver, &args, field, expr)
        }
        syn::Expr::Call(call) => {
            let syn::Expr::Path(path) = &*call.func else {
                return Err(unsupported(expr, label, "this call"));
            };
            let Some(function) = path.path.get_ident() else {
                return Err(unknown_function(&path.path, label));
            };
            let Some((first, rest)) = call
                .args
                .iter()
                .collect::<Vec<_>>()
                .split_first()
                .map(|(f, r)| (*f, r.to_vec()))
            else {
                return Err(Error::new_spanned(
                    expr,
                    format!("`{function}` needs an argument in `{label}`"),
                ));
            };
            let receiver = lower(first, field)?;
            apply(function, receiver, &rest, field, expr)
        }
        syn::Expr::If(_) => Err(unsupported(expr, label, "`if` expressions")),
        syn::Expr::Match(_) => Err(unsupported(expr, label, "`match` expressions")),
        syn::Expr::Closure(_) => Err(unsupported(expr, label, "closures")),
        syn::Expr::Block(_) | syn::Expr::Unsafe(_) => Err(unsupported(expr, label, "blocks")),
        syn::Expr::Index(_) => Err(unsupported(expr, label, "indexing")),
        syn::Expr::Macro(_) => Err(unsupported(expr, label, "macro calls")),
        _ => Err(unsupported(expr, label, "this syntax")),
    }
}

fn unsupported(expr: &syn::Expr, field: &str, what: &str) -> Error {
    Error::new_spanned(
        expr,
        format!(
            "unsupported syntax in `{field}`: {what} cannot be used (the model must be one smooth expression, emitted as branch-free code); allowed: {}",
            functions::supported()
        ),
    )
}

fn unknown_function(name: &impl ToTokens, field: &str) -> Error {
    Error::new_spanned(
        name,
        format!(
            "unknown method `{}` in `{field}`; supported: {}",
            name.to_token_stream(),
            functions::methods()
        ),
    )
}

/// `receiver.method(args)` or `method(receiver, args)`.
fn apply(
    method: &Ident,
    receiver: Expr,
    args: &[&syn::Expr],
    field: FieldName,
    whole: &syn::Expr,
) -> syn::Result<Expr> {
    let label = field.as_str();
    let name = method.to_string();
    // `expected` arguments besides the receiver; a free call `f(a, b)` counts its
    // first argument too, and the message counts as the user wrote it.
    let free = matches!(whole, syn::Expr::Call(_));
    let arity = |expected: usize| {
        if args.len() == expected {
            return Ok(());
        }
        let plural = |n: usize| if n == 1 { "" } else { "s" };
        let message = if free {
            let (expected, found) = (expected + 1, args.len() + 1);
            format!(
                "`{name}` takes {expected} argument{} in `{label}`, found {found}",
                plural(expected)
            )
        } else {
            format!(
                "`{name}` takes {expected} argument{} besides its receiver in `{label}`, found {}",
                plural(expected),
                args.len()
            )
        };
        Err(Error::new_spanned(whole, message))
    };
    match name.as_str() {
        "powi" => {
            arity(1)?;
            let exponent = number(args[0])
                .filter(|v| v.fract() == 0.0 && v.abs() <= f64::from(i32::MAX))
                .ok_or_else(|| {
                    Error::new_spanned(
                        args[0],
                        format!("the exponent of `powi` in `{label}` must be an integer literal, like `.powi(2)`; use `.powf(e)` for other exponents"),
                    )
                })?;
            Ok(Expr::Powi(Box::new(receiver), exponent as i32))
        }
        "powf" => {
            arity(1)?;
            let exponent = lower(args[0], field)?;
            Ok(Expr::Powf(Box::new(receiver), Box::new(exponent)))
        }
        _ => match functions::by_name(&name) {
            Some(function) => {
                arity(function.arity - 1)?;
                let mut arguments = vec![receiver];
                for arg in args {
                    arguments.push(lower(arg, field)?);
                }
                Ok(Expr::Call(function, arguments))
            }
            None => Err(unknown_function(method, label)),
        },
    }
}
