//! Reading back what a run (or a part of one) wrote: its `table2.json` and its `trials.jsonl`.

use std::path::Path;

use regrasp_sim::collect::Shard;

use crate::trial::GraspTrial;
use crate::{EvalError, RunConfig};

/// What `--merge` and `--resume` read of a part's `table2.json` (the rest is derived from its
/// trials).
#[derive(Debug, serde::Deserialize)]
pub struct PartFile {
    /// The run's configuration.
    pub run: RunConfig,
    /// The parts the file covers.
    pub parts: Vec<Option<Shard>>,
    /// The grasps that failed.
    pub failures: Vec<String>,
    /// Wall time, seconds.
    pub wall_s: f64,
}

/// A part's `table2.json`, its physics read with the legacy defaults
/// ([`crate::CellPhysics::or_legacy`]).
///
/// # Errors
/// The file cannot be read or is not a report of `regrasp eval regrasp`.
pub fn read_part(json_path: &Path) -> Result<PartFile, EvalError> {
    let text = std::fs::read_to_string(json_path).map_err(|e| EvalError::read(json_path, e))?;
    let mut part: PartFile = serde_json::from_str(&text).map_err(|source| EvalError::Json {
        what: format!(
            "{}: not a part written by `regrasp eval regrasp` (or by an older one)",
            json_path.display()
        ),
        source,
    })?;
    part.run.physics = part.run.physics.or_legacy();
    Ok(part)
}

/// The grasp trials of a `trials.jsonl`, one a line (blank lines skipped).
///
/// # Errors
/// The file cannot be read or a line is not a grasp trial.
pub fn read_trials(trials_path: &Path) -> Result<Vec<GraspTrial>, EvalError> {
    let text = std::fs::read_to_string(trials_path).map_err(|e| EvalError::read(trials_path, e))?;
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, line)| {
            serde_json::from_str(line).map_err(|source| EvalError::Json {
                what: format!("{}:{}: not a grasp trial", trials_path.display(), k + 1),
                source,
            })
        })
        .collect()
}
