//! How `eval regrasp` stops on SIGINT/SIGTERM: the acknowledgement of the first signal and the
//! line of a stopped run (the journal and `--resume` are `regrasp_eval`'s: `Journal`,
//! `earlier_trials`).

use std::path::Path;

use anyhow::Result;
use regrasp_eval::journal_path;

use crate::interrupt::{resume_command, Interrupt, Interrupted, Received};

/// Catches SIGINT/SIGTERM for the run writing into `out` (see [`crate::interrupt`]); the
/// acknowledgement of the first goes through the progress `bar`.
///
/// # Errors
/// The handlers cannot be installed.
pub(super) fn install_interrupt(bar: &indicatif::ProgressBar, out: &Path) -> Result<Interrupt> {
    Interrupt::install_with_progress(
        bar,
        format!(
            "writing the report of those evaluated into {}",
            out.display()
        ),
        format!(
            "{} keeps the grasps evaluated so far; continue with: {}",
            journal_path(out).display(),
            resume_command()
        ),
    )
}

/// The line of a run stopped by `signal` with the report of `held = (grasps evaluated, grasps
/// of the run)` in `out` (None: stopped before any grasp was evaluated, no report written).
pub(super) fn stopped(signal: Received, held: Option<(usize, usize)>, out: &str) -> anyhow::Error {
    let line = match held {
        Some((held, of)) => format!(
            "interrupted by {}: {out} holds the report of {held} of the run's {of} grasps \
             (trials.jsonl, table2.*); continue with: {}",
            signal.name,
            resume_command()
        ),
        None => format!(
            "interrupted by {} before any grasp was evaluated ({out} has no report); run \
             again with: {}",
            signal.name,
            resume_command()
        ),
    };
    Interrupted {
        line,
        exit_code: signal.exit_code,
    }
    .into()
}
