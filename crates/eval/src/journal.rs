//! `--resume`: continue a run stopped early in its own output folder.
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

use regrasp_sim::collect::Shard;

use crate::atomic::write_atomically;
use crate::part::{read_part, read_trials};
use crate::trial::GraspTrial;
use crate::{EvalError, RunConfig};

/// What an earlier, stopped run left in the output folder.
#[derive(Debug, Default)]
pub struct Earlier {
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
pub fn journal_path(out: &Path) -> PathBuf {
    out.join("trials.partial.jsonl")
}

/// The trials of an earlier run of `run` (part `shard`) in `out`: its report's and its
/// journal's; none if `out` holds neither.
///
/// # Errors
/// A report or journal of another run or part, or files that cannot be read.
pub fn earlier_trials(
    out: &Path,
    run: &RunConfig,
    shard: Option<Shard>,
) -> Result<Earlier, EvalError> {
    let another = |file: &Path| {
        EvalError::Mismatch(format!(
            "{}: --resume: it is of another run (model, seed, objects, policies, options or \
             --shard differ); choose another --out",
            file.display()
        ))
    };
    let mut earlier = Earlier::default();
    let json_path = out.join("table2.json");
    if json_path.exists() {
        let part = read_part(&json_path)?;
        if !part.run.same_run(run) || part.parts != [shard] {
            return Err(another(&json_path));
        }
        earlier.trials = read_trials(&out.join("trials.jsonl"))?;
        earlier.wall_s = part.wall_s;
    }
    let journal = journal_path(out);
    if journal.exists() {
        let text = std::fs::read_to_string(&journal).map_err(|e| EvalError::read(&journal, e))?;
        let mut lines = text.lines();
        let header: JournalHeader = lines
            .next()
            .and_then(|l| serde_json::from_str(l).ok())
            .ok_or_else(|| {
                EvalError::Mismatch(format!("{}: no run on its first line", journal.display()))
            })?;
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
#[derive(Debug)]
pub struct Journal {
    file: Mutex<File>,
    path: PathBuf,
}

impl Journal {
    /// Starts the journal of `run` (part `shard`) in `out` with the `earlier` trials (written
    /// to a temporary file renamed into place, so an earlier journal is never lost).
    ///
    /// # Errors
    /// The journal cannot be written.
    pub fn start(
        out: &Path,
        run: &RunConfig,
        shard: Option<Shard>,
        earlier: &[GraspTrial],
    ) -> Result<Self, EvalError> {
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
        write_atomically(&path, text.as_bytes())?;
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .map_err(|source| EvalError::Io {
                what: format!("{}: cannot open for appending", path.display()),
                source,
            })?;
        Ok(Self {
            file: Mutex::new(file),
            path,
        })
    }

    /// The journal's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends one evaluated grasp.
    ///
    /// # Errors
    /// The line cannot be written (the report written at the end holds every trial anyway).
    pub fn append(&self, trial: &GraspTrial) -> std::io::Result<()> {
        let mut line = serde_json::to_string(trial).map_err(std::io::Error::from)?;
        line.push('\n');
        let mut file = self.file.lock().unwrap_or_else(|p| p.into_inner());
        file.write_all(line.as_bytes())
    }

    /// Removes the journal: the report now holds its trials.
    pub fn remove(self) {
        drop(self.file);
        let _ = std::fs::remove_file(&self.path);
    }
}
