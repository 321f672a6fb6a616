//! Generates the planar 10-link chain of `vsc_codegen::chain::planar_chain` with the
//! pipeline of `vsc::plant!` and writes it, formatted, to `OUT_DIR/chain.rs`. Its
//! largest functions have about 5 000 statements, past the ~2 500 nested `let`s at
//! which rustc's debug info used to overflow its stack (docs/PERFORMANCE.md).
//!
//! The derivation goes through vsc's cache (`target/vsc` of the workspace unless
//! `VSC_CACHE_DIR` says otherwise).

use std::path::PathBuf;

/// The chain's length.
const LINKS: usize = 10;

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    let mut settings = vsc_codegen::Settings::from_env();
    if std::env::var_os("VSC_CACHE_DIR").is_none() {
        let manifest =
            PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
        settings.cache_dir = manifest.join("../../target/vsc");
    }
    let spec = vsc_codegen::chain::planar_chain(LINKS);
    let tokens = vsc_codegen::generate(&spec, &settings)
        .unwrap_or_else(|error| panic!("the planar {LINKS}-link chain does not generate: {error}"));
    let file = syn::parse2::<syn::File>(tokens)
        .unwrap_or_else(|error| panic!("bug: the chain's expansion does not parse: {error}"));
    std::fs::write(out.join("chain.rs"), prettyplease::unparse(&file))
        .expect("OUT_DIR is writable");
}
