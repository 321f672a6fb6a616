//! Gets CasADi's own C code of every plant of `tests/common/plants.rs` from the vsc
//! bridge (`vsc_codegen::casadi_c_source`: the same CasADi Functions the macro turns
//! into Rust), compiles it with the `cc` crate at `-O3` (portable: no `-march`), and
//! writes the Rust declarations of the C functions to `$OUT_DIR/ffi.rs`.
//!
//! CasADi exports each function under its own name (`contact_force`, ...), the same
//! for every plant, so each plant's C is compiled as its own translation unit through a
//! shim that makes CasADi's exported symbols `static` and re-exports the ones the bench
//! calls as `<Plant>_<function>`: a one-line wrapper the compiler inlines.

use std::env;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// The bodies of the `plant! { ... }` invocations of a file.
struct Declarations(Vec<proc_macro2::TokenStream>);

impl<'ast> Visit<'ast> for Declarations {
    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        if mac.path.segments.last().is_some_and(|s| s.ident == "plant") {
            self.0.push(mac.tokens.clone());
        }
        syn::visit::visit_macro(self, mac);
    }
}

fn main() {
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets it"));
    let plants = manifest.join("../../tests/common/plants.rs");
    println!("cargo::rerun-if-changed={}", plants.display());
    println!("cargo::rerun-if-changed=build.rs");
    for variable in [
        "VSC_CACHE_DIR",
        "VSC_PYTHON",
        "VSC_OFFLINE",
        "VSC_TIMEOUT",
        "VSC_NO_CACHE",
    ] {
        println!("cargo::rerun-if-env-changed={variable}");
    }

    // Share the vsc workspace's derivation cache (the default of `cargo build` in the
    // repository) rather than deriving again under this crate's own target directory;
    // CasADi's environment is the user's one either way.
    let mut settings = vsc_codegen::Settings::from_env();
    if env::var_os("VSC_CACHE_DIR").is_none_or(|v| v.is_empty()) {
        settings.cache_dir = manifest.join("../../target/vsc");
    }

    let source = fs::read_to_string(&plants)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", plants.display()));
    let file = syn::parse_file(&source)
        .unwrap_or_else(|e| panic!("{} is not valid Rust: {e}", plants.display()));
    let mut declarations = Declarations(Vec::new());
    declarations.visit_file(&file);

    let mut build = cc::Build::new();
    // -O3 and nothing target-specific, like the Rust side (no target-cpu): both run on
    // any x86-64. cc compiles with -fPIC, under which GCC may not inline CasADi's
    // non-static helpers (casadi_sq, casadi_fmin, ...) because a shared library could
    // interpose them; -fno-semantic-interposition gives the code what a static build of
    // it gets. CasADi's code is not ours to lint: no -Wall -Wextra.
    build
        .opt_level(3)
        .flag_if_supported("-fno-semantic-interposition")
        .warnings(false);
    let mut ffi = String::new();
    let mut table = String::new();
    for tokens in declarations.0 {
        let spec = vsc_codegen::parse(tokens).expect("tests/common/plants.rs parses");
        let name = spec.name.to_string();
        let c_source = vsc_codegen::casadi_c_source(&spec, &settings)
            .unwrap_or_else(|e| panic!("CasADi's C code of {name}: {e}"));
        let casadi_file = out.join(format!("{name}_casadi.c"));
        fs::write(&casadi_file, c_source).expect("write to OUT_DIR");

        let functions: Vec<&str> = vsc_codegen::item_names(spec.tangent.is_some()).collect();
        let shim = shim(&name, &casadi_file, &functions);
        let shim_file = out.join(format!("{name}_shim.c"));
        fs::write(&shim_file, shim).expect("write to OUT_DIR");
        build.file(&shim_file);

        writeln!(ffi, "unsafe extern \"C\" {{").unwrap();
        for function in &functions {
            let symbol = format!("{name}_{function}");
            writeln!(
                ffi,
                "    fn {symbol}(arg: *mut *const f64, res: *mut *mut f64, iw: *mut i64, w: *mut f64, mem: c_int) -> c_int;\n    \
                 fn {symbol}_work(sz_arg: *mut i64, sz_res: *mut i64, sz_iw: *mut i64, sz_w: *mut i64) -> c_int;\n    \
                 fn {symbol}_sparsity_out(i: i64) -> *const i64;\n    \
                 fn {symbol}_n_out() -> i64;"
            )
            .unwrap();
            writeln!(
                table,
                "    (\"{name}\", \"{function}\", CFunction {{ eval: {symbol}, work: {symbol}_work, sparsity_out: {symbol}_sparsity_out, n_out: {symbol}_n_out }}),"
            )
            .unwrap();
        }
        writeln!(ffi, "}}").unwrap();
    }
    writeln!(
        ffi,
        "/// Every C function: plant, function name, entry points.\n\
         pub static FUNCTIONS: &[(&str, &str, CFunction)] = &[\n{table}];"
    )
    .unwrap();
    fs::write(out.join("ffi.rs"), ffi).expect("write to OUT_DIR");
    build.compile("casadi_plants");
    println!("cargo::rustc-link-lib=m");
}

/// A translation unit that includes CasADi's code for plant `name` with its exports
/// made `static` and re-exports `functions` (with their work sizes, output sparsity
/// and output count) as `<name>_<function>`.
fn shim(name: &str, casadi_file: &Path, functions: &[&str]) -> String {
    let mut shim = format!(
        "/* CasADi's code for {name}, its exports made static and re-exported under the\n   \
         prefix {name}_ so that several plants link into one binary. */\n\
         #define CASADI_SYMBOL_EXPORT static\n\
         #include \"{}\"\n\n",
        casadi_file.display()
    );
    for f in functions {
        write!(
            shim,
            "int {name}_{f}(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem) {{\n  \
               return {f}(arg, res, iw, w, mem);\n}}\n\
             int {name}_{f}_work(casadi_int* sz_arg, casadi_int* sz_res, casadi_int* sz_iw, casadi_int* sz_w) {{\n  \
               return {f}_work(sz_arg, sz_res, sz_iw, sz_w);\n}}\n\
             const casadi_int* {name}_{f}_sparsity_out(casadi_int i) {{ return {f}_sparsity_out(i); }}\n\
             casadi_int {name}_{f}_n_out(void) {{ return {f}_n_out(); }}\n\n"
        )
        .unwrap();
    }
    shim
}
