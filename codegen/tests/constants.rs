//! The named constants of `codegen/src/functions.rs`: `PI` and `E` are their values
//! unless the declaration names a coordinate, velocity or parameter so.

use vsc_codegen::spec::{Dynamics, Expr};

fn bias(declaration: proc_macro2::TokenStream) -> Vec<Expr> {
    let spec = vsc_codegen::parse(declaration).expect("the declaration parses");
    let Dynamics::Matrices { bias, .. } = spec.dynamics else {
        panic!("the declaration writes M and F out");
    };
    bias.value.into_iter().map(|entry| entry.expr).collect()
}

#[test]
fn pi_and_e_are_constants_unless_declared() {
    let constants = bias(quote::quote! {
        pub struct P {
            coordinates: [x, y],
            velocities: [dx, dy],
            parameters: { m: 1.0 },
            inertia: [[m, 0.0], [0.0, m]],
            bias: [PI, E],
            constraint: [y - x],
        }
    });
    assert_eq!(
        constants,
        [
            Expr::Literal(std::f64::consts::PI),
            Expr::Literal(std::f64::consts::E)
        ]
    );
    // A parameter called E (a Young's modulus) is the parameter, not Euler's number.
    let shadowed = bias(quote::quote! {
        pub struct P {
            coordinates: [x, y],
            velocities: [dx, dy],
            parameters: { E: 210.0 },
            inertia: [[E, 0.0], [0.0, E]],
            bias: [PI * E, E],
            constraint: [y - x],
        }
    });
    assert!(
        matches!(&shadowed[1], Expr::Name(name) if name == "E"),
        "{shadowed:?}"
    );
    let Expr::Binary(_, pi, e) = &shadowed[0] else {
        panic!("{shadowed:?}")
    };
    assert_eq!(**pi, Expr::Literal(std::f64::consts::PI));
    assert!(matches!(&**e, Expr::Name(name) if name == "E"));
}
