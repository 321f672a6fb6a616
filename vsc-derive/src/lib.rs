//! The `plant!` macro of vsc. It only hands its input to `vsc_codegen::expand`; see
//! the `vsc` crate for the documentation.

use proc_macro::TokenStream;

/// (The macro itself lives in `vsc-derive`, which only hands its input to
/// `vsc_codegen::expand`.)
#[proc_macro]
pub fn plant(input: TokenStream) -> TokenStream {
    vsc_codegen::expand(input.into()).into()
}
