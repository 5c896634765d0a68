//! Report files written whole or not at all: the text goes to a temporary file in the same
//! folder, which is renamed over the target (a rename within one file system is atomic), so a
//! reader, a crash or a second signal never finds a half-written table.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};

/// Writes `bytes` to `path` through a temporary sibling renamed into place.
///
/// # Errors
/// The temporary file cannot be created or written, or the rename fails; each names `path`.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    let folder = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let cannot = || format!("cannot write {}", path.display());
    let mut tmp = tempfile::Builder::new()
        .prefix(".regrasp-")
        .suffix(".tmp")
        .tempfile_in(folder)
        .with_context(cannot)?;
    tmp.write_all(bytes).with_context(cannot)?;
    tmp.as_file().sync_data().with_context(cannot)?;
    tmp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("cannot move the new {} into place", path.display()))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_whole_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("table2.md");
        std::fs::write(&path, "old").unwrap();
        write_atomically(&path, b"new table").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new table");
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("table2.md")]);
        let missing = dir.path().join("no/such/folder/x.md");
        let err = write_atomically(&missing, b"x").unwrap_err();
        assert!(format!("{err:#}").contains("x.md"), "{err:#}");
    }
}
