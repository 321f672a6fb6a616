//! How the bridge finds Python and CasADi, and the errors when it cannot: each must
//! say what happened and what fixes it.
//!
//! Every test runs with SIGPIPE's default action, as rustc does (a proc macro runs
//! inside rustc): a write of vsc's into a closed pipe that raised the signal would kill
//! this test binary.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use vsc_codegen::Settings;

/// Gives SIGPIPE its default action (terminate), as rustc has it; the Rust runtime of a
/// test binary ignores it otherwise.
fn like_rustc() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    // SAFETY: signal() with SIG_DFL installs no handler; it only sets the disposition.
    ONCE.call_once(|| unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    });
}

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
    like_rustc();
    Settings {
        python,
        offline: false,
        venv_dir: cache_dir.join("venv"),
        cache_dir,
        timeout: Duration::from_secs(60),
        use_cache: true,
        max_operations: vsc_codegen::DEFAULT_MAX_OPERATIONS,
        invalid: Vec::new(),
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

/// An interpreter that runs Python 3 but has no CasADi: a venv without pip.
fn bare_python(dir: &Path) -> PathBuf {
    let venv = dir.join("bare");
    let made = Command::new("python3")
        .args(["-m", "venv", "--without-pip"])
        .arg(&venv)
        .status()
        .expect("python3 runs");
    assert!(made.success());
    venv.join("bin").join("python")
}

#[test]
fn a_vsc_python_without_casadi_is_used_and_named_with_both_fixes() {
    for offline in [false, true] {
        let dir = scratch(&format!("without-casadi-{offline}"));
        let python = bare_python(&dir);
        let mut chosen = settings(Some(python.clone()), dir.join("cache"));
        chosen.offline = offline;
        let message = error_of(&chosen);
        assert!(
            message.starts_with(&format!(
                "`VSC_PYTHON={}` has no usable CasADi 3.8.2; install it into that interpreter (`{} -m pip install casadi==3.8.2`), or unset VSC_PYTHON",
                python.display(),
                python.display()
            )),
            "{message}"
        );
        assert!(message.contains("No module named 'casadi'"), "{message}");
        assert!(
            !dir.join("cache").join("venv").exists(),
            "an explicit VSC_PYTHON is never replaced by the private environment"
        );
    }
}

#[test]
fn a_failing_script_shows_the_tail_of_its_stderr() {
    let dir = scratch("crash");
    // Python 3 for anything but the script, which crashes.
    let python = fake_python(
        &dir,
        "[ \"$1\" = -c ] && exec python3 \"$@\"; echo 'Traceback: something broke' >&2; exit 1",
    );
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
    like_rustc();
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

/// A declaration whose request is larger than a pipe's buffer (64 KiB on Linux): the
/// slider with 4 000 parameters more, which the model does not use.
fn large_spec() -> vsc_codegen::PlantSpec {
    let parameters: String = (0..4000).map(|i| format!("p{i}: {i}.5, ")).collect();
    let source = format!(
        "pub struct Large {{ coordinates: [x, y], velocities: [dx, dy], \
         parameters: {{ m: 2.0, {parameters} }}, inertia: [[m, 0.0], [0.0, m]], \
         bias: [0.0, 9.81 * m], constraint: [x + y], }}"
    );
    vsc_codegen::parse(source.parse().expect("the declaration lexes")).expect("it parses")
}

fn large_error_of(settings: &Settings) -> String {
    vsc_codegen::generate(&large_spec(), settings)
        .expect_err("the derivation must fail")
        .to_string()
}

#[test]
fn the_large_request_is_larger_than_a_pipe_buffer() {
    let dir = scratch("large");
    // Reads the whole request and reports its size as a crash of the script.
    let python = fake_python(
        &dir,
        "[ \"$1\" = -c ] && exec python3 \"$@\"; echo \"request bytes: $(wc -c)\" >&2; exit 1",
    );
    let message = large_error_of(&settings(Some(python), dir.join("cache")));
    let bytes: usize = message
        .split("request bytes: ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("{message}"));
    assert!(bytes > 2 * 65_536, "{bytes} bytes");
}

#[test]
fn interpreters_that_are_not_python_are_named_with_what_they_did() {
    // Each exits without reading the large request, as the issue's `/bin/true` did:
    // under rustc's SIGPIPE disposition, a write raising the signal kills this test.
    let dir = scratch("not-python");
    let garbage = fake_python(&dir, "echo 'hello from a fake'; exit 0");
    let cases = [
        (
            PathBuf::from("/bin/true"),
            "exited with status 0 without answering the vsc protocol (it wrote nothing to stdout)",
        ),
        (
            PathBuf::from("/bin/echo"),
            "exited with status 0 without answering the vsc protocol (it wrote `",
        ),
        (
            PathBuf::from("/bin/sh"),
            "exited with status 2 without answering the vsc protocol (it wrote nothing to stdout)",
        ),
        (
            garbage.clone(),
            "exited with status 0 without answering the vsc protocol (it wrote `hello from a fake`)",
        ),
    ];
    for (python, did) in cases {
        let message = large_error_of(&settings(Some(python.clone()), dir.join("cache")));
        assert!(
            message.starts_with(&format!("`VSC_PYTHON={}` {did}", python.display())),
            "{message}"
        );
        assert!(
            message.contains(
                "it does not run Python 3 code; set VSC_PYTHON to a Python 3 interpreter"
            ),
            "{message}"
        );
        assert!(!message.contains("bug in vsc"), "{message}");
    }
    let message = large_error_of(&settings(Some("/bin/sh".into()), dir.join("cache")));
    assert!(
        message.ends_with("or unset it to use `python3`; its stderr ends:\n    vsc_bridge.py is a Python 3 script, not a shell script: set VSC_PYTHON to a Python 3 interpreter"),
        "{message}"
    );
}

#[test]
fn a_python_that_answers_garbage_is_told_from_one_that_is_not_python() {
    let dir = scratch("garbage");
    let python = fake_python(
        &dir,
        "[ \"$1\" = -c ] && exec python3 \"$@\"; echo '{\"casadi\": 3'; exit 0",
    );
    let message = large_error_of(&settings(Some(python.clone()), dir.join("cache")));
    assert!(
        message.starts_with(&format!(
            "`{}` ran the CasADi bridge script but answered something that is not the vsc protocol (it wrote `{{\"casadi\": 3`: ",
            python.display()
        )),
        "{message}"
    );
}

#[test]
fn a_python_without_casadi_exits_before_reading_a_large_request() {
    // The real script exits 3 at `import casadi`, before it reads stdin.
    let dir = scratch("large-without-casadi");
    let python = bare_python(&dir);
    let message = large_error_of(&settings(Some(python.clone()), dir.join("cache")));
    assert!(
        message.starts_with(&format!(
            "`VSC_PYTHON={}` has no usable CasADi 3.8.2",
            python.display()
        )),
        "{message}"
    );
}

#[test]
fn unreadable_variables_are_errors_that_name_them() {
    like_rustc();
    let dir = scratch("variables");
    for (name, value, expected) in [
        (
            "VSC_TIMEOUT",
            "abc",
            "`VSC_TIMEOUT=abc` is not a whole number of seconds greater than 0: set it to one, such as `VSC_TIMEOUT=600`, or unset it for the default (300)",
        ),
        (
            "VSC_MAX_OPERATIONS",
            "lots",
            "`VSC_MAX_OPERATIONS=lots` is not a whole number of operations greater than 0",
        ),
        (
            "VSC_OFFLINE",
            "false-ish",
            "`VSC_OFFLINE=false-ish` is not understood: set `VSC_OFFLINE=1` to never install CasADi, or `VSC_OFFLINE=0`",
        ),
    ] {
        let settings = Settings::from_lookup(|n| match n {
            "VSC_CACHE_DIR" => Some(dir.clone().into()),
            _ if n == name => Some(value.into()),
            _ => None,
        });
        let message = error_of(&settings);
        assert!(message.starts_with(expected), "{message}");
    }
}

/// An interpreter with CasADi 3.8.2: the build's own (`VSC_PYTHON` or vsc's private
/// environment, provisioned here if no build has made it yet).
fn casadi_python() -> PathBuf {
    let settings = Settings::from_env();
    if let Some(python) = settings.python {
        return python;
    }
    let python = settings.venv_dir.join("bin").join("python");
    if !python.is_file() {
        let uncached = Settings {
            use_cache: false,
            ..settings
        };
        vsc_codegen::derive(&spec(), &uncached).expect("CasADi is provisioned");
    }
    python
}

/// The one entry of the derivation cache in `cache_dir`.
fn only_entry(cache_dir: &Path) -> PathBuf {
    let entries: Vec<PathBuf> = std::fs::read_dir(cache_dir.join("derivations"))
        .expect("the cache has entries")
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|e| e == "json"))
        .collect();
    assert_eq!(entries.len(), 1, "{entries:?}");
    entries[0].clone()
}

#[test]
fn a_corrupt_cache_entry_is_derived_again_and_offline_is_an_error_naming_it() {
    let dir = scratch("corrupt");
    let good = settings(Some(casadi_python()), dir.clone());
    let expected = vsc_codegen::generate(&spec(), &good)
        .expect("CasADi derives the slider")
        .to_string();
    let entry = only_entry(&dir);
    let original = std::fs::read_to_string(&entry).unwrap();
    // Gravity 9.81 is one OP_CONST, sent as its IEEE-754 bits.
    let gravity = 9.81f64.to_bits().to_string();
    assert!(original.contains(&gravity), "{original}");
    let edited = original.replacen(&gravity, &19.81f64.to_bits().to_string(), 1);
    let (_header, body) = edited.split_once('\n').unwrap();
    serde_json::from_str::<serde_json::Value>(body).expect("the edited entry is valid JSON");
    let offline = Settings {
        offline: true,
        python: Some("/nonexistent/python".into()),
        ..good.clone()
    };
    let truncated = &original.as_bytes()[..original.len() / 2];
    let header_only = &original.as_bytes()[..=original.find('\n').unwrap()];
    for (case, content, reason) in [
        (
            "edited",
            edited.as_bytes(),
            "its content does not match its checksum",
        ),
        (
            "truncated",
            truncated,
            "its content does not match its checksum",
        ),
        (
            "header only",
            header_only,
            "its content does not match its checksum",
        ),
        ("empty", b"".as_slice(), "it is empty"),
        (
            "headless",
            body.as_bytes(),
            "it does not start with `vsc-derivation sha256=<checksum>`",
        ),
    ] {
        std::fs::write(&entry, content).unwrap();
        let message = error_of(&offline);
        assert!(
            message.starts_with(&format!(
                "the cached derivation {} is corrupt ({reason}), and VSC_OFFLINE=1 forbids deriving it again; delete the file",
                entry.display()
            )),
            "{case}: {message}"
        );
        assert_eq!(
            std::fs::read(&entry).unwrap(),
            content,
            "{case}: left alone offline"
        );
        let again = vsc_codegen::generate(&spec(), &good).expect("derived again");
        assert!(again.to_string() == expected, "{case}: the code differs");
        assert_eq!(
            std::fs::read_to_string(&entry).unwrap(),
            original,
            "{case}: the entry is derived again and stored"
        );
    }
    // An entry that cannot be read at all: a directory in its place.
    std::fs::remove_file(&entry).unwrap();
    std::fs::create_dir(&entry).unwrap();
    let message = error_of(&offline);
    assert!(
        message.starts_with(&format!(
            "the cached derivation {} is corrupt (it cannot be read: ",
            entry.display()
        )),
        "{message}"
    );
    let again = vsc_codegen::generate(&spec(), &good).expect("derived again");
    assert!(
        again.to_string() == expected,
        "unreadable: the code differs"
    );
    assert_eq!(std::fs::read_to_string(&entry).unwrap(), original);
}

/// Runs `vsc-expand` on the slider in `dir` as a build would run the macro: with only
/// the `VSC_*` variables given and `path` first on PATH.
fn expand(dir: &Path, path: Option<&Path>, variables: &[(&str, &std::ffi::OsStr)]) -> Output {
    let file = plant_file(dir);
    let mut command = Command::new(env!("CARGO_BIN_EXE_vsc-expand"));
    command.arg(&file);
    for (name, _) in std::env::vars_os() {
        if name.to_string_lossy().starts_with("VSC_") {
            command.env_remove(name);
        }
    }
    if let Some(path) = path {
        let mut paths = vec![path.to_path_buf()];
        paths.extend(std::env::split_paths(
            &std::env::var_os("PATH").unwrap_or_default(),
        ));
        command.env("PATH", std::env::join_paths(paths).unwrap());
    }
    command.envs(variables.iter().copied());
    command.output().expect("vsc-expand runs")
}

/// The slider's declaration as a file `vsc-expand` reads.
fn plant_file(dir: &Path) -> PathBuf {
    let file = dir.join("plant.rs");
    std::fs::write(
        &file,
        "vsc::plant! {\n    pub struct Slider {\n        coordinates: [x, y],\n        velocities: [dx, dy],\n        parameters: { m: 2.0 },\n        inertia: [[m, 0.0], [0.0, m]],\n        bias: [0.0, 9.81 * m],\n        constraint: [x + y],\n    }\n}\n",
    )
    .unwrap();
    file
}

#[test]
fn the_warning_for_a_corrupt_entry_is_one_line_naming_it() {
    let dir = scratch("corrupt-warning");
    let python = casadi_python();
    let variables = [
        ("VSC_CACHE_DIR", dir.join("cache").into_os_string()),
        ("VSC_PYTHON", python.into_os_string()),
    ];
    let variables: Vec<(&str, &std::ffi::OsStr)> =
        variables.iter().map(|(n, v)| (*n, v.as_os_str())).collect();
    let first = expand(&dir, None, &variables);
    assert!(first.status.success(), "{first:?}");
    let entry = only_entry(&dir.join("cache"));
    let original = std::fs::read_to_string(&entry).unwrap();
    let gravity = 9.81f64.to_bits().to_string();
    let edited = original.replacen(&gravity, &19.81f64.to_bits().to_string(), 1);
    std::fs::write(&entry, edited).unwrap();
    let second = expand(&dir, None, &variables);
    assert!(second.status.success(), "{second:?}");
    assert_eq!(second.stdout, first.stdout, "the same code as before");
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert_eq!(
        stderr,
        format!(
            "vsc: warning: the cached derivation {} is corrupt (its content does not match its checksum); discarding it and deriving it again\n",
            entry.display()
        )
    );
}

/// A directory with a `python3` that has no CasADi and whose `-m venv` makes a fake
/// environment: its `python` is `real` (which has CasADi) except for `-m pip`, which
/// runs `pip` of this directory: it installs nothing and succeeds, or, while a file
/// `pip-hangs` is there, unpacks 2 000 files into the environment and hangs, while a
/// background process goes on adding files there every few milliseconds (for at most
/// a minute), as a real pip unpacking CasADi does; the pids are in `pip.pid` and
/// `writer.pid`.
fn fake_bin(dir: &Path, real: &Path) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let (bin_s, real_s) = (bin.display(), real.display());
    let python3 = format!(
        r#"#!/bin/sh
case "$1" in
-c) exec {real_s} "$@" ;;
-m) [ "$2" = venv ] || exit 9
    mkdir -p "$3/bin"
    printf '#!/bin/sh\n[ "$1" = -m ] && [ "$2" = pip ] && exec {bin_s}/pip "%s"\nexec {real_s} "$@"\n' "$3" > "$3/bin/python"
    chmod +x "$3/bin/python"
    exit 0 ;;
*) echo "vsc_bridge: cannot import casadi: ModuleNotFoundError(\"No module named 'casadi'\")" >&2
   exit 3 ;;
esac
"#
    );
    let pip = format!(
        r#"#!/bin/sh
if [ -e {bin_s}/pip-hangs ]; then
    mkdir -p "$1/lib/site-packages"
    i=0; while [ $i -lt 2000 ]; do i=$((i+1)); : > "$1/lib/site-packages/unpacked.$i"; done
    (while [ $i -lt 20000 ]; do i=$((i+1)); : > "$1/lib/site-packages/unpacked.$i"; sleep 0.003; done) </dev/null >/dev/null 2>&1 &
    echo $! > {bin_s}/writer.pid
    echo $$ > {bin_s}/pip.pid
    exec sleep 60 </dev/null >/dev/null 2>&1
fi
exit 0
"#
    );
    for (name, body) in [("python3", python3), ("pip", pip)] {
        let path = bin.join(name);
        std::fs::write(&path, body).unwrap();
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    bin
}

/// Processes a test started and must end: killed by pid when dropped.
struct Started(Vec<libc::pid_t>);

impl Drop for Started {
    fn drop(&mut self) {
        for &pid in &self.0 {
            // SAFETY: kill() with a pid this test's fake started; no memory involved.
            unsafe { libc::kill(pid, libc::SIGKILL) };
        }
    }
}

fn alive(pid: libc::pid_t) -> bool {
    // SAFETY: signal 0 only checks that the process exists.
    unsafe { libc::kill(pid, 0) == 0 }
}

#[test]
fn a_build_killed_mid_install_leaves_nothing_that_blocks_the_next() {
    let dir = scratch("killed");
    let bin = fake_bin(&dir, &casadi_python());
    let cache = dir.join("cache").into_os_string();
    let variables = [("VSC_CACHE_DIR", cache.as_os_str())];
    std::fs::write(bin.join("pip-hangs"), "").unwrap();
    let file = plant_file(&dir);
    // The first build, killed as rustc would be (SIGKILL) while pip runs.
    let mut command = Command::new(env!("CARGO_BIN_EXE_vsc-expand"));
    command.arg(&file).env("VSC_CACHE_DIR", &cache).env(
        "PATH",
        format!("{}:{}", bin.display(), std::env::var("PATH").unwrap()),
    );
    for (name, _) in std::env::vars_os() {
        if name.to_string_lossy().starts_with("VSC_") && name != "VSC_CACHE_DIR" {
            command.env_remove(name);
        }
    }
    let mut first = command
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !bin.join("pip.pid").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "pip never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(100));
    first.kill().unwrap();
    first.wait().unwrap();
    let pid = |name: &str| -> libc::pid_t {
        std::fs::read_to_string(bin.join(name))
            .unwrap()
            .trim()
            .parse()
            .unwrap()
    };
    let orphans = Started(vec![pid("writer.pid"), pid("pip.pid")]);
    assert!(
        orphans.0.iter().all(|&pid| alive(pid)),
        "pip outlives the build"
    );
    // The next build installs again and derives, while the orphan still writes.
    std::fs::remove_file(bin.join("pip-hangs")).unwrap();
    let second = expand(&dir, Some(&bin), &variables);
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert!(second.status.success(), "{stderr}");
    assert!(!stderr.contains("VSC_CACHE_DIR"), "{stderr}");
    assert!(stderr.contains("installing it once into"), "{stderr}");
    assert!(
        alive(orphans.0[0]),
        "the test must have run while pip still wrote"
    );
    assert!(dir.join("cache").join("venv").join(".vsc-ready").is_file());
}

#[test]
fn a_broken_private_environment_is_named_and_rebuilt() {
    let real = casadi_python();
    let system = Command::new("python3")
        .args(["-c", "import sys; print(sys.executable)"])
        .output()
        .expect("python3 runs");
    let system = PathBuf::from(String::from_utf8(system.stdout).unwrap().trim());
    for case in ["dangling", "half-finished", "without casadi"] {
        let dir = scratch(&format!("broken-{}", case.replace(' ', "-")));
        let bin = fake_bin(&dir, &real);
        let venv = dir.join("cache").join("venv");
        let python = venv.join("bin").join("python");
        std::fs::create_dir_all(python.parent().unwrap()).unwrap();
        let marker = venv.join(".vsc-ready");
        let reason = match case {
            "dangling" => {
                std::os::unix::fs::symlink("/nonexistent/python3.11", &python).unwrap();
                std::fs::write(&marker, "3.8.2").unwrap();
                format!(
                    "its interpreter {} is a dangling link to /nonexistent/python3.11",
                    python.display()
                )
            }
            "half-finished" => {
                std::os::unix::fs::symlink(&system, &python).unwrap();
                "a half-finished install: it has no `.vsc-ready`".to_string()
            }
            _ => {
                std::os::unix::fs::symlink(&system, &python).unwrap();
                std::fs::write(&marker, "3.8.2").unwrap();
                "CasADi cannot be imported: vsc_bridge: cannot import casadi: ModuleNotFoundError(\"No module named 'casadi'\")".to_string()
            }
        };
        let cache = dir.join("cache").into_os_string();
        let offline = expand(
            &dir,
            Some(&bin),
            &[("VSC_CACHE_DIR", &cache), ("VSC_OFFLINE", "1".as_ref())],
        );
        let stderr = String::from_utf8_lossy(&offline.stderr);
        assert!(!offline.status.success(), "{case}");
        assert!(
            stderr.contains(&format!(
                "vsc's private environment {} is broken ({reason}) and VSC_OFFLINE=1 forbids rebuilding it; unset VSC_OFFLINE",
                venv.display()
            )),
            "{case}: {stderr}"
        );
        let online = expand(&dir, Some(&bin), &[("VSC_CACHE_DIR", &cache)]);
        let stderr = String::from_utf8_lossy(&online.stderr);
        assert!(online.status.success(), "{case}: {stderr}");
        assert!(
            stderr.starts_with(&format!(
                "vsc: warning: vsc's private environment {} is broken ({reason}); rebuilding it\n",
                venv.display()
            )),
            "{case}: {stderr}"
        );
        assert!(marker.is_file() && python.is_file(), "{case}: rebuilt");
    }
}

#[test]
fn offline_without_casadi_refuses_to_install_and_says_how_to_get_it() {
    let dir = scratch("offline");
    let bin = fake_bin(&dir, &casadi_python());
    let cache = dir.join("cache").into_os_string();
    let offline = expand(
        &dir,
        Some(&bin),
        &[("VSC_CACHE_DIR", &cache), ("VSC_OFFLINE", "1".as_ref())],
    );
    let stderr = String::from_utf8_lossy(&offline.stderr);
    assert!(!offline.status.success());
    assert!(
        stderr.contains(
            "CasADi 3.8.2 is not available to `python3` (    vsc_bridge: cannot import casadi"
        ),
        "{stderr}"
    );
    assert!(
        stderr.contains(
            "VSC_OFFLINE=1 forbids installing it; run `python3 -m pip install casadi==3.8.2`"
        ),
        "{stderr}"
    );
    assert!(
        !dir.join("cache").join("venv").exists(),
        "nothing may be installed offline"
    );
}
