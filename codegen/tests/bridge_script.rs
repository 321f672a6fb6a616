//! Runs the bridge script's own unit tests (`codegen/python/test_vsc_bridge.py`) under
//! the interpreter the build uses, so that `cargo test` covers the Python side too.

use std::path::PathBuf;
use std::process::Command;

#[test]
fn the_bridge_scripts_unit_tests_pass() {
    let settings = vsc_codegen::Settings::from_env();
    // The private environment exists once any plant has been derived without a cache
    // hit; the determinism test of this crate does that, but may run in parallel.
    let python = settings.python.clone().unwrap_or_else(|| {
        let venv = settings.cache_dir.join("venv").join("bin").join("python");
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
