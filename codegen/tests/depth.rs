//! Declarations of any depth expand without overflowing the macro's stack: long chains
//! `a + b + ...` (left-nested trees as deep as they have terms), deep parentheses,
//! unary minus, method chains and nested calls, each parsed, checked, derived by CasADi
//! and emitted on a thread with rustc's stack (8 MiB), as the macro runs.

use std::str::FromStr;

use vsc_codegen::Settings;

/// rustc's main thread, on which it runs proc macros, has 8 MiB of stack.
const RUSTC_STACK: usize = 8 << 20;

/// A plant whose first bias entry is `bias`.
fn declaration(bias: &str) -> String {
    format!(
        "pub struct Deep {{
            coordinates: [q1, q2],
            velocities: [dq1, dq2],
            parameters: {{ m: 1.0 }},
            inertia: [[m, 0.0], [0.0, m]],
            bias: [{bias}, 0.0],
            constraint: [q1 - q2],
        }}"
    )
}

/// Expands `source` on a thread with rustc's stack, returning the tokens as text or the
/// error. Tokens cannot cross threads, so they are made on that thread.
fn expand(source: String) -> Result<String, String> {
    std::thread::Builder::new()
        .stack_size(RUSTC_STACK)
        .spawn(move || {
            let tokens = proc_macro2::TokenStream::from_str(&source).unwrap();
            let spec = vsc_codegen::parse(tokens).map_err(|e| e.to_string())?;
            let mut settings = Settings::from_env();
            settings.use_cache = false;
            vsc_codegen::generate(&spec, &settings)
                .map(|tokens| tokens.to_string())
                .map_err(|e| e.to_string())
        })
        .unwrap()
        .join()
        .expect("the expansion does not panic")
}

#[test]
fn a_flat_sum_of_20000_terms_expands() {
    let sum: Vec<String> = (0..20_000).map(|k| format!("{k}.0 * q1")).collect();
    let code = expand(declaration(&sum.join(" + "))).unwrap();
    // The raw model binds the sum in pieces (rustc itself overflows on a sum of 10,000
    // terms): one `let` per 127 levels.
    assert!(code.contains("fn raw_bias"));
    let pieces = code.matches("let w").count();
    assert!(pieces > 20_000 / 128, "{pieces} temporaries");
}

#[test]
fn nesting_5000_deep_expands() {
    let depth = 5_000;
    let cases = [
        format!("{}q1{}", "(".repeat(depth), ")".repeat(depth)),
        format!("{}q1", "-".repeat(depth)),
        format!("q1{}", ".sin()".repeat(depth)),
        format!("{}q1{}", "sin(".repeat(depth), ")".repeat(depth)),
        format!("{}q1{}", "(q2 * ".repeat(depth), ")".repeat(depth)),
    ];
    for bias in cases {
        let start = bias[..20].to_string();
        let code = expand(declaration(&bias)).unwrap_or_else(|e| panic!("{start}...: {e}"));
        assert!(code.contains("fn raw_bias"), "{start}...");
    }
}

#[test]
fn a_declaration_over_the_token_limit_is_an_error_not_a_crash() {
    let sum = vec!["q1"; vsc_codegen::MAX_TOKENS / 2 + 1].join(" + ");
    let error = expand(declaration(&sum)).unwrap_err();
    assert!(
        error.contains("more than the 1048576 a `plant!` may have"),
        "{error}"
    );
}

#[test]
fn a_spec_built_with_more_nodes_than_the_limit_is_an_error_not_a_crash() {
    use vsc_codegen::spec::{BinaryOp, Dynamics, Expr};
    let source = declaration("0.0");
    let tokens = proc_macro2::TokenStream::from_str(&source).unwrap();
    let mut spec = vsc_codegen::parse(tokens).unwrap();
    let mut chain = Expr::name("q1");
    for _ in 0..vsc_codegen::MAX_TOKENS / 2 + 1 {
        chain = Expr::Binary(BinaryOp::Add, Box::new(chain), Box::new(Expr::Literal(1.0)));
    }
    let Dynamics::Matrices { bias, .. } = &mut spec.dynamics else {
        unreachable!("declared with inertia and bias")
    };
    bias.value[0].expr = chain;
    let error = vsc_codegen::check(&spec).unwrap_err().to_string();
    assert!(
        error.starts_with(
            "the expressions of `Deep` have 1048587 nodes, more than the 1048576 a plant may have"
        ),
        "{error}"
    );
    // The spec, a tree a million levels deep, drops here without recursion.
}
