//! The derivation cache: one file per request, named by a content hash of everything
//! that determines the answer.

use std::fs;
use std::path::Path;

use sha2::{Digest, Sha256};

use super::{BridgeError, CASADI_VERSION, SCRIPT};

/// The cache key of a request: SHA-256 of (request, script, CasADi version, vsc-codegen
/// version), in hex.
pub fn key(request: &str) -> String {
    let mut hasher = Sha256::new();
    for part in [request, SCRIPT, CASADI_VERSION, env!("CARGO_PKG_VERSION")] {
        hasher.update((part.len() as u64).to_le_bytes());
        hasher.update(part.as_bytes());
    }
    hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// A temporary file name in `dir` that no other write, in this process or another,
/// uses at the same time: the process id and a per-process counter. (The process id
/// alone is shared by the threads of one test binary that derive in parallel: one
/// could rename a file another is still writing.)
pub fn temporary_path(dir: &Path, stem: &str) -> std::path::PathBuf {
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    dir.join(format!("{stem}.{}.{n}.tmp", std::process::id()))
}

/// The cached response for `key`, if there is one.
pub fn load(cache_dir: &Path, key: &str) -> Option<String> {
    fs::read_to_string(cache_dir.join("derivations").join(format!("{key}.json"))).ok()
}

/// Stores `response` under `key`, atomically (write a temporary file, then rename), so
/// that parallel builds never read half a file.
pub fn store(cache_dir: &Path, key: &str, response: &str) -> Result<(), BridgeError> {
    let dir = cache_dir.join("derivations");
    let io = |action: String| {
        move |e: std::io::Error| BridgeError::Io {
            action,
            error: e.to_string(),
        }
    };
    fs::create_dir_all(&dir).map_err(io(format!("create {}", dir.display())))?;
    let temporary = temporary_path(&dir, key);
    fs::write(&temporary, response).map_err(io(format!("write {}", temporary.display())))?;
    let target = dir.join(format!("{key}.json"));
    fs::rename(&temporary, &target).map_err(io(format!("write {}", target.display())))
}
