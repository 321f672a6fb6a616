//! vsc's on-disk cache: files named by a content hash of everything that determines
//! them, each holding a checksum of its own content.
//!
//! An entry is one header line, `<kind's header><hex>`, the SHA-256 of the rest, then
//! the content. The checksum catches an entry that was edited (one constant changed
//! and still valid JSON or Rust), truncated or emptied. What is cached is a [`Kind`]:
//! the bridge's derivations and the macro's expansions.

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

/// One kind of cache entry: where its files live and how they start.
#[derive(Debug)]
pub struct Kind {
    /// What an entry is, for messages: "derivation".
    pub noun: &'static str,
    /// Its directory under the cache directory.
    dir: &'static str,
    /// Its files' extension.
    extension: &'static str,
    /// The start of its header line; the hex digest follows.
    header: &'static str,
}

/// The bridge's answer to a request (docs/BRIDGE.md), keyed by the request.
pub const DERIVATION: Kind = Kind {
    noun: "derivation",
    dir: "derivations",
    extension: "json",
    header: "vsc-derivation sha256=",
};

/// The macro's output for a declaration, as Rust source text, keyed by the
/// declaration's text (see `crate::expansion`).
pub const EXPANSION: Kind = Kind {
    noun: "expansion",
    dir: "expansions",
    extension: "rs",
    header: "// vsc-expansion sha256=",
};

impl Kind {
    /// Its header, which is part of its keys: a change of format misses every entry.
    pub fn header(&self) -> &'static str {
        self.header
    }
}

/// SHA-256 of `parts`, each prefixed by its length so that no two lists of parts
/// hash alike, in hex: a cache key.
pub fn digest(parts: &[&[u8]]) -> String {
    let mut hasher = Sha256::new();
    for part in parts {
        hasher.update((part.len() as u64).to_le_bytes());
        hasher.update(part);
    }
    hex(&hasher.finalize())
}

/// SHA-256 of `bytes` in hex.
pub fn sha256(bytes: &[u8]) -> String {
    hex(&Sha256::digest(bytes))
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// A cache entry that cannot be read or fails its integrity check.
#[derive(Debug)]
pub struct Corrupt {
    /// What the entry is.
    pub kind: &'static Kind,
    /// The entry's file.
    pub path: PathBuf,
    /// What is wrong with it.
    pub reason: String,
}

impl fmt::Display for Corrupt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the cached {} {} is corrupt ({})",
            self.kind.noun,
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

/// The file of the entry of `kind` for `key`.
pub fn entry_path(kind: &Kind, cache_dir: &Path, key: &str) -> PathBuf {
    cache_dir
        .join(kind.dir)
        .join(format!("{key}.{}", kind.extension))
}

/// The content of the entry of `kind` for `key` and the file it came from, if there
/// is one.
///
/// # Errors
///
/// An entry that exists but cannot be read, or whose content does not match its
/// checksum.
pub fn load(
    kind: &'static Kind,
    cache_dir: &Path,
    key: &str,
) -> Result<Option<(PathBuf, String)>, Corrupt> {
    let path = entry_path(kind, cache_dir, key);
    let bytes = match fs::read(&path) {
        Ok(bytes) => bytes,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(error) => {
            return Err(Corrupt {
                kind,
                path,
                reason: format!("it cannot be read: {error}"),
            });
        }
    };
    match check(kind.header, &bytes) {
        Ok(content) => Ok(Some((path, content))),
        Err(reason) => Err(Corrupt { kind, path, reason }),
    }
}

/// The content an entry holds, if its header's checksum matches it.
fn check(header_start: &str, bytes: &[u8]) -> Result<String, String> {
    if bytes.is_empty() {
        return Err("it is empty".into());
    }
    let newline = bytes.iter().position(|&b| b == b'\n');
    let header = newline.map_or(bytes, |n| &bytes[..n]);
    let Some(digest) = std::str::from_utf8(header)
        .ok()
        .and_then(|header| header.strip_prefix(header_start))
    else {
        return Err(format!("it does not start with `{header_start}<checksum>`"));
    };
    let Some(newline) = newline else {
        return Err("it ends after its header".into());
    };
    let body = &bytes[newline + 1..];
    if sha256(body) != digest {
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

/// A file operation on the cache that failed.
#[derive(Debug)]
pub struct IoFailure {
    /// What was being done: "write <file>".
    pub action: String,
    /// The operating system's error.
    pub error: String,
}

/// Stores `content` under `key` with its checksum, atomically (write a temporary
/// file, then rename), so that parallel builds never read half a file.
pub fn store(kind: &Kind, cache_dir: &Path, key: &str, content: &str) -> Result<(), IoFailure> {
    let dir = cache_dir.join(kind.dir);
    let io = |action: String| {
        move |e: std::io::Error| IoFailure {
            action,
            error: e.to_string(),
        }
    };
    fs::create_dir_all(&dir).map_err(io(format!("create {}", dir.display())))?;
    let temporary = temporary_path(&dir, key);
    let entry = format!("{}{}\n{content}", kind.header, sha256(content.as_bytes()));
    let target = entry_path(kind, cache_dir, key);
    let written = fs::write(&temporary, entry)
        .map_err(io(format!("write {}", temporary.display())))
        .and_then(|()| {
            fs::rename(&temporary, &target).map_err(io(format!("write {}", target.display())))
        });
    if written.is_err() {
        // Nothing is left behind: a half-written temporary file only takes space.
        let _ = fs::remove_file(&temporary);
    }
    written
}
