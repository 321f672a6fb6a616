//! The same declaration always expands to the same tokens, with Python run afresh
//! each time (no cache).

use vsc_codegen::Settings;

#[test]
fn expanding_one_declaration_twice_gives_identical_tokens() {
    let declaration = quote::quote! {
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
    };
    let mut settings = Settings::from_env();
    settings.use_cache = false;
    let expand = || {
        let spec = vsc_codegen::parse(declaration.clone()).unwrap();
        vsc_codegen::generate(&spec, &settings)
            .expect("the paper's plant expands")
            .to_string()
    };
    let first = expand();
    let second = expand();
    assert!(first.contains("fn transformed_bias"));
    assert_eq!(first, second);
}
