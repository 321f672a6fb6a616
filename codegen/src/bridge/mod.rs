//! The bridge to CasADi: a JSON request to a Python script, instruction tapes back,
//! cached by content hash so that Python runs once per declaration.

mod python;
mod request;
pub(crate) mod response;
mod settings;

use std::fmt;

use crate::cache::{self, DERIVATION};

pub use request::{Request, request};
pub use response::{Diagnostic, Instruction, Response, Tape};
pub use settings::{DEFAULT_MAX_OPERATIONS, Settings, VARIABLES};

/// The CasADi version the bridge script requires; part of every cache key.
pub const CASADI_VERSION: &str = "3.8.2";

/// The bridge script, shipped inside this crate.
pub const SCRIPT: &str = include_str!("../../python/vsc_bridge.py");

/// Why the derivation could not be obtained. Each message says what happened and how
/// to fix it.
#[derive(Debug)]
pub enum BridgeError {
    /// The interpreter could not be started.
    NoInterpreter {
        /// How it was chosen, e.g. "`VSC_PYTHON=/usr/bin/python9`" or "`python3`".
        chosen: String,
        /// The operating system's error.
        error: String,
    },
    /// CasADi is missing and `VSC_OFFLINE=1` forbids installing it.
    Offline {
        /// The interpreter that lacks CasADi.
        chosen: String,
        /// What it said.
        detail: String,
    },
    /// Creating the private environment or installing CasADi into it failed.
    InstallFailed {
        /// The command that failed.
        command: String,
        /// The tail of its output.
        stderr_tail: String,
    },
    /// CasADi was installed but still cannot be imported.
    ImportFailed {
        /// The interpreter.
        python: String,
        /// The tail of its stderr.
        stderr_tail: String,
    },
    /// The bridge script failed.
    ScriptFailed {
        /// The interpreter.
        python: String,
        /// Its exit status.
        status: String,
        /// The tail of its stderr.
        stderr_tail: String,
    },
    /// A command took longer than allowed.
    Timeout {
        /// The command.
        command: String,
        /// The limit, in seconds.
        seconds: u64,
    },
    /// The script's answer is not valid protocol JSON, from an interpreter that runs
    /// Python 3.
    BadResponse {
        /// The interpreter.
        python: String,
        /// What it wrote and why that is not a response.
        detail: String,
    },
    /// The interpreter ran the script but is not Python 3 (`/bin/true`, `/bin/sh`).
    NotPython {
        /// How it was chosen, as for [`BridgeError::NoInterpreter`].
        chosen: String,
        /// What it did instead of answering, e.g. "exited with status 0 without
        /// answering the vsc protocol (it wrote nothing to stdout)".
        did: String,
        /// The tail of its stderr, empty if it wrote none.
        stderr_tail: String,
    },
    /// The interpreter `VSC_PYTHON` names has no usable CasADi.
    ChosenLacksCasadi {
        /// The interpreter.
        python: String,
        /// What the script said.
        detail: String,
    },
    /// vsc's private environment is broken and `VSC_OFFLINE=1` forbids rebuilding it.
    BrokenVenv {
        /// Its directory.
        venv: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A cache entry failed its integrity check and `VSC_OFFLINE=1` forbids deriving it
    /// again.
    CorruptCache(crate::cache::Corrupt),
    /// `VSC_*` variables whose values vsc cannot read, each as the message that says so.
    InvalidSettings(Vec<String>),
    /// Reading or writing vsc's cache directory failed.
    Io {
        /// What was being done.
        action: String,
        /// The operating system's error.
        error: String,
    },
}

impl fmt::Display for BridgeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BridgeError::NoInterpreter { chosen, error } => write!(
                f,
                "vsc needs Python 3 at build time, but {chosen} could not be started ({error}); set VSC_PYTHON to a Python 3 interpreter, e.g. `VSC_PYTHON=/usr/bin/python3 cargo build`"
            ),
            BridgeError::Offline { chosen, detail } => write!(
                f,
                "CasADi {CASADI_VERSION} is not available to {chosen} ({detail}) and VSC_OFFLINE=1 forbids installing it; run `{chosen_cmd} -m pip install casadi=={CASADI_VERSION}`, or point VSC_PYTHON at an interpreter that has it, or unset VSC_OFFLINE to let vsc install it into a private environment",
                chosen_cmd = chosen.trim_matches('`').trim_start_matches("VSC_PYTHON=")
            ),
            BridgeError::InstallFailed {
                command,
                stderr_tail,
            } => write!(
                f,
                "vsc could not install CasADi {CASADI_VERSION}: `{command}` failed:\n{stderr_tail}\ncheck that the package index is reachable, or install it yourself (`pip install casadi=={CASADI_VERSION}`) and set VSC_PYTHON to that interpreter"
            ),
            BridgeError::ImportFailed {
                python,
                stderr_tail,
            } => write!(
                f,
                "CasADi is installed for `{python}` but cannot be imported:\n{stderr_tail}\nreinstall it (`{python} -m pip install --force-reinstall casadi=={CASADI_VERSION}`), or delete vsc's private environment (that interpreter's environment folder) to have it recreated"
            ),
            BridgeError::ScriptFailed {
                python,
                status,
                stderr_tail,
            } => write!(
                f,
                "the CasADi bridge script failed under `{python}` ({status}):\n{stderr_tail}\nthis is a bug in vsc unless the message above says otherwise; please report it with the declaration"
            ),
            BridgeError::Timeout { command, seconds } => write!(
                f,
                "`{command}` did not finish within {seconds} s; raise the limit with VSC_TIMEOUT=<seconds>"
            ),
            BridgeError::BadResponse { python, detail } => write!(
                f,
                "`{python}` ran the CasADi bridge script but answered something that is not the vsc protocol ({detail}); if that interpreter prints to stdout when it starts (sitecustomize, usercustomize), make it stop, otherwise this is a bug in vsc, please report it"
            ),
            BridgeError::NotPython {
                chosen,
                did,
                stderr_tail,
            } => {
                write!(
                    f,
                    "{chosen} {did}, and it does not run Python 3 code; set VSC_PYTHON to a Python 3 interpreter, e.g. `VSC_PYTHON=/usr/bin/python3 cargo build`, or unset it to use `python3`"
                )?;
                if stderr_tail.trim().is_empty() {
                    Ok(())
                } else {
                    write!(f, "; its stderr ends:\n{stderr_tail}")
                }
            }
            BridgeError::ChosenLacksCasadi { python, detail } => write!(
                f,
                "`VSC_PYTHON={python}` has no usable CasADi {CASADI_VERSION}; install it into that interpreter (`{python} -m pip install casadi=={CASADI_VERSION}`), or unset VSC_PYTHON to let vsc install it into its private environment:\n{detail}"
            ),
            BridgeError::BrokenVenv { venv, reason } => write!(
                f,
                "vsc's private environment {venv} is broken ({reason}) and VSC_OFFLINE=1 forbids rebuilding it; unset VSC_OFFLINE to have vsc rebuild it, or set VSC_PYTHON to an interpreter that has CasADi {CASADI_VERSION}"
            ),
            BridgeError::CorruptCache(corrupt) => write!(
                f,
                "{corrupt}, and VSC_OFFLINE=1 forbids deriving it again; delete the file and build once without VSC_OFFLINE=1, or restore the derivation cache from a good copy"
            ),
            BridgeError::InvalidSettings(messages) => write!(f, "{}", messages.join("\n")),
            BridgeError::Io { action, error } => write!(
                f,
                "vsc could not {action} ({error}); set VSC_CACHE_DIR to a writable directory"
            ),
        }
    }
}

impl std::error::Error for BridgeError {}

/// Derives what `request` asks for: from the cache if this exact request was derived
/// before, otherwise by running the bridge script (provisioning CasADi if needed).
///
/// # Errors
///
/// Every way running Python can fail, each as a [`BridgeError`] that says how to fix it.
pub fn derive(request: &Request, settings: &Settings) -> Result<Response, BridgeError> {
    Ok(respond(request, settings)?.1)
}

/// Derives what `request` asks for, as [`derive`] does, and also returns the response's
/// `c_source`: CasADi's own C code for the requested functions, present when the
/// request has `"c_source": true` and the model checks passed (docs/BRIDGE.md).
///
/// # Errors
///
/// As [`derive`].
#[cfg(feature = "bench")]
pub fn derive_with_c_source(
    request: &Request,
    settings: &Settings,
) -> Result<(Response, Option<String>), BridgeError> {
    #[derive(serde::Deserialize)]
    struct CSource {
        #[serde(default)]
        c_source: Option<String>,
    }
    let (text, response) = respond(request, settings)?;
    let c: CSource = serde_json::from_str(&text).map_err(|e| BridgeError::BadResponse {
        python: "the derivation".into(),
        detail: e.to_string(),
    })?;
    Ok((response, c.c_source))
}

/// The cache key of a request: SHA-256 of (request, script, CasADi version, vsc-codegen
/// version, entry format), in hex.
pub(crate) fn derivation_key(request: &str) -> String {
    cache::digest(&[
        request.as_bytes(),
        SCRIPT.as_bytes(),
        CASADI_VERSION.as_bytes(),
        env!("CARGO_PKG_VERSION").as_bytes(),
        DERIVATION.header().as_bytes(),
    ])
}

/// The response for `request`, as text and parsed, from the cache or from a run of
/// the bridge script.
///
/// A cache entry that fails its integrity check, or does not parse, is named in a
/// one-line warning on stderr (which cargo shows, as it shows the install notice),
/// discarded and derived again; with `VSC_OFFLINE=1` it is an error instead.
fn respond(request: &Request, settings: &Settings) -> Result<(String, Response), BridgeError> {
    if !settings.invalid.is_empty() {
        return Err(BridgeError::InvalidSettings(settings.invalid.clone()));
    }
    let text = serde_json::to_string(request)
        .expect("a request serializes: its maps have string keys and nothing else can fail");
    let key = derivation_key(&text);
    if settings.use_cache {
        let cached = cache::load(&DERIVATION, &settings.cache_dir, &key).and_then(|entry| {
            entry
                .map(
                    |(path, text)| match serde_json::from_str::<Response>(&text) {
                        Ok(response) => Ok((text, response)),
                        Err(error) => Err(cache::Corrupt {
                            kind: &DERIVATION,
                            path,
                            reason: format!("it does not parse: {error}"),
                        }),
                    },
                )
                .transpose()
        });
        match cached {
            Ok(Some(hit)) => return Ok(hit),
            Ok(None) => {}
            Err(corrupt) if settings.offline => return Err(BridgeError::CorruptCache(corrupt)),
            Err(corrupt) => {
                eprintln!("vsc: warning: {corrupt}; discarding it and deriving it again");
                cache::discard(&corrupt);
            }
        }
    }
    let (text, response) = python::run_bridge(&text, settings)?;
    if settings.use_cache {
        cache::store(&DERIVATION, &settings.cache_dir, &key, &text).map_err(|failure| {
            BridgeError::Io {
                action: failure.action,
                error: failure.error,
            }
        })?;
    }
    Ok((text, response))
}
