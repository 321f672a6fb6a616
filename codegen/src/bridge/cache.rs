//! The derivation cache: one file per request, named by a content hash of everything
//! that determines the answer, and holding a checksum of its own content.
//!
//! An entry is one header line, `vsc-derivation sha256=<hex>`, the SHA-256 of the rest,
//! then the response exactly as the script wrote it. The checksum catches an entry
//! that was edited (one constant changed and still valid JSON), truncated or emptied.

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use super::{BridgeError, CASADI_VERSION, SCRIPT};

/// The start of an entry's header line; the hex digest follows.
const HEADER: &str = "vsc-derivation sha256=";

/// The cache key of a request: SHA-256 of (request, script, CasADi version, vsc-codegen
/// version, entry format), in hex.
pub fn key(request: &str) -> String {
    let mut hasher = Sha256::new();
    for part in [
        request,
        SCRIPT,
        CASADI_VERSION,
        env!("CARGO_PKG_VERSION"),
        HEADER,
    ] {
        hasher.update((part.len() as u64).to_le_bytes());
        hasher.update(part.as_bytes());
    }
    hex(&hasher.finalize())
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A cache entry that cannot be read or fails its integrity check.
#[derive(Debug)]
pub struct Corrupt {
    /// The entry's file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub reason: String,
}

impl fmt::Display for Corrupt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the cached derivation {} is corrupt ({})",
            self.path.display(),
            self.reason
        )
    }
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

fn entry_path(cache_dir: &Path, key: &str) -> PathBuf {
    cache_dir.join("derivations").join(format!("{key}.json"))
}

/// The cached response for `key` and the file it came from, if there is one.
///
/// # Errors
///
/// An entry that exists but cannot be read, or whose content does not match its
/// checksum.
pub fn load(cache_dir: &Path, key: &str) -> Result<Option<(PathBuf, String)>, Corrupt> {
    let path = entry_path(cache_dir, key);
    let bytes = match fs::read(&path) {
        Ok(bytes) => bytes,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(error) => {
            return Err(Corrupt {
                path,
                reason: format!("it cannot be read: {error}"),
            });
        }
    };
    match check(&bytes) {
        Ok(response) => Ok(Some((path, response))),
        Err(reason) => Err(Corrupt { path, reason }),
    }
}

/// The response an entry holds, if its header's checksum matches it.
fn check(bytes: &[u8]) -> Result<String, String> {
    if bytes.is_empty() {
        return Err("it is empty".into());
    }
    let newline = bytes.iter().position(|&b| b == b'\n');
    let header = newline.map_or(bytes, |n| &bytes[..n]);
    let Some(digest) = std::str::from_utf8(header)
        .ok()
        .and_then(|header| header.strip_prefix(HEADER))
    else {
        return Err(format!("it does not start with `{HEADER}<checksum>`"));
    };
    let Some(newline) = newline else {
        return Err("it ends after its header".into());
    };
    let body = &bytes[newline + 1..];
    if hex(&Sha256::digest(body)) != digest {
        return Err("its content does not match its checksum".into());
    }
    String::from_utf8(body.to_vec()).map_err(|_| "it is not UTF-8".into())
}

/// Removes a corrupt entry (a file, or a directory in its place), if it can be removed;
/// the next store replaces a file anyway.
pub fn discard(corrupt: &Corrupt) {
    if fs::remove_file(&corrupt.path).is_err() {
        let _ = fs::remove_dir_all(&corrupt.path);
    }
}

/// Stores `response` under `key` with its checksum, atomically (write a temporary
/// file, then rename), so that parallel builds never read half a file.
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
    let entry = format!("{HEADER}{}\n{response}", hex(&Sha256::digest(response)));
    fs::write(&temporary, entry).map_err(io(format!("write {}", temporary.display())))?;
    let target = entry_path(cache_dir, key);
    fs::rename(&temporary, &target).map_err(io(format!("write {}", target.display())))
}
