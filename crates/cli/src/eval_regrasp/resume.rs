//! `eval regrasp --resume`: continue a run stopped early in its own `--out`.
//!
//! A run stopped by a first SIGINT/SIGTERM writes its report over the grasps it evaluated,
//! `trials.jsonl` among them. While it runs, each evaluated grasp is also appended (and
//! flushed) to the journal `trials.partial.jsonl`, whose first line names the run; the journal
//! is removed once the report is written, so a run killed (`kill -9`, a second signal) leaves
//! its grasps there. A resumed run keeps the trials of both, evaluates the run's other grasps
//! and writes the report of the whole run. Each grasp being a function of `(seed, object,
//! index)`, the trials are those of an uninterrupted run (only the timings differ). The report
//! and the journal must be of the same run and part (`--shard`); grasps that failed are
//! evaluated again.

use std::collections::BTreeSet;
use std::fs::File;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};
use regrasp_sim::collect::Shard;

use super::{GraspTrial, PartFile, RunConfig};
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

/// What an earlier, stopped run left in the output folder.
#[derive(Default)]
pub(super) struct Earlier {
    /// Its evaluated grasps.
    pub trials: Vec<GraspTrial>,
    /// Its wall time, seconds.
    pub wall_s: f64,
}

/// The journal's first line: the run it belongs to.
#[derive(serde::Serialize, serde::Deserialize)]
struct JournalHeader {
    run: RunConfig,
    parts: Vec<Option<Shard>>,
}

/// The journal of a run in `out`.
fn journal_path(out: &Path) -> PathBuf {
    out.join("trials.partial.jsonl")
}

/// The trials of an earlier run of `run` (part `shard`) in `out`: its report's and its
/// journal's; none if `out` holds neither.
///
/// # Errors
/// A report or journal of another run or part, or files that cannot be read.
pub(super) fn earlier_trials(out: &Path, run: &RunConfig, shard: Option<Shard>) -> Result<Earlier> {
    let another = |file: &Path| {
        anyhow::anyhow!(
            "{}: --resume: it is of another run (model, seed, objects, policies, options or \
             --shard differ); choose another --out",
            file.display()
        )
    };
    let mut earlier = Earlier::default();
    let json_path = out.join("table2.json");
    if json_path.exists() {
        let mut part = read_part(&json_path)?;
        part.run.physics = part.run.physics.or_legacy();
        if !part.run.same_run(run) || part.parts != [shard] {
            return Err(another(&json_path));
        }
        earlier.trials = read_trials(&out.join("trials.jsonl"))?;
        earlier.wall_s = part.wall_s;
    }
    let journal = journal_path(out);
    if journal.exists() {
        let text = std::fs::read_to_string(&journal)
            .with_context(|| format!("{}: cannot read", journal.display()))?;
        let mut lines = text.lines();
        let header: JournalHeader = lines
            .next()
            .and_then(|l| serde_json::from_str(l).ok())
            .with_context(|| format!("{}: no run on its first line", journal.display()))?;
        if !header.run.same_run(run) || header.parts != [shard] {
            return Err(another(&journal));
        }
        let mut seen: BTreeSet<(String, u32)> = earlier
            .trials
            .iter()
            .map(|t| (t.object.clone(), t.index))
            .collect();
        // A line cut by the kill is dropped: that grasp is evaluated again.
        for trial in lines.filter_map(|l| serde_json::from_str::<GraspTrial>(l).ok()) {
            if seen.insert((trial.object.clone(), trial.index)) {
                earlier.trials.push(trial);
            }
        }
    }
    Ok(earlier)
}

/// The journal of a running evaluation: every evaluated grasp, a line each, flushed.
pub(super) struct Journal {
    file: Mutex<File>,
    path: PathBuf,
    warned: std::sync::atomic::AtomicBool,
}

impl Journal {
    /// Starts the journal of `run` in `out` with the `earlier` trials (written to a temporary
    /// file renamed into place, so an earlier journal is never lost).
    ///
    /// # Errors
    /// The journal cannot be written.
    pub(super) fn start(
        out: &Path,
        run: &RunConfig,
        shard: Option<Shard>,
        earlier: &[GraspTrial],
    ) -> Result<Self> {
        let path = journal_path(out);
        let header = JournalHeader {
            run: run.clone(),
            parts: vec![shard],
        };
        let mut text = serde_json::to_string(&header)?;
        text.push('\n');
        for t in earlier {
            text.push_str(&serde_json::to_string(t)?);
            text.push('\n');
        }
        crate::atomic_file::write_atomically(&path, text.as_bytes())?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .with_context(|| format!("{}: cannot open for appending", path.display()))?;
        Ok(Self {
            file: Mutex::new(file),
            path,
            warned: Default::default(),
        })
    }

    /// Appends one evaluated grasp. A failed write is a warning (once): the report written at
    /// the end holds every trial anyway.
    pub(super) fn append(&self, trial: &GraspTrial) {
        let written = serde_json::to_string(trial)
            .map_err(std::io::Error::from)
            .and_then(|mut line| {
                line.push('\n');
                let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
                file.write_all(line.as_bytes())
            });
        if let Err(e) = written {
            if !self.warned.swap(true, std::sync::atomic::Ordering::SeqCst) {
                eprintln!(
                    "regrasp: warning: {}: cannot write ({e}); a kill now loses this run's grasps",
                    self.path.display()
                );
            }
        }
    }

    /// Removes the journal: the report now holds its trials.
    pub(super) fn remove(self) {
        drop(self.file);
        let _ = std::fs::remove_file(&self.path);
    }
}

/// A part's `table2.json`.
pub(super) fn read_part(json_path: &Path) -> Result<PartFile> {
    let text = std::fs::read_to_string(json_path)
        .with_context(|| format!("{}: cannot read", json_path.display()))?;
    serde_json::from_str(&text).with_context(|| {
        format!(
            "{}: not a part written by `regrasp eval regrasp` (or by an older one)",
            json_path.display()
        )
    })
}

/// The grasp trials of a `trials.jsonl`, one a line.
pub(super) fn read_trials(trials_path: &Path) -> Result<Vec<GraspTrial>> {
    let text = std::fs::read_to_string(trials_path)
        .with_context(|| format!("{}: cannot read", trials_path.display()))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, line)| {
            serde_json::from_str(line)
                .with_context(|| format!("{}:{}: not a grasp trial", trials_path.display(), k + 1))
        })
        .collect()
}
