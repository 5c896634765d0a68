//! Joining the files of a run's parts (`collect --shard K/N`, e.g. Ray tasks) into the file the
//! whole run writes.
//!
//! Part `K` holds grasp indices `⌊K·G/N⌋ .. ⌊(K+1)·G/N⌋` of every object, object-major; the whole
//! run's file holds every object's indices `0..G` in the same object order. [`merge_parts`] reads
//! the parts side by side (one grasp of each in memory) and writes each object's grasps part after
//! part with [`LogWriter::write_raw_rebased`]: the times and sequence numbers the whole run gives
//! them, so the result equals the single-machine run's file byte for byte.

use std::path::{Path, PathBuf};

use super::{is_success, CollectSummary, ObjectSummary};
use crate::log::{GraspFile, LogWriter, RawGrasp};
use crate::record::{CellCalibration, GraspInfo};
use crate::SimError;

/// One part being read: the next grasp not yet written, with its `/grasp` record.
struct Part {
    path: PathBuf,
    file: GraspFile,
    next: Option<(RawGrasp, GraspInfo)>,
}

impl Part {
    fn open(path: &Path) -> Result<Self, SimError> {
        let mut part = Self {
            path: path.to_path_buf(),
            file: GraspFile::open(path)?,
            next: None,
        };
        part.advance()?;
        if part.next.is_none() {
            return Err(invalid(format!("{} holds no grasp", path.display())));
        }
        Ok(part)
    }

    /// Reads the next grasp; a damaged or truncated part is an error (run that part again).
    fn advance(&mut self) -> Result<(), SimError> {
        self.next = match self.file.next_raw() {
            None => None,
            Some(Ok(raw)) => {
                let info = raw.info(&self.path)?;
                Some((raw, info))
            }
            Some(Err(e)) => {
                return Err(invalid(format!(
                    "{} is not a complete part ({e}); collect it again",
                    self.path.display()
                )))
            }
        };
        Ok(())
    }

    fn next_object(&self) -> Option<&str> {
        self.next.as_ref().map(|(_, info)| info.object.as_str())
    }
}

fn invalid(reason: String) -> SimError {
    SimError::InvalidParameter {
        name: "merge".into(),
        reason,
    }
}

/// What every grasp of one run shares: its seed and what was done after the imprints. (The
/// cell calibration is per object: it holds the object's noise tailoring.)
fn run_key(info: &GraspInfo) -> (u64, bool, usize) {
    (info.seed, info.regrasp.is_some(), info.explored.len())
}

/// Writes `out`, the file of the whole run whose parts' files are `parts` (any order), and
/// returns its summary (every grasp counted as collected).
///
/// # Errors
/// [`SimError::InvalidParameter`] naming the file when the parts are not the complete, disjoint
/// parts of one run (an empty, damaged or truncated part; grasps of another seed, cell or
/// exploration; a missing, repeated or overlapping part; `out` among the parts); I/O and format
/// errors naming the file. `out` is written through a temporary sibling and renamed, so a failed
/// merge leaves no partial file.
pub fn merge_parts(parts: &[PathBuf], out: &Path) -> Result<CollectSummary, SimError> {
    if parts.is_empty() {
        return Err(invalid("needs at least one part".into()));
    }
    let same_file = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if let Some(p) = parts.iter().find(|p| same_file(p, out)) {
        return Err(invalid(format!(
            "the output {} is one of the parts",
            p.display()
        )));
    }
    let mut open = parts
        .iter()
        .map(|p| Part::open(p))
        .collect::<Result<Vec<_>, _>>()?;
    // Parts in index order: part K's first grasp has the lowest index of its range.
    open.sort_by_key(|p| p.next.as_ref().map_or(u32::MAX, |(_, info)| info.index));

    let tmp = super::temp_path(out, ".merge-tmp");
    let result = write_merged(&mut open, &tmp);
    match result {
        Ok(summary) => {
            std::fs::rename(&tmp, out).map_err(|source| SimError::Io {
                path: out.to_path_buf(),
                source,
            })?;
            Ok(summary)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

fn write_merged(parts: &mut [Part], tmp: &Path) -> Result<CollectSummary, SimError> {
    let mut writer = LogWriter::create(tmp)?;
    let key = parts[0].next.as_ref().map(|(_, info)| run_key(info));
    let first_path = parts[0].path.display().to_string();
    let mut objects: Vec<ObjectSummary> = Vec::new();
    let mut written = 0;
    // The objects in the run's order are those of the first part, which holds every object.
    while let Some(object) = parts[0].next_object().map(str::to_string) {
        if objects.iter().any(|o| o.object == object) {
            return Err(invalid(format!(
                "{}: the grasps of {object} are not contiguous",
                parts[0].path.display()
            )));
        }
        let mut row = ObjectSummary {
            object: object.clone(),
            grasps: 0,
            successes: 0,
            mean_label: 0.0,
        };
        let mut label_sum = 0.0;
        // Every grasp of an object was simulated in the cell of the object's first grasp.
        let cell: Option<CellCalibration> = parts[0].next.as_ref().and_then(|(_, i)| i.cell);
        for part in parts.iter_mut() {
            while part.next_object() == Some(object.as_str()) {
                let Some((raw, info)) = part.next.take() else {
                    break;
                };
                let expected = row.grasps as u32;
                if info.index != expected {
                    return Err(invalid(format!(
                        "{}: grasp {} where {object}/{expected} is next (a part missing, \
                         repeated or of another split?)",
                        part.path.display(),
                        info.grasp_id
                    )));
                }
                if Some(run_key(&info)) != key || info.cell != cell {
                    return Err(invalid(format!(
                        "{}: grasp {} is not of the same run as {} (seed, cell calibration or \
                         exploration differ)",
                        part.path.display(),
                        info.grasp_id,
                        first_path
                    )));
                }
                writer.write_raw_rebased(&raw, &part.path)?;
                row.grasps += 1;
                row.successes += usize::from(is_success(info.label));
                label_sum += info.label;
                written += 1;
                part.advance()?;
            }
        }
        if row.grasps > 0 {
            row.mean_label = label_sum / row.grasps as f64;
        }
        objects.push(row);
    }
    if let Some(part) = parts.iter().find(|p| p.next.is_some()) {
        let id = part
            .next
            .as_ref()
            .map(|(_, i)| i.grasp_id.clone())
            .unwrap_or_default();
        return Err(invalid(format!(
            "{}: grasp {id} is out of the run's order (the parts are of different runs?)",
            part.path.display()
        )));
    }
    writer.finish()?;
    Ok(CollectSummary {
        objects,
        resumed: 0,
        collected: written,
        resume_note: None,
        interrupted: false,
    })
}
