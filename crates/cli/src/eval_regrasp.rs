//! `regrasp eval regrasp`: the paper's Table II, closed loop in the simulated cell.
//!
//! ```text
//! regrasp eval regrasp --objects test --grasps-per-object 100 \
//!     --policies none,centroid,tactile --seed 1 --out results/ [--model m.pt] [--threads N]
//! ```
//!
//! For every grasp `(seed, object, index)`: a noisy initial grasp, its imprints, each policy's
//! motion, executed for real (open, move, close, new imprints), lift, shake, Eq. 1 label from the
//! load cells. Policies are paired: each one starts from the same initial grasp, because an
//! episode is a function of `(seed, object, index)` alone. The initial grasp is simulated once and
//! its imprints feed every policy's decision; a policy that keeps the grasp (zero motion) shares
//! the shake of `none`; each distinct non-zero motion runs in a twin episode of the same triple
//! (whose initial imprints are checked to be identical: "pairing check" in the report).
//!
//! `oracle` is a privileged reference that only the simulator can run: it takes the candidate
//! nearest to the object's true centre of mass (ground truth at the initial grasp): what a policy
//! that knew the centre of mass could gain with this candidate set and these initial grasps.
//! `oracle_visible` does the same only when an imprint shows a lateral end of the object (the
//! contact stops short of a lateral image border) and keeps the grasp otherwise: what a policy
//! could gain from the lateral-position information the imprints carry. `hindsight` executes
//! every candidate and keeps the best outcome: the bound for any policy choosing among these
//! candidates (it adds every candidate's twin episode, and their samples to the NCC table).
//!
//! Success is the paper's rule, label > 0.5. Outputs in `--out`: `table2.md`, `table2.csv`,
//! `table2.json`, `table2.png` (bar chart beside the paper's numbers), `grasps.csv` (one row
//! per grasp and policy) and `trials.jsonl` (every measurement, for `--merge`). The report also
//! measures the paper's second approximation: the normalised cross-correlation between the
//! simulated imprint (shift + mirror of the initial one) and the imprint actually recorded after
//! the motion, binned by |motion| (with the unshifted initial imprint as the no-simulation
//! reference).
//!
//! SIGINT or SIGTERM stops a run cleanly: no new grasp is started, those in flight are finished,
//! and the report covers the grasps evaluated; `--resume` (same arguments) then evaluates the
//! others and writes the whole run's report (see `resume`). A second signal stops at once.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use crate::eval_failures::{FailureDiagnostics, FailureSample, ImprintContact};
use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use regrasp_planner::{
    imprint_similarity, lateral_end_visible, retain_feasible, CandidateLayout, GraspImprints,
    HandMotion, Planner, Policy, QualityModel,
};
use regrasp_sim::cell::CellConfig;
use regrasp_sim::collect::Shard;
use regrasp_sim::episode::Episode;
use regrasp_sim::objects::ObjectSpec;
use regrasp_sim::record::ImprintPair;

mod resume;

/// Arguments of `regrasp eval regrasp`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// TorchScript grasp-quality model (default: the shipped `assets/models/default.pt`).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// Which objects: `test` (the paper's 8), `train`, `all`, or a comma-separated list of names.
    #[arg(long, default_value = "test")]
    pub objects: String,
    /// Grasps per object.
    #[arg(long, default_value_t = 100)]
    pub grasps_per_object: u32,
    /// Comma-separated policies among none, centroid, tactile, and the privileged references
    /// oracle, oracle_visible and hindsight (simulation only, they read the ground truth;
    /// hindsight executes every candidate).
    #[arg(long, default_value = "none,centroid,tactile")]
    pub policies: String,
    /// Candidate set of the tactile policy (and range of the centroid one): lateral, grid5,
    /// grid11.
    #[arg(long, default_value = "lateral")]
    pub candidates: CandidateLayout,
    /// Run seed: grasp (object, index) depends on (seed, object, index) alone.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Gripper URDF (default: built-in).
    #[arg(long = "gripper-urdf", value_name = "PATH")]
    pub gripper_urdf: Option<PathBuf>,
    /// Minimum fingertip clearance above the bin floor for a candidate motion, millimetres:
    /// motions that would bring the fingertips lower are dropped (the collision check).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub floor_clearance_mm: f64,
    /// The tactile policy moves only when the best candidate's predicted quality beats keeping
    /// the grasp by at least this much (0: the paper's plain argmax).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub min_gain: f32,
    /// The tactile policy ranks the candidates by their predicted qualities smoothed over the
    /// motions with a Gaussian of this standard deviation, millimetres (0: the paper's plain
    /// argmax over the raw predictions).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub smooth_mm: f64,
    /// Drop candidate motions longer than this, millimetres (default: keep the whole set). The
    /// shift + mirror images of long motions are mostly mirror fill (see the NCC table).
    #[arg(long, allow_negative_numbers = true)]
    pub max_motion_mm: Option<f64>,
    /// Never let the tactile policy pick a motion whose simulated imprints lose contact on a pad
    /// (default: the paper's plain argmax over every candidate).
    #[arg(long)]
    pub require_contact: bool,
    /// Lateral noise options.
    #[command(flatten)]
    pub noise: crate::collect::NoiseArgs,
    /// Contact physics options (the documented calibration by default).
    #[command(flatten)]
    pub physics: crate::collect::PhysicsArgs,
    /// Evaluate only part K of N (0-based): grasp indices ⌊K·G/N⌋ to ⌊(K+1)·G/N⌋ − 1 of every
    /// object (G = `--grasps-per-object`). Each grasp is a function of (seed, object, index)
    /// alone, so the parts can run on different machines; `--merge` joins their folders.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Join the output folders of the parts of one run (`--shard`) into the tables of the whole
    /// run in `--out`, without simulating anything. The parts must agree on everything but
    /// `--shard` and hold each grasp once.
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with = "shard")]
    pub merge: Vec<PathBuf>,
    /// Continue a run stopped early (SIGINT, SIGTERM) in `--out`: its evaluated grasps
    /// (`trials.jsonl`) are kept, the others evaluated, and the report covers the whole run.
    /// The same arguments as the stopped run; a folder without a report starts afresh.
    #[arg(long, conflicts_with = "merge")]
    pub resume: bool,
}

/// The paper's Table II (percent): none, tactile; and the centroid baseline where reported.
const PAPER_TABLE2: [(&str, f64, Option<f64>, f64); 8] = [
    ("black_pepper", 61.0, None, 85.0),
    ("heavy_playdoh", 38.0, None, 61.0),
    ("logitech_mouse", 64.0, None, 78.0),
    ("metal_bar", 75.0, None, 93.0),
    ("satin_care", 46.0, None, 63.0),
    ("soy_milk", 61.0, None, 83.0),
    ("tomato_can", 36.0, Some(53.0), 72.0),
    ("zzzquil_bottle", 17.0, None, 49.0),
];

/// The paper's success rule.
fn is_success(label: f64) -> bool {
    label > 0.5
}

/// One policy's result on one grasp.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct PolicyTrial {
    policy: Policy,
    motion: HandMotion,
    label: f64,
    predicted_quality: Option<f32>,
}

/// The similarity samples of one executed regrasp (mean over the two pads).
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
struct SimilaritySample {
    motion_mm: f64,
    simulated: f64,
    unshifted: f64,
}

/// Everything measured on one grasp (one line of `trials.jsonl`).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
struct GraspTrial {
    object: String,
    index: u32,
    trials: Vec<PolicyTrial>,
    similarity: Vec<SimilaritySample>,
    pairing_ok: bool,
    plan_s: f64,
    /// Whether an initial imprint shows a lateral end of the object (see `oracle_visible`).
    end_visible: bool,
    /// Ground truth: the hand's signed lateral offset from the centre of mass at the initial
    /// grasp, metres (the ideal motion is its negative).
    offset_from_com_m: Option<f64>,
    /// What the initial imprints show (absent in folders written before 2026-12-18).
    #[serde(default)]
    imprint_contact: Option<ImprintContact>,
}

/// One row of the direction table: (grasps, successes) per kind of motion.
#[derive(Clone, Copy, Debug, serde::Serialize)]
struct DirectionRow {
    policy: Policy,
    end_visible: bool,
    grasps: usize,
    toward: (usize, usize),
    away: (usize, usize),
    kept: (usize, usize),
    none_successes: usize,
}

/// Counts of one (object, policy) cell.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
struct Cell {
    n: usize,
    successes: usize,
    label_sum: f64,
    moved: usize,
}

impl Cell {
    fn rate(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.successes as f64 / self.n as f64
        }
    }
    fn mean_label(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.label_sum / self.n as f64
        }
    }
}

/// Wilson score interval for `k` successes out of `n` at 95 %.
///
/// ```text
/// wilson(5, 10) ≈ (0.237, 0.763)
/// ```
pub fn wilson_95(k: usize, n: usize) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let z = 1.959_963_984_540_054_f64;
    let (n, p) = (n as f64, k as f64 / n as f64);
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

fn parse_policies(list: &str) -> Result<Vec<Policy>> {
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let p: Policy = name
            .parse()
            .with_context(|| format!("--policies {list:?}"))?;
        if out.contains(&p) {
            bail!("--policies {list:?}: {name} is given twice");
        }
        out.push(p);
    }
    if out.is_empty() {
        bail!("--policies is empty");
    }
    Ok(out)
}

fn view(pair: &ImprintPair) -> GraspImprints<'_> {
    GraspImprints::new(&pair.left, &pair.right)
}

/// Runs one grasp under every policy.
#[allow(clippy::too_many_arguments)]
fn run_grasp(
    cfg: &CellConfig,
    object: &ObjectSpec,
    seed: u64,
    index: u32,
    policies: &[Policy],
    model: &dyn QualityModel,
    layout: CandidateLayout,
    floor_clearance_m: f64,
    min_gain: f32,
    smoothing_m: f64,
    max_motion_m: f64,
    contact_required: bool,
) -> Result<GraspTrial> {
    let context = || format!("{}/{index}", object.name);
    let mut first = Episode::new(cfg, object, seed, index).with_context(context)?;
    first.grasp_initial().with_context(context)?;
    let imprints = first.imprints().with_context(context)?.clone();
    let background = first.background().clone();
    let grasp_view = view(&imprints).with_backgrounds(&background.left, &background.right);

    // Collision check: fingertips stay above the bin floor (world z = 0).
    let hand_z_m = first.grasp_pose().position_m[2];
    let fingertip_z_m = cfg.gripper.fingertip_z_m();
    let mut candidates = layout.motions();
    retain_feasible(&mut candidates, |m| {
        hand_z_m + m.dz_m + fingertip_z_m >= floor_clearance_m && m.norm_m() <= max_motion_m
    });
    let planner = Planner::new(model, candidates)?
        .with_min_gain(min_gain)?
        .with_smoothing(smoothing_m)?
        .with_contact_required(contact_required);
    let end_visible = lateral_end_visible(&grasp_view, END_MARGIN_PX).with_context(context)?;
    // A pad "touches" when it carries at least a tenth of the grip force (ground truth).
    let touch_n = 0.1 * cfg.grip_force_n;
    let pads_touch = first
        .cell()
        .pad_normal_forces_n()
        .iter()
        .any(|&f| f > touch_n);
    let imprint_contact =
        Some(ImprintContact::of(&grasp_view, end_visible, pads_touch).with_context(context)?);
    let offset_from_com_m = first.lateral_offset_from_com_m();
    let started = Instant::now();
    let mut decisions: Vec<(Policy, HandMotion, Option<f32>)> = Vec::new();
    for &policy in policies {
        if policy == Policy::Hindsight {
            // Chosen below, once every candidate has been executed.
            decisions.push((policy, HandMotion::ZERO, None));
            continue;
        }
        if policy.is_privileged() {
            let offset_m = offset_from_com_m
                .with_context(|| format!("{}: the object has no centre of mass", context()))?;
            let sees_end = policy == Policy::Oracle || end_visible;
            let motion = if sees_end {
                oracle_motion(planner.candidates(), offset_m)
            } else {
                HandMotion::ZERO
            };
            decisions.push((policy, motion, None));
            continue;
        }
        let plan = planner.plan(policy, &grasp_view).with_context(context)?;
        decisions.push((policy, plan.chosen, plan.chosen_quality()));
    }
    let plan_s = started.elapsed().as_secs_f64();

    let kept = first.lift_and_shake().with_context(context)?;
    let mut executed: Vec<(HandMotion, f64)> = Vec::new();
    let mut similarity = Vec::new();
    let mut pairing_ok = true;
    let hindsight = policies.contains(&Policy::Hindsight);
    let to_execute: Vec<HandMotion> = decisions
        .iter()
        .map(|d| d.1)
        .chain(if hindsight {
            planner.candidates().to_vec()
        } else {
            Vec::new()
        })
        .collect();
    for motion in to_execute {
        if motion.is_zero() || executed.iter().any(|(m, _)| *m == motion) {
            continue;
        }
        let mut twin = Episode::new(cfg, object, seed, index).with_context(context)?;
        twin.grasp_initial().with_context(context)?;
        pairing_ok &= *twin.imprints().with_context(context)? == imprints;
        twin.regrasp(motion.dy_m, motion.dz_m)
            .with_context(context)?;
        let after = twin.imprints().with_context(context)?.clone();
        let label = twin.lift_and_shake().with_context(context)?.label;
        executed.push((motion, label));
        // The paper's second approximation: simulated vs recorded imprint after the motion.
        let simulated = planner.simulated_imprints(&view(&imprints), motion)?;
        let simulated_bg = planner.simulated_imprints(&view(&background), motion)?;
        let mut sim_sum = 0.0;
        let mut raw_sum = 0.0;
        for (k, (before, (recorded, bg))) in [&imprints.left, &imprints.right]
            .into_iter()
            .zip([
                (&after.left, &background.left),
                (&after.right, &background.right),
            ])
            .enumerate()
        {
            sim_sum +=
                imprint_similarity(&simulated[k], Some(&simulated_bg[k]), recorded, Some(bg))?;
            raw_sum += imprint_similarity(before, Some(bg), recorded, Some(bg))?;
        }
        similarity.push(SimilaritySample {
            motion_mm: motion.norm_m() * 1000.0,
            simulated: sim_sum / 2.0,
            unshifted: raw_sum / 2.0,
        });
    }
    if hindsight {
        // The best executed outcome; ties → keep the grasp, then the smallest motion.
        let mut best = (HandMotion::ZERO, kept.label);
        for &(motion, label) in &executed {
            let better = label > best.1
                || (label == best.1 && !best.0.is_zero() && motion.norm_m() < best.0.norm_m());
            if better {
                best = (motion, label);
            }
        }
        for d in decisions.iter_mut().filter(|d| d.0 == Policy::Hindsight) {
            d.1 = best.0;
        }
    }
    let trials = decisions
        .into_iter()
        .map(|(policy, motion, predicted_quality)| {
            let label = if motion.is_zero() {
                kept.label
            } else {
                executed
                    .iter()
                    .find(|(m, _)| *m == motion)
                    .map(|(_, l)| *l)
                    .unwrap_or(kept.label)
            };
            PolicyTrial {
                policy,
                motion,
                label,
                predicted_quality,
            }
        })
        .collect();
    Ok(GraspTrial {
        object: object.name.clone(),
        index,
        trials,
        similarity,
        pairing_ok,
        plan_s,
        end_visible,
        offset_from_com_m,
        imprint_contact,
    })
}

/// `oracle_visible`: a contact that stops more than this short of a lateral image border shows an
/// object end (2 px = 0.5 mm at the default 4 px/mm).
const END_MARGIN_PX: usize = 2;

/// The oracle's choice: the candidate that brings the hand nearest to the centre of mass
/// laterally (`offset_m`: the hand's signed offset from it along `y_hand`, so the ideal motion is
/// `dy = -offset_m`), preferring no vertical motion and then the smaller motion.
fn oracle_motion(candidates: &[HandMotion], offset_m: f64) -> HandMotion {
    let cost = |m: &HandMotion| ((m.dy_m + offset_m).abs(), m.dz_m.abs(), m.norm_m());
    candidates
        .iter()
        .copied()
        .min_by(|a, b| {
            cost(a)
                .partial_cmp(&cost(b))
                .unwrap_or(std::cmp::Ordering::Equal)
        })
        .unwrap_or(HandMotion::ZERO)
}

/// Runs `regrasp eval regrasp`.
pub fn run(args: Args) -> Result<()> {
    if !args.merge.is_empty() {
        return merge(&args);
    }
    if args.grasps_per_object == 0 {
        bail!("--grasps-per-object must be positive");
    }
    if !(args.floor_clearance_mm.is_finite() && args.floor_clearance_mm >= 0.0) {
        bail!("--floor-clearance-mm must be a non-negative number");
    }
    if args.threads == Some(0) {
        bail!("--threads must be positive");
    }
    let policies = parse_policies(&args.policies)?;
    if let Some(mm) = args.max_motion_mm {
        if !(mm.is_finite() && mm >= 0.0) {
            bail!("--max-motion-mm must be a non-negative number, got {mm}");
        }
    }
    if !(args.min_gain.is_finite() && (0.0..1.0).contains(&args.min_gain)) {
        bail!("--min-gain must be in [0, 1), got {}", args.min_gain);
    }
    let smoothing_m = crate::plan::smoothing_m_from_mm(args.smooth_mm)?;
    let indices = match args.shard {
        Some(shard) => shard.nonempty_indices(args.grasps_per_object)?,
        None => 0..args.grasps_per_object,
    };
    let mut objects = crate::collect::resolve_objects(Some(&args.objects), None, &[])?;
    let mut cfg = crate::collect::cell_config(args.gripper_urdf.as_deref())?;
    args.noise.apply(&mut objects, &mut cfg)?;
    args.physics.apply(&mut cfg)?;
    let model = crate::plan::load_model(args.model.as_deref())?;
    let physics = crate::collect::PhysicsArgs::of_cell(&cfg);
    let run_config = RunConfig::new(&args, &policies, &objects, model.path(), physics)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create output folder {}", args.out.display()))?;
    let _lock = crate::output_lock::lock_output_dir(&args.out, "eval regrasp")?;
    let earlier = if args.resume {
        resume::earlier_trials(&args.out, &run_config, args.shard)?
    } else {
        resume::Earlier::default()
    };
    let evaluated: std::collections::BTreeSet<(&str, u32)> = earlier
        .trials
        .iter()
        .map(|t| (t.object.as_str(), t.index))
        .collect();
    let run_grasps = objects.len() * indices.len();
    let journal = resume::Journal::start(&args.out, &run_config, args.shard, &earlier.trials)?;
    let tasks: Vec<(&ObjectSpec, u32)> = objects
        .iter()
        .flat_map(|o| indices.clone().map(move |i| (o, i)))
        .filter(|(o, i)| !evaluated.contains(&(o.name.as_str(), *i)))
        .collect();
    let bar = ProgressBar::new(tasks.len() as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} grasps, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let running: Mutex<BTreeMap<Policy, Cell>> = Mutex::new(BTreeMap::new());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let out_name = args.out.display().to_string();
    let interrupt = resume::install_interrupt(&bar, &args.out)?;
    let stop = interrupt.stop_flag();
    let started = Instant::now();
    let results: Vec<Option<Result<GraspTrial>>> = pool.install(|| {
        tasks
            .par_iter()
            .map(|&(object, index)| {
                if stop.load(std::sync::atomic::Ordering::SeqCst) {
                    // Stopping: hand out no new grasp.
                    return None;
                }
                let r = run_grasp(
                    &cfg,
                    object,
                    args.seed,
                    index,
                    &policies,
                    &model,
                    args.candidates,
                    args.floor_clearance_mm / 1000.0,
                    args.min_gain,
                    smoothing_m,
                    args.max_motion_mm
                        .map_or(f64::INFINITY, |mm| mm / 1000.0 + 1e-9),
                    args.require_contact,
                );
                if let Ok(trial) = &r {
                    journal.append(trial);
                    if let Ok(mut cells) = running.lock() {
                        for t in &trial.trials {
                            let c = cells.entry(t.policy).or_default();
                            c.n += 1;
                            c.successes += usize::from(is_success(t.label));
                        }
                        let msg: Vec<String> = policies
                            .iter()
                            .filter_map(|p| {
                                cells
                                    .get(p)
                                    .map(|c| format!("{p} {:.0}%", 100.0 * c.rate()))
                            })
                            .collect();
                        bar.set_message(msg.join(", "));
                    }
                }
                bar.inc(1);
                Some(r)
            })
            .collect()
    });
    let wall_s = earlier.wall_s + started.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let mut trials = earlier.trials;
    let mut failures = Vec::new();
    let mut skipped = 0;
    for r in results {
        match r {
            Some(Ok(t)) => trials.push(t),
            Some(Err(e)) => failures.push(format!("{e:#}")),
            None => skipped += 1,
        }
    }
    let signal = interrupt.received().filter(|_| skipped > 0);
    if trials.is_empty() {
        if let Some(signal) = signal {
            return Err(resume::stopped(signal, None, &out_name));
        }
        bail!(
            "no grasp could be evaluated; first failure: {}",
            failures.first().map(String::as_str).unwrap_or("none")
        );
    }
    let held = (trials.len(), run_grasps);
    let report = Report::new(run_config, vec![args.shard], &trials, &failures, wall_s);
    report.publish(&args.out)?;
    journal.remove();
    match signal {
        Some(signal) => Err(resume::stopped(signal, Some(held), &out_name)),
        None => Ok(()),
    }
}

/// `--merge`: the tables of a whole run from its parts' folders (`table2.json` + `trials.jsonl`).
fn merge(args: &Args) -> Result<()> {
    let mut run: Option<(RunConfig, &Path)> = None;
    let mut parts = Vec::new();
    let mut trials: Vec<GraspTrial> = Vec::new();
    let mut failures = Vec::new();
    let mut wall_s = 0.0;
    let mut seen = std::collections::BTreeSet::new();
    for dir in &args.merge {
        let mut part = resume::read_part(&dir.join("table2.json"))?;
        part.run.physics = part.run.physics.or_legacy();
        match &run {
            None => run = Some((part.run, dir)),
            Some((first, first_dir)) if !first.same_run(&part.run) => bail!(
                "{}: not a part of the same run as {} (model, seed, objects, policies or options differ)",
                dir.display(),
                first_dir.display()
            ),
            Some(_) => {}
        }
        let trials_path = dir.join("trials.jsonl");
        for trial in resume::read_trials(&trials_path)? {
            if !seen.insert((trial.object.clone(), trial.index)) {
                bail!(
                    "{}: grasp {}/{} is also in an earlier part",
                    trials_path.display(),
                    trial.object,
                    trial.index
                );
            }
            trials.push(trial);
        }
        parts.extend(part.parts);
        failures.extend(part.failures);
        wall_s += part.wall_s;
    }
    let Some((run, _)) = run else {
        bail!("--merge needs at least one folder");
    };
    let expected = run.objects.len() * run.grasps_per_object as usize;
    if trials.len() + failures.len() != expected {
        eprintln!(
            "regrasp: warning: the parts hold {} of the run's {expected} grasps ({} failed)",
            trials.len() + failures.len(),
            failures.len()
        );
    }
    if trials.is_empty() {
        bail!("the parts hold no evaluated grasp");
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create output folder {}", args.out.display()))?;
    let _lock = crate::output_lock::lock_output_dir(&args.out, "eval regrasp --merge")?;
    let report = Report::new(run, parts, &trials, &failures, wall_s);
    report.publish(&args.out)
}

/// What `--merge` reads of a part's `table2.json` (the rest is derived from its trials).
#[derive(serde::Deserialize)]
struct PartFile {
    run: RunConfig,
    parts: Vec<Option<Shard>>,
    failures: Vec<String>,
    wall_s: f64,
}

/// What a run was asked to do: everything that must agree for parts of a run to be merged.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct RunConfig {
    /// Where the model was read (informative: parts on other machines may read it elsewhere).
    model: String,
    /// sha256 of the model file's bytes: what identifies the model when merging.
    model_sha256: String,
    seed: u64,
    grasps_per_object: u32,
    candidates: CandidateLayout,
    policies: Vec<Policy>,
    objects: Vec<String>,
    /// Each object's tailored noise scale (after `--object-noise-scale`), in `objects` order.
    object_noise_scales: Vec<f64>,
    noise_scale: f64,
    /// `--border-noise-mm` (absent: the uniform noise, as in every folder written before it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    border_noise_mm: Option<f64>,
    gripper_urdf: Option<String>,
    floor_clearance_mm: f64,
    min_gain: f32,
    /// The tactile policy's smoothing over the motions, mm (0: none; absent in folders written
    /// before the option existed).
    #[serde(default)]
    smooth_mm: f64,
    max_motion_mm: Option<f64>,
    require_contact: bool,
    /// The cell's contact calibration the run used (`--gel-friction`, `--solver-iterations`,
    /// `--friction-model` or the cell's defaults), every field set; folders written until
    /// 2026-12-17 left unset the fields that kept the earlier defaults (read as
    /// [`crate::collect::PhysicsArgs::or_legacy`]).
    #[serde(flatten)]
    physics: crate::collect::PhysicsArgs,
}

impl RunConfig {
    fn new(
        args: &Args,
        policies: &[Policy],
        objects: &[ObjectSpec],
        model: &Path,
        physics: crate::collect::PhysicsArgs,
    ) -> Result<Self> {
        use sha2::Digest;
        let bytes = std::fs::read(model)
            .with_context(|| format!("{}: cannot read the model", model.display()))?;
        let model_sha256: String = sha2::Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        Ok(Self {
            model: model.display().to_string(),
            model_sha256,
            seed: args.seed,
            grasps_per_object: args.grasps_per_object,
            candidates: args.candidates,
            policies: policies.to_vec(),
            objects: objects.iter().map(|o| o.name.clone()).collect(),
            object_noise_scales: objects.iter().map(|o| o.lateral_noise_scale).collect(),
            noise_scale: args.noise.scale(),
            border_noise_mm: args.noise.border_mm()?,
            gripper_urdf: args.gripper_urdf.as_ref().map(|p| p.display().to_string()),
            floor_clearance_mm: args.floor_clearance_mm,
            min_gain: args.min_gain,
            smooth_mm: args.smooth_mm,
            max_motion_mm: args.max_motion_mm,
            require_contact: args.require_contact,
            physics,
        })
    }

    /// The tactile policy's options in words, for the Markdown report.
    fn tactile_options(&self) -> String {
        let mut words = vec![if self.require_contact {
            "argmax over the candidates whose simulated imprints keep contact on both pads \
             (`--require-contact`)"
                .to_string()
        } else {
            "plain argmax over every candidate (the paper's)".to_string()
        }];
        if self.min_gain > 0.0 {
            words.push(format!(
                "moves only for a predicted gain of at least {} (`--min-gain`)",
                self.min_gain
            ));
        }
        if self.smooth_mm > 0.0 {
            words.push(format!(
                "ranked by the predicted quality smoothed over the motions with a Gaussian of \
                 σ = {} mm (`--smooth-mm`)",
                self.smooth_mm
            ));
        }
        if let Some(mm) = self.max_motion_mm {
            words.push(format!("motions up to {mm} mm (`--max-motion-mm`)"));
        }
        words.join("; ")
    }

    /// Whether two parts belong to the same run: everything equal but where the model was read.
    fn same_run(&self, other: &Self) -> bool {
        Self {
            model: other.model.clone(),
            ..self.clone()
        } == *other
    }
}

/// The aggregated results.
struct Report {
    run: RunConfig,
    /// The parts this report covers: `[None]` for a whole run, `[Some(k/N)]` for one part, the
    /// merged parts' shards after `--merge`.
    parts: Vec<Option<Shard>>,
    cells: BTreeMap<(String, Policy), Cell>,
    trials: Vec<GraspTrial>,
    failures: Vec<String>,
    wall_s: f64,
}

/// Similarity bins: |motion| rounded to the nearest 6 mm (the paper's step).
const BIN_MM: f64 = 6.0;

impl Report {
    fn new(
        run: RunConfig,
        parts: Vec<Option<Shard>>,
        trials: &[GraspTrial],
        failures: &[String],
        wall_s: f64,
    ) -> Self {
        let mut cells: BTreeMap<(String, Policy), Cell> = BTreeMap::new();
        for g in trials {
            for t in &g.trials {
                let c = cells.entry((g.object.clone(), t.policy)).or_default();
                c.n += 1;
                c.successes += usize::from(is_success(t.label));
                c.label_sum += t.label;
                c.moved += usize::from(!t.motion.is_zero());
            }
        }
        let mut sorted = trials.to_vec();
        sorted.sort_by(|a, b| a.object.cmp(&b.object).then(a.index.cmp(&b.index)));
        Self {
            run,
            parts,
            cells,
            trials: sorted,
            failures: failures.to_vec(),
            wall_s,
        }
    }

    fn cell(&self, object: &str, policy: Policy) -> Cell {
        self.cells
            .get(&(object.to_string(), policy))
            .copied()
            .unwrap_or_default()
    }

    /// Mean over objects of the success rate and the mean label.
    fn mean_row(&self, policy: Policy) -> (f64, f64) {
        let rows: Vec<Cell> = self
            .run
            .objects
            .iter()
            .map(|o| self.cell(o, policy))
            .filter(|c| c.n > 0)
            .collect();
        let n = rows.len().max(1) as f64;
        (
            rows.iter().map(Cell::rate).sum::<f64>() / n,
            rows.iter().map(Cell::mean_label).sum::<f64>() / n,
        )
    }

    /// Per policy other than `none`: the mean over objects of `(rate − none) / none` (objects
    /// where `none` never succeeded are left out); empty without `none`.
    fn per_object_improvements(&self) -> Vec<(Policy, f64)> {
        if !self.run.policies.contains(&Policy::None) {
            return Vec::new();
        }
        self.run
            .policies
            .iter()
            .filter(|p| **p != Policy::None)
            .filter_map(|&p| {
                let rel: Vec<f64> = self
                    .run
                    .objects
                    .iter()
                    .filter_map(|o| {
                        self.relative(self.cell(o, p).rate(), self.cell(o, Policy::None).rate())
                    })
                    .collect();
                (!rel.is_empty()).then(|| (p, rel.iter().sum::<f64>() / rel.len() as f64))
            })
            .collect()
    }

    fn relative(&self, rate: f64, base: f64) -> Option<f64> {
        (base > 0.0).then(|| (rate - base) / base)
    }

    fn similarity_bins(&self) -> Vec<(f64, usize, f64, f64)> {
        let mut bins: BTreeMap<i64, (usize, f64, f64)> = BTreeMap::new();
        for s in self.trials.iter().flat_map(|t| &t.similarity) {
            let e = bins
                .entry((s.motion_mm / BIN_MM).round() as i64)
                .or_default();
            e.0 += 1;
            e.1 += s.simulated;
            e.2 += s.unshifted;
        }
        bins.into_iter()
            .map(|(k, (n, sim, raw))| (k as f64 * BIN_MM, n, sim / n as f64, raw / n as f64))
            .collect()
    }

    fn paper(object: &str) -> Option<(f64, Option<f64>, f64)> {
        PAPER_TABLE2
            .iter()
            .find(|(name, ..)| *name == object)
            .map(|&(_, none, centroid, tactile)| (none, centroid, tactile))
    }

    fn paper_for(object: &str, policy: Policy) -> Option<f64> {
        let (none, centroid, tactile) = Self::paper(object)?;
        match policy {
            Policy::None => Some(none),
            Policy::Centroid => centroid,
            Policy::Tactile => Some(tactile),
            Policy::Oracle | Policy::OracleVisible | Policy::Hindsight => None,
        }
    }

    fn markdown(&self) -> String {
        let mut s = String::new();
        let n_grasps = self.trials.len();
        s.push_str(&format!(
            "# Table II (simulated): regrasp success per object\n\nModel `{}`, seed {}, {} grasps per object, candidates `{}`, {}; success = label > 0.5; 95 % Wilson intervals; paper values in parentheses.\n\n",
            self.run.model,
            self.run.seed,
            self.run.grasps_per_object,
            self.run.candidates,
            match self.run.border_noise_mm {
                Some(mm) => format!("border noise ± {mm} mm"),
                None => format!("noise scale {}", self.run.noise_scale),
            }
        ));
        match self.run.border_noise_mm {
            Some(mm) => s.push_str(&format!(
                "Border noise (`--border-noise-mm {mm}`): every grasp at one of the object's ends, the pad's outer edge on the end ± {mm} mm; the noise scales are unused.\n\n"
            )),
            None => {
                let scales: Vec<String> = self
                    .run
                    .objects
                    .iter()
                    .zip(&self.run.object_noise_scales)
                    .map(|(o, k)| format!("{o} {k}"))
                    .collect();
                s.push_str(&format!(
                    "Per-object noise scales (amplitude = noise scale × object scale × half length): {}.\n\n",
                    scales.join(", ")
                ));
            }
        }
        if let Some(physics) = self.run.physics.describe() {
            s.push_str(&format!("Cell physics: {physics}.\n\n"));
        }
        if self.run.policies.contains(&Policy::Tactile) {
            s.push_str(&format!(
                "Tactile policy: {}.\n\n",
                self.run.tactile_options()
            ));
        }
        s.push_str("| object | n |");
        for p in &self.run.policies {
            s.push_str(&format!(" {p} success | {p} mean label |"));
        }
        for p in self.run.policies.iter().filter(|p| **p != Policy::None) {
            s.push_str(&format!(" {p} vs none |"));
        }
        s.push('\n');
        let cols = 2
            + 2 * self.run.policies.len()
            + self
                .run
                .policies
                .iter()
                .filter(|p| **p != Policy::None)
                .count();
        s.push_str(&"|---".repeat(cols));
        s.push_str("|\n");
        for o in &self.run.objects {
            let base = self.cell(o, Policy::None);
            let n = self
                .run
                .policies
                .first()
                .map(|p| self.cell(o, *p).n)
                .unwrap_or(0);
            s.push_str(&format!("| {o} | {n} |"));
            for p in &self.run.policies {
                let c = self.cell(o, *p);
                let (lo, hi) = wilson_95(c.successes, c.n);
                let paper = Self::paper_for(o, *p)
                    .map(|v| format!(" ({v:.0})"))
                    .unwrap_or_default();
                s.push_str(&format!(
                    " {:.0} % [{:.0}, {:.0}]{paper} | {:.2} |",
                    100.0 * c.rate(),
                    100.0 * lo,
                    100.0 * hi,
                    c.mean_label()
                ));
            }
            for p in self.run.policies.iter().filter(|p| **p != Policy::None) {
                let rel = if self.run.policies.contains(&Policy::None) {
                    self.relative(self.cell(o, *p).rate(), base.rate())
                } else {
                    None
                };
                match rel {
                    Some(r) => s.push_str(&format!(" {:+.0} % |", 100.0 * r)),
                    None => s.push_str(" – |"),
                }
            }
            s.push('\n');
        }
        s.push_str("| **mean** | |");
        let base = self.mean_row(Policy::None).0;
        for p in &self.run.policies {
            let (rate, label) = self.mean_row(*p);
            s.push_str(&format!(" **{:.0} %** | {:.2} |", 100.0 * rate, label));
        }
        for p in self.run.policies.iter().filter(|p| **p != Policy::None) {
            match self.relative(self.mean_row(*p).0, base) {
                Some(r) if self.run.policies.contains(&Policy::None) => {
                    s.push_str(&format!(" {:+.0} % |", 100.0 * r))
                }
                _ => s.push_str(" – |"),
            }
        }
        let per_object: Vec<String> = self
            .per_object_improvements()
            .into_iter()
            .map(|(p, r)| format!("{p} {:+.1} %", 100.0 * r))
            .collect();
        if !per_object.is_empty() {
            s.push_str(&format!(
                "\n\nMean of the per-object relative improvements over none (the paper's measure): {}. The mean row's \"vs none\" cells are the relative improvement of the means.",
                per_object.join(", ")
            ));
        }
        s.push_str("\n\nPaper means: none 50 %, tactile 73 % (relative improvement of the means +47 %; the paper's mean of per-object improvements is 70 %).\n");
        s.push_str("\n## Regrasp motions\n\n| policy | grasps moved |\n|---|---|\n");
        for p in &self.run.policies {
            let moved: usize = self
                .run
                .objects
                .iter()
                .map(|o| self.cell(o, *p).moved)
                .sum();
            let n: usize = self.run.objects.iter().map(|o| self.cell(o, *p).n).sum();
            s.push_str(&format!("| {p} | {moved} / {n} |\n"));
        }
        s.push_str(&self.direction_markdown());
        if let Some(d) = self.failure_diagnostics() {
            s.push_str(&d.markdown());
        }
        s.push_str("\n## Second approximation: simulated vs recorded imprint after the motion\n\nNormalised cross-correlation of background-subtracted imprints (mean of the two pads), over executed regrasps, binned by the motion's length, rounded to the nearest 6 mm. `simulated`: the planner's shift + mirror of the initial imprint; `unshifted`: the initial imprint itself (no simulation).\n\n| motion size [mm] | regrasps | NCC simulated | NCC unshifted |\n|---|---|---|---|\n");
        for (mm, n, sim, raw) in self.similarity_bins() {
            s.push_str(&format!("| {mm:.0} | {n} | {sim:.3} | {raw:.3} |\n"));
        }
        let pairing_bad = self.trials.iter().filter(|t| !t.pairing_ok).count();
        let plan_ms = 1000.0 * self.trials.iter().map(|t| t.plan_s).sum::<f64>() / n_grasps as f64;
        s.push_str(&format!(
            "\n## Run\n\n{} grasps evaluated in {:.1} s ({:.2} grasps/s, every policy included; {:.1} ms of planning per grasp); {} failed{}; pairing check (twin episodes reproduce the initial imprints): {}.\n",
            n_grasps,
            self.wall_s,
            n_grasps as f64 / self.wall_s.max(1e-9),
            plan_ms,
            self.failures.len(),
            self.failures
                .first()
                .map(|f| format!(" (first: {f})"))
                .unwrap_or_default(),
            if pairing_bad == 0 {
                "all identical".to_string()
            } else {
                format!("{pairing_bad} grasps differed")
            }
        ));
        if self.parts != [None] {
            let names: Vec<String> = self
                .parts
                .iter()
                .map(|p| p.map_or("whole run".to_string(), |p| p.to_string()))
                .collect();
            s.push_str(&format!(
                "\nParts (`--shard`): {}{}.\n",
                names.join(", "),
                if self.parts.len() > 1 {
                    "; merged with `--merge`, wall time summed over the parts"
                } else {
                    ""
                }
            ));
        }
        s
    }

    /// Per moving policy, split by whether an end of the object was in view: how often it moved
    /// toward the true centre of mass, away from it, or kept the grasp, and how those grasps
    /// ended (with `none`'s outcome on the same initial grasps for reference).
    fn direction_rows(&self) -> Vec<DirectionRow> {
        let mut rows = Vec::new();
        for &policy in self.run.policies.iter().filter(|p| **p != Policy::None) {
            for end_visible in [true, false] {
                let mut row = DirectionRow {
                    policy,
                    end_visible,
                    grasps: 0,
                    toward: (0, 0),
                    away: (0, 0),
                    kept: (0, 0),
                    none_successes: 0,
                };
                for g in self.trials.iter().filter(|g| g.end_visible == end_visible) {
                    let (Some(offset_m), Some(t)) = (
                        g.offset_from_com_m,
                        g.trials.iter().find(|t| t.policy == policy),
                    ) else {
                        continue;
                    };
                    let none = g.trials.iter().find(|t| t.policy == Policy::None);
                    let slot = if t.motion.dy_m.abs() < 1e-9 {
                        &mut row.kept
                    } else if t.motion.dy_m * -offset_m > 0.0 {
                        &mut row.toward
                    } else {
                        &mut row.away
                    };
                    slot.0 += 1;
                    slot.1 += usize::from(is_success(t.label));
                    row.grasps += 1;
                    row.none_successes += none.map_or(0, |n| usize::from(is_success(n.label)));
                }
                if row.grasps > 0 {
                    rows.push(row);
                }
            }
        }
        rows
    }

    /// `none`'s failures by what the initial imprints show, and their repairs.
    fn failure_diagnostics(&self) -> Option<FailureDiagnostics> {
        let held = |g: &GraspTrial, p: Policy| {
            g.trials
                .iter()
                .find(|t| t.policy == p)
                .map(|t| is_success(t.label))
        };
        let samples: Vec<FailureSample> = self
            .trials
            .iter()
            .filter_map(|g| {
                Some(FailureSample {
                    contact: g.imprint_contact,
                    none_failed: !held(g, Policy::None)?,
                    hindsight_held: held(g, Policy::Hindsight),
                    tactile_held: held(g, Policy::Tactile),
                })
            })
            .collect();
        FailureDiagnostics::of(&samples)
    }

    fn direction_markdown(&self) -> String {
        let rows = self.direction_rows();
        if rows.is_empty() {
            return String::new();
        }
        let mut s = String::from(
            "\n## Which way the policies move\n\nLateral motion against the direction to the true centre of mass (simulator ground truth at the initial grasp). `end visible`: an initial imprint's contact stops short of a lateral pad border, so the imprints show where the object ends. Each cell: grasps (success after the motion).\n\n| policy | end visible | grasps | toward the CoM | away from it | kept | none's success on these grasps |\n|---|---|---|---|---|---|---|\n",
        );
        let cell = |(n, k): (usize, usize)| {
            if n == 0 {
                "0".to_string()
            } else {
                format!("{n} ({:.0} %)", 100.0 * k as f64 / n as f64)
            }
        };
        for r in rows {
            s.push_str(&format!(
                "| {} | {} | {} | {} | {} | {} | {:.0} % |\n",
                r.policy,
                if r.end_visible { "yes" } else { "no" },
                r.grasps,
                cell(r.toward),
                cell(r.away),
                cell(r.kept),
                100.0 * r.none_successes as f64 / r.grasps as f64
            ));
        }
        s
    }

    fn csv(&self) -> String {
        let mut s = String::from(
            "object,policy,n,successes,success_rate,wilson_lo,wilson_hi,mean_label,relative_to_none,paper_success_rate\n",
        );
        let mut rows: Vec<(String, Policy, Cell)> = Vec::new();
        for o in &self.run.objects {
            for p in &self.run.policies {
                rows.push((o.clone(), *p, self.cell(o, *p)));
            }
        }
        for (o, p, c) in rows {
            let (lo, hi) = wilson_95(c.successes, c.n);
            let rel = if self.run.policies.contains(&Policy::None) && p != Policy::None {
                self.relative(c.rate(), self.cell(&o, Policy::None).rate())
                    .map(|r| format!("{r:.4}"))
                    .unwrap_or_default()
            } else {
                String::new()
            };
            let paper = Self::paper_for(&o, p)
                .map(|v| format!("{:.2}", v / 100.0))
                .unwrap_or_default();
            s.push_str(&format!(
                "{o},{p},{},{},{:.4},{lo:.4},{hi:.4},{:.4},{rel},{paper}\n",
                c.n,
                c.successes,
                c.rate(),
                c.mean_label()
            ));
        }
        for p in &self.run.policies {
            let (rate, label) = self.mean_row(*p);
            s.push_str(&format!("mean,{p},,,{rate:.4},,,{label:.4},,\n"));
        }
        s
    }

    fn json(&self) -> serde_json::Value {
        let objects: Vec<serde_json::Value> = self
            .run.objects
            .iter()
            .zip(&self.run.object_noise_scales)
            .map(|(o, object_noise_scale)| {
                let per: serde_json::Map<String, serde_json::Value> = self
                    .run.policies
                    .iter()
                    .map(|p| {
                        let c = self.cell(o, *p);
                        let (lo, hi) = wilson_95(c.successes, c.n);
                        (
                            p.name().to_string(),
                            serde_json::json!({
                                "n": c.n, "successes": c.successes, "success_rate": c.rate(),
                                "wilson95": [lo, hi], "mean_label": c.mean_label(),
                                "moved": c.moved, "paper_success_rate": Self::paper_for(o, *p).map(|v| v / 100.0),
                            }),
                        )
                    })
                    .collect();
                serde_json::json!({"object": o, "noise_scale": object_noise_scale, "policies": per})
            })
            .collect();
        let mean: serde_json::Map<String, serde_json::Value> = self
            .run
            .policies
            .iter()
            .map(|p| {
                let (rate, label) = self.mean_row(*p);
                (
                    p.name().to_string(),
                    serde_json::json!({"success_rate": rate, "mean_label": label}),
                )
            })
            .collect();
        let bins: Vec<serde_json::Value> = self
            .similarity_bins()
            .into_iter()
            .map(|(mm, n, sim, raw)| serde_json::json!({"motion_mm": mm, "n": n, "ncc_simulated": sim, "ncc_unshifted": raw}))
            .collect();
        serde_json::json!({
            "run": self.run,
            "parts": self.parts,
            "model": self.run.model,
            "seed": self.run.seed,
            "grasps_per_object": self.run.grasps_per_object,
            "candidates": self.run.candidates.name(),
            "noise_scale": self.run.noise_scale,
            "border_noise_mm": self.run.border_noise_mm,
            "success_rule": "label > 0.5",
            "policies": self.run.policies.iter().map(|p| p.name()).collect::<Vec<_>>(),
            "objects": objects,
            "mean": mean,
            "mean_per_object_improvement": self
                .per_object_improvements()
                .into_iter()
                .map(|(p, r)| (p.name().to_string(), serde_json::json!(r)))
                .collect::<serde_json::Map<String, serde_json::Value>>(),
            "similarity_by_motion": bins,
            "direction": self.direction_rows(),
            "none_failures_by_contact": self.failure_diagnostics(),
            "grasps_evaluated": self.trials.len(),
            "failures": self.failures,
            "pairing_identical": self.trials.iter().all(|t| t.pairing_ok),
            "wall_s": self.wall_s,
            "grasps_per_s": self.trials.len() as f64 / self.wall_s.max(1e-9),
        })
    }

    fn grasps_csv(&self) -> String {
        let mut s = String::from(
            "object,index,policy,dy_m,dz_m,label,success,predicted_quality,end_visible,offset_from_com_m\n",
        );
        for g in &self.trials {
            for t in &g.trials {
                s.push_str(&format!(
                    "{},{},{},{:.4},{:.4},{:.4},{},{},{},{}\n",
                    g.object,
                    g.index,
                    t.policy,
                    t.motion.dy_m,
                    t.motion.dz_m,
                    t.label,
                    u8::from(is_success(t.label)),
                    t.predicted_quality
                        .map(|q| format!("{q:.4}"))
                        .unwrap_or_default(),
                    u8::from(g.end_visible),
                    g.offset_from_com_m
                        .map(|m| format!("{m:.4}"))
                        .unwrap_or_default()
                ));
            }
        }
        s
    }

    /// Writes the files into `out` and prints the Markdown table and where the files are.
    fn publish(&self, out: &Path) -> Result<()> {
        self.write(out)?;
        print!("{}", self.markdown());
        println!(
            "wrote {}/table2.{{md,csv,json,png}}, grasps.csv and trials.jsonl",
            out.display()
        );
        Ok(())
    }

    fn write(&self, out: &Path) -> Result<()> {
        let write = |name: &str, text: &str| -> Result<()> {
            crate::atomic_file::write_atomically(&out.join(name), text.as_bytes())
        };
        write("table2.md", &self.markdown())?;
        write("table2.csv", &self.csv())?;
        let json = self.json();
        write("table2.json", &serde_json::to_string_pretty(&json)?)?;
        write("grasps.csv", &self.grasps_csv())?;
        let mut jsonl = String::new();
        for t in &self.trials {
            jsonl.push_str(&serde_json::to_string(t)?);
            jsonl.push('\n');
        }
        write("trials.jsonl", &jsonl)?;
        if let Err(e) = plot_chart(&out.join("table2.json"), &out.join("table2.png")) {
            eprintln!("regrasp: warning: no chart: {e:#}");
        }
        Ok(())
    }
}

const CHART_PY: &str = r##"
import json, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
report = json.load(open(sys.argv[1]))
objects = [o["object"] for o in report["objects"]]
policies = report["policies"]
paper_mean = {"none": 0.4975, "tactile": 0.73}
rows = report["objects"] + [{"object": "mean", "policies": {
    p: {"success_rate": report["mean"][p]["success_rate"], "wilson95": None,
        "paper_success_rate": paper_mean.get(p)} for p in policies}}]
objects = [o["object"] for o in rows]
colors = {"none": "#888888", "centroid": "#e69f00", "tactile": "#0072b2",
          "oracle": "#009e73", "oracle_visible": "#cc79a7", "hindsight": "#d55e00"}
# One bar per policy, plus the paper's bar where the paper reports that policy.
slots = []
for p in policies:
    slots.append((p, "sim"))
    if any(o["policies"][p].get("paper_success_rate") is not None for o in rows):
        slots.append((p, "paper"))
fig, ax = plt.subplots(figsize=(max(8, 1.3 * len(objects) + 2), 4.8))
x = np.arange(len(objects))
width = 0.8 / len(slots)
for k, (p, source) in enumerate(slots):
    vals, err = [], [[], []]
    for o in rows:
        c = o["policies"][p]
        if source == "sim":
            v = 100 * c["success_rate"]
            vals.append(v)
            lo, hi = c["wilson95"] or (c["success_rate"], c["success_rate"])
            err[0].append(v - 100 * lo); err[1].append(100 * hi - v)
        else:
            v = c.get("paper_success_rate")
            vals.append(np.nan if v is None else 100 * v)
    pos = x - 0.4 + (k + 0.5) * width
    label = p.replace("_", " ") + (" (paper)" if source == "paper" else "")
    if source == "sim":
        ax.bar(pos, vals, width, color=colors.get(p, "C0"), label=label, yerr=err, capsize=2)
    else:
        ax.bar(pos, vals, width, color=colors.get(p, "C0"), alpha=0.35, hatch="//", label=label)
ax.set_xticks(x)
ax.set_xticklabels([o.replace("_", " ") for o in objects], rotation=20)
ax.set_ylabel("grasp success [%] (label > 0.5)")
ax.set_ylim(0, 105)
ax.set_title(f"Table II: regrasp policies, sim (95% Wilson) vs paper; {report['grasps_per_object']} grasps/object", pad=28)
ax.legend(ncol=len(slots), fontsize=8, loc="lower center", bbox_to_anchor=(0.5, 1.0), frameon=False)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
"##;

/// Draws the bar chart with matplotlib from the venv's python (a subprocess).
fn plot_chart(json: &Path, png: &Path) -> Result<()> {
    let python = regrasp_planner::find_venv()
        .map(|v| v.join("bin").join("python"))
        .filter(|p| p.exists())
        .unwrap_or_else(crate::python::interpreter);
    let output = std::process::Command::new(&python)
        .arg("-c")
        .arg(CHART_PY)
        .arg(json)
        .arg(png)
        .output()
        .with_context(|| format!("cannot start {}", python.display()))?;
    if !output.status.success() {
        let err = String::from_utf8_lossy(&output.stderr);
        bail!(
            "{} failed: {}",
            python.display(),
            err.lines().last().unwrap_or("unknown error")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_known_values() {
        let (lo, hi) = wilson_95(5, 10);
        assert!(
            (lo - 0.2366).abs() < 1e-3 && (hi - 0.7634).abs() < 1e-3,
            "{lo} {hi}"
        );
        let (lo, hi) = wilson_95(0, 20);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.1611).abs() < 1e-3, "{hi}");
        let (lo, hi) = wilson_95(100, 100);
        assert!((lo - 0.9630).abs() < 1e-3 && hi == 1.0, "{lo}");
    }

    #[test]
    fn policies_parse_and_reject_duplicates() {
        assert_eq!(
            parse_policies("none, tactile").unwrap(),
            vec![Policy::None, Policy::Tactile]
        );
        assert!(parse_policies("none,none").is_err());
        assert!(parse_policies("none,greedy").is_err());
    }

    #[test]
    fn oracle_moves_toward_the_centre_of_mass_within_range() {
        let lateral = CandidateLayout::Lateral11.motions();
        // Hand 10 mm on the +y side of the CoM: move about −10 mm → the −12 mm candidate.
        let m = oracle_motion(&lateral, 0.010);
        assert!((m.dy_m + 0.012).abs() < 1e-9, "{m:?}");
        // Far beyond the range: the largest motion toward the CoM.
        let m = oracle_motion(&lateral, -0.2);
        assert!((m.dy_m - 0.030).abs() < 1e-9, "{m:?}");
        // Already on it: keep the grasp.
        assert!(oracle_motion(&lateral, 0.001).is_zero());
        // On a grid it never moves vertically.
        assert_eq!(
            oracle_motion(&CandidateLayout::Grid5x5.motions(), 0.004).dz_m,
            0.0
        );
    }

    #[test]
    fn success_is_the_papers_rule() {
        assert!(!is_success(0.5));
        assert!(is_success(0.51));
        assert!(is_success(1.0));
    }
}
