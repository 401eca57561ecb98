//! Output files are written whole or not at all: to a temporary file in the same folder, then renamed.

use std::path::{Path, PathBuf};

use crate::Failure;

/// A temporary path next to `path`, with the same extension (plot backends choose the format by it).
pub fn temporary_beside(path: &Path) -> PathBuf {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let ext = path.extension().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    dir.join(format!(".{stem}.{}.tmp.{ext}", std::process::id()))
}

/// Runs `write` on a temporary path, then moves the file to `path`; removes the temporary file on failure.
pub fn write_via_temporary(path: &Path, write: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), Failure> {
    let tmp = temporary_beside(path);
    let result = write(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Failure::Run(format!("error: cannot write '{}': {e}", path.display())));
    }
    Ok(())
}

/// The plot format from a file name: svg or png, else a clear error.
pub fn plot_kind(path: &Path) -> Result<PlotKind, Failure> {
    by_extension(path, "--plot", &[("svg", PlotKind::Svg), ("png", PlotKind::Png)])
}

/// The choice that the file name's extension (any case) names among `choices`, else an input error for
/// the option `flag` listing the extensions.
pub fn by_extension<T: Copy>(path: &Path, flag: &str, choices: &[(&str, T)]) -> Result<T, Failure> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    if let Some(&(_, choice)) = choices.iter().find(|(e, _)| ext.as_deref() == Some(*e)) {
        return Ok(choice);
    }
    let names: Vec<String> = choices.iter().map(|(e, _)| format!(".{e}")).collect();
    Err(Failure::Input(format!("error: {flag} '{}': the file name must end in {}", path.display(), names.join(" or "))))
}

/// Picture formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotKind {
    /// Scalable vector graphics.
    Svg,
    /// Portable network graphics (bitmap).
    Png,
}
