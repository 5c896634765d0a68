//! Where this command line runs: as the `regrasp` binary, or inside a Python interpreter (the
//! Python package's `regrasp` command, `regrasp._native.run_cli`). The difference matters in
//! three places: which Python runs the subcommands whose work is in the Python package
//! ([`python_interpreter`]), how a step re-runs this command ([`self_command`], `regrasp demo`),
//! and where the shipped model is when `--model` is not given ([`packaged_model`]).

use std::ffi::OsString;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The process this command line runs in.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Host {
    /// The `regrasp` binary (`cargo build -p regrasp-cli`): Python is found beside it (its venv,
    /// `$REGRASP_PYTHON`, `$REGRASP_VENV`, a `.venv` above the working directory), the shipped
    /// model in the repository.
    Binary,
    /// A Python interpreter that has the `regrasp` package installed (a wheel).
    Python {
        /// The interpreter (`sys.executable`): it runs the Python subcommands and this command
        /// again (`python -m regrasp`).
        executable: PathBuf,
        /// The shipped model inside the installed package, if the package has one (a wheel
        /// does; a source checkout's model is found in the repository).
        packaged_model: Option<PathBuf>,
    },
}

struct Recorded {
    host: Host,
    args: Vec<OsString>,
}

static RECORDED: OnceLock<Recorded> = OnceLock::new();

/// Records the host and the command line for the rest of the process (the first call wins).
pub(crate) fn record(host: Host, args: &[OsString]) {
    let _ = RECORDED.set(Recorded {
        host,
        args: args.to_vec(),
    });
}

fn host() -> &'static Host {
    static BINARY: Host = Host::Binary;
    RECORDED.get().map_or(&BINARY, |r| &r.host)
}

/// The command line being run (`args[0]` first), as given to [`crate::run`]; the process's own
/// when nothing was recorded.
pub(crate) fn args() -> Vec<OsString> {
    match RECORDED.get() {
        Some(r) => r.args.clone(),
        None => std::env::args_os().collect(),
    }
}

/// The Python interpreter of a Python host; None for the binary (which looks for one).
pub(crate) fn python_interpreter() -> Option<PathBuf> {
    match host() {
        Host::Binary => None,
        Host::Python { executable, .. } => Some(executable.clone()),
    }
}

/// The program and first arguments that run this command again: the binary itself, or
/// `python -m regrasp` in a Python host.
pub(crate) fn self_command() -> std::io::Result<Vec<OsString>> {
    match host() {
        Host::Binary => Ok(vec![std::env::current_exe()?.into_os_string()]),
        Host::Python { executable, .. } => Ok(vec![
            executable.clone().into_os_string(),
            "-m".into(),
            "regrasp".into(),
        ]),
    }
}

/// The model shipped inside the installed Python package, when the host has one.
pub(crate) fn packaged_model() -> Option<PathBuf> {
    match host() {
        Host::Binary => None,
        Host::Python { packaged_model, .. } => packaged_model.clone(),
    }
}
