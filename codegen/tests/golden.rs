//! Golden files: the formatted expansion of the paper's plant, so that any change of
//! the emitted code is visible in review. `BLESS=1 cargo test -p vsc-codegen --test
//! golden` rewrites them.

use std::path::Path;

fn check(name: &str, declaration: proc_macro2::TokenStream) {
    let spec = vsc_codegen::parse(declaration).expect("the declaration parses");
    let tokens = vsc_codegen::generate(&spec, &vsc_codegen::Settings::from_env())
        .expect("the declaration expands");
    let file = syn::parse2::<syn::File>(tokens).expect("the expansion parses as Rust");
    let actual = prettyplease::unparse(&file);
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
        .join(format!("_expected_{name}.rs"));
    if std::env::var_os("BLESS").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &actual).unwrap();
        return;
    }
    let expected = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}; run with BLESS=1 to create it", path.display()));
    assert!(
        expected == actual,
        "the expansion of {name} changed; review the diff and rerun with BLESS=1:\n{}",
        first_difference(&expected, &actual)
    );
}

fn first_difference(expected: &str, actual: &str) -> String {
    let line = expected
        .lines()
        .zip(actual.lines())
        .position(|(e, a)| e != a)
        .unwrap_or(expected.lines().count().min(actual.lines().count()));
    format!(
        "line {}:\n- {}\n+ {}",
        line + 1,
        expected.lines().nth(line).unwrap_or("<end>"),
        actual.lines().nth(line).unwrap_or("<end>")
    )
}

#[test]
fn paper_plant() {
    check(
        "paper_plant",
        quote::quote! {
            /// The second order system of the paper's Example, eq. (52)-(54).
            pub struct PaperPlant {
                coordinates: [q1, q2],
                velocities: [dq1, dq2],
                parameters: { alpha: 1.0, beta: 1.0, gamma: 1.0 },
                inertia: [[alpha, 0.0], [0.0, beta]],
                bias: [10.0 * q1 * q2, -80.0 * gamma * q2.powi(2) * dq2],
                constraint: [q1 - q2.powi(2)],
                tangent: [q2],
            }
        },
    );
}

#[test]
fn plant_without_parameters_or_tangent() {
    check(
        "bead_on_parabola",
        quote::quote! {
            /// A unit bead on the parabola y = x² under unit gravity.
            pub struct Bead {
                coordinates: [x, y],
                velocities: [dx, dy],
                inertia: [[1.0, 0.0], [0.0, 1.0]],
                bias: [0.0, 1.0],
                constraint: [y - x.powi(2)],
            }
        },
    );
}
