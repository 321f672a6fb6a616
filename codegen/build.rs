//! Gives the crate an OUT_DIR inside the target directory, from which the default
//! location of vsc's cache is found (see src/bridge/settings.rs), and a fingerprint of
//! its own sources, `VSC_CODEGEN_FINGERPRINT`: part of the key of every cached
//! expansion (src/expansion.rs), so that a changed emitter never serves code it would
//! no longer write. A published version's sources never change, but a path or git
//! dependency's do, without a new version number.

use std::fs;
use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    let mut files = Vec::new();
    for dir in ["src", "python"] {
        println!("cargo::rerun-if-changed={dir}");
        collect(Path::new(dir), &mut files);
    }
    files.sort();
    let mut hasher = Sha256::new();
    for file in &files {
        let content =
            fs::read(file).unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
        for part in [file.to_string_lossy().as_bytes(), &content] {
            hasher.update((part.len() as u64).to_le_bytes());
            hasher.update(part);
        }
    }
    let fingerprint: String = hasher
        .finalize()
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    println!("cargo::rustc-env=VSC_CODEGEN_FINGERPRINT={fingerprint}");
}

/// Every Rust and Python source under `dir`, recursively (not `__pycache__`'s files).
fn collect(dir: &Path, files: &mut Vec<PathBuf>) {
    let entries =
        fs::read_dir(dir).unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()));
    for entry in entries {
        let path = entry
            .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
            .path();
        if path.is_dir() {
            collect(&path, files);
        } else if path.extension().is_some_and(|e| e == "rs" || e == "py") {
            files.push(path);
        }
    }
}
