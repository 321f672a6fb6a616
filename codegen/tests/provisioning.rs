//! How the bridge finds Python and CasADi, and the errors when it cannot: each must
//! say what happened and what fixes it.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use vsc_codegen::Settings;

/// A small valid declaration, so that the bridge has something to derive.
fn spec() -> vsc_codegen::PlantSpec {
    vsc_codegen::parse(quote::quote! {
        pub struct Slider {
            coordinates: [x, y],
            velocities: [dx, dy],
            parameters: { m: 2.0 },
            inertia: [[m, 0.0], [0.0, m]],
            bias: [0.0, 9.81 * m],
            constraint: [x + y],
        }
    })
    .expect("the declaration parses")
}

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("provisioning")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn settings(python: Option<PathBuf>, cache_dir: PathBuf) -> Settings {
    Settings {
        python,
        offline: false,
        venv_dir: cache_dir.join("venv"),
        cache_dir,
        timeout: Duration::from_secs(60),
        use_cache: true,
        max_operations: vsc_codegen::DEFAULT_MAX_OPERATIONS,
    }
}

/// An executable shell script standing in for an interpreter.
fn fake_python(dir: &Path, body: &str) -> PathBuf {
    let path = dir.join("python");
    std::fs::write(&path, format!("#!/bin/sh\n{body}\n")).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path
}

fn error_of(settings: &Settings) -> String {
    vsc_codegen::generate(&spec(), settings)
        .expect_err("the derivation must fail")
        .to_string()
}

#[test]
fn a_vsc_python_that_does_not_exist_is_named_with_the_fix() {
    let dir = scratch("missing");
    let message = error_of(&settings(Some("/nonexistent/python3.11".into()), dir));
    assert!(
        message.contains("`VSC_PYTHON=/nonexistent/python3.11` could not be started"),
        "{message}"
    );
    assert!(
        message.contains("set VSC_PYTHON to a Python 3 interpreter"),
        "{message}"
    );
}

#[test]
fn offline_without_casadi_refuses_to_install_and_says_how_to_get_it() {
    let dir = scratch("offline");
    let venv = dir.join("bare");
    let made = std::process::Command::new("python3")
        .args(["-m", "venv", "--without-pip"])
        .arg(&venv)
        .status()
        .expect("python3 runs");
    assert!(made.success());
    let python = venv.join("bin").join("python");
    let mut offline = settings(Some(python.clone()), dir.join("cache"));
    offline.offline = true;
    let message = error_of(&offline);
    assert!(
        message.contains("VSC_OFFLINE=1 forbids installing it"),
        "{message}"
    );
    assert!(
        message.contains(&format!(
            "{} -m pip install casadi==3.8.2",
            python.display()
        )),
        "{message}"
    );
    assert!(message.contains("No module named 'casadi'"), "{message}");
    assert!(
        !dir.join("cache").join("venv").exists(),
        "nothing may be installed offline"
    );
}

#[test]
fn a_failing_script_shows_the_tail_of_its_stderr() {
    let dir = scratch("crash");
    let python = fake_python(&dir, "echo 'Traceback: something broke' >&2; exit 1");
    let message = error_of(&settings(Some(python), dir.join("cache")));
    assert!(
        message.contains("the CasADi bridge script failed"),
        "{message}"
    );
    assert!(message.contains("Traceback: something broke"), "{message}");
}

#[test]
fn a_script_that_hangs_is_stopped_with_the_variable_that_raises_the_limit() {
    let dir = scratch("hang");
    let python = fake_python(&dir, "sleep 30");
    let mut slow = settings(Some(python), dir.join("cache"));
    slow.timeout = Duration::from_secs(1);
    let started = std::time::Instant::now();
    let message = error_of(&slow);
    assert!(started.elapsed() < Duration::from_secs(20));
    assert!(message.contains("did not finish within 1 s"), "{message}");
    assert!(message.contains("VSC_TIMEOUT"), "{message}");
}

#[test]
fn a_cached_derivation_needs_no_python() {
    // Derive once with whatever interpreter the environment provides (this fills the
    // cache), then again with an interpreter that cannot start: the cache answers.
    let dir = scratch("cache");
    let mut working = Settings::from_env();
    working.use_cache = true;
    let first = vsc_codegen::generate(&spec(), &working).expect("the environment's Python works");
    let mut shared = working.clone();
    shared.python = Some("/nonexistent/python".into());
    let second = vsc_codegen::generate(&spec(), &shared).expect("answered from the cache");
    assert_eq!(first.to_string(), second.to_string());
    let mut cold = shared.clone();
    cold.cache_dir = dir;
    assert!(
        vsc_codegen::generate(&spec(), &cold).is_err(),
        "an empty cache must run Python"
    );
}
