//! Prints what `plant!` generates for each declaration in a Rust file, formatted.
//!
//! ```text
//! cargo run -p vsc-codegen --bin vsc-expand -- tests/common/plants.rs [PlantName]
//! ```

use std::process::ExitCode;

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
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: vsc-expand <file.rs> [PlantName]");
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
