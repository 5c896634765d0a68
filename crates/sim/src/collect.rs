//! The collection runner: episodes in parallel, written to one MCAP log in a fixed order.
//!
//! The grasps of a run are the `(object, index)` pairs in object-major order (`objects[0]/0`,
//! `objects[0]/1`, ..., `objects[1]/0`, ...). Episodes run on a rayon pool of `threads` workers
//! that take the next grasp in that order; the calling thread writes each record as soon as all
//! earlier ones are written (at most a few per worker wait in memory), so the file is the same
//! whatever the number of threads. With `resume`, the complete grasps of an existing file are
//! copied into a fresh file (temporary file + rename: nothing already written is ever lost) and
//! the run continues from the next grasp.
//!
//! ```
//! use regrasp_sim::collect::{collect, CollectPlan};
//! use regrasp_sim::log::synthetic_record;
//! # fn main() -> Result<(), regrasp_sim::SimError> {
//! let dir = tempfile::tempdir().unwrap();
//! let plan = CollectPlan {
//!     objects: vec!["mug".into(), "box".into()],
//!     grasps_per_object: 3,
//!     seed: 1,
//!     threads: 2,
//!     out: dir.path().join("run.mcap"),
//!     resume: false,
//!     random_regrasp: None,
//!     shard: None,
//! };
//! let summary = collect(
//!     &plan,
//!     |task| Ok(synthetic_record(&task.object, task.index, task.seed)),
//!     |_progress| {},
//! )?;
//! assert_eq!(summary.objects.len(), 2);
//! assert_eq!(summary.objects[0].grasps, 3);
//! # Ok(())
//! # }
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{mpsc, Condvar, Mutex};
use std::time::Duration;

use crate::cell::CellConfig;
use crate::episode::{explore_motions, run_episode, run_paired};
use crate::log::{GraspFile, LogWriter};
use crate::objects::ObjectSpec;
use crate::record::{GraspInfo, GraspRecord};
use crate::SimError;

mod explore;
mod merge;
mod shard;

pub use explore::RandomRegrasp;
pub use merge::merge_parts;
pub use shard::Shard;

/// What to collect and where.
#[derive(Clone, Debug, PartialEq)]
pub struct CollectPlan {
    /// Object names, in collection order (no duplicates).
    pub objects: Vec<String>,
    /// Grasps per object (> 0).
    pub grasps_per_object: u32,
    /// Run seed; grasp `(object, index)` is derived from `(seed, object, index)` alone.
    pub seed: u64,
    /// Worker threads (> 0).
    pub threads: usize,
    /// The MCAP file to write.
    pub out: PathBuf,
    /// Continue an interrupted run in `out` instead of starting afresh.
    pub resume: bool,
    /// Exploration regrasps: when set, every grasp is a paired trial regrasped by a random
    /// lateral motion (see [`RandomRegrasp`]); `None` collects the paper's plain grasps.
    pub random_regrasp: Option<RandomRegrasp>,
    /// Collect only this part of the run (see [`Shard`]); `None` collects every grasp.
    pub shard: Option<Shard>,
}

/// One grasp to run.
#[derive(Clone, Debug, PartialEq)]
pub struct GraspTask {
    /// Position of the grasp in the run (0-based, object-major).
    pub sequence: usize,
    /// Position of the object in [`CollectPlan::objects`].
    pub object_index: usize,
    /// Object name.
    pub object: String,
    /// Grasp index within the object.
    pub index: u32,
    /// Run seed.
    pub seed: u64,
    /// The exploration regrasp `(dy, dz)` in the hand frame, metres, when the plan has
    /// [`CollectPlan::random_regrasp`].
    pub regrasp_motion_m: Option<[f64; 2]>,
    /// The lateral motions (metres) whose outcomes the record must carry in
    /// [`GraspInfo::explored`]: the whole grid with [`RandomRegrasp::every_motion`], else empty.
    pub explore_m: Vec<f64>,
}

/// Progress after each written grasp.
#[derive(Clone, Debug)]
pub struct Progress<'a> {
    /// Grasps in the file so far (resumed ones included).
    pub done: usize,
    /// Grasps the run will have in the end.
    pub total: usize,
    /// How many of `done` were copied from the file being resumed.
    pub resumed: usize,
    /// Grasps so far with label 1 (held through the shake).
    pub successes: usize,
    /// The grasp just written.
    pub last: &'a GraspInfo,
}

impl Progress<'_> {
    /// Running success rate, in `[0, 1]` (0 before any grasp).
    pub fn success_rate(&self) -> f64 {
        if self.done == 0 {
            0.0
        } else {
            self.successes as f64 / self.done as f64
        }
    }
}

/// Per-object totals of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectSummary {
    /// Object name.
    pub object: String,
    /// Grasps in the file.
    pub grasps: usize,
    /// Grasps with label 1.
    pub successes: usize,
    /// Mean Eq. 1 label.
    pub mean_label: f64,
}

impl ObjectSummary {
    /// `successes / grasps` (0 for no grasps).
    pub fn success_rate(&self) -> f64 {
        if self.grasps == 0 {
            0.0
        } else {
            self.successes as f64 / self.grasps as f64
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct CollectSummary {
    /// One row per object, in plan order.
    pub objects: Vec<ObjectSummary>,
    /// Grasps copied from the resumed file.
    pub resumed: usize,
    /// Grasps run in this call.
    pub collected: usize,
    /// With `resume`: what was wrong with the old file's tail, if anything (e.g. an unfinished
    /// grasp cut by a kill), which was dropped.
    pub resume_note: Option<String>,
    /// Whether [`collect_until`]'s stop flag ended the run early: the file then holds the first
    /// `resumed + collected` grasps of the run, with its summary, and `resume` continues it.
    pub interrupted: bool,
}

/// Whether a label counts as a success (held through the whole shake).
pub fn is_success(label: f64) -> bool {
    label >= 1.0
}

impl CollectPlan {
    /// Checks the plan's parameters.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] for no objects, a duplicate object, zero grasps, zero
    /// threads, impossible exploration motions or a shard that holds no grasp.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad = |name: &str, reason: String| SimError::InvalidParameter {
            name: name.into(),
            reason,
        };
        if self.objects.is_empty() {
            return Err(bad("objects", "no objects to collect".into()));
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.is_empty() {
                return Err(bad("objects", "empty object name".into()));
            }
            if self.objects[..i].contains(o) {
                return Err(bad("objects", format!("object '{o}' listed twice")));
            }
        }
        if self.grasps_per_object == 0 {
            return Err(bad("grasps-per-object", "must be at least 1".into()));
        }
        if self.threads == 0 {
            return Err(bad("threads", "must be at least 1".into()));
        }
        if let Some(explore) = &self.random_regrasp {
            explore.validate()?;
        }
        if let Some(shard) = &self.shard {
            shard.nonempty_indices(self.grasps_per_object)?;
        }
        Ok(())
    }

    /// Every grasp of the run, in file order.
    pub fn tasks(&self) -> Vec<GraspTask> {
        let indices = self.shard.map_or(0..self.grasps_per_object, |s| {
            s.indices(self.grasps_per_object)
        });
        let mut out = Vec::with_capacity(self.objects.len() * indices.len());
        for (object_index, object) in self.objects.iter().enumerate() {
            for index in indices.clone() {
                out.push(GraspTask {
                    sequence: out.len(),
                    object_index,
                    object: object.clone(),
                    index,
                    seed: self.seed,
                    regrasp_motion_m: self
                        .random_regrasp
                        .map(|e| [e.motion_m(self.seed, object, index), 0.0]),
                    explore_m: self
                        .random_regrasp
                        .filter(|e| e.every_motion)
                        .map(|e| e.grid_m())
                        .unwrap_or_default(),
                });
            }
        }
        out
    }
}

/// Runs one task with the simulator: a plain episode, or the paired trial of its exploration
/// regrasp and, for dense exploration, the outcome of every other motion of its grid (each in a
/// twin episode; the regrasp's own outcome is reused for its motion). The usual `run_episode`
/// argument of [`collect`] for `(cfg, objects)`.
///
/// # Errors
/// As [`crate::episode::run_episode`].
pub fn run_task(
    cfg: &CellConfig,
    object: &ObjectSpec,
    task: &GraspTask,
) -> Result<GraspRecord, SimError> {
    let Some(motion_m) = task.regrasp_motion_m else {
        return run_episode(cfg, object, task.seed, task.index);
    };
    let mut record = run_paired(cfg, object, task.seed, task.index, |_, _| Ok(motion_m))?;
    if task.explore_m.is_empty() {
        return Ok(record);
    }
    let same = |dy: f64| (dy - motion_m[0]).abs() < 1e-12 && motion_m[1] == 0.0;
    let others: Vec<f64> = task
        .explore_m
        .iter()
        .copied()
        .filter(|&dy| !same(dy))
        .collect();
    let mut outcomes = explore_motions(cfg, object, task.seed, task.index, &others)?.into_iter();
    let mut explored = Vec::with_capacity(task.explore_m.len());
    for &dy in &task.explore_m {
        match record.info.regrasp {
            Some(own) if same(dy) => explored.push(own),
            _ => explored.extend(outcomes.next()),
        }
    }
    record.info.explored = explored;
    Ok(record)
}

fn matches_task(info: &GraspInfo, task: &GraspTask) -> bool {
    let same_regrasp = match (&info.regrasp, task.regrasp_motion_m) {
        // A plain run takes whatever the runner did after the imprints.
        (_, None) => true,
        // The motion went through JSON: equal to well below a micrometre.
        (Some(r), Some(m)) => (0..2).all(|k| (r.motion_in_hand_m[k] - m[k]).abs() < 1e-9),
        (None, Some(_)) => false,
    };
    let same_exploration = info.explored.len() == task.explore_m.len()
        && info
            .explored
            .iter()
            .zip(&task.explore_m)
            .all(|(r, &dy)| (r.motion_in_hand_m[0] - dy).abs() < 1e-9);
    same_exploration
        && info.object == task.object
        && info.index == task.index
        && info.seed == task.seed
        && same_regrasp
}

/// `", regrasp dy N mm"` for an exploration task, else nothing (for error messages).
fn regrasp_note(task: &GraspTask) -> String {
    let regrasp = task.regrasp_motion_m.map(|m| m[0]);
    describe_regrasp(regrasp, task.explore_m.len())
}

/// The same note for a grasp read from a file.
fn record_note(info: &GraspInfo) -> String {
    let regrasp = info.regrasp.map(|r| r.motion_in_hand_m[0]);
    describe_regrasp(regrasp, info.explored.len())
}

fn describe_regrasp(regrasp_dy_m: Option<f64>, explored: usize) -> String {
    let mut note = regrasp_dy_m
        .map(|dy| format!(", regrasp dy {:.0} mm", dy * 1e3))
        .unwrap_or_default();
    if explored > 0 {
        note.push_str(&format!(", {explored} motions explored"));
    }
    note
}

/// How often a worker waiting for the writer looks at [`collect_until`]'s stop flag.
const STOP_POLL: Duration = Duration::from_millis(50);

/// A sibling path of `out` for a rewrite in progress (`run.mcap` → `run.mcap<suffix>`, e.g.
/// `.resume-tmp` for the resume rewrite, `.merge-tmp` for a merge).
pub(crate) fn temp_path(out: &Path, suffix: &str) -> PathBuf {
    let mut name = out
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_default();
    name.push(suffix);
    out.with_file_name(name)
}

struct Tally {
    grasps: Vec<(usize, usize, f64)>,
    successes: usize,
}

impl Tally {
    fn add(&mut self, object_index: usize, label: f64) {
        let row = &mut self.grasps[object_index];
        row.0 += 1;
        if is_success(label) {
            row.1 += 1;
            self.successes += 1;
        }
        row.2 += label;
    }
}

/// Opens the output: a fresh file, or (resume) a rewrite of the old file's complete grasps.
/// Returns the writer, the number of grasps already there and the resume note.
fn open_output(
    plan: &CollectPlan,
    tasks: &[GraspTask],
    tally: &mut Tally,
    progress: &mut impl FnMut(&Progress),
) -> Result<(LogWriter, usize, Option<String>), SimError> {
    let out = &plan.out;
    let existing = plan.resume && std::fs::metadata(out).is_ok_and(|m| m.len() > 0);
    if !existing {
        return Ok((LogWriter::create(out)?, 0, None));
    }
    let tmp = temp_path(out, ".resume-tmp");
    let copied = copy_complete_grasps(out, &tmp, tasks, tally, progress);
    match copied {
        Ok((writer, n, note)) => {
            std::fs::rename(&tmp, out).map_err(|source| SimError::Io {
                path: out.clone(),
                source,
            })?;
            Ok((writer, n, note))
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Streams the complete grasps of `out` into a fresh log at `tmp`, checking that they are this
/// run's first grasps. Memory stays at one grasp whatever the file's size.
fn copy_complete_grasps(
    out: &Path,
    tmp: &Path,
    tasks: &[GraspTask],
    tally: &mut Tally,
    progress: &mut impl FnMut(&Progress),
) -> Result<(LogWriter, usize, Option<String>), SimError> {
    let mut old = GraspFile::open(out)?;
    let mut writer = LogWriter::create(tmp)?;
    let total = tasks.len();
    let mut k = 0;
    let mut note = None;
    while let Some(item) = old.next_raw() {
        let raw = match item {
            Ok(raw) => raw,
            Err(e) if old.error_is_fatal() => return Err(e),
            Err(e) => {
                note = Some(e.to_string());
                break;
            }
        };
        let info = raw.info(out)?;
        let Some(task) = tasks.get(k) else {
            return Err(SimError::InvalidParameter {
                name: "resume".into(),
                reason: format!(
                    "{} holds more grasps than this run's {total}",
                    out.display()
                ),
            });
        };
        if !matches_task(&info, task) {
            return Err(SimError::InvalidParameter {
                name: "resume".into(),
                reason: format!(
                    "{}: grasp {k} is {} with seed {}{}, but this run's grasp {k} is {}/{} with \
                     seed {}{} (different --seed, objects, --grasps-per-object, \
                     --random-regrasp-mm, --explore-every-motion or --shard?)",
                    out.display(),
                    info.grasp_id,
                    info.seed,
                    record_note(&info),
                    task.object,
                    task.index,
                    task.seed,
                    regrasp_note(task)
                ),
            });
        }
        writer.write_raw(&raw)?;
        tally.add(task.object_index, info.label);
        k += 1;
        progress(&Progress {
            done: k,
            total,
            resumed: k,
            successes: tally.successes,
            last: &info,
        });
    }
    Ok((writer, k, note))
}

/// Runs the plan: every grasp not yet in the file is produced by `run_episode` (in parallel,
/// on `plan.threads` workers) and appended in order; `progress` is called on the calling thread
/// after each written grasp.
///
/// `run_episode` must return the record of exactly the task it is given (same object, index
/// and seed); it typically wraps [`crate::episode::run_episode`].
///
/// # Errors
/// Invalid plan, unreadable/unwritable files (naming them), a resumed file that belongs to a
/// different run, or the first error of an episode (grasps before it are in the file).
pub fn collect<F, P>(
    plan: &CollectPlan,
    run_episode: F,
    progress: P,
) -> Result<CollectSummary, SimError>
where
    F: Fn(&GraspTask) -> Result<GraspRecord, SimError> + Sync,
    P: FnMut(&Progress),
{
    collect_until(plan, run_episode, progress, &AtomicBool::new(false))
}

/// [`collect`] that ends early once `stop` is set (e.g. by a signal handler): no worker takes a
/// new grasp after that, the grasps already being simulated are finished and written (those
/// waiting for the writer to catch up are dropped), and the file is closed with its summary,
/// complete and readable. The summary then has [`CollectSummary::interrupted`] set; the run
/// continues with `resume`.
///
/// ```
/// use std::sync::atomic::{AtomicBool, Ordering};
/// use regrasp_sim::collect::{collect_until, CollectPlan};
/// use regrasp_sim::log::{read_log, synthetic_record};
/// # fn main() -> Result<(), regrasp_sim::SimError> {
/// let dir = tempfile::tempdir().unwrap();
/// let plan = CollectPlan {
///     objects: vec!["mug".into()],
///     grasps_per_object: 3,
///     seed: 1,
///     threads: 1,
///     out: dir.path().join("run.mcap"),
///     resume: false,
///     random_regrasp: None,
///     shard: None,
/// };
/// let stop = AtomicBool::new(false);
/// let episode = |task: &regrasp_sim::collect::GraspTask| {
///     if task.index == 1 {
///         // As a signal handler would, while grasp 1 runs: it is finished, no other started.
///         stop.store(true, Ordering::SeqCst);
///     }
///     Ok(synthetic_record(&task.object, task.index, task.seed))
/// };
/// let summary = collect_until(&plan, episode, |_| {}, &stop)?;
/// assert!(summary.interrupted);
/// assert_eq!(summary.collected, 2);
/// assert_eq!(read_log(&plan.out)?.grasps.len(), 2);
/// # Ok(())
/// # }
/// ```
///
/// # Errors
/// As [`collect`].
pub fn collect_until<F, P>(
    plan: &CollectPlan,
    run_episode: F,
    mut progress: P,
    stop: &AtomicBool,
) -> Result<CollectSummary, SimError>
where
    F: Fn(&GraspTask) -> Result<GraspRecord, SimError> + Sync,
    P: FnMut(&Progress),
{
    plan.validate()?;
    let tasks = plan.tasks();
    let total = tasks.len();
    let mut tally = Tally {
        grasps: vec![(0, 0, 0.0); plan.objects.len()],
        successes: 0,
    };
    let (mut writer, resumed, resume_note) = open_output(plan, &tasks, &mut tally, &mut progress)?;

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(plan.threads)
        .build()
        .map_err(|e| SimError::InvalidParameter {
            name: "threads".into(),
            reason: format!("cannot start {} worker threads: {e}", plan.threads),
        })?;
    // Workers wait rather than run more than `window` grasps ahead of the writer.
    let window = plan.threads * 4;
    let next_task = AtomicUsize::new(resumed);
    let written = Mutex::new(resumed);
    let written_changed = Condvar::new();
    let abort = AtomicBool::new(false);
    let (tx, rx) = mpsc::channel::<(usize, Result<GraspRecord, SimError>)>();

    let mut failure: Option<SimError> = None;
    let mut next_written = resumed;
    std::thread::scope(|scope| {
        let worker_tx = tx;
        let (tasks, run_episode, next_task, written, written_changed, abort) = (
            &tasks,
            &run_episode,
            &next_task,
            &written,
            &written_changed,
            &abort,
        );
        let halted = || abort.load(Ordering::SeqCst) || stop.load(Ordering::SeqCst);
        scope.spawn(move || {
            pool.broadcast(|_| {
                let tx = worker_tx.clone();
                loop {
                    if halted() {
                        break;
                    }
                    let i = next_task.fetch_add(1, Ordering::SeqCst);
                    if i >= tasks.len() {
                        break;
                    }
                    {
                        let mut w = written.lock().unwrap_or_else(|p| p.into_inner());
                        while i >= *w + window && !halted() {
                            // `stop` is set from outside, without a notification: poll it.
                            w = written_changed
                                .wait_timeout(w, STOP_POLL)
                                .unwrap_or_else(|p| p.into_inner())
                                .0;
                        }
                    }
                    if halted() {
                        break;
                    }
                    let result = run_episode(&tasks[i]);
                    if tx.send((i, result)).is_err() {
                        break;
                    }
                }
            });
            drop(worker_tx);
        });

        let mut pending: BTreeMap<usize, Result<GraspRecord, SimError>> = BTreeMap::new();
        let mut next_write = resumed;
        let stop = |failure: &mut Option<SimError>, e: SimError| {
            *failure = Some(e);
            abort.store(true, Ordering::SeqCst);
            written_changed.notify_all();
        };
        'receive: for (i, result) in rx.iter() {
            pending.insert(i, result);
            while let Some(result) = pending.remove(&next_write) {
                let task = &tasks[next_write];
                let record = match result {
                    Ok(r) if matches_task(&r.info, task) => r,
                    Ok(r) => {
                        stop(
                            &mut failure,
                            SimError::InvalidParameter {
                                name: "episode".into(),
                                reason: format!(
                                    "asked for {}/{} (seed {}{}), got record {} (seed {})",
                                    task.object,
                                    task.index,
                                    task.seed,
                                    regrasp_note(task),
                                    r.info.grasp_id,
                                    r.info.seed
                                ),
                            },
                        );
                        break 'receive;
                    }
                    Err(e) => {
                        stop(&mut failure, e);
                        break 'receive;
                    }
                };
                if let Err(e) = writer.write_grasp(&record) {
                    stop(&mut failure, e);
                    break 'receive;
                }
                tally.add(task.object_index, record.info.label);
                next_write += 1;
                next_written = next_write;
                {
                    let mut w = written.lock().unwrap_or_else(|p| p.into_inner());
                    *w = next_write;
                }
                written_changed.notify_all();
                progress(&Progress {
                    done: next_write,
                    total,
                    resumed,
                    successes: tally.successes,
                    last: &record.info,
                });
            }
        }
    });
    if let Some(e) = failure {
        // Keep the complete grasps: the writer's summary is written on drop.
        drop(writer);
        return Err(e);
    }
    writer.finish()?;
    let objects = plan
        .objects
        .iter()
        .zip(&tally.grasps)
        .map(|(object, &(grasps, successes, label_sum))| ObjectSummary {
            object: object.clone(),
            grasps,
            successes,
            mean_label: if grasps == 0 {
                0.0
            } else {
                label_sum / grasps as f64
            },
        })
        .collect();
    Ok(CollectSummary {
        objects,
        resumed,
        collected: next_written - resumed,
        resume_note,
        interrupted: next_written < total,
    })
}
