//! Stand-ins for the methods a plant declared without `tangent` does not have.
//!
//! Such a plant implements neither `vsc::TransformedPlant` nor the T-VSC and CTC laws,
//! so `plant.t_vsc(...)` alone would be rustc's bare "no method named `t_vsc`". For
//! each of those traits the plant gets an inherent impl of the same methods, with the
//! same signatures, whose `where Self: ::vsc::__private::TangentFor...` bound is never
//! met: the trait is sealed and implemented for no type. Method lookup then finds the
//! method, sees the bound unmet and reports the guard's
//! `#[diagnostic::on_unimplemented]` message, which says to add `tangent`. An impl
//! whose bound fails is passed over by method lookup, so a method of the same name
//! from another trait in scope is still found; and since no call can compile, the
//! bodies (the guard's `absent`) never run. A plant with `tangent` gets none of this.

use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::Dims;
use super::method::signature;
use crate::items::{ITEMS, Trait};
use crate::spec::PlantSpec;

/// The stand-in impls of a plant without `tangent`, one per trait that needs it;
/// nothing for a plant with `tangent`.
pub(super) fn stand_ins(spec: &PlantSpec) -> Option<TokenStream> {
    if spec.tangent.is_some() {
        return None;
    }
    let name = &spec.name;
    let dims = Dims::free(spec);
    let impls = Trait::ALL.into_iter().filter_map(|belongs_to| {
        let guard = format_ident!("{}", belongs_to.tangent_guard()?);
        let methods = ITEMS
            .iter()
            .filter(|item| item.belongs_to == belongs_to)
            .map(|item| {
                let method = format_ident!("{}", item.name);
                let (arguments, returns) = signature(item, dims);
                let types = arguments.iter().map(|(_, ty)| ty);
                let doc = format!(
                    " Not available: `{}` was declared without `tangent`, so calling `{}` is a compile error that says so.",
                    name, item.name
                );
                quote! {
                    #[doc = #doc]
                    #[doc(hidden)]
                    pub fn #method(&self, #(_: #types),*) -> #returns {
                        ::vsc::__private::#guard::absent(self)
                    }
                }
            });
        Some(quote! {
            #[doc(hidden)]
            #[allow(dead_code, reason = "stand-ins that no call can reach: their bound is never met")]
            impl<R: ::vsc::Real> #name<R>
            where
                Self: ::vsc::__private::#guard,
            {
                #(#methods)*
            }
        })
    });
    Some(quote!(#(#impls)*))
}
