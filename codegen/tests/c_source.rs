//! `casadi_c_source`: CasADi's own C code of every function the macro emits, from the
//! same derivation (benches/casadi-c compiles it; the Python tests check its numbers).

use vsc_codegen::Settings;

#[test]
fn the_c_source_exports_every_generated_function() {
    let spec = vsc_codegen::parse(quote::quote! {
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
    .unwrap();
    let settings = Settings::from_env();
    let source = vsc_codegen::casadi_c_source(&spec, &settings).expect("the paper's plant");
    for name in vsc_codegen::item_names(true) {
        for export in [
            format!("int {name}(const casadi_real** arg, casadi_real** res,"),
            format!("int {name}_work("),
        ] {
            assert!(source.contains(&export), "no `{export}` in the C source");
        }
    }
    // Internal symbols carry the plant's name.
    assert!(source.contains("#define CASADI_PREFIX(ID) PaperPlant_ ## ID"));
}

#[test]
fn a_model_check_failure_is_reported_as_for_the_macro() {
    let spec = vsc_codegen::parse(quote::quote! {
        pub struct Bad {
            coordinates: [q1, q2],
            velocities: [dq1, dq2],
            parameters: {},
            inertia: [[1.0, 0.0], [0.0, -1.0]],
            bias: [0.0, 0.0],
            constraint: [q1],
        }
    })
    .unwrap();
    let error = vsc_codegen::casadi_c_source(&spec, &Settings::from_env()).unwrap_err();
    assert!(
        error.to_string().contains("not positive definite"),
        "{error}"
    );
}

#[test]
fn definitions_are_inlined_as_for_the_macro() {
    let spec = vsc_codegen::parse(quote::quote! {
        pub struct Slider {
            coordinates: [x, y],
            velocities: [dx, dy],
            parameters: { m: 1.0 },
            definitions: { speed2: dx.powi(2) + dy.powi(2) },
            kinetic: 0.5 * m * speed2,
            potential: 9.81 * m * y,
            constraint: [y - x.powi(2)],
        }
    })
    .unwrap();
    let source = vsc_codegen::casadi_c_source(&spec, &Settings::from_env())
        .expect("a plant with definitions and energies");
    assert!(source.contains("int contact_force(const casadi_real** arg"));
}
