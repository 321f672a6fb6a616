//! Where Python comes from and where vsc keeps its files, from the environment.

use std::path::PathBuf;
use std::time::Duration;

use super::CASADI_VERSION;

/// How the bridge finds Python and where it keeps its files.
#[derive(Clone, Debug)]
pub struct Settings {
    /// `VSC_PYTHON`: the interpreter to use; `None` means `python3`.
    pub python: Option<PathBuf>,
    /// `VSC_OFFLINE=1`: never install CasADi.
    pub offline: bool,
    /// `VSC_CACHE_DIR`: the derivation cache; by default `<cargo target dir>/vsc`.
    pub cache_dir: PathBuf,
    /// Where vsc's private Python environment with CasADi lives: `<VSC_CACHE_DIR>/venv`
    /// when that is set, otherwise one per machine user, `<user cache>/vsc/casadi-3.8.2`
    /// (see [`Settings::from_lookup`]).
    pub venv_dir: PathBuf,
    /// `VSC_TIMEOUT` (seconds): limit for one run of the bridge script; installing
    /// CasADi may take five times as long.
    pub timeout: Duration,
    /// Whether to read and write the derivation cache (`VSC_NO_CACHE=1` turns it off).
    pub use_cache: bool,
    /// `VSC_MAX_OPERATIONS`: the most operations one generated function may have
    /// (default [`DEFAULT_MAX_OPERATIONS`]); a larger one is a compile error rather
    /// than megabytes of emitted code.
    pub max_operations: usize,
    /// The `VSC_*` variables whose values could not be read, each as the message that
    /// names it and the expected form; deriving with any is an error, never a silent
    /// default.
    pub invalid: Vec<String>,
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

    /// Settings from `lookup`, which maps a variable name to its value. Only the
    /// [`VARIABLES`] are vsc's own; the private environment's default place also
    /// reads the platform's user cache directory: `XDG_CACHE_HOME` or `HOME/.cache`
    /// (Linux and other Unix), `HOME/Library/Caches` (macOS), `LOCALAPPDATA`
    /// (Windows), and falls back to the target directory without one.
    pub fn from_lookup(lookup: impl Fn(&str) -> Option<std::ffi::OsString>) -> Settings {
        let mut invalid = Vec::new();
        let mut flag = |name: &str, meaning: &str| {
            let value = lookup(name)?;
            match value
                .to_str()
                .map(|v| v.trim().to_ascii_lowercase())
                .as_deref()
            {
                Some("" | "0" | "false" | "no" | "off") => Some(false),
                Some("1" | "true" | "yes" | "on") => Some(true),
                _ => {
                    invalid.push(format!(
                        "`{name}={}` is not understood: set `{name}=1` to {meaning}, or `{name}=0` (or unset it) for the default",
                        value.to_string_lossy()
                    ));
                    None
                }
            }
        };
        let offline = flag("VSC_OFFLINE", "never install CasADi").unwrap_or(false);
        let no_cache = flag("VSC_NO_CACHE", "derive afresh on every expansion").unwrap_or(false);
        let mut count = |name: &str, unit: &str, default: u64| -> u64 {
            let Some(value) = lookup(name) else {
                return default;
            };
            match value.to_str().map(|v| v.trim().parse::<u64>()) {
                Some(Ok(n)) if n > 0 => n,
                _ => {
                    invalid.push(format!(
                        "`{name}={}` is not a whole number of {unit} greater than 0: set it to one, such as `{name}={}`, or unset it for the default ({default})",
                        value.to_string_lossy(),
                        default.saturating_mul(2)
                    ));
                    default
                }
            }
        };
        let timeout = count("VSC_TIMEOUT", "seconds", 300);
        let max_operations = count(
            "VSC_MAX_OPERATIONS",
            "operations",
            DEFAULT_MAX_OPERATIONS as u64,
        );
        let cache_dir = lookup("VSC_CACHE_DIR")
            .filter(|v| !v.is_empty())
            .map(PathBuf::from);
        Settings {
            python: lookup("VSC_PYTHON")
                .filter(|v| !v.is_empty())
                .map(PathBuf::from),
            offline,
            cache_dir: cache_dir.clone().unwrap_or_else(default_cache_dir),
            venv_dir: match cache_dir {
                Some(dir) => dir.join("venv"),
                None => user_cache_dir(&lookup).map_or_else(
                    || default_cache_dir().join("venv"),
                    |dir| dir.join("vsc").join(format!("casadi-{CASADI_VERSION}")),
                ),
            },
            timeout: Duration::from_secs(timeout),
            use_cache: !no_cache,
            max_operations: usize::try_from(max_operations).unwrap_or(usize::MAX),
            invalid,
        }
    }
}

/// The platform's per-user cache directory, from `lookup`.
fn user_cache_dir(lookup: &impl Fn(&str) -> Option<std::ffi::OsString>) -> Option<PathBuf> {
    let var = |name: &str| lookup(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    if cfg!(windows) {
        var("LOCALAPPDATA")
    } else if cfg!(target_os = "macos") {
        var("HOME").map(|home| home.join("Library").join("Caches"))
    } else {
        var("XDG_CACHE_HOME").or_else(|| var("HOME").map(|home| home.join(".cache")))
    }
}

/// The environment variables vsc reads. The macro's expansion names each in an
/// `option_env!`, so that cargo re-expands it when one changes.
pub const VARIABLES: [&str; 6] = [
    "VSC_PYTHON",
    "VSC_OFFLINE",
    "VSC_CACHE_DIR",
    "VSC_TIMEOUT",
    "VSC_NO_CACHE",
    "VSC_MAX_OPERATIONS",
];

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
    fn the_private_environment_is_per_user_unless_vsc_cache_dir_says_otherwise() {
        let on_linux = cfg!(all(unix, not(target_os = "macos")));
        let settings = Settings::from_lookup(|name| match name {
            "HOME" => Some("/home/ada".into()),
            "LOCALAPPDATA" => Some("C:\\Users\\ada\\AppData\\Local".into()),
            _ => None,
        });
        if on_linux {
            assert_eq!(
                settings.venv_dir,
                PathBuf::from("/home/ada/.cache/vsc/casadi-3.8.2")
            );
            let xdg = Settings::from_lookup(|name| match name {
                "HOME" => Some("/home/ada".into()),
                "XDG_CACHE_HOME" => Some("/var/cache/ada".into()),
                _ => None,
            });
            assert_eq!(
                xdg.venv_dir,
                PathBuf::from("/var/cache/ada/vsc/casadi-3.8.2")
            );
        }
        // The derivation cache stays with the target directory.
        assert!(settings.cache_dir.ends_with("vsc"));
        assert!(!settings.cache_dir.starts_with("/home/ada"));
        // VSC_CACHE_DIR moves both.
        let moved = Settings::from_lookup(|name| match name {
            "HOME" => Some("/home/ada".into()),
            "VSC_CACHE_DIR" => Some("/srv/vsc".into()),
            _ => None,
        });
        assert_eq!(moved.cache_dir, PathBuf::from("/srv/vsc"));
        assert_eq!(moved.venv_dir, PathBuf::from("/srv/vsc/venv"));
        // No user cache directory: beside the derivation cache.
        let homeless = Settings::from_lookup(|_| None);
        assert_eq!(homeless.venv_dir, homeless.cache_dir.join("venv"));
    }

    #[test]
    fn every_variable_read_is_listed_for_re_expansion() {
        let asked = std::cell::RefCell::new(Vec::new());
        Settings::from_lookup(|name| {
            asked.borrow_mut().push(name.to_owned());
            None
        });
        let asked = asked.into_inner();
        let own: Vec<&String> = asked.iter().filter(|n| n.starts_with("VSC_")).collect();
        for name in &own {
            assert!(
                VARIABLES.contains(&name.as_str()),
                "{name} is read but not tracked"
            );
        }
        for name in VARIABLES {
            assert!(
                asked.iter().any(|n| n == name),
                "{name} is tracked but never read"
            );
        }
    }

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
        assert!(defaults.invalid.is_empty());
    }

    #[test]
    fn unreadable_values_are_named_with_the_expected_form() {
        let settings = Settings::from_lookup(|name| match name {
            "VSC_TIMEOUT" => Some("abc".into()),
            "VSC_MAX_OPERATIONS" => Some("lots".into()),
            "VSC_OFFLINE" => Some("sometimes".into()),
            "VSC_NO_CACHE" => Some("true".into()),
            _ => None,
        });
        let [offline, timeout, operations] = settings.invalid.as_slice() else {
            panic!("three values are invalid: {:?}", settings.invalid);
        };
        assert!(
            offline.starts_with("`VSC_OFFLINE=sometimes` is not understood: set `VSC_OFFLINE=1`"),
            "{offline}"
        );
        assert!(
            timeout.starts_with("`VSC_TIMEOUT=abc` is not a whole number of seconds"),
            "{timeout}"
        );
        assert!(
            operations.starts_with("`VSC_MAX_OPERATIONS=lots` is not a whole number of operations"),
            "{operations}"
        );
        assert!(!settings.use_cache, "`true` is a yes");
        for zero in ["0", "-5", "1.5", " "] {
            let settings =
                Settings::from_lookup(|name| (name == "VSC_TIMEOUT").then(|| zero.into()));
            assert_eq!(settings.invalid.len(), 1, "VSC_TIMEOUT={zero:?}");
        }
    }
}
