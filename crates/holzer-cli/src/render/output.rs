//! Output files never destroy anything: a target must be absent or a regular file that may be written and is
//! none of the command's inputs; the file is written whole to an unpredictable, exclusively created
//! temporary file beside the target, then renamed over it.
//!
//! Exit codes: a target that is not a place for an output (a symbolic link, folder, FIFO, device, socket, or
//! one of the inputs) is bad input, exit 2; a target the file system will not let us write (a read-only file,
//! a missing folder, no permission, a full disk) is a failed output, exit 1, like every other write error.

use std::fs::{File, Metadata};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

use crate::{interrupt, Failure};

/// A file the command reads, which no output may replace.
pub struct Input {
    /// What it is, for messages: "model file", "pressure curve", ...
    pub what: &'static str,
    /// The path as the command reads it.
    pub path: PathBuf,
}

/// Refuses, before any work is done, every output in `outputs` that is not absent or a writable regular file,
/// or that is one of `inputs` (also under another path, through a link or a hard link).
pub fn check_outputs(outputs: &[Option<&Path>], inputs: &[Input]) -> Result<(), Failure> {
    for path in outputs.iter().flatten() {
        let Some(meta) = check_target(path)? else { continue };
        if let Some(input) = inputs.iter().find(|i| same_file(path, &meta, &i.path)) {
            return Err(Failure::Input(format!(
                "error: cannot write '{}': it is the {} '{}', an input of this command; choose another file name",
                path.display(),
                input.what,
                input.path.display()
            )));
        }
    }
    Ok(())
}

/// Whether the output `path` (whose metadata is `meta`) and `input` are one file: the same device and inode
/// on unix, so another path, a symbolic link or a hard link to it count as the same file; elsewhere the
/// canonical paths (links and `..` resolved).
fn same_file(path: &Path, meta: &Metadata, input: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        let _ = path;
        std::fs::metadata(input).is_ok_and(|m| (m.dev(), m.ino()) == (meta.dev(), meta.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        matches!((path.canonicalize(), input.canonicalize()), (Ok(a), Ok(b)) if a == b)
    }
}

/// Checks that `path` may receive an output: absent (its folder existing), or a regular file that may be
/// written. Returns the file's metadata when it exists.
fn check_target(path: &Path) -> Result<Option<Metadata>, Failure> {
    let shown = path.display();
    let meta = match std::fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            check_folder(path)?;
            return Ok(None);
        }
        Err(e) => return Err(Failure::Run(format!("error: cannot write '{shown}': {e}"))),
    };
    if let Some(kind) = not_regular(&meta) {
        let advice = if meta.file_type().is_symlink() {
            "holzer neither writes through nor replaces a link; give the path of the file itself"
        } else {
            "an output must be a regular file; choose a file name"
        };
        return Err(Failure::Input(format!("error: cannot write '{shown}': it is {kind}; {advice}")));
    }
    // The mode bits catch a read-only file even for root, who may open anything; the open (for writing, without
    // truncating) catches a file of another user. Either way the file is left as it is.
    let writable = std::fs::OpenOptions::new().write(true).open(path);
    if meta.permissions().readonly() || writable.is_err() {
        return Err(Failure::Run(format!(
            "error: cannot write '{shown}': the file is read-only; it is left unchanged"
        )));
    }
    Ok(Some(meta))
}

/// What a file that is not a regular file is, in words; `None` for a regular file.
fn not_regular(meta: &Metadata) -> Option<&'static str> {
    let t = meta.file_type();
    if t.is_file() {
        return None;
    }
    if t.is_symlink() {
        return Some("a symbolic link");
    }
    if t.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let kinds = [
            (t.is_fifo(), "a named pipe (FIFO)"),
            (t.is_char_device(), "a character device"),
            (t.is_block_device(), "a block device"),
            (t.is_socket(), "a socket"),
        ];
        if let Some((_, kind)) = kinds.iter().find(|(is, _)| *is) {
            return Some(kind);
        }
    }
    Some("not a regular file")
}

/// The folder a new file at `path` goes into, which must exist.
fn check_folder(path: &Path) -> Result<(), Failure> {
    let dir = folder(path);
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(()),
        Ok(_) => {
            Err(Failure::Run(format!("error: cannot write '{}': '{}' is not a folder", path.display(), dir.display())))
        }
        Err(_) => Err(Failure::Run(format!(
            "error: cannot write '{}': the folder '{}' does not exist",
            path.display(),
            dir.display()
        ))),
    }
}

/// The folder of `path`: its parent, or the current folder for a bare file name.
fn folder(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// A temporary file beside an output, known to the interrupt handler from its creation until it is renamed
/// or removed, so that an interrupted run leaves nothing behind.
struct Temporary(Option<NamedTempFile>);

impl Temporary {
    /// Creates the temporary for `target`: `.<stem>.<random>.tmp.<ext>` in the same folder (so the rename
    /// stays on one file system), exclusively (no file, link or FIFO of that name is ever opened), keeping the
    /// extension because plot backends choose the format by it.
    fn create(target: &Path) -> std::io::Result<Temporary> {
        let stem = target.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let ext = target.extension().map(|s| format!(".tmp.{}", s.to_string_lossy())).unwrap_or(".tmp".into());
        let prefix = format!(".{stem}.");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(&ext).rand_bytes(8);
        // The mode a plain create gives (0666 less the umask), not the temporary files' private 0600.
        #[cfg(unix)]
        builder.permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666));
        interrupt::with_live(|live| {
            let file = builder.tempfile_in(folder(target))?;
            live.push(file.path().to_path_buf());
            Ok(Temporary(Some(file)))
        })
    }

    /// Runs `write` on the temporary's path and open file.
    fn write(&mut self, write: impl FnOnce(&Path, &mut File) -> Result<(), String>) -> Result<(), String> {
        let file = self.0.as_mut().ok_or("the temporary file is gone")?;
        let path = file.path().to_path_buf();
        write(&path, file.as_file_mut())
    }

    /// Renames the temporary over `target` (which is replaced, not followed, if it is a link by now).
    fn persist(mut self, target: &Path) -> std::io::Result<()> {
        let Some(file) = self.0.take() else { return Ok(()) };
        interrupt::with_live(|live| {
            interrupt::forget(live, file.path());
            // On failure the error holds the temporary, removed as it drops here.
            file.persist(target).map(drop).map_err(|e| e.error)
        })
    }
}

impl Drop for Temporary {
    fn drop(&mut self) {
        if let Some(file) = self.0.take() {
            interrupt::with_live(|live| {
                interrupt::forget(live, file.path());
                drop(file);
            });
        }
    }
}

/// Runs `write` on a new temporary file beside `path` (given its path, for plot backends that open it
/// themselves, and its open file), then renames it to `path`; the temporary is removed on failure. The target
/// is checked as [`check_outputs`] does, again, right before.
pub fn write_via_temporary(
    path: &Path,
    write: impl FnOnce(&Path, &mut File) -> Result<(), String>,
) -> Result<(), Failure> {
    check_target(path)?;
    let fail = |e: String| Failure::Run(format!("error: cannot write '{}': {e}", path.display()));
    let mut tmp = Temporary::create(path).map_err(|e| fail(e.to_string()))?;
    tmp.write(write).map_err(fail)?;
    tmp.persist(path).map_err(|e| fail(e.to_string()))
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

#[cfg(test)]
mod tests {
    use super::*;

    fn refusal(path: &Path) -> String {
        match check_target(path) {
            Err(Failure::Input(m)) => m,
            Err(Failure::Run(m)) => panic!("exit 1 for {}: {m}", path.display()),
            Ok(_) => panic!("{} accepted", path.display()),
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_device_or_folder_is_no_target() {
        assert!(refusal(Path::new("/dev/null")).contains("'/dev/null': it is a character device"));
        assert!(refusal(Path::new("/")).contains("it is a folder"));
    }
}
