//! `definitions: { name: expr, ... }`: a plant declared with named subexpressions
//! expands to exactly the code of the same plant written out.

fn expansion(declaration: proc_macro2::TokenStream) -> String {
    let spec = vsc_codegen::parse(declaration).expect("the declaration parses");
    vsc_codegen::generate(&spec, &vsc_codegen::Settings::from_env())
        .expect("the declaration expands")
        .to_string()
}

#[test]
fn definitions_expand_to_the_code_of_the_written_out_plant() {
    // The two-link wall arm's M and F with c2 = cos q2 and friends named.
    let with_definitions = expansion(quote::quote! {
        pub struct Arm {
            coordinates: [q1, q2],
            velocities: [dq1, dq2],
            parameters: { m1: 1.0, m2: 1.0, l1: 1.0, l2: 0.8, g: 9.81 },
            definitions: {
                c2: q2.cos(),
                s2: q2.sin(),
                h: m2 * l1 * l2 * s2,
                m12: m2 * l2.powi(2) + m2 * l1 * l2 * c2,
                coriolis: -h * dq2.powi(2) - 2.0 * h * dq1 * dq2,
            },
            inertia: [
                [(m1 + m2) * l1.powi(2) + m2 * l2.powi(2) + 2.0 * m2 * l1 * l2 * c2, m12],
                [m12, m2 * l2.powi(2)]
            ],
            bias: [coriolis + g * (m1 + m2) * l1 * q1.cos(), h * dq1.powi(2) + g * m2 * l2 * (q1 + q2).cos()],
            constraint: [l1 * q1.cos() + l2 * (q1 + q2).cos() - 1.2],
            tangent: [l1 * q1.sin() + l2 * (q1 + q2).sin()],
        }
    });
    let written_out = expansion(quote::quote! {
        pub struct Arm {
            coordinates: [q1, q2],
            velocities: [dq1, dq2],
            parameters: { m1: 1.0, m2: 1.0, l1: 1.0, l2: 0.8, g: 9.81 },
            inertia: [
                [(m1 + m2) * l1.powi(2) + m2 * l2.powi(2) + 2.0 * m2 * l1 * l2 * q2.cos(), m2 * l2.powi(2) + m2 * l1 * l2 * q2.cos()],
                [m2 * l2.powi(2) + m2 * l1 * l2 * q2.cos(), m2 * l2.powi(2)]
            ],
            bias: [
                -(m2 * l1 * l2 * q2.sin()) * dq2.powi(2) - 2.0 * (m2 * l1 * l2 * q2.sin()) * dq1 * dq2 + g * (m1 + m2) * l1 * q1.cos(),
                (m2 * l1 * l2 * q2.sin()) * dq1.powi(2) + g * m2 * l2 * (q1 + q2).cos()
            ],
            constraint: [l1 * q1.cos() + l2 * (q1 + q2).cos() - 1.2],
            tangent: [l1 * q1.sin() + l2 * (q1 + q2).sin()],
        }
    });
    assert_eq!(with_definitions, written_out);
}
