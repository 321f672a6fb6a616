//! Where Python comes from and where vsc keeps its files, from the environment.

use std::path::PathBuf;
use std::time::Duration;

/// How the bridge finds Python and where it keeps its files.
#[derive(Clone, Debug)]
pub struct Settings {
    /// `VSC_PYTHON`: the interpreter to use; `None` means `python3`.
    pub python: Option<PathBuf>,
    /// `VSC_OFFLINE=1`: never install CasADi.
    pub offline: bool,
    /// `VSC_CACHE_DIR`: derivation cache and private Python environment; by default
    /// `<cargo target dir>/vsc`.
    pub cache_dir: PathBuf,
    /// `VSC_TIMEOUT` (seconds): limit for one run of the bridge script; installing
    /// CasADi may take five times as long.
    pub timeout: Duration,
    /// Whether to read and write the derivation cache (`VSC_NO_CACHE=1` turns it off).
    pub use_cache: bool,
    /// `VSC_MAX_OPERATIONS`: the most operations one generated function may have
    /// (default [`DEFAULT_MAX_OPERATIONS`]); a larger one is a compile error rather
    /// than megabytes of emitted code.
    pub max_operations: usize,
}

/// The default instruction budget of one generated function (`VSC_MAX_OPERATIONS`).
///
/// About 10 MB of emitted Rust and minutes of rustc. The planar 16-link chain's largest
/// function (`ns_vsc`) has about 16 000 operations, so the budget only stops symbolic
/// blow-ups, not large robots.
pub const DEFAULT_MAX_OPERATIONS: usize = 200_000;

impl Settings {
    /// Settings from the process environment.
    pub fn from_env() -> Settings {
        Settings::from_lookup(|name| std::env::var_os(name))
    }

    /// Settings from `lookup`, which maps a variable name to its value.
    pub fn from_lookup(lookup: impl Fn(&str) -> Option<std::ffi::OsString>) -> Settings {
        let flag = |name: &str| lookup(name).is_some_and(|v| !v.is_empty() && v != "0");
        let timeout = lookup("VSC_TIMEOUT")
            .and_then(|v| v.to_str().and_then(|s| s.trim().parse::<u64>().ok()))
            .unwrap_or(300);
        Settings {
            python: lookup("VSC_PYTHON")
                .filter(|v| !v.is_empty())
                .map(PathBuf::from),
            offline: flag("VSC_OFFLINE"),
            cache_dir: lookup("VSC_CACHE_DIR")
                .filter(|v| !v.is_empty())
                .map_or_else(default_cache_dir, PathBuf::from),
            timeout: Duration::from_secs(timeout),
            use_cache: !flag("VSC_NO_CACHE"),
            max_operations: lookup("VSC_MAX_OPERATIONS")
                .and_then(|v| v.to_str().and_then(|s| s.trim().parse::<usize>().ok()))
                .unwrap_or(DEFAULT_MAX_OPERATIONS),
        }
    }
}

/// `<target dir>/vsc`, found from where cargo built this crate: its build script's
/// `OUT_DIR` is `<target dir>/<profile>/build/vsc-codegen-<hash>/out`.
fn default_cache_dir() -> PathBuf {
    let out_dir = PathBuf::from(env!("OUT_DIR"));
    let target = out_dir.ancestors().nth(4).filter(|_| {
        out_dir.ancestors().nth(2).and_then(|b| b.file_name()) == Some("build".as_ref())
    });
    match target {
        Some(target) => target.join("vsc"),
        None => out_dir.join("vsc"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variables_are_read_and_defaults_apply() {
        let settings = Settings::from_lookup(|name| match name {
            "VSC_PYTHON" => Some("/opt/py/bin/python".into()),
            "VSC_OFFLINE" => Some("1".into()),
            "VSC_TIMEOUT" => Some("12".into()),
            "VSC_MAX_OPERATIONS" => Some(" 5000 ".into()),
            _ => None,
        });
        assert_eq!(settings.python, Some(PathBuf::from("/opt/py/bin/python")));
        assert!(settings.offline);
        assert_eq!(settings.timeout, Duration::from_secs(12));
        assert!(settings.use_cache);
        assert_eq!(settings.max_operations, 5000);
        assert!(settings.cache_dir.ends_with("vsc"));

        let defaults = Settings::from_lookup(|name| (name == "VSC_OFFLINE").then(|| "0".into()));
        assert_eq!(defaults.python, None);
        assert!(!defaults.offline);
        assert_eq!(defaults.timeout, Duration::from_secs(300));
        assert_eq!(defaults.max_operations, DEFAULT_MAX_OPERATIONS);
    }
}
