//! The `regrasp` command line inside Python: `run_cli` runs the same code as the `regrasp` binary
//! ([`regrasp_cli::run`]) in the calling interpreter, for the wheel's `regrasp` command
//! (`regrasp.command:main`, also `python -m regrasp`).
//!
//! Register with [`register`] from the module init.

use std::ffi::OsString;
use std::path::PathBuf;

use pyo3::prelude::*;

/// Runs the `regrasp` command line `argv` (``argv[0]`` the program's name) and returns its exit
/// code: 0, 2 after a one-line error on stderr, 128 + the signal's number for a run stopped by
/// SIGINT or SIGTERM (`--help` and `--version` exit the process). `executable` is the Python
/// interpreter that runs the Python subcommands (`sys.executable`), `packaged_model` the model
/// shipped inside the installed package (None: the repository's). The GIL is released while it
/// runs: the planner's TorchScript bridge takes it from its own threads.
#[pyfunction]
#[pyo3(signature = (argv, executable, packaged_model = None))]
fn run_cli(
    py: Python<'_>,
    argv: Vec<OsString>,
    executable: PathBuf,
    packaged_model: Option<PathBuf>,
) -> i32 {
    let host = regrasp_cli::Host::Python {
        executable,
        packaged_model,
    };
    py.detach(|| regrasp_cli::run(argv, host))
}

/// Adds `run_cli` to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_cli, m)?)?;
    Ok(())
}
