//! Compiles `src/pinocchio.cpp` against the headers of Pinocchio 4.1.0 from PyPI, the
//! environment the tests use as their witness (tests/common/pinocchio.rs), found and
//! provisioned the same way:
//!
//! - `VSC_PINOCCHIO_PYTHON` names an interpreter that has it; otherwise
//! - `$VSC_CACHE_DIR/pinocchio-4.1.0`, or `<user cache>/vsc/pinocchio-4.1.0`
//!   (`XDG_CACHE_HOME` or `~/.cache`), created with `python3 -m venv` and
//!   `tests/pinocchio/requirements.txt` when it is missing (then marked `vsc-ready`).
//!
//! The wheels ship Pinocchio's and Boost's headers but not Eigen's, so the
//! environment also gets the pinned `cmeel-eigen` of `requirements.txt` (headers only)
//! when `cmeel.prefix/include/eigen3` is missing. `python -m cmeel cmake` names the
//! prefix.
//!
//! The URDF parser is not header-only (libpinocchio_parsers, with urdfdom's headers
//! that no wheel ships), so `model.py` asks Pinocchio's Python for the model it parses
//! from each URDF and writes the C++ that builds the same `pinocchio::Model`
//! (`$OUT_DIR/models.hpp`). The bench then links no Pinocchio library: every algorithm
//! is the header template, compiled `-O3 -DNDEBUG` without `-march`, like the CasADi
//! bench.
//!
//! It also generates the planar n-link chains of `vsc_codegen::chain::planar_chain`
//! for [`CHAINS`] with the pipeline of `vsc::plant!` (`$OUT_DIR/chains.rs`), through
//! vsc's derivation cache in the workspace's `target/vsc` (shared with
//! benches/scaling) unless `VSC_CACHE_DIR` says otherwise.

use std::env;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The pinned Pinocchio version (tests/pinocchio/requirements.txt).
const VERSION: &str = "4.1.0";

/// The URDF robots: the name of their C++ builder and the file (from the repository).
const URDFS: [(&str, &str); 3] = [
    ("planar3", "tests/urdf/planar3.urdf"),
    ("spatial3", "tests/urdf/spatial3.urdf"),
    ("arm6", "tests/urdf/arm6.urdf"),
];

/// The chain lengths timed for the crossover in n (also `vsc_bench_pinocchio::CHAINS`).
const CHAINS: [usize; 8] = [2, 3, 4, 6, 8, 10, 12, 16];

fn main() {
    let manifest = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let root = manifest.join("../..");
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets it"));
    for file in [
        "build.rs",
        "model.py",
        "requirements.txt",
        "src/pinocchio.cpp",
    ] {
        println!("cargo::rerun-if-changed={file}");
    }
    for (_, urdf) in URDFS {
        println!("cargo::rerun-if-changed={}", root.join(urdf).display());
    }
    for variable in [
        "VSC_PINOCCHIO_PYTHON",
        "VSC_CACHE_DIR",
        "XDG_CACHE_HOME",
        "HOME",
        "VSC_PYTHON",
        "VSC_OFFLINE",
        "VSC_TIMEOUT",
        "VSC_MAX_OPERATIONS",
    ] {
        println!("cargo::rerun-if-env-changed={variable}");
    }

    chains(&root, &out);
    let python = python(&root);
    let prefix = PathBuf::from(
        run(
            Command::new(&python).args(["-m", "cmeel", "cmake"]),
            "python -m cmeel cmake (where the wheels put Pinocchio's headers)",
        )
        .trim(),
    );
    if !prefix.join("include/eigen3/Eigen/Core").exists() {
        println!(
            "cargo::warning=installing the pinned cmeel-eigen (Eigen's headers) into Pinocchio's environment"
        );
        run(
            Command::new(&python)
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--disable-pip-version-check",
                    "-r",
                ])
                .arg(manifest.join("requirements.txt")),
            "pip install -r benches/pinocchio/requirements.txt (Eigen's headers)",
        );
    }
    for header in [
        "pinocchio/algorithm/crba.hpp",
        "eigen3/Eigen/Core",
        "boost/version.hpp",
    ] {
        assert!(
            prefix.join("include").join(header).exists(),
            "{} is missing from Pinocchio's environment ({}); remove the environment to have it made again, \
             or point VSC_PINOCCHIO_PYTHON at a Python with pin==4.1.0 and cmeel-eigen",
            header,
            prefix.display()
        );
    }

    let mut model = Command::new(&python);
    model.arg(manifest.join("model.py"));
    for (name, urdf) in URDFS {
        model.arg(name).arg(root.join(urdf));
    }
    let models = run(&mut model, "benches/pinocchio/model.py (the URDF models)");
    fs::write(out.join("models.hpp"), models).expect("OUT_DIR is writable");

    let include = prefix.join("include");
    cc::Build::new()
        .cpp(true)
        .std("c++17")
        .file(manifest.join("src/pinocchio.cpp"))
        .include(&out)
        .include(&include)
        .include(include.join("eigen3"))
        // -O3, assertions off, nothing target-specific (no -march=native), so the code
        // runs on any x86-64, as the Rust side does (no target-cpu).
        .opt_level(3)
        .define("NDEBUG", None)
        // Pinocchio's interface definitions (lib/cmake/pinocchio/pinocchioTargets.cmake),
        // without PINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION: the templates are
        // instantiated here, so the compiler sees every algorithm whole.
        .define("BOOST_MPL_LIMIT_LIST_SIZE", "30")
        .define("BOOST_MPL_LIMIT_VECTOR_SIZE", "30")
        .define("BOOST_MPL_CFG_NO_PREPROCESSED_HEADERS", None)
        .define("BOOST_FUSION_INVOKE_MAX_ARITY", "12")
        .flag_if_supported("-fno-semantic-interposition")
        // Pinocchio's headers are not ours to lint (forwardDynamics is deprecated).
        .warnings(false)
        .flag_if_supported("-Wno-deprecated-declarations")
        .compile("vsc_pinocchio");
}

/// Writes the generated chains to `out/chain_<n>.rs` and `out/chains.rs`, which
/// includes them.
fn chains(root: &Path, out: &Path) {
    let mut settings = vsc_codegen::Settings::from_env();
    if env::var_os("VSC_CACHE_DIR").is_none_or(|v| v.is_empty()) {
        settings.cache_dir = root.join("target/vsc");
    }
    let mut chains = String::from("// Generated by build.rs: the planar chains.\n");
    for n in CHAINS {
        let spec = vsc_codegen::chain::planar_chain(n);
        let tokens = vsc_codegen::generate(&spec, &settings)
            .unwrap_or_else(|error| panic!("the planar {n}-link chain does not generate: {error}"));
        let path = out.join(format!("chain_{n}.rs"));
        fs::write(&path, tokens.to_string()).expect("OUT_DIR is writable");
        chains.push_str(&format!("include!({:?});\n", path.display().to_string()));
    }
    fs::write(out.join("chains.rs"), chains).expect("OUT_DIR is writable");
}

/// The interpreter with the pinned Pinocchio, provisioned on first use as the tests do.
fn python(root: &Path) -> PathBuf {
    if let Some(python) = env::var_os("VSC_PINOCCHIO_PYTHON").filter(|v| !v.is_empty()) {
        return PathBuf::from(python);
    }
    let var = |name: &str| {
        env::var_os(name)
            .filter(|v| !v.is_empty())
            .map(PathBuf::from)
    };
    let name = format!("pinocchio-{VERSION}");
    let venv = match var("VSC_CACHE_DIR") {
        Some(dir) => dir.join(name),
        None => var("XDG_CACHE_HOME")
            .or_else(|| var("HOME").map(|home| home.join(".cache")))
            .expect("HOME or XDG_CACHE_HOME is set, for Pinocchio's environment")
            .join("vsc")
            .join(name),
    };
    let ready = venv.join("vsc-ready");
    if !ready.exists() {
        println!(
            "cargo::warning=installing Pinocchio {VERSION} once into {} (tests/pinocchio/requirements.txt)",
            venv.display()
        );
        if venv.exists() {
            fs::remove_dir_all(&venv).expect("a half-made Pinocchio environment can be removed");
        }
        run(
            Command::new("python3").arg("-m").arg("venv").arg(&venv),
            "python3 -m venv (Pinocchio's environment)",
        );
        run(
            Command::new(venv.join("bin/python"))
                .args([
                    "-m",
                    "pip",
                    "install",
                    "--quiet",
                    "--disable-pip-version-check",
                    "-r",
                ])
                .arg(root.join("tests/pinocchio/requirements.txt")),
            "pip install -r tests/pinocchio/requirements.txt",
        );
        fs::write(&ready, VERSION).expect("Pinocchio's environment is writable");
    }
    venv.join("bin/python")
}

/// Runs `command` and returns its standard output, or panics saying what failed and
/// how to get Pinocchio.
fn run(command: &mut Command, what: &str) -> String {
    let output = command.output().unwrap_or_else(|e| {
        panic!("cannot run {what}: {e}; Python 3 with venv is needed, or VSC_PINOCCHIO_PYTHON set to a Python with pin==4.1.0 and cmeel-eigen")
    });
    assert!(
        output.status.success(),
        "{what} failed ({}):\n{}\nPinocchio comes from PyPI (pin==4.1.0, tests/pinocchio/requirements.txt, and \
         cmeel-eigen of benches/pinocchio/requirements.txt); set VSC_PINOCCHIO_PYTHON to a Python that has them",
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("the output is UTF-8")
}
