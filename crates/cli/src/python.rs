//! Running the project's Python (the interpreter hosting this command line, else the `.venv` beside
//! the installed binary) as a subprocess, for the subcommands whose work lives in the `regrasp`
//! Python package (train, eval quality, eval choice, eval model, cam).

use std::path::PathBuf;
use std::process::Command;

use anyhow::{bail, Context};

/// The Python interpreter to run: `$REGRASP_PYTHON` if set, else the interpreter this command line
/// runs in (the Python package's `regrasp` command, [`crate::Host::Python`]), else the `python` of
/// the project's venv as the planner's embedded interpreter finds it
/// ([`regrasp_planner::find_venv`]: the venv this binary is installed in, `$REGRASP_VENV`, or the
/// nearest `.venv` above the working directory), else `python3` from `PATH`.
pub fn interpreter() -> PathBuf {
    if let Some(p) = std::env::var_os("REGRASP_PYTHON") {
        return PathBuf::from(p);
    }
    if let Some(p) = crate::host::python_interpreter() {
        return p;
    }
    regrasp_planner::find_venv()
        .map(|venv| venv.join("bin").join("python"))
        .filter(|python| python.exists())
        .unwrap_or_else(|| PathBuf::from("python3"))
}

/// The error of a Python subprocess that already reported itself on stderr (one line, exit
/// status 2): [`crate::run`] exits 2 without another line.
#[derive(Debug)]
pub struct Reported;

impl std::fmt::Display for Reported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the Python side reported the error")
    }
}

impl std::error::Error for Reported {}

/// Runs `python -m <module> <args...>`, inheriting stdio. The module reports its own errors as
/// one line and exits 2; this passes that status through ([`Reported`]).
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
        Some(2) => Err(Reported.into()),
        Some(code) => bail!("python -m {module} failed with exit code {code}"),
        None => bail!("python -m {module} was killed by a signal"),
    }
}

/// Arguments of a subcommand whose options are defined once, by the Python module's argparse
/// parser (`regrasp train`, `regrasp eval quality`, `regrasp eval choice`, `regrasp eval model`,
/// `regrasp cam`):
/// everything after the subcommand, `--help` included, is handed to `python -m regrasp.<module>`
/// unchanged.
#[derive(clap::Args, Debug)]
#[command(disable_help_flag = true)]
pub struct PassThroughArgs {
    /// Options of the Python entry point; `--help` lists them.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, num_args = 0.., value_name = "OPTIONS")]
    pub args: Vec<String>,
}
