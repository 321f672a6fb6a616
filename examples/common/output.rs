//! Where the examples write their files, and the font their figures are drawn in.

use std::error::Error;
use std::fs;
use std::path::{Path, PathBuf};

use plotters::style::{FontStyle, register_font};

/// `<target>/<name>`, created if missing, where `<target>` is `CARGO_TARGET_DIR` or
/// `target` in the workspace root.
pub fn output_dir(name: &str) -> std::io::Result<PathBuf> {
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("target"),
        PathBuf::from,
    );
    let dir = target.join(name);
    fs::create_dir_all(&dir)?;
    Ok(dir)
}

/// Registers DejaVu Sans, embedded by the `dejavu` crate, as the figures'
/// `sans-serif`: no system font is assumed.
pub fn register_figure_font() -> Result<(), Box<dyn Error>> {
    register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
        .map_err(|_| "DejaVu Sans could not be loaded".into())
}
