//! The model checks evaluate every declared expression at the sample points, drawn from
//! the declaration's `domain` (CasADi, through the bridge, afresh: no cache).

use vsc_codegen::Settings;

/// The error (or nothing) of expanding `declaration`, with each error's message.
fn errors(declaration: proc_macro2::TokenStream) -> Vec<String> {
    let spec = vsc_codegen::parse(declaration).unwrap();
    let mut settings = Settings::from_env();
    settings.use_cache = false;
    match vsc_codegen::generate(&spec, &settings) {
        Ok(_) => Vec::new(),
        Err(error) => error.into_iter().map(|e| e.to_string()).collect(),
    }
}

#[test]
fn a_root_of_a_coordinate_needs_a_domain_where_it_is_defined() {
    let plant = |domain: proc_macro2::TokenStream| {
        quote::quote! {
            pub struct Root {
                coordinates: [q1, q2],
                velocities: [dq1, dq2],
                parameters: { m: 1.0 },
                inertia: [[m, 0.0], [0.0, m]],
                bias: [q1.sqrt(), 0.0],
                constraint: [q1 - q2.ln()],
                #domain
            }
        }
    };
    let found = errors(plant(quote::quote!()));
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(
        found[0].starts_with("`bias` entry 0 is nan at q1 = -"),
        "{found:?}"
    );
    assert!(
        found[0].contains("q1 in [-1, 1], q2 in [-1, 1]"),
        "{found:?}"
    );
    assert!(
        found[0].contains("`domain: { q1: [lo, hi], ... }`"),
        "{found:?}"
    );
    assert!(
        found[1].starts_with("`constraint` entry 0 is nan at q1 = "),
        "{found:?}"
    );
    let found = errors(plant(
        quote::quote!(domain: { q1: [0.1, 2.0], q2: [0.5, 1.5] },),
    ));
    assert!(found.is_empty(), "{found:?}");
}

#[test]
fn a_bias_that_is_infinite_everywhere_is_an_error_at_its_entry() {
    for bias in [
        quote::quote!(q1 / (q2 - q2)),
        quote::quote!(q1 / k),
        quote::quote!(dq1 / (k * q2)),
    ] {
        let found = errors(quote::quote! {
            pub struct Infinite {
                coordinates: [q1, q2],
                velocities: [dq1, dq2],
                parameters: { m: 1.0, k: 0.0 },
                inertia: [[m, 0.0], [0.0, m]],
                bias: [0.0, #bias],
                constraint: [q1 - q2],
            }
        });
        assert_eq!(found.len(), 1, "{bias}: {found:?}");
        assert!(
            found[0].starts_with("`bias` entry 1 is "),
            "{bias}: {found:?}"
        );
        assert!(
            found[0].contains("at every sample point"),
            "{bias}: {found:?}"
        );
    }
}

#[test]
fn energies_and_forces_are_checked_too() {
    let found = errors(quote::quote! {
        pub struct Energies {
            coordinates: [q1, q2],
            velocities: [dq1, dq2],
            parameters: { m: 1.0, k: 0.0 },
            kinetic: 0.5 * m * (dq1.powi(2) + dq2.powi(2)),
            potential: q1.ln(),
            forces: [0.0, dq2 / k],
            constraint: [q1 - q2],
        }
    });
    assert_eq!(found.len(), 2, "{found:?}");
    assert!(
        found[0].starts_with("`potential` is nan at q1 = -"),
        "{found:?}"
    );
    assert!(found[1].starts_with("`forces` entry 1 is "), "{found:?}");
    assert!(found[1].contains("dq1 = "), "{found:?}");
}
