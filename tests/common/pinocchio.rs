//! Pinocchio as a witness: the quantities of a URDF robot from `tests/pinocchio/witness.py`,
//! run in a private environment with the pinned Pinocchio of
//! `tests/pinocchio/requirements.txt`.
//!
//! The environment is provisioned the way the build provisions CasADi: once per user,
//! in `<user cache>/vsc/pinocchio-4.1.0` (`XDG_CACHE_HOME` or `~/.cache`), or in
//! `$VSC_CACHE_DIR/pinocchio-4.1.0` when `VSC_CACHE_DIR` is set; `VSC_PINOCCHIO_PYTHON`
//! names an interpreter that already has it. A missing or broken Pinocchio fails the
//! test with the reason: the witness is never skipped.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;

use serde_json::{Value, json};

/// The pinned Pinocchio version (tests/pinocchio/requirements.txt).
const VERSION: &str = "4.1.0";

/// The repository's root, where `tests/` lives.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The interpreter with the pinned Pinocchio, provisioned on first use.
fn python() -> &'static Path {
    static PYTHON: OnceLock<PathBuf> = OnceLock::new();
    PYTHON.get_or_init(|| {
        if let Some(python) = std::env::var_os("VSC_PINOCCHIO_PYTHON") {
            return PathBuf::from(python);
        }
        let venv = environment_dir();
        let python = venv.join("bin").join("python");
        let ready = venv.join("vsc-ready");
        if !ready.exists() {
            provision(&venv);
            std::fs::write(&ready, VERSION).expect("the Pinocchio environment is writable");
        }
        python
    })
}

/// Where the private environment lives.
fn environment_dir() -> PathBuf {
    let var = |name: &str| {
        std::env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    let name = format!("pinocchio-{VERSION}");
    match var("VSC_CACHE_DIR") {
        Some(dir) => dir.join(name),
        None => var("XDG_CACHE_HOME")
            .or_else(|| var("HOME").map(|home| home.join(".cache")))
            .expect("HOME or XDG_CACHE_HOME is set, for the Pinocchio environment")
            .join("vsc")
            .join(name),
    }
}

/// Creates the environment at `venv` with `python3 -m venv` and installs the pinned
/// requirements, starting afresh if an earlier attempt was interrupted.
fn provision(venv: &Path) {
    eprintln!(
        "tests: installing Pinocchio {VERSION} once into {} (tests/pinocchio/requirements.txt)",
        venv.display()
    );
    if venv.exists() {
        std::fs::remove_dir_all(venv).expect("a half-made Pinocchio environment can be removed");
    }
    let run = |command: &mut Command, what: &str| {
        let output = command
            .output()
            .unwrap_or_else(|e| panic!("tests: cannot run {what}: {e}"));
        assert!(
            output.status.success(),
            "tests: {what} failed ({}):\n{}",
            output.status,
            String::from_utf8_lossy(&output.stderr)
        );
    };
    run(
        Command::new("python3").args(["-m", "venv"]).arg(venv),
        "python3 -m venv (Pinocchio's environment)",
    );
    run(
        Command::new(venv.join("bin").join("python"))
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(root().join("tests/pinocchio/requirements.txt")),
        "pip install -r tests/pinocchio/requirements.txt",
    );
}

/// What Pinocchio says of a robot at one state.
#[derive(Debug)]
pub struct Witness {
    /// The joint-space inertia matrix (CRBA), row-major.
    pub inertia: Vec<Vec<f64>>,
    /// `nonLinearEffects`: Coriolis, centrifugal and gravity terms.
    pub bias: Vec<f64>,
    /// The constraint rows' values.
    pub constraint: Vec<f64>,
    /// Their Jacobian, one row per constraint.
    pub jacobian: Vec<Vec<f64>>,
    /// `J'q'`: the rows' second time derivative at zero joint acceleration.
    pub jacobian_dot_qdot: Vec<f64>,
    /// `λ` of `M q'' + F = u + Jᵀ λ`, `J q'' + J'q' = 0`.
    pub contact_force: Vec<f64>,
}

/// A robot state to ask about.
pub struct State<'a> {
    pub q: &'a [f64],
    pub qd: &'a [f64],
    pub u: &'a [f64],
}

/// Pinocchio's joint order and its quantities at each state, for the robot
/// `urdf` (relative to the repository) under `gravity`, with constraint rows `rows`:
/// `(link, component)` with component `x`, `y`, `z` or `rIJ`.
pub fn witness(
    urdf: &str,
    gravity: [f64; 3],
    rows: &[(&str, &str)],
    states: &[State<'_>],
) -> (Vec<String>, Vec<Witness>) {
    let request = json!({
        "urdf": root().join(urdf),
        "gravity": gravity,
        "rows": rows.iter().map(|(link, component)| json!({"link": link, "component": component})).collect::<Vec<_>>(),
        "states": states.iter().map(|s| json!({"q": s.q, "qd": s.qd, "u": s.u})).collect::<Vec<_>>(),
    });
    let mut child = Command::new(python())
        .arg(root().join("tests/pinocchio/witness.py"))
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the Pinocchio environment's python runs");
    child
        .stdin
        .take()
        .expect("stdin is piped")
        .write_all(request.to_string().as_bytes())
        .expect("the witness reads its request");
    let output = child.wait_with_output().expect("the witness finishes");
    assert!(
        output.status.success(),
        "the Pinocchio witness failed ({}):\n{}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    let response: Value =
        serde_json::from_slice(&output.stdout).expect("the witness writes one JSON object");
    assert_eq!(
        response["pinocchio"], VERSION,
        "the pinned Pinocchio answers"
    );
    let strings = |v: &Value| -> Vec<String> {
        v.as_array()
            .expect("an array")
            .iter()
            .map(|s| s.as_str().expect("a string").to_string())
            .collect()
    };
    let vector = |v: &Value| -> Vec<f64> {
        v.as_array()
            .expect("an array")
            .iter()
            .map(|x| x.as_f64().expect("a number"))
            .collect()
    };
    let matrix = |v: &Value| -> Vec<Vec<f64>> {
        v.as_array().expect("an array").iter().map(vector).collect()
    };
    let witnesses = response["states"]
        .as_array()
        .expect("one answer per state")
        .iter()
        .map(|s| Witness {
            inertia: matrix(&s["M"]),
            bias: vector(&s["F"]),
            constraint: vector(&s["phi"]),
            jacobian: matrix(&s["J"]),
            jacobian_dot_qdot: vector(&s["gamma"]),
            contact_force: vector(&s["lambda"]),
        })
        .collect();
    (strings(&response["coordinates"]), witnesses)
}
