//! The expansion cache: the macro's output for a declaration it expanded before.
//!
//! Cargo recompiles a crate, and so re-runs `plant!`, for any edit anywhere in it.
//! With the derivation cached, what is left of an expansion is the Rust side's own
//! work: parsing the declaration, checking it, building the request, decoding the
//! tapes and emitting the code, with every token crossing the proc-macro bridge one
//! by one. For a large plant that costs seconds (the 16-link chain written out in
//! full: 3.2–4.8 s). A hit here costs printing the declaration's tokens (one call
//! into rustc), hashing the text, reading one file and handing its text back to rustc
//! to lex (one more call).
//!
//! The key is the SHA-256 of
//! - the declaration, as rustc prints its tokens;
//! - vsc-codegen's version and the fingerprint of its sources (build.rs), so that a
//!   changed emitter never serves code it would no longer write;
//! - the declaring crate's directory (`CARGO_MANIFEST_DIR`, which a URDF path is
//!   relative to);
//! - the instruction budget (`VSC_MAX_OPERATIONS`), which decides whether a plant
//!   expands at all;
//! - the entry format.
//!
//! An entry (a [`cache::EXPANSION`]) starts with one line per file the declaration
//! read, `// vsc-file <sha256> <path>`, checked on every hit, then the output's text.
//! Only an expansion without errors is stored: the errors of a declaration are
//! reported by doing the work again.
//!
//! A declaration with an invisible group is never cached. rustc makes one for a
//! `macro_rules!` fragment (`$e:expr`) and prints it without delimiters, so that
//! `$e * 2.0` with `$e = a + b` and the declaration `a + b * 2.0` would print alike
//! and share a key.
//!
//! The output is handed to rustc as text on a miss too, so that a build reports the
//! same spans whether or not it hit. The emitter's tokens have the call site's span
//! anyway, except the names a declaration gives; from text, these get it as well.

use std::path::Path;

use proc_macro2::TokenStream;

use crate::bridge::Settings;
use crate::cache::{self, EXPANSION};
use crate::spec::PlantSpec;

/// The start of a line that names a file the declaration read.
const FILE_LINE: &str = "// vsc-file ";

/// The key of `declaration` (its tokens' text) under `settings`; `None` when it must
/// not be cached: caching is off, or a `VSC_*` variable is invalid (the full
/// expansion reports it).
pub fn key(declaration: &str, settings: &Settings) -> Option<String> {
    if !settings.use_cache || !settings.invalid.is_empty() {
        return None;
    }
    let manifest_dir = std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default();
    Some(cache::digest(&[
        declaration.as_bytes(),
        env!("CARGO_PKG_VERSION").as_bytes(),
        env!("VSC_CODEGEN_FINGERPRINT").as_bytes(),
        manifest_dir.as_encoded_bytes(),
        &(settings.max_operations as u64).to_le_bytes(),
        EXPANSION.header().as_bytes(),
    ]))
}

/// The cached output for `key` as source text, if there is an entry and every file
/// it read is unchanged. A corrupt entry gets a one-line warning on stderr and is
/// discarded: the caller expands again.
pub fn load(key: &str, settings: &Settings) -> Option<String> {
    match cache::load(&EXPANSION, &settings.cache_dir, key) {
        Ok(None) => None,
        Ok(Some((_, source))) => files_unchanged(&source).then_some(source),
        Err(corrupt) => {
            eprintln!("vsc: warning: {corrupt}; discarding it and expanding the declaration again");
            cache::discard(&corrupt);
            None
        }
    }
}

/// Stores `output`, the expansion of `spec` without errors, under `key`, and returns
/// its source text. If the entry cannot be written, the build goes on (with a
/// warning): it is only a cache.
pub fn store(key: &str, spec: &PlantSpec, output: &TokenStream, settings: &Settings) -> String {
    let mut source = String::new();
    if let Some(robot) = spec.dynamics.robot() {
        let path = robot.read_at.display().to_string();
        if path.contains(['\n', '\r']) {
            return output.to_string();
        }
        source.push_str(&format!("{FILE_LINE}{} {path}\n", robot.sha256));
    }
    source.push_str(&output.to_string());
    // A URDF edited since it was read is not stored: the next build reads it again.
    if files_unchanged(&source)
        && let Err(failure) = cache::store(&EXPANSION, &settings.cache_dir, key, &source)
    {
        eprintln!(
            "vsc: warning: cannot cache the expansion: cannot {} ({}); the next build expands it again",
            failure.action, failure.error
        );
    }
    source
}

/// Whether every `// vsc-file` line at the start of `source` names a file whose
/// content still has the recorded SHA-256. (A path that is not UTF-8 is never found,
/// so such a declaration is stored but never hit; one with a line break is not
/// stored.)
fn files_unchanged(source: &str) -> bool {
    source
        .lines()
        .map_while(|line| line.strip_prefix(FILE_LINE))
        .all(|rest| {
            rest.split_once(' ').is_some_and(|(sha256, path)| {
                std::fs::read(Path::new(path))
                    .is_ok_and(|content| cache::sha256(&content) == sha256)
            })
        })
}
