//! The `plant!` macro of vsc. It only hands its input to `vsc_codegen::expand`; see
//! the `vsc` crate for the documentation.

use proc_macro::TokenStream;

/// (The macro itself lives in `vsc-derive`, which only hands its input to
/// `vsc_codegen::expand`.)
#[proc_macro]
pub fn plant(input: TokenStream) -> TokenStream {
    match vsc_codegen::expand(input.into()) {
        vsc_codegen::Expansion::Tokens(tokens) => tokens.into(),
        // rustc's own lexer, in one call: vsc wrote this text from tokens, and the
        // cache checked it against its checksum.
        vsc_codegen::Expansion::Source(source) => source.parse().unwrap_or_else(|error| {
            let message = format!(
                "vsc: rustc cannot lex the expansion vsc wrote ({error}); this is a bug in vsc, \
                 please report it; `VSC_NO_CACHE=1` works around it"
            );
            format!("::core::compile_error!({message:?});")
                .parse()
                .unwrap_or_default()
        }),
    }
}
