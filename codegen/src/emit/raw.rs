//! The raw model: the declared expressions exactly as written, generic over
//! `ModelScalar`, for the numeric reference.

use std::collections::BTreeSet;

use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use super::constants::literal;
use super::method::temp;
use super::{count, tuple};
use crate::spec::{BinaryOp, Entry, Expr, PlantSpec};

/// The `RawModel` impl: the declared expressions, generic over the scalar.
pub(super) fn raw_model(spec: &PlantSpec) -> TokenStream {
    let name = &spec.name;
    let (n, m) = (count(spec.n()), count(spec.m()));
    let inertia_entries: Vec<&Entry> = spec.inertia.value.iter().flatten().collect();
    let inertia_bindings = raw_bindings(spec, &inertia_entries, false);
    let (inertia_values, inertia_names) = raw_entries(&inertia_entries);
    let rows = inertia_names
        .chunks(spec.n().max(1))
        .map(|row| quote!([#(#row),*]));
    let bias = raw_vector(spec, &spec.bias.value, true);
    let constraint = raw_vector(spec, &spec.constraint.value, false);
    quote! {
        #[automatically_derived]
        impl<R: ::vsc::Real> ::vsc::RawModel<#n, #m> for #name<R> {
            #[inline]
            fn raw_inertia<S: ::vsc::ModelScalar>(&self, q: [S; #n]) -> [[S; #n]; #n] {
                #inertia_bindings
                #inertia_values
                [#(#rows),*]
            }

            #[inline]
            fn raw_bias<S: ::vsc::ModelScalar>(&self, q: [S; #n], qd: [S; #n]) -> [S; #n] {
                #bias
            }

            #[inline]
            fn raw_constraint<S: ::vsc::ModelScalar>(&self, q: [S; #n]) -> [S; #m] {
                #constraint
            }
        }
    }
}

/// The body of a raw function returning the vector `entries`.
pub(super) fn raw_vector(
    spec: &PlantSpec,
    entries: &[Entry],
    with_velocities: bool,
) -> TokenStream {
    let refs: Vec<&Entry> = entries.iter().collect();
    let bindings = raw_bindings(spec, &refs, with_velocities);
    let (values, names) = raw_entries(&refs);
    quote! {
        #bindings
        #values
        [#(#names),*]
    }
}

/// One `let w<k> = ...;` per entry and the names, so that the returned array holds
/// names only: an operator inside an array literal whose tokens span several lines
/// (as the macro call site does) trips clippy's `possible_missing_comma`.
fn raw_entries(entries: &[&Entry]) -> (TokenStream, Vec<Ident>) {
    let names: Vec<Ident> = (0..entries.len()).map(temp).collect();
    let values = entries.iter().zip(&names).map(|(entry, name)| {
        let value = raw_expr(&entry.expr).0;
        quote!(let #name = #value;)
    });
    (quote!(#(#values)*), names)
}

/// Binds the names `entries` use: coordinates (and velocities) destructured from the
/// arguments in one `let`, parameters converted to the scalar `S`.
fn raw_bindings(spec: &PlantSpec, entries: &[&Entry], with_velocities: bool) -> TokenStream {
    let mut used = BTreeSet::new();
    for entry in entries {
        entry.expr.for_each_name(&mut |name| {
            used.insert(name.to_string());
        });
    }
    let pattern = |names: &[Ident]| {
        let entries = names.iter().map(|name| {
            if used.contains(&name.to_string()) {
                quote!(#name)
            } else {
                quote!(_)
            }
        });
        quote!([#(#entries),*])
    };
    let any_used = |names: &[Ident]| names.iter().any(|n| used.contains(&n.to_string()));
    let mut patterns = Vec::new();
    let mut values = Vec::new();
    if any_used(&spec.coordinates.value) {
        patterns.push(pattern(&spec.coordinates.value));
        values.push(quote!(q));
    }
    if with_velocities && any_used(&spec.velocities.value) {
        patterns.push(pattern(&spec.velocities.value));
        values.push(quote!(qd));
    }
    let destructure = if patterns.is_empty() {
        TokenStream::new()
    } else {
        let (pattern, value) = (tuple(patterns), tuple(values));
        quote!(let #pattern = #value;)
    };
    let parameters = spec
        .parameters
        .value
        .iter()
        .filter(|p| used.contains(&p.name.to_string()))
        .map(|p| {
            let name = &p.name;
            quote!(let #name = S::from_f64(::vsc::Real::to_f64(self.#name));)
        });
    quote! {
        #destructure
        #(#parameters)*
    }
}

/// Binding strength, for parentheses: the emitted expression evaluates in exactly
/// the order the declaration wrote.
const SUM: u8 = 1;
const PRODUCT: u8 = 2;
const UNARY: u8 = 3;
const POSTFIX: u8 = 4;

/// `e` as Rust over `S: ModelScalar`, with its binding strength.
fn raw_expr(e: &Expr) -> (TokenStream, u8) {
    let at_least = |e: &Expr, strength: u8| {
        let (tokens, s) = raw_expr(e);
        if s >= strength {
            tokens
        } else {
            quote!((#tokens))
        }
    };
    match e {
        Expr::Literal(value) => {
            let value = literal(*value);
            (quote!(S::from_f64(#value)), POSTFIX)
        }
        Expr::Name(name) => (quote!(#name), POSTFIX),
        Expr::Neg(a) => {
            let a = at_least(a, UNARY);
            (quote!(-#a), UNARY)
        }
        Expr::Binary(op, a, b) => {
            let (strength, symbol) = match op {
                BinaryOp::Add => (SUM, quote!(+)),
                BinaryOp::Sub => (SUM, quote!(-)),
                BinaryOp::Mul => (PRODUCT, quote!(*)),
                BinaryOp::Div => (PRODUCT, quote!(/)),
            };
            let a = at_least(a, strength);
            let b = at_least(b, strength + 1);
            (quote!(#a #symbol #b), strength)
        }
        Expr::Powi(a, n) => {
            let a = at_least(a, POSTFIX);
            let n = Literal::i32_unsuffixed(*n);
            (quote!(#a.powi(#n)), POSTFIX)
        }
        Expr::Powf(a, b) => {
            let a = at_least(a, POSTFIX);
            let b = raw_expr(b).0;
            (quote!(#a.powf(#b)), POSTFIX)
        }
        Expr::Call(function, args) => {
            let receiver = at_least(&args[0], POSTFIX);
            let rest = args[1..].iter().map(|a| raw_expr(a).0);
            let method = format_ident!("{}", function.name);
            (quote!(#receiver.#method(#(#rest),*)), POSTFIX)
        }
    }
}
