//! Compile-fail tests of `vsc::plant!`: every declaration under `tests/ui/` must fail
//! with exactly the error in its `.stderr` file, at the span at fault.
//!
//! Regenerate the `.stderr` files with `TRYBUILD=overwrite cargo test --test ui`, then
//! read each one as a user would before committing it.

use std::path::PathBuf;

#[test]
fn ui() {
    // trybuild compiles the cases in its own target directory, where the macro's
    // default cache (and private CasADi environment) would be a second, empty copy.
    // Point it at the main target directory's instead: `CARGO_TARGET_TMPDIR` is
    // `<target dir>/tmp`.
    let cache = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("CARGO_TARGET_TMPDIR has a parent, the target directory")
        .join("vsc");
    if std::env::var_os("VSC_CACHE_DIR").is_none() {
        // SAFETY: no other thread runs yet: this is the only test of this binary and
        // trybuild starts its compilers only below, after the variable is set.
        unsafe { std::env::set_var("VSC_CACHE_DIR", &cache) };
    }

    let cases = trybuild::TestCases::new();
    cases.compile_fail("tests/ui/*/*.rs");
}
