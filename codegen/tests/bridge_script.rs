//! Runs the bridge script's own unit tests (`codegen/python/test_vsc_bridge.py`) under
//! the interpreter the build uses, so that `cargo test` covers the Python side too.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn the_bridge_scripts_unit_tests_pass() {
    let settings = vsc_codegen::Settings::from_env();
    // The interpreter the build uses: VSC_PYTHON, or vsc's private environment, which
    // one derivation past the cache provisions if python3 lacks CasADi.
    let python = settings.python.clone().unwrap_or_else(|| {
        let venv = settings.venv_dir.join("bin").join("python");
        if !venv.is_file() {
            provision(&settings);
        }
        if venv.is_file() {
            venv
        } else {
            PathBuf::from("python3")
        }
    });
    let script_dir = concat!(env!("CARGO_MANIFEST_DIR"), "/python");
    let output = Command::new(&python)
        .args(["-m", "unittest", "discover", "-s", script_dir])
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", python.display()));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{}:\n{stderr}", python.display());
    assert!(stderr.contains("OK"), "{stderr}");
}

/// Derives a one-coordinate plant without the cache, which installs CasADi into the
/// private environment when the base interpreter lacks it.
fn provision(settings: &vsc_codegen::Settings) {
    let spec = vsc_codegen::parse(quote::quote! {
        pub struct Point {
            coordinates: [x, y],
            velocities: [dx, dy],
            parameters: { m: 1.0 },
            inertia: [[m, 0.0], [0.0, m]],
            bias: [0.0, 0.0],
            constraint: [y - x],
        }
    })
    .expect("the declaration parses");
    let uncached = vsc_codegen::Settings {
        use_cache: false,
        ..settings.clone()
    };
    vsc_codegen::derive(&spec, &uncached).expect("CasADi derives the point");
}
