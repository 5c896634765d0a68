//! `--merge`: the report of a whole run from its parts' folders (`table2.json` +
//! `trials.jsonl`), refusing parts of different runs and grasps given twice.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use regrasp_sim::collect::Shard;

use crate::part::{read_part, read_trials};
use crate::trial::GraspTrial;
use crate::{EvalError, Report, RunConfig};

/// The parts of one run, read and checked.
#[derive(Debug)]
pub struct Merged {
    /// The run (the first part's record).
    pub run: RunConfig,
    /// Every part's shards.
    pub parts: Vec<Option<Shard>>,
    /// Every part's evaluated grasps.
    pub trials: Vec<GraspTrial>,
    /// Every part's failed grasps.
    pub failures: Vec<String>,
    /// Wall time summed over the parts, seconds.
    pub wall_s: f64,
}

/// Reads the parts in `dirs` (each an output folder of `eval regrasp`).
///
/// # Errors
/// No folder, a folder that cannot be read, parts of different runs, or a grasp in two parts.
pub fn merge(dirs: &[PathBuf]) -> Result<Merged, EvalError> {
    let mut run: Option<(RunConfig, &Path)> = None;
    let mut parts = Vec::new();
    let mut trials: Vec<GraspTrial> = Vec::new();
    let mut failures = Vec::new();
    let mut wall_s = 0.0;
    let mut seen = BTreeSet::new();
    for dir in dirs {
        let part = read_part(&dir.join("table2.json"))?;
        match &run {
            None => run = Some((part.run, dir)),
            Some((first, first_dir)) if !first.same_run(&part.run) => {
                return Err(EvalError::Mismatch(format!(
                    "{}: not a part of the same run as {} (model, seed, objects, policies or options differ)",
                    dir.display(),
                    first_dir.display()
                )))
            }
            Some(_) => {}
        }
        let trials_path = dir.join("trials.jsonl");
        for trial in read_trials(&trials_path)? {
            if !seen.insert((trial.object.clone(), trial.index)) {
                return Err(EvalError::Mismatch(format!(
                    "{}: grasp {}/{} is also in an earlier part",
                    trials_path.display(),
                    trial.object,
                    trial.index
                )));
            }
            trials.push(trial);
        }
        parts.extend(part.parts);
        failures.extend(part.failures);
        wall_s += part.wall_s;
    }
    let Some((run, _)) = run else {
        return Err(EvalError::Mismatch(
            "--merge needs at least one folder".to_string(),
        ));
    };
    Ok(Merged {
        run,
        parts,
        trials,
        failures,
        wall_s,
    })
}

impl Merged {
    /// `(grasps held, grasps of the run, of them failed)` when the parts do not hold every
    /// grasp of the run once (evaluated or failed); None when they do.
    pub fn shortfall(&self) -> Option<(usize, usize, usize)> {
        let expected = self.run.objects.len() * self.run.grasps_per_object as usize;
        let held = self.trials.len() + self.failures.len();
        (held != expected).then_some((held, expected, self.failures.len()))
    }

    /// The merged run's report.
    ///
    /// # Errors
    /// The parts hold no evaluated grasp.
    pub fn into_report(self) -> Result<Report, EvalError> {
        if self.trials.is_empty() {
            return Err(EvalError::Mismatch(
                "the parts hold no evaluated grasp".to_string(),
            ));
        }
        Ok(Report::new(
            self.run,
            self.parts,
            &self.trials,
            &self.failures,
            self.wall_s,
        ))
    }
}
