//! One writer per output: an exclusive advisory lock held for the whole run.
//!
//! The lock is taken on a sidecar file (`F.lock` beside an output file `F`, `DIR/.regrasp.lock`
//! inside an output folder), not on the output itself, so that the output may be truncated,
//! rewritten or renamed into place while the lock holds. The sidecar carries the holder's pid
//! and command, for the error a second writer prints; it is removed when the run ends.
//!
//! The lock is `std::fs::File::try_lock` (stable since Rust 1.89, the workspace's
//! `rust-version`): `flock(LOCK_EX | LOCK_NB)` on Unix, `LockFileEx` on Windows. It is released
//! by the kernel when the process dies, however it dies, so a killed run never leaves a stale
//! lock behind (only, at worst, a stale sidecar file, which the next run takes over).

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};

/// Held for as long as the output is being written; dropping it releases the lock and removes
/// the sidecar.
#[derive(Debug)]
pub struct OutputLock {
    file: File,
    path: PathBuf,
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Remove the sidecar while still holding the lock: a writer that opened it meanwhile
        // notices, once it gets the lock, that the path no longer names its file, and retries.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

/// The sidecar lock file of the output file `out`: `out` with `.lock` appended.
pub fn lock_path_of_file(out: &Path) -> PathBuf {
    let mut name = out.as_os_str().to_owned();
    name.push(".lock");
    PathBuf::from(name)
}

/// Takes the lock on the output file `out` for the command `what` (e.g. `collect`).
///
/// # Errors
/// One line naming `out` and, if known, the pid and command holding it, when another process
/// writes it; or the sidecar's I/O error.
pub fn lock_output_file(out: &Path, what: &str) -> Result<OutputLock> {
    lock(out, &lock_path_of_file(out), what)
}

/// Takes the lock on the output folder `dir` (which must exist) for the command `what`.
///
/// # Errors
/// As [`lock_output_file`].
pub fn lock_output_dir(dir: &Path, what: &str) -> Result<OutputLock> {
    lock(dir, &dir.join(".regrasp.lock"), what)
}

fn lock(out: &Path, lock_path: &Path, what: &str) -> Result<OutputLock> {
    // A holder that ends between our open and our lock removes the path: retry a few times.
    for _ in 0..8 {
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(lock_path)
            .with_context(|| format!("{}: cannot create its lock file", out.display()))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let holder = read_holder(&mut file);
                let by = if holder.is_empty() {
                    "another process".to_string()
                } else {
                    format!("another process ({holder})")
                };
                bail!(
                    "{}: {by} is writing it (lock {}); one writer per output: wait for it, \
                     or choose another output",
                    out.display(),
                    lock_path.display()
                );
            }
            Err(TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("{}: cannot lock it", lock_path.display()))
            }
        }
        if !names_same_file(&file, lock_path) {
            continue;
        }
        let me = format!("pid {}, regrasp {what}\n", std::process::id());
        file.set_len(0)
            .and_then(|()| file.seek(SeekFrom::Start(0)))
            .and_then(|_| file.write_all(me.as_bytes()))
            .and_then(|()| file.flush())
            .with_context(|| format!("{}: cannot write it", lock_path.display()))?;
        return Ok(OutputLock {
            file,
            path: lock_path.to_path_buf(),
        });
    }
    bail!(
        "{}: its lock file {} keeps changing hands",
        out.display(),
        lock_path.display()
    )
}

/// The holder's line in the locked sidecar `file` ("pid N, regrasp what"), whitespace-joined;
/// empty if it does not say. A holder writes it right after taking the lock, so an empty
/// sidecar is read again for up to 0.2 s (two runs started together otherwise race to it).
fn read_holder(file: &mut File) -> String {
    for attempt in 0..20 {
        let mut holder = String::new();
        let _ = file
            .seek(SeekFrom::Start(0))
            .and_then(|_| file.read_to_string(&mut holder));
        let holder = holder.split_whitespace().collect::<Vec<_>>().join(" ");
        if !holder.is_empty() || attempt == 19 {
            return holder;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    String::new()
}

/// Whether `path` still names the open `file` (not removed or replaced since it was opened).
#[cfg(unix)]
fn names_same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), std::fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn names_same_file(_file: &File, path: &Path) -> bool {
    path.exists()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_fails_naming_the_output_and_the_holder() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run.mcap");
        let first = lock_output_file(&out, "collect").unwrap();
        let sidecar = lock_path_of_file(&out);
        assert!(std::fs::read_to_string(&sidecar)
            .unwrap()
            .contains(&format!("pid {}", std::process::id())));
        // Another open file description: flock locks conflict even within one process.
        let err = format!("{:#}", lock_output_file(&out, "collect").unwrap_err());
        assert!(
            err.contains("run.mcap")
                && err.contains(&format!("pid {}", std::process::id()))
                && !err.contains('\n'),
            "{err}"
        );
        assert!(!out.exists(), "the output is not touched");
        drop(first);
        assert!(!sidecar.exists());
        let again = lock_output_file(&out, "collect").unwrap();
        drop(again);

        let _d = lock_output_dir(dir.path(), "eval regrasp").unwrap();
        assert!(lock_output_dir(dir.path(), "eval regrasp").is_err());
    }

    /// Regression (session 22): two runs started together; the second read the sidecar after
    /// the first had locked it but before it wrote its pid, and said "another process" only.
    #[test]
    fn a_holder_that_writes_its_pid_late_is_still_named() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("both.mcap");
        let sidecar = lock_path_of_file(&out);
        let mut held = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&sidecar)
            .unwrap();
        held.lock().unwrap();
        let writer = std::thread::spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(50));
            held.write_all(b"pid 4242, regrasp collect\n").unwrap();
            held.flush().unwrap();
            std::thread::sleep(std::time::Duration::from_millis(200));
            drop(held);
        });
        let err = format!("{:#}", lock_output_file(&out, "collect").unwrap_err());
        assert!(
            err.contains("another process (pid 4242, regrasp collect)"),
            "{err}"
        );
        writer.join().unwrap();
    }
}
