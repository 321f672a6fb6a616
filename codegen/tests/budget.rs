//! The instruction budget (`VSC_MAX_OPERATIONS`): a generated function longer than the
//! budget is a compile error at the struct's name that names the function, its size
//! and the fixes, instead of emitted code.

use vsc_codegen::{PlantSpec, Settings};

fn paper_plant() -> PlantSpec {
    vsc_codegen::parse(quote::quote! {
        /// The paper's Example, eq. (52)-(54).
        pub struct PaperPlant {
            coordinates: [q1, q2],
            velocities: [dq1, dq2],
            parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
            inertia: [[alpha, 0.0], [0.0, beta]],
            bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
            constraint: [q1 - q2.powi(2)],
            tangent: [q2],
        }
    })
    .unwrap()
}

/// Each generated function's name and number of operations, under no budget.
fn sizes(spec: &PlantSpec) -> Vec<(&'static str, usize)> {
    let mut settings = Settings::from_env();
    settings.max_operations = usize::MAX;
    vsc_codegen::derive(spec, &settings)
        .expect("the plant derives")
        .iter()
        .map(|(item, program)| (item.name, program.statements.len()))
        .collect()
}

fn with_budget(max_operations: usize) -> Settings {
    let mut settings = Settings::from_env();
    settings.max_operations = max_operations;
    settings
}

#[test]
fn a_function_over_the_budget_is_an_error_naming_it_its_size_and_the_fixes() {
    let spec = paper_plant();
    let sizes = sizes(&spec);
    let &(largest, most) = sizes.iter().max_by_key(|(_, size)| *size).unwrap();
    // Exactly the budget passes.
    vsc_codegen::generate(&spec, &with_budget(most))
        .expect("a function of exactly the budget is fine");
    // One less names the largest function, and only the functions over the budget.
    let message = vsc_codegen::generate(&spec, &with_budget(most - 1))
        .expect_err("the largest function is over the budget")
        .into_iter()
        .map(|e| e.to_string())
        .collect::<Vec<_>>();
    let over: Vec<&str> = sizes
        .iter()
        .filter(|(_, s)| *s > most - 1)
        .map(|(n, _)| *n)
        .collect();
    assert_eq!(
        message.len(),
        over.len(),
        "one error per function over the budget: {message:#?}"
    );
    let first = &message[0];
    assert!(
        first.contains(&format!(
            "the generated `{largest}` of `PaperPlant` has {most} operations, more than the budget of {}",
            most - 1
        )),
        "{first}"
    );
    for hint in [
        "fewer coordinates",
        "simpler expressions",
        "VSC_MAX_OPERATIONS=",
    ] {
        assert!(
            first.contains(hint),
            "the message gives the hint {hint:?}: {first}"
        );
    }
}

#[test]
fn every_function_over_a_small_budget_is_reported() {
    let spec = paper_plant();
    let sizes = sizes(&spec);
    let budget = 20;
    let errors: Vec<String> = vsc_codegen::generate(&spec, &with_budget(budget))
        .expect_err("most functions are longer than 20 operations")
        .into_iter()
        .map(|e| e.to_string())
        .collect();
    let over: Vec<String> = sizes
        .iter()
        .filter(|(_, size)| *size > budget)
        .map(|(name, size)| format!("the generated `{name}` of `PaperPlant` has {size} operations"))
        .collect();
    assert!(over.len() > 3 && over.len() < sizes.len(), "{sizes:?}");
    assert_eq!(errors.len(), over.len());
    for (error, expected) in errors.iter().zip(&over) {
        assert!(error.starts_with(expected), "{error}\nexpected: {expected}");
    }
}

#[test]
fn the_macro_emits_the_error_and_the_struct_instead_of_the_code() {
    let tokens = vsc_codegen::expand_spec(&paper_plant(), &with_budget(20)).to_string();
    assert!(tokens.contains("compile_error"), "{tokens}");
    assert!(
        tokens.contains("struct PaperPlant"),
        "the stub struct is emitted: {tokens}"
    );
    assert!(
        !tokens.contains("fn ns_vsc"),
        "no generated code is emitted: {tokens}"
    );
}

/// Needs the chain builder (feature `bench`; CI runs it).
#[cfg(feature = "bench")]
#[test]
fn the_default_budget_admits_the_planar_chains_of_the_scaling_study() {
    let settings = Settings::from_env();
    assert_eq!(
        vsc_codegen::DEFAULT_MAX_OPERATIONS,
        200_000,
        "docs and README name this default"
    );
    if std::env::var_os("VSC_MAX_OPERATIONS").is_none() {
        assert_eq!(settings.max_operations, vsc_codegen::DEFAULT_MAX_OPERATIONS);
    }
    let spec = vsc_codegen::chain::planar_chain(4);
    vsc_codegen::derive(&spec, &with_budget(vsc_codegen::DEFAULT_MAX_OPERATIONS))
        .expect("the 4-link chain is far below the default budget");
}
