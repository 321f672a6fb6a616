//! Prints what `plant!` generates for each declaration in a Rust file, formatted.
//!
//! ```text
//! cargo run -p vsc-codegen --bin vsc-expand -- tests/common/plants.rs [PlantName]
//! cargo run --release -p vsc-codegen --bin vsc-expand -- --stats tests/common/plants.rs
//! ```
//!
//! With `--stats` it prints, instead of the code, each generated function's size
//! (arithmetic operations after dead-code elimination, how many of them depend on the
//! parameters alone, and emitted source bytes) and the expansion time cold (Python
//! runs, no cache) and warm (cache hit).

use std::process::ExitCode;
use std::time::Instant;

use syn::visit::Visit;

/// Collects the bodies of `plant! { ... }` invocations.
struct Declarations(Vec<proc_macro2::TokenStream>);

impl<'ast> Visit<'ast> for Declarations {
    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        if mac.path.segments.last().is_some_and(|s| s.ident == "plant") {
            self.0.push(mac.tokens.clone());
        }
        syn::visit::visit_macro(self, mac);
    }
}

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let stats = args.first().is_some_and(|a| a == "--stats");
    if stats {
        args.remove(0);
    }
    let mut args = args.into_iter();
    let Some(path) = args.next() else {
        eprintln!("usage: vsc-expand [--stats] <file.rs> [PlantName]");
        return ExitCode::FAILURE;
    };
    let only = args.next();
    let source = match std::fs::read_to_string(&path) {
        Ok(source) => source,
        Err(error) => {
            eprintln!("vsc-expand: cannot read {path}: {error}");
            return ExitCode::FAILURE;
        }
    };
    // `urdf:` paths are relative to the declaring crate, as under cargo: the nearest
    // directory above the file with a Cargo.toml.
    let crate_dir = std::path::Path::new(&path)
        .canonicalize()
        .ok()
        .and_then(|file| {
            file.ancestors()
                .skip(1)
                .find(|dir| dir.join("Cargo.toml").is_file())
                .map(std::path::Path::to_path_buf)
        });
    if let Some(dir) = crate_dir {
        // SAFETY: single-threaded here; nothing else reads the environment yet.
        unsafe { std::env::set_var("CARGO_MANIFEST_DIR", dir) };
    }
    let file = match syn::parse_file(&source) {
        Ok(file) => file,
        Err(error) => {
            eprintln!("vsc-expand: {path} is not valid Rust: {error}");
            return ExitCode::FAILURE;
        }
    };
    let mut declarations = Declarations(Vec::new());
    declarations.visit_file(&file);
    let settings = vsc_codegen::Settings::from_env();
    let mut found = false;
    for tokens in declarations.0 {
        let spec = match vsc_codegen::parse(tokens) {
            Ok(spec) => spec,
            Err(error) => {
                eprintln!("vsc-expand: {path}: {error}");
                return ExitCode::FAILURE;
            }
        };
        if only.as_ref().is_some_and(|name| spec.name != name) {
            continue;
        }
        found = true;
        if stats {
            print_stats(&spec, &settings);
            continue;
        }
        let expanded = match vsc_codegen::generate(&spec, &settings) {
            Ok(expanded) => expanded,
            Err(error) => {
                eprintln!("vsc-expand: {}: {error}", spec.name);
                return ExitCode::FAILURE;
            }
        };
        match syn::parse2::<syn::File>(expanded) {
            Ok(file) => println!("{}", prettyplease::unparse(&file)),
            Err(error) => {
                eprintln!(
                    "vsc-expand: bug: the expansion of {} does not parse: {error}",
                    spec.name
                );
                return ExitCode::FAILURE;
            }
        }
    }
    if !found {
        eprintln!(
            "vsc-expand: no plant! declaration{} in {path}",
            only.map(|n| format!(" named {n}")).unwrap_or_default()
        );
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}

/// Per function: arithmetic operations and emitted bytes; then the expansion time cold
/// and warm.
fn print_stats(spec: &vsc_codegen::PlantSpec, settings: &vsc_codegen::Settings) {
    let time = |settings: &vsc_codegen::Settings| {
        let start = Instant::now();
        let result = vsc_codegen::generate(spec, settings);
        (start.elapsed(), result)
    };
    let mut cold = settings.clone();
    cold.use_cache = false;
    let (cold_time, _) = time(&cold);
    // Fill the cache, then time a hit.
    let _ = vsc_codegen::generate(spec, settings);
    let (warm_time, _) = time(settings);
    println!("{}", spec.name);
    match vsc_codegen::derive(spec, settings) {
        Ok(programs) => {
            println!(
                "  {:<22} {:>10} {:>14} {:>14}",
                "function", "operations", "parameter-only", "emitted bytes"
            );
            for (item, program) in &programs {
                let bytes = vsc_codegen::method_source_len(spec, item, program);
                println!(
                    "  {:<22} {:>10} {:>14} {:>14}",
                    item.name,
                    program.statements.len(),
                    vsc_codegen::parameter_only_statements(item, program),
                    bytes
                );
            }
        }
        Err(error) => println!("  {error}"),
    }
    println!(
        "  expansion: cold {:.0} ms (Python runs), warm {:.1} ms (cache hit)",
        cold_time.as_secs_f64() * 1e3,
        warm_time.as_secs_f64() * 1e3
    );
}
