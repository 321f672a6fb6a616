//! The Rust emitter: the generated struct, its [`Plant`]/[`TransformedPlant`] methods
//! as straight-line code from CasADi's tapes, and the raw model for the reference.
//!
//! Everything emitted names `::core` and `::vsc` paths only. Temporaries are `w0, w1,
//! ...` in order and the control input's entries `u1, u2, ...`; user names of those
//! forms are rejected by [`crate::check`](fn@crate::check).
//!
//! One module per thing emitted: `definition` (the struct, `Default`,
//! `Parameters`), `method` (a trait method from a program), `constants` (literals and
//! the constants a method binds once), `raw` (the declared expressions for the
//! reference); this module assembles them.
//!
//! [`Plant`]: https://docs.rs/vsc/latest/vsc/trait.Plant.html
//! [`TransformedPlant`]: https://docs.rs/vsc/latest/vsc/trait.TransformedPlant.html

mod absent;
mod constants;
mod definition;
mod method;
mod raw;

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

pub use definition::definition;
use definition::parameters_impl;
use raw::{raw_model, raw_vector};

use crate::items::{Item, Size, Trait};
use crate::spec::PlantSpec;
use crate::tape::Program;

/// The generated struct, `Default`, `Parameters`, every trait impl and the raw model.
pub fn plant(spec: &PlantSpec, programs: &[(&Item, Program)]) -> TokenStream {
    let definition = definition(spec);
    let parameters = parameters_impl(spec);
    let impls = Trait::ALL.into_iter().filter_map(|belongs_to| {
        let methods: Vec<TokenStream> = programs
            .iter()
            .filter(|(item, _)| item.belongs_to == belongs_to)
            .map(|(item, program)| method::method(spec, item, program))
            .collect();
        (!methods.is_empty()).then(|| trait_impl(spec, belongs_to, &methods))
    });
    let absent = absent::stand_ins(spec);
    let raw = raw_model(spec);
    let raw_tangent = spec.tangent.as_ref().map(|tangent| {
        let name = &spec.name;
        let (n, m, p) = (count(spec.n()), count(spec.m()), count(spec.p()));
        let body = raw_vector(spec, &tangent.value, false);
        quote! {
            #[automatically_derived]
            impl<R: ::vsc::Real> ::vsc::RawTangent<#n, #m, #p> for #name<R> {
                #[inline]
                fn raw_tangent<S: ::vsc::ModelScalar>(&self, q: [S; #n]) -> [S; #p] {
                    #body
                }
            }
        }
    });
    quote! {
        #definition
        #parameters
        #(#impls)*
        #absent
        #raw
        #raw_tangent
    }
}

/// The sizes n, m and p = n − m that a signature is written with.
#[derive(Clone, Copy)]
pub(super) struct Dims {
    n: usize,
    m: usize,
    p: usize,
}

impl Dims {
    /// The plant's own sizes (p is 0 without `tangent`).
    pub(super) fn of(spec: &PlantSpec) -> Dims {
        Dims {
            n: spec.n(),
            m: spec.m(),
            p: spec.p(),
        }
    }

    /// The sizes with p = n − m, the number of entries a `tangent` would give: what the
    /// transformed model and its laws take, declared or not (m < n once checked).
    pub(super) fn free(spec: &PlantSpec) -> Dims {
        Dims {
            p: spec.n() - spec.m(),
            ..Dims::of(spec)
        }
    }

    /// The number `size` stands for.
    pub(super) fn get(self, size: Size) -> usize {
        match size {
            Size::N => self.n,
            Size::M => self.m,
            Size::P => self.p,
        }
    }
}

/// `::vsc::<name><R, sizes...>` for a catalogue path (a trait or a gains type).
pub(super) fn vsc_path(dims: Dims, (name, sizes): (&str, &[Size])) -> TokenStream {
    let name = format_ident!("{name}");
    let sizes = sizes.iter().map(|&s| count(dims.get(s)));
    quote!(::vsc::#name<R, #(#sizes),*>)
}

/// `impl<R: Real> Trait<R, ...> for Name<R> { methods }`.
fn trait_impl(spec: &PlantSpec, belongs_to: Trait, methods: &[TokenStream]) -> TokenStream {
    let name = &spec.name;
    let path = vsc_path(Dims::of(spec), belongs_to.path());
    quote! {
        #[automatically_derived]
        impl<R: ::vsc::Real> #path for #name<R> {
            #(#methods)*
        }
    }
}

/// A size as an unsuffixed literal (`2`, not `2usize`).
pub(super) fn count(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

pub(super) fn tuple(mut parts: Vec<TokenStream>) -> TokenStream {
    if parts.len() == 1 {
        parts.remove(0)
    } else {
        quote!((#(#parts),*))
    }
}

/// The length of the formatted source of one generated method, for size reports.
pub fn method_source_len(spec: &PlantSpec, item: &Item, program: &Program) -> usize {
    let method = method::method(spec, item, program);
    syn::parse2::<syn::File>(quote!(impl X { #method }))
        .map(|file| prettyplease::unparse(&file).len())
        .unwrap_or(0)
}
