//! Running the project's Python (the `.venv` beside the installed binary) as a subprocess, for the
//! subcommands whose work lives in the `regrasp` Python package (train, eval quality, cam).

use std::path::PathBuf;
use std::process::Command;

use anyhow::{bail, Context};

/// The Python interpreter of the virtual environment this binary was installed into
/// (`<venv>/bin/regrasp` → `<venv>/bin/python`), else `$REGRASP_PYTHON`, else `python3`.
pub fn interpreter() -> PathBuf {
    if let Some(p) = std::env::var_os("REGRASP_PYTHON") {
        return PathBuf::from(p);
    }
    if let Ok(exe) = std::env::current_exe() {
        if let Some(dir) = exe.parent() {
            let candidate = dir.join("python");
            if candidate.exists() && dir.parent().is_some_and(|v| v.join("pyvenv.cfg").exists()) {
                return candidate;
            }
        }
    }
    PathBuf::from("python3")
}

/// Runs `python -m <module> <args...>`, inheriting stdio. The module reports its own errors as
/// one line and exits 2; this passes that status through.
pub fn run_module(module: &str, args: &[String]) -> anyhow::Result<()> {
    let python = interpreter();
    let status = Command::new(&python)
        .arg("-m")
        .arg(module)
        .args(args)
        .status()
        .with_context(|| format!("cannot start {}", python.display()))?;
    if status.success() {
        return Ok(());
    }
    match status.code() {
        // The Python side already printed its one-line error.
        Some(2) => std::process::exit(2),
        Some(code) => bail!("python -m {module} failed with exit code {code}"),
        None => bail!("python -m {module} was killed by a signal"),
    }
}
