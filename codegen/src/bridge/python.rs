//! Finding a Python with CasADi, installing CasADi into a private environment when
//! there is none, and running the bridge script with a time limit.

use std::fs;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use super::{BridgeError, CASADI_VERSION, SCRIPT, Settings, cache};

/// Exit code of the script when `import casadi` fails (docs/BRIDGE.md).
const EXIT_NO_CASADI: i32 = 3;
/// Exit code of the script when CasADi is not the pinned version.
const EXIT_WRONG_CASADI: i32 = 4;
/// Lines of a failing command's stderr shown to the user.
const TAIL_LINES: usize = 20;

/// Runs the bridge script on `request` and returns its standard output.
pub fn run_bridge(request: &str, settings: &Settings) -> Result<String, BridgeError> {
    let script = write_script(&settings.cache_dir)?;
    let venv = Venv(settings.venv_dir.clone());
    let (base, chosen) = match &settings.python {
        Some(path) => (path.clone(), format!("`VSC_PYTHON={}`", path.display())),
        None => (PathBuf::from("python3"), "`python3`".to_string()),
    };
    // Without VSC_PYTHON, a private environment made earlier is the interpreter that
    // is known to work: use it before probing python3 again.
    let first = if settings.python.is_none() && venv.is_ready() {
        venv.python()
    } else {
        base.clone()
    };
    let lacks_casadi = match run(&first, &script, request, settings.timeout) {
        Ok(Ran::Succeeded(stdout)) => return Ok(stdout),
        Ok(Ran::LacksCasadi(detail)) => detail,
        Ok(Ran::Failed { status, stderr }) => {
            return Err(BridgeError::ScriptFailed {
                python: first.display().to_string(),
                status,
                stderr_tail: tail(&stderr),
            });
        }
        Err(Failure::Spawn(error)) => return Err(BridgeError::NoInterpreter { chosen, error }),
        Err(Failure::Timeout(seconds)) => {
            return Err(BridgeError::Timeout {
                command: format!("{} {}", first.display(), script.display()),
                seconds,
            });
        }
    };
    if !venv.is_ready() {
        if settings.offline {
            return Err(BridgeError::Offline {
                chosen,
                detail: lacks_casadi,
            });
        }
        venv.create(&base, settings)?;
    }
    let python = venv.python();
    match run(&python, &script, request, settings.timeout) {
        Ok(Ran::Succeeded(stdout)) => Ok(stdout),
        Ok(Ran::LacksCasadi(detail)) => Err(BridgeError::ImportFailed {
            python: python.display().to_string(),
            stderr_tail: detail,
        }),
        Ok(Ran::Failed { status, stderr }) => Err(BridgeError::ScriptFailed {
            python: python.display().to_string(),
            status,
            stderr_tail: tail(&stderr),
        }),
        Err(Failure::Spawn(error)) => Err(BridgeError::NoInterpreter {
            chosen: format!("vsc's private interpreter `{}`", python.display()),
            error,
        }),
        Err(Failure::Timeout(seconds)) => Err(BridgeError::Timeout {
            command: format!("{} {}", python.display(), script.display()),
            seconds,
        }),
    }
}

/// Writes the shipped script next to the cache (once per script version) and returns
/// its path.
fn write_script(cache_dir: &Path) -> Result<PathBuf, BridgeError> {
    let dir = cache_dir.join("bridge");
    let path = dir.join(format!("vsc_bridge-{}.py", &cache::key("")[..16]));
    if path.is_file() {
        return Ok(path);
    }
    let io = |action: String| {
        move |e: std::io::Error| BridgeError::Io {
            action,
            error: e.to_string(),
        }
    };
    fs::create_dir_all(&dir).map_err(io(format!("create {}", dir.display())))?;
    let temporary = cache::temporary_path(&dir, "vsc_bridge");
    fs::write(&temporary, SCRIPT).map_err(io(format!("write {}", temporary.display())))?;
    fs::rename(&temporary, &path).map_err(io(format!("write {}", path.display())))?;
    Ok(path)
}

/// vsc's private virtual environment with CasADi.
struct Venv(PathBuf);

impl Venv {
    fn python(&self) -> PathBuf {
        if cfg!(windows) {
            self.0.join("Scripts").join("python.exe")
        } else {
            self.0.join("bin").join("python")
        }
    }

    fn marker(&self) -> PathBuf {
        self.0.join(".vsc-ready")
    }

    fn is_ready(&self) -> bool {
        self.marker().is_file()
    }

    /// Creates the environment from `base` and installs the pinned CasADi, once: a file
    /// lock serializes parallel builds, and the marker file is written last so a
    /// half-made environment is never used.
    fn create(&self, base: &Path, settings: &Settings) -> Result<(), BridgeError> {
        let io = |action: String| {
            move |e: std::io::Error| BridgeError::Io {
                action,
                error: e.to_string(),
            }
        };
        let parent = self.0.parent().unwrap_or(Path::new("."));
        fs::create_dir_all(parent).map_err(io(format!("create {}", parent.display())))?;
        let mut lock_name = self.0.file_name().unwrap_or_default().to_os_string();
        lock_name.push(".lock");
        let lock_path = self.0.with_file_name(lock_name);
        let lock =
            fs::File::create(&lock_path).map_err(io(format!("create {}", lock_path.display())))?;
        lock.lock()
            .map_err(io(format!("lock {}", lock_path.display())))?;
        if self.is_ready() {
            return Ok(());
        }
        if self.0.exists() {
            fs::remove_dir_all(&self.0)
                .map_err(io(format!("remove the half-made {}", self.0.display())))?;
        }
        eprintln!(
            "vsc: CasADi {CASADI_VERSION} not found for {}; installing it once into {} (set VSC_PYTHON to an interpreter that has it, or VSC_OFFLINE=1 to forbid this)",
            base.display(),
            self.0.display()
        );
        let install_timeout = settings.timeout * 5;
        let requirement = format!("casadi=={CASADI_VERSION}");
        let steps: [(&Path, Vec<&str>); 2] = [
            (base, vec!["-m", "venv", path_str(&self.0)]),
            (
                &self.python(),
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
        fs::write(self.marker(), CASADI_VERSION)
            .map_err(io(format!("write {}", self.marker().display())))
    }
}

fn path_str(path: &Path) -> &str {
    path.to_str().unwrap_or(".")
}

/// What a run of the bridge script came to.
enum Ran {
    Succeeded(String),
    LacksCasadi(String),
    Failed { status: String, stderr: String },
}

/// Why a command did not finish.
enum Failure {
    Spawn(String),
    Timeout(u64),
}

fn run(python: &Path, script: &Path, request: &str, timeout: Duration) -> Result<Ran, Failure> {
    let finished = execute(python, &[path_str(script)], Some(request), timeout)?;
    Ok(match finished.status.code() {
        Some(0) => Ran::Succeeded(finished.stdout),
        Some(EXIT_NO_CASADI | EXIT_WRONG_CASADI) => Ran::LacksCasadi(tail(&finished.stderr)),
        _ => Ran::Failed {
            status: finished.status.to_string(),
            stderr: finished.stderr,
        },
    })
}

struct Finished {
    status: ExitStatus,
    stdout: String,
    stderr: String,
}

/// Runs `program args`, feeding `input` to its stdin, killing it after `timeout`.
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
    let stdin = child.stdin.take();
    let input = input.unwrap_or_default().to_string();
    // Write and read on threads so that a large request or answer cannot deadlock on
    // full pipes.
    let writer = std::thread::spawn(move || {
        if let Some(mut stdin) = stdin {
            // A script that exits early closes the pipe; its exit status tells why.
            let _ = stdin.write_all(input.as_bytes());
        }
    });
    let reader = |pipe: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut text = String::new();
            if let Some(mut pipe) = pipe {
                let _ = pipe.read_to_string(&mut text);
            }
            text
        })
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
    let _ = writer.join();
    Ok(Finished {
        status,
        stdout: stdout.join().unwrap_or_default(),
        stderr: stderr.join().unwrap_or_default(),
    })
}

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
