//! Report files written whole or not at all: the text goes to a temporary file in the same
//! folder, which is renamed over the target (a rename within one file system is atomic), so a
//! reader, a crash or a second signal never finds a half-written table.

use std::io::Write;
use std::path::Path;

use crate::EvalError;

/// Writes `bytes` to `path` through a temporary sibling renamed into place.
///
/// # Errors
/// The temporary file cannot be created or written, or the rename fails; each names `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), EvalError> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let cannot = |source| EvalError::Io {
        what: format!("cannot write {}", path.display()),
        source,
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".regrasp-")
        .suffix(".tmp")
        .tempfile_in(folder)
        .map_err(cannot)?;
    tmp.write_all(bytes).map_err(cannot)?;
    tmp.as_file().sync_data().map_err(cannot)?;
    tmp.persist(path).map_err(|e| EvalError::Io {
        what: format!("cannot move the new {} into place", path.display()),
        source: e.error,
    })?;
    Ok(())
}
