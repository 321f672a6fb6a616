//! Finding a Python with CasADi, installing CasADi into a private environment when
//! there is none, and running the bridge script with a time limit.
//!
//! The interpreter is `VSC_PYTHON` when that is set, and only that: one without
//! CasADi is an error with the fixes, never a silent switch to another. Otherwise it
//! is vsc's private environment when that is ready, then `python3`, and the private
//! environment is (re)built when neither has CasADi.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use super::{BridgeError, CASADI_VERSION, Response, SCRIPT, Settings, derivation_key};
use crate::cache;

/// Exit code of the script when `import casadi` fails (docs/BRIDGE.md).
const EXIT_NO_CASADI: i32 = 3;
/// Exit code of the script when CasADi is not the pinned version.
const EXIT_WRONG_CASADI: i32 = 4;
/// Lines of a failing command's stderr shown to the user.
const TAIL_LINES: usize = 20;
/// Characters of an answer that is not the protocol quoted in a message.
const QUOTE_CHARS: usize = 80;
/// A Python statement that prints [`PROBE_ANSWER`] under Python 3 and nothing like it
/// under anything else: how a failure of the interpreter is told from a failure of
/// the script.
const PROBE: &str = "import sys; sys.stdout.write('vsc-probe %d' % sys.version_info[0])";
/// What [`PROBE`] prints under Python 3.
const PROBE_ANSWER: &str = "vsc-probe 3";

/// Runs the bridge script on `request` and returns its response, as text and parsed.
pub fn run_bridge(request: &str, settings: &Settings) -> Result<(String, Response), BridgeError> {
    let script = write_script(&settings.cache_dir)?;
    if let Some(python) = &settings.python {
        let chosen = format!("`VSC_PYTHON={}`", python.display());
        return match run(python, &chosen, &script, request, settings.timeout)? {
            Ran::Succeeded(text, response) => Ok((text, response)),
            Ran::LacksCasadi(detail) => Err(BridgeError::ChosenLacksCasadi {
                python: python.display().to_string(),
                detail,
            }),
        };
    }
    let venv = Venv(settings.venv_dir.clone());
    // A private environment made earlier is the interpreter known to work: use it
    // before probing python3 again. If it does not work, it is broken, not python3.
    let broken = match venv.state() {
        State::Absent => None,
        State::Broken(reason) => Some(reason),
        State::Ready => {
            let chosen = format!("vsc's private interpreter `{}`", venv.python().display());
            match run(&venv.python(), &chosen, &script, request, settings.timeout) {
                Ok(Ran::Succeeded(text, response)) => return Ok((text, response)),
                Ok(Ran::LacksCasadi(detail)) => Some(format!(
                    "CasADi cannot be imported: {}",
                    detail.lines().last().unwrap_or_default().trim()
                )),
                Err(BridgeError::NoInterpreter { error, .. }) => {
                    Some(format!("its interpreter cannot be started: {error}"))
                }
                Err(BridgeError::NotPython { did, .. }) => {
                    Some(format!("its interpreter does not run Python 3: it {did}"))
                }
                Err(other) => return Err(other),
            }
        }
    };
    let base = PathBuf::from("python3");
    let lacks_casadi = match run(&base, "`python3`", &script, request, settings.timeout)? {
        Ran::Succeeded(text, response) => return Ok((text, response)),
        Ran::LacksCasadi(detail) => detail,
    };
    if settings.offline {
        return Err(match broken {
            Some(reason) => BridgeError::BrokenVenv {
                venv: venv.0.display().to_string(),
                reason,
            },
            None => BridgeError::Offline {
                chosen: "`python3`".to_string(),
                detail: lacks_casadi,
            },
        });
    }
    if let Some(reason) = &broken {
        eprintln!(
            "vsc: warning: vsc's private environment {} is broken ({reason}); rebuilding it",
            venv.0.display()
        );
    }
    venv.create(&base, settings, broken.is_some())?;
    let python = venv.python();
    let chosen = format!("vsc's private interpreter `{}`", python.display());
    match run(&python, &chosen, &script, request, settings.timeout)? {
        Ran::Succeeded(text, response) => Ok((text, response)),
        Ran::LacksCasadi(detail) => Err(BridgeError::ImportFailed {
            python: python.display().to_string(),
            stderr_tail: detail,
        }),
    }
}

/// Writes the shipped script next to the cache (once per script version) and returns
/// its path.
fn write_script(cache_dir: &Path) -> Result<PathBuf, BridgeError> {
    let dir = cache_dir.join("bridge");
    let path = dir.join(format!("vsc_bridge-{}.py", &derivation_key("")[..16]));
    if path.is_file() {
        return Ok(path);
    }
    fs::create_dir_all(&dir).map_err(io(format!("create {}", dir.display())))?;
    let temporary = cache::temporary_path(&dir, "vsc_bridge");
    fs::write(&temporary, SCRIPT).map_err(io(format!("write {}", temporary.display())))?;
    fs::rename(&temporary, &path).map_err(io(format!("write {}", path.display())))?;
    Ok(path)
}

/// The [`BridgeError::Io`] of a failed `action`.
fn io(action: String) -> impl FnOnce(std::io::Error) -> BridgeError {
    move |e| BridgeError::Io {
        action,
        error: e.to_string(),
    }
}

/// vsc's private virtual environment with CasADi.
struct Venv(PathBuf);

/// What is found where the private environment belongs.
enum State {
    /// Nothing: it was never made.
    Absent,
    /// Complete, as far as can be seen without running it.
    Ready,
    /// There, but unusable, and why.
    Broken(String),
}

impl Venv {
    fn python(&self) -> PathBuf {
        python_in(&self.0)
    }

    fn marker(&self) -> PathBuf {
        self.0.join(".vsc-ready")
    }

    fn state(&self) -> State {
        if !self.0.exists() {
            return State::Absent;
        }
        if !self.marker().is_file() {
            return State::Broken("a half-finished install: it has no `.vsc-ready`".into());
        }
        let python = self.python();
        match fs::metadata(&python) {
            Ok(_) => State::Ready,
            Err(error) => State::Broken(match fs::read_link(&python) {
                Ok(target) => format!(
                    "its interpreter {} is a dangling link to {}",
                    python.display(),
                    target.display()
                ),
                Err(_) => format!("its interpreter {} is missing ({error})", python.display()),
            }),
        }
    }

    /// A sibling of the environment's directory: `<name><suffix>`.
    fn sibling(&self, suffix: &str) -> PathBuf {
        let mut name = self.0.file_name().unwrap_or_default().to_os_string();
        name.push(suffix);
        self.0.with_file_name(name)
    }

    /// Creates the environment from `base` and installs the pinned CasADi, once, or
    /// again if it is `broken`.
    ///
    /// A file lock serializes parallel builds; the operating system releases it when
    /// the process that holds it dies, so a build killed mid-install leaves no stale
    /// lock. The environment is built in a directory of its own and renamed into place
    /// when complete (marker included), so that a half-made environment is never at
    /// the final path, and an installer that outlived a killed build, still writing
    /// into its directory, never meets the next build's files.
    fn create(&self, base: &Path, settings: &Settings, broken: bool) -> Result<(), BridgeError> {
        let parent = self.0.parent().unwrap_or(Path::new("."));
        fs::create_dir_all(parent).map_err(io(format!("create {}", parent.display())))?;
        let lock_path = self.sibling(".lock");
        let lock =
            fs::File::create(&lock_path).map_err(io(format!("create {}", lock_path.display())))?;
        let marker_before = fs::read(self.marker()).ok();
        lock.lock()
            .map_err(io(format!("lock {}", lock_path.display())))?;
        // Built by another build while this one waited for the lock: a new marker.
        if matches!(self.state(), State::Ready)
            && (!broken || fs::read(self.marker()).ok() != marker_before)
        {
            return Ok(());
        }
        self.remove_leftovers();
        eprintln!(
            "vsc: CasADi {CASADI_VERSION} not found for {}; installing it once into {} (set VSC_PYTHON to an interpreter that has it, or VSC_OFFLINE=1 to forbid this)",
            base.display(),
            self.0.display()
        );
        let building = self.sibling(&format!(".building.{}", std::process::id()));
        if building.exists() {
            fs::remove_dir_all(&building).map_err(io(format!("remove {}", building.display())))?;
        }
        let install_timeout = settings.timeout.saturating_mul(5);
        let requirement = format!("casadi=={CASADI_VERSION}");
        let steps: [(&Path, Vec<&str>); 2] = [
            (base, vec!["-m", "venv", path_str(&building)]),
            (
                &python_in(&building),
                vec![
                    "-m",
                    "pip",
                    "install",
                    "--disable-pip-version-check",
                    "--no-input",
                    "--quiet",
                    &requirement,
                ],
            ),
        ];
        for (program, args) in steps {
            let command = format!("{} {}", program.display(), args.join(" "));
            match execute(program, &args, None, install_timeout) {
                Ok(finished) if finished.status.success() => {}
                Ok(finished) => {
                    return Err(BridgeError::InstallFailed {
                        command,
                        stderr_tail: tail(&(finished.stderr + &finished.stdout)),
                    });
                }
                Err(Failure::Spawn(error)) => {
                    return Err(BridgeError::InstallFailed {
                        command,
                        stderr_tail: error,
                    });
                }
                Err(Failure::Timeout(seconds)) => {
                    return Err(BridgeError::Timeout { command, seconds });
                }
            }
        }
        // Unique, so that a build waiting for the lock sees that this one rebuilt it.
        let stamp = format!(
            "{CASADI_VERSION}\n{} {:?}\n",
            std::process::id(),
            std::time::SystemTime::now()
        );
        let marker = building.join(".vsc-ready");
        fs::write(&marker, stamp).map_err(io(format!("write {}", marker.display())))?;
        if self.0.exists() {
            // Moved aside rather than deleted in place: a directory something still
            // writes into cannot always be deleted, but it can be renamed.
            let old = self.sibling(&format!(".stale.{}", std::process::id()));
            fs::rename(&self.0, &old).map_err(io(format!(
                "move the broken {} aside to {}",
                self.0.display(),
                old.display()
            )))?;
            let _ = fs::remove_dir_all(&old);
        }
        fs::rename(&building, &self.0).map_err(io(format!(
            "move the new environment {} to {}",
            building.display(),
            self.0.display()
        )))
    }

    /// Deletes what killed or failed builds left beside the environment, as far as it
    /// can be deleted: run under the lock, so no other vsc build is using it, but an
    /// installer that outlived its build may still be writing into it, and is left
    /// alone.
    fn remove_leftovers(&self) {
        let (Some(parent), Some(name)) = (self.0.parent(), self.0.file_name()) else {
            return;
        };
        let name = name.to_string_lossy();
        let Ok(entries) = fs::read_dir(parent) else {
            return;
        };
        for entry in entries.flatten() {
            let file_name = entry.file_name();
            let file_name = file_name.to_string_lossy();
            let leftover = [".building.", ".stale."]
                .iter()
                .any(|kind| file_name.starts_with(&format!("{name}{kind}")));
            if leftover {
                let _ = fs::remove_dir_all(entry.path());
            }
        }
    }
}

/// The interpreter of the virtual environment in `dir`.
fn python_in(dir: &Path) -> PathBuf {
    if cfg!(windows) {
        dir.join("Scripts").join("python.exe")
    } else {
        dir.join("bin").join("python")
    }
}

fn path_str(path: &Path) -> &str {
    path.to_str().unwrap_or(".")
}

/// What a run of the bridge script came to, when it was not an error.
enum Ran {
    /// A response, as text and parsed.
    Succeeded(String, Response),
    /// The script said that CasADi cannot be imported or is another version.
    LacksCasadi(String),
}

/// Why a command did not finish.
enum Failure {
    Spawn(String),
    Timeout(u64),
}

/// Runs the bridge script under `python` (described to the user as `chosen`) and
/// tells what happened: a failure of the interpreter (it cannot start, it is not
/// Python 3) is told from a failure of the script.
fn run(
    python: &Path,
    chosen: &str,
    script: &Path,
    request: &str,
    timeout: Duration,
) -> Result<Ran, BridgeError> {
    let finished =
        execute(python, &[path_str(script)], Some(request), timeout).map_err(|failure| {
            match failure {
                Failure::Spawn(error) => BridgeError::NoInterpreter {
                    chosen: chosen.to_string(),
                    error,
                },
                Failure::Timeout(seconds) => BridgeError::Timeout {
                    command: format!("{} {}", python.display(), script.display()),
                    seconds,
                },
            }
        })?;
    let code = finished.status.code();
    if code == Some(0) {
        return match serde_json::from_str::<Response>(&finished.stdout) {
            Ok(response) => Ok(Ran::Succeeded(finished.stdout, response)),
            Err(error) if runs_python3(python, timeout) => Err(BridgeError::BadResponse {
                python: python.display().to_string(),
                detail: format!("{}: {error}", quote_output(&finished.stdout)),
            }),
            Err(_) => Err(BridgeError::NotPython {
                chosen: chosen.to_string(),
                did: format!(
                    "exited with status 0 without answering the vsc protocol ({})",
                    quote_output(&finished.stdout)
                ),
                stderr_tail: tail(&finished.stderr),
            }),
        };
    }
    // The script's own words for a missing or wrong CasADi (docs/BRIDGE.md); an exit
    // code alone could come from any program.
    let says_lacks_casadi = match code {
        Some(EXIT_NO_CASADI) => finished.stderr.contains("vsc_bridge: cannot import casadi"),
        Some(EXIT_WRONG_CASADI) => finished.stderr.starts_with("casadi "),
        _ => false,
    };
    if says_lacks_casadi {
        Ok(Ran::LacksCasadi(tail(&finished.stderr)))
    } else if runs_python3(python, timeout) {
        Err(BridgeError::ScriptFailed {
            python: python.display().to_string(),
            status: describe(finished.status),
            stderr_tail: tail(&finished.stderr),
        })
    } else {
        Err(BridgeError::NotPython {
            chosen: chosen.to_string(),
            did: format!(
                "{} without answering the vsc protocol ({})",
                describe(finished.status),
                quote_output(&finished.stdout),
            ),
            stderr_tail: tail(&finished.stderr),
        })
    }
}

/// Whether `python` runs Python 3 code ([`PROBE`]).
fn runs_python3(python: &Path, timeout: Duration) -> bool {
    execute(python, &["-c", PROBE], None, timeout)
        .is_ok_and(|finished| finished.stdout.trim_end() == PROBE_ANSWER)
}

/// "exited with status 2", "was killed by signal 9", as a message says it.
fn describe(status: ExitStatus) -> String {
    if let Some(code) = status.code() {
        return format!("exited with status {code}");
    }
    #[cfg(unix)]
    if let Some(signal) = std::os::unix::process::ExitStatusExt::signal(&status) {
        return format!("was killed by signal {signal}");
    }
    format!("ended with {status}")
}

/// What a program wrote to stdout, for a message: nothing, or its first line quoted.
fn quote_output(stdout: &str) -> String {
    let Some(first) = stdout.lines().find(|line| !line.trim().is_empty()) else {
        return "it wrote nothing to stdout".to_string();
    };
    let mut quoted: String = first.chars().take(QUOTE_CHARS).collect();
    if quoted.len() < first.len() {
        quoted.push_str("...");
    }
    format!("it wrote `{quoted}`")
}

struct Finished {
    status: ExitStatus,
    stdout: String,
    stderr: String,
}

/// Runs `program args`, feeding `input` to its stdin, killing it after `timeout`.
///
/// The input is written on a thread of its own while stdout and stderr are read on
/// two others, so that a large request or answer cannot deadlock on full pipes; the
/// writer ignores a pipe closed by a program that exits without reading (its exit
/// status and output tell what happened) and never raises SIGPIPE, which would kill
/// rustc. Output still held open by a process the program left running is waited for
/// only until `timeout`.
fn execute(
    program: &Path,
    args: &[&str],
    input: Option<&str>,
    timeout: Duration,
) -> Result<Finished, Failure> {
    let mut child = Command::new(program)
        .args(args)
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .stdin(if input.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| Failure::Spawn(e.to_string()))?;
    if let Some(mut stdin) = child.stdin.take() {
        let input = input.unwrap_or_default().to_string();
        // Not joined: a process the program started may hold the pipe open without
        // reading; the thread ends when that process does.
        std::thread::spawn(move || {
            ignore_sigpipe_on_this_thread();
            let _ = stdin.write_all(input.as_bytes());
        });
    }
    let reader = |pipe: Option<Box<dyn Read + Send>>| {
        let (sender, receiver) = mpsc::channel();
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut pipe) = pipe {
                let _ = pipe.read_to_end(&mut bytes);
            }
            let _ = sender.send(String::from_utf8_lossy(&bytes).into_owned());
        });
        receiver
    };
    let stdout = reader(
        child
            .stdout
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let stderr = reader(
        child
            .stderr
            .take()
            .map(|p| Box::new(p) as Box<dyn Read + Send>),
    );
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if start.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(Failure::Timeout(timeout.as_secs()));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(Failure::Spawn(e.to_string())),
        }
    };
    let deadline = start + timeout;
    let collect = |receiver: mpsc::Receiver<String>| {
        receiver
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
            .map_err(|_| Failure::Timeout(timeout.as_secs()))
    };
    Ok(Finished {
        status,
        stdout: collect(stdout)?,
        stderr: collect(stderr)?,
    })
}

/// Blocks SIGPIPE for the calling thread, so that writing into a pipe whose reader
/// has gone fails with `EPIPE` instead of killing the process. rustc, unlike most Rust
/// programs, runs with SIGPIPE's default action (terminate), and a proc macro runs
/// inside it. The signal a failed write raises is directed at the writing thread; left
/// pending there, it is discarded when the thread ends.
#[cfg(unix)]
fn ignore_sigpipe_on_this_thread() {
    // SAFETY: `set` is initialized by sigemptyset before use, and pthread_sigmask only
    // changes the calling thread's signal mask.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGPIPE);
        libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut());
    }
}

/// Windows has no SIGPIPE: a write into a closed pipe is an error.
#[cfg(not(unix))]
fn ignore_sigpipe_on_this_thread() {}

/// The last lines of `text`, indented for an error message.
fn tail(text: &str) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let start = lines.len().saturating_sub(TAIL_LINES);
    lines[start..]
        .iter()
        .map(|line| format!("    {line}"))
        .collect::<Vec<_>>()
        .join("\n")
}
