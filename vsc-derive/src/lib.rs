//! The `plant!` macro of vsc. It only hands its input to `vsc_codegen::expand`; see
//! the `vsc` crate for the documentation.

use proc_macro::TokenStream;

/// Declares a constrained plant and generates its model, derived by CasADi at build
/// time. See the `vsc` crate's documentation for the declaration.
#[proc_macro]
pub fn plant(input: TokenStream) -> TokenStream {
    vsc_codegen::expand(input.into()).into()
}
