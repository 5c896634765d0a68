//! `regrasp collect`: self-labelled grasps in the simulated cell, into one MCAP file.
//!
//! ```text
//! regrasp collect --objects train --grasps-per-object 250 --seed 1 --out data/train.mcap
//! ```
//!
//! Shows a progress bar (ETA, running success rate), then a per-object table (grasps, success
//! rate, mean Eq. 1 label). `--resume` continues an interrupted run in the same file.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use regrasp_sim::cell::CellConfig;
use regrasp_sim::collect::{
    collect_until, run_task, CollectPlan, CollectSummary, RandomRegrasp, Shard,
};
use regrasp_sim::episode::Episode;
use regrasp_sim::gripper::GripperSpec;
use regrasp_sim::log::GraspFile;
use regrasp_sim::objects::{ObjectLibrary, ObjectSpec};
use regrasp_sim::pad_contact::PadContactModel;
use regrasp_sim::procedural::procedural_objects;
use regrasp_sim::record::{CellCalibration, ObjectSet};

use crate::interrupt::{resume_command, write_failure, Interrupt, Interrupted};

/// Arguments of `regrasp collect`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// Which objects: `train`, `test`, `all`, or a comma-separated list of names. Default:
    /// `train`, or none when `--procedural` or `--object-urdf` objects are given.
    #[arg(long)]
    pub objects: Option<String>,
    /// A user object (URDF); repeatable. Collected after the `--objects` and `--procedural`
    /// ones.
    #[arg(long = "object-urdf", value_name = "PATH")]
    pub object_urdf: Vec<PathBuf>,
    /// Also collect this many generated objects (`proc_<seed>_<index>`: boxes and cylinders
    /// with random size, mass, centre of mass and friction, each from (procedural seed, index)
    /// alone; see `regrasp objects --procedural N`). Collected after the `--objects` ones.
    #[arg(long, value_name = "N")]
    pub procedural: Option<u32>,
    /// Seed of the generated objects (default: `--seed`).
    #[arg(long, value_name = "SEED", requires = "procedural")]
    pub procedural_seed: Option<u64>,
    /// Gripper URDF (its sensor config is `<stem>.sensor.json` beside it). Default: built-in.
    #[arg(long = "gripper-urdf", value_name = "PATH")]
    pub gripper_urdf: Option<PathBuf>,
    /// Grasps per object.
    #[arg(long, default_value_t = 250)]
    pub grasps_per_object: i64,
    /// Run seed: grasp (object, index) depends on (seed, object, index) alone.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output MCAP file.
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Continue an interrupted run in `--out` (same objects, grasps per object and seed).
    #[arg(long)]
    pub resume: bool,
    /// Exploration data: after the imprints, regrasp every grasp by a random lateral motion of
    /// up to this many millimetres (multiples of `--random-regrasp-step-mm`, drawn from
    /// (seed, object, index) alone) and shake both the grasp and its regrasped twin (twice the
    /// time). Training can then score shifted imprints against the executed regrasps.
    #[arg(long, value_name = "MM")]
    pub random_regrasp_mm: Option<f64>,
    /// Step of the exploration motions, millimetres.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 6.0,
        requires = "random_regrasp_mm"
    )]
    pub random_regrasp_step_mm: f64,
    /// Dense exploration: also execute every other non-zero motion of the exploration grid
    /// (each in its own twin episode, shaken) and record its outcome in the grasp's JSON
    /// (`explored`; the imprints after those motions are not kept). Every grasp then labels the
    /// planner's whole candidate line; `regrasp train --regrasp-samples simulated` uses them all.
    /// About `2·max/step + 1` episodes per grasp (11 with the defaults) instead of 2.
    #[arg(long, requires = "random_regrasp_mm")]
    pub explore_every_motion: bool,
    /// Lateral noise options.
    #[command(flatten)]
    pub noise: NoiseArgs,
    /// Contact physics options (the documented calibration by default).
    #[command(flatten)]
    pub physics: PhysicsArgs,
    /// Collect only part K of N (0-based) of the run: grasp indices ⌊K·G/N⌋ to ⌊(K+1)·G/N⌋ − 1
    /// of every object (G = `--grasps-per-object`). The N files hold exactly the grasps of the
    /// whole run, each as the whole run would collect it (train on all of them).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
}

/// Which lateral noise a run infuses (`--noise`).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoiseKind {
    /// Every grasp at one of the object's two ends (the paper's "grasps at the borders").
    Border,
    /// A uniform offset of up to a fraction of the object's half length (the cell's noise
    /// until 2026-12-18).
    Uniform,
}

/// The lateral noise options shared by `collect` and `eval regrasp`.
///
/// Unset, the border noise ± 20 mm (chosen on the training objects, BENCHMARKS.md). Giving
/// `--noise-scale` or `--object-noise-scale` selects the uniform noise, as it always did.
#[derive(clap::Args, Debug, Clone)]
pub struct NoiseArgs {
    /// The noise: `border` (the default: each grasp goes to one of the object's two ends along
    /// the lateral axis, side at random, the pad's outer edge on the end, then moved uniformly
    /// within ±W mm of `--border-noise-mm`, inward or past the end) or `uniform` (an offset of
    /// up to `--noise-scale` half lengths). Recorded with every grasp; `collect --resume`
    /// checks it on the file's first grasp.
    #[arg(long, value_enum, value_name = "KIND")]
    pub noise: Option<NoiseKind>,
    /// The uniform noise's amplitude in half lengths: the grasp is offset along the hand's
    /// lateral axis by up to `scale × noise_scale × half length`, `noise_scale` being the
    /// library's per-object tailoring (default 1.5: offsets reach past the ends; 0 puts every
    /// grasp at the proposal). Selects the uniform noise.
    #[arg(long, allow_negative_numbers = true, value_name = "F")]
    pub noise_scale: Option<f64>,
    /// Replaces one object's tailored uniform-noise scale (`noise_scale` in the object library,
    /// 1 for generated and user objects); repeatable, e.g. `--object-noise-scale
    /// metal_bar=0.5`. Selects the uniform noise.
    #[arg(long, value_name = "NAME=F", allow_negative_numbers = true)]
    pub object_noise_scale: Vec<String>,
    /// The border noise's spread W in mm (default 20).
    #[arg(long, value_name = "W", allow_negative_numbers = true)]
    pub border_noise_mm: Option<f64>,
}

/// The uniform noise's default amplitude, half lengths.
const DEFAULT_NOISE_SCALE: f64 = 1.5;

/// The cell's contact-physics options shared by `collect` and `eval regrasp`: a researcher's
/// handles on the calibration that decides where along an object grasps fail (BENCHMARKS.md,
/// "Where the failures are"). Unset, each keeps the documented cell value. Every grasp's
/// record names the values it was simulated with (`sim::record::CellCalibration`). The cell
/// until 2026-12-18 is `--pad-contact rigid`; the one until 2026-12-17 `--pad-contact rigid
/// --gel-friction 0.5 --solver-iterations 4 --friction-model coulomb --noise-scale 1.0`.
#[derive(clap::Args, Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct PhysicsArgs {
    /// Friction coefficient of the gel, combined multiplicatively with each object's (default:
    /// the gripper's sensor config, 2.0 for the built-in one).
    #[arg(long, value_name = "MU", allow_negative_numbers = true)]
    pub gel_friction: Option<f64>,
    /// Solver iterations per physics step (default 16). Friction constraints converge more
    /// slowly than contacts: raise it with the gel friction.
    #[arg(long, value_name = "N")]
    pub solver_iterations: Option<usize>,
    /// `twist` (the default): rapier's simplified model, one friction constraint per contact
    /// manifold with a twist term; `coulomb`: a friction cone per contact point (it lets grasps
    /// slip at the shake's first reversal at high gel friction).
    #[arg(long, value_enum)]
    pub friction_model: Option<FrictionModelArg>,
    /// The pads' friction: `soft` (the default): the soft-finger model from the gel's pressure
    /// field (sliding μN and torsion μ·Σp·A·|r−c| on an ellipsoidal limit surface); `rigid`:
    /// rapier's friction over the rigid overlap (the cell until 2026-12-18; about twice a soft
    /// pad's torque).
    #[arg(long, value_enum)]
    pub pad_contact: Option<PadContactArg>,
}

/// `--pad-contact` values.
#[derive(
    clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum PadContactArg {
    /// The soft-finger model (`sim::pad_contact`).
    Soft,
    /// rapier's rigid-overlap friction.
    Rigid,
}

impl From<PadContactArg> for PadContactModel {
    fn from(a: PadContactArg) -> Self {
        match a {
            PadContactArg::Soft => Self::Soft,
            PadContactArg::Rigid => Self::Rigid,
        }
    }
}

impl From<PadContactModel> for PadContactArg {
    fn from(m: PadContactModel) -> Self {
        match m {
            PadContactModel::Soft => Self::Soft,
            PadContactModel::Rigid => Self::Rigid,
        }
    }
}

/// `--friction-model` values.
#[derive(
    clap::ValueEnum, Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum FrictionModelArg {
    /// Coulomb friction per contact point.
    Coulomb,
    /// rapier's simplified friction with a twist term.
    Twist,
}

impl PhysicsArgs {
    /// The options that are set, in words (e.g. "gel friction 2, 16 solver iterations, twist
    /// friction"); None when all keep the cell's values.
    pub fn describe(&self) -> Option<String> {
        let mut words = Vec::new();
        if let Some(mu) = self.gel_friction {
            words.push(format!("gel friction {mu}"));
        }
        if let Some(n) = self.solver_iterations {
            words.push(format!("{n} solver iterations"));
        }
        match self.friction_model {
            Some(FrictionModelArg::Coulomb) => words.push("coulomb friction".to_string()),
            Some(FrictionModelArg::Twist) => words.push("twist friction".to_string()),
            None => {}
        }
        match self.pad_contact {
            Some(PadContactArg::Soft) => words.push("soft pads".to_string()),
            Some(PadContactArg::Rigid) => words.push("rigid pads".to_string()),
            None => {}
        }
        (!words.is_empty()).then(|| words.join(", "))
    }

    /// The calibration `cfg` runs with, every field set: what a results record states.
    pub fn of_cell(cfg: &CellConfig) -> Self {
        Self::every_field(
            cfg.gripper.sensor.gel_friction,
            cfg.solver_iterations,
            cfg.coulomb_friction,
            cfg.pad_contact,
        )
    }

    /// The calibration a grasp record names ([`CellCalibration`]), every field set.
    pub fn of_record(cell: &CellCalibration) -> Self {
        Self::every_field(
            cell.gel_friction,
            cell.solver_iterations,
            cell.coulomb_friction,
            cell.pad_contact,
        )
    }

    fn every_field(
        gel_friction: f64,
        solver_iterations: usize,
        coulomb_friction: bool,
        pad_contact: PadContactModel,
    ) -> Self {
        Self {
            pad_contact: Some(pad_contact.into()),
            gel_friction: Some(gel_friction),
            solver_iterations: Some(solver_iterations),
            friction_model: Some(if coulomb_friction {
                FrictionModelArg::Coulomb
            } else {
                FrictionModelArg::Twist
            }),
        }
    }

    /// Fills the fields a record left unset with the built-in cell's earlier calibration (gel
    /// friction 0.5, 4 solver iterations, Coulomb friction; the default until 2026-12-17):
    /// records written until then left a field unset when the run kept that calibration. An
    /// unset pad contact is the rigid one (records before 2026-12-18 ran with it).
    pub fn or_legacy(self) -> Self {
        Self {
            gel_friction: self.gel_friction.or(Some(0.5)),
            solver_iterations: self.solver_iterations.or(Some(4)),
            friction_model: self.friction_model.or(Some(FrictionModelArg::Coulomb)),
            pad_contact: self.pad_contact.or(Some(PadContactArg::Rigid)),
        }
    }

    /// Applies the options that are set to `cfg`.
    ///
    /// # Errors
    /// A gel friction that is not a finite number ≥ 0, or zero solver iterations.
    pub fn apply(&self, cfg: &mut CellConfig) -> Result<()> {
        if let Some(mu) = self.gel_friction {
            if !(mu.is_finite() && mu >= 0.0) {
                bail!("--gel-friction must be a finite number >= 0, got {mu}");
            }
            std::sync::Arc::make_mut(&mut cfg.gripper)
                .sensor
                .gel_friction = mu;
        }
        if let Some(n) = self.solver_iterations {
            if n == 0 {
                bail!("--solver-iterations must be at least 1, got 0");
            }
            cfg.solver_iterations = n;
        }
        if let Some(model) = self.friction_model {
            cfg.coulomb_friction = model == FrictionModelArg::Coulomb;
        }
        if let Some(pad) = self.pad_contact {
            cfg.pad_contact = pad.into();
        }
        Ok(())
    }
}

impl NoiseArgs {
    /// The noise this run infuses: `--noise` if given, else uniform when a uniform-noise
    /// option is given, else border.
    ///
    /// # Errors
    /// Options of the other noise (`--border-noise-mm` with the uniform noise, a scale with
    /// the border noise).
    pub fn kind(&self) -> Result<NoiseKind> {
        let uniform_given = self.noise_scale.is_some() || !self.object_noise_scale.is_empty();
        let kind = self.noise.unwrap_or(if uniform_given {
            NoiseKind::Uniform
        } else {
            NoiseKind::Border
        });
        match kind {
            NoiseKind::Border if uniform_given => bail!(
                "--noise-scale and --object-noise-scale set the uniform noise; drop them or \
                 drop --noise border"
            ),
            NoiseKind::Uniform if self.border_noise_mm.is_some() => {
                bail!("--border-noise-mm sets the border noise; drop it or use --noise border")
            }
            k => Ok(k),
        }
    }

    /// The border noise's spread in mm, `None` for the uniform noise.
    ///
    /// # Errors
    /// See [`Self::kind`].
    pub fn border_mm(&self) -> Result<Option<f64>> {
        Ok(match self.kind()? {
            NoiseKind::Border => Some(
                self.border_noise_mm
                    .unwrap_or(regrasp_sim::grasp::DEFAULT_BORDER_SPREAD_M * 1e3),
            ),
            NoiseKind::Uniform => None,
        })
    }

    /// The uniform noise's amplitude in half lengths (1.5 unless `--noise-scale`).
    pub fn scale(&self) -> f64 {
        self.noise_scale.unwrap_or(DEFAULT_NOISE_SCALE)
    }

    /// Applies the options: the per-object scales to `objects`, the noise to `cfg`.
    ///
    /// # Errors
    /// See [`Self::kind`], [`apply_object_noise_scales`] and [`set_noise_scale`]; a
    /// `--border-noise-mm` that is not a finite number ≥ 0.
    pub fn apply(&self, objects: &mut [ObjectSpec], cfg: &mut CellConfig) -> Result<()> {
        apply_object_noise_scales(objects, &self.object_noise_scale)?;
        set_noise_scale(cfg, self.scale())?;
        let border_mm = self.border_mm()?;
        if let Some(mm) = border_mm {
            if !(mm.is_finite() && mm >= 0.0) {
                bail!("--border-noise-mm must be a finite number >= 0, got {mm}");
            }
        }
        cfg.noise.border_spread_m = border_mm.map(|mm| mm * 1e-3);
        Ok(())
    }
}

/// Applies `--object-noise-scale NAME=F` overrides to the resolved objects.
///
/// # Errors
/// A malformed entry, an object that is not among `objects`, or a scale that is not a finite
/// number ≥ 0.
pub fn apply_object_noise_scales(objects: &mut [ObjectSpec], overrides: &[String]) -> Result<()> {
    for entry in overrides {
        let Some((name, value)) = entry.split_once('=') else {
            bail!("--object-noise-scale {entry:?}: expected NAME=F, e.g. metal_bar=0.5");
        };
        let scale: f64 = value
            .trim()
            .parse()
            .ok()
            .filter(|s: &f64| s.is_finite() && *s >= 0.0)
            .with_context(|| {
                format!("--object-noise-scale {entry:?}: the scale must be a finite number >= 0")
            })?;
        let name = name.trim();
        let Some(object) = objects.iter_mut().find(|o| o.name == name) else {
            bail!("--object-noise-scale {entry:?}: '{name}' is not one of the objects of this run");
        };
        object.lateral_noise_scale = scale;
    }
    Ok(())
}

/// `--resume`: the first grasp of the file is re-derived (a reset, no shake) and its recorded
/// cell calibration (files since 2026-12-17) and noise offset compared with this run's. A file that
/// cannot be read, or whose first grasp is of another seed or object, is left to the resume
/// check of the collection runner, which names the mismatch.
fn check_resume_cell(
    out: &Path,
    seed: u64,
    objects: &[ObjectSpec],
    cfg: &CellConfig,
) -> Result<()> {
    let Ok(mut file) = GraspFile::open(out) else {
        return Ok(());
    };
    let Some(Ok(raw)) = file.next_raw() else {
        return Ok(());
    };
    let Ok(info) = raw.info(out) else {
        return Ok(());
    };
    let Some(object) = objects
        .iter()
        .find(|o| o.name == info.object && info.seed == seed)
    else {
        return Ok(());
    };
    let episode = Episode::new(cfg, object, info.seed, info.index)
        .with_context(|| format!("--resume: cannot re-derive {}", info.grasp_id))?;
    let now = episode.cell_calibration();
    if let Some(then) = info.cell.filter(|then| *then != now) {
        bail!(
            "{}: grasp {} was collected in another cell ({}), this run's is {} (different \
             --gel-friction, --solver-iterations, --friction-model, --pad-contact, \
             --noise-scale, --object-noise-scale or --border-noise-mm?)",
            out.display(),
            info.grasp_id,
            describe_calibration(&then),
            describe_calibration(&now)
        );
    }
    let now_m = episode.noise_offset_m();
    if (now_m - info.noise_offset_m).abs() > 1e-9 {
        bail!(
            "{}: grasp {} was collected with a lateral noise offset of {:+.2} mm, this run would \
             use {:+.2} mm (different --noise-scale or --object-noise-scale?)",
            out.display(),
            info.grasp_id,
            info.noise_offset_m * 1e3,
            now_m * 1e3
        );
    }
    Ok(())
}

/// One line for a cell calibration, e.g. `gel friction 2, 16 solver iterations, twist friction,
/// dt 2 ms, noise scale 1.5 × 1` (the noise fraction of the half size × the object's own scale),
/// or `…, dt 2 ms, border noise ± 30 mm` for border noise.
pub fn describe_calibration(c: &CellCalibration) -> String {
    let physics = PhysicsArgs::of_record(c).describe().unwrap_or_default();
    let noise = match c.noise_border_spread_m {
        Some(spread_m) => format!("border noise ± {} mm", spread_m * 1e3),
        None => format!(
            "noise scale {} × {}",
            c.noise_fraction_of_half_extent, c.object_noise_scale
        ),
    };
    format!("{physics}, dt {} ms, {noise}", c.dt_s * 1e3)
}

/// Sets the cell's lateral noise multiplier from `--noise-scale`.
///
/// # Errors
/// The scale is not a finite number ≥ 0.
pub fn set_noise_scale(cfg: &mut CellConfig, scale: f64) -> Result<()> {
    if !(scale.is_finite() && scale >= 0.0) {
        bail!("--noise-scale must be a finite number >= 0, got {scale}");
    }
    cfg.noise.fraction_of_half_extent = scale;
    Ok(())
}

/// The gripper's sensor config path for a gripper URDF: `<dir>/<stem>.sensor.json`.
pub fn sensor_config_for(urdf: &Path) -> PathBuf {
    let stem = urdf
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    urdf.with_file_name(format!("{stem}.sensor.json"))
}

/// The cell with the given gripper (or the built-in one).
pub fn cell_config(gripper_urdf: Option<&Path>) -> Result<CellConfig> {
    match gripper_urdf {
        None => CellConfig::builtin().context("built-in gripper"),
        Some(urdf) => {
            let sensor = sensor_config_for(urdf);
            let gripper = GripperSpec::from_files(urdf, &sensor)
                .with_context(|| format!("gripper {}", urdf.display()))?;
            Ok(CellConfig::with_gripper(gripper))
        }
    }
}

/// Resolves `--objects`, `--procedural` (`(seed, count)`) and `--object-urdf` into the objects
/// to collect, in that order.
pub fn resolve_objects(
    objects: Option<&str>,
    procedural: Option<(u64, u32)>,
    urdfs: &[PathBuf],
) -> Result<Vec<ObjectSpec>> {
    let library = ObjectLibrary::builtin().context("built-in object library")?;
    let mut out: Vec<ObjectSpec> = match objects {
        None if !urdfs.is_empty() || procedural.is_some() => Vec::new(),
        None => library.of_set(ObjectSet::Train).cloned().collect(),
        Some("train") => library.of_set(ObjectSet::Train).cloned().collect(),
        Some("test") => library.of_set(ObjectSet::Test).cloned().collect(),
        Some("all") => library.objects().to_vec(),
        Some(list) => {
            let mut v = Vec::new();
            for name in list.split(',').map(str::trim) {
                if name.is_empty() {
                    bail!("--objects {list:?}: empty object name");
                }
                v.push(library.get(name).context("--objects")?.clone());
            }
            v
        }
    };
    if let Some((seed, count)) = procedural {
        if count == 0 {
            bail!("--procedural must be at least 1, got 0");
        }
        out.extend(procedural_objects(seed, count).context("--procedural")?);
    }
    for path in urdfs {
        let spec = ObjectSpec::from_urdf_file(path)
            .with_context(|| format!("--object-urdf {}", path.display()))?;
        out.push(spec);
    }
    for (i, o) in out.iter().enumerate() {
        if out[..i].iter().any(|p| p.name == o.name) {
            bail!("object '{}' is given twice", o.name);
        }
    }
    Ok(out)
}

/// Runs `regrasp collect`.
pub fn run(args: Args) -> Result<()> {
    if args.grasps_per_object <= 0 {
        bail!(
            "--grasps-per-object must be positive, got {}",
            args.grasps_per_object
        );
    }
    let grasps_per_object = u32::try_from(args.grasps_per_object).with_context(|| {
        format!(
            "--grasps-per-object {} is too large",
            args.grasps_per_object
        )
    })?;
    let threads = match args.threads {
        Some(0) => bail!("--threads must be at least 1"),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let procedural = args
        .procedural
        .map(|count| (args.procedural_seed.unwrap_or(args.seed), count));
    let mut objects = resolve_objects(args.objects.as_deref(), procedural, &args.object_urdf)?;
    let mut cfg = cell_config(args.gripper_urdf.as_deref())?;
    args.noise.apply(&mut objects, &mut cfg)?;
    args.physics.apply(&mut cfg)?;
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        if !parent.is_dir() {
            bail!(
                "{}: cannot write the output: folder {} does not exist",
                args.out.display(),
                parent.display()
            );
        }
    }
    // One writer per output, for the whole run (released when `_lock` drops).
    let _lock = crate::output_lock::lock_output_file(&args.out, "collect")?;
    let plan = CollectPlan {
        objects: objects.iter().map(|o| o.name.clone()).collect(),
        grasps_per_object,
        seed: args.seed,
        threads,
        out: args.out.clone(),
        resume: args.resume,
        random_regrasp: args.random_regrasp_mm.map(|max_mm| RandomRegrasp {
            max_m: max_mm * 1e-3,
            step_m: args.random_regrasp_step_mm * 1e-3,
            every_motion: args.explore_every_motion,
        }),
        shard: args.shard,
    };
    if let Some(explore) = &plan.random_regrasp {
        explore.validate().context("--random-regrasp-mm")?;
    }
    if args.resume {
        check_resume_cell(&args.out, args.seed, &objects, &cfg)?;
    }
    plan.validate()?;
    let total = plan.tasks().len() as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} grasps, ETA {eta} {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let out_name = args.out.display().to_string();
    let interrupt = Interrupt::install_with_progress(
        &bar,
        format!("closing {out_name} with its summary"),
        format!(
            "{out_name} keeps its complete grasps; resume with: {}",
            resume_command()
        ),
    )?;
    let started = Instant::now();
    let summary = collect_until(
        &plan,
        |task| run_task(&cfg, &objects[task.object_index], task),
        |p| {
            if p.done == p.resumed && p.resumed > 0 {
                // Resumed grasps are not new work: keep them out of the ETA.
                bar.reset_eta();
            }
            bar.set_position(p.done as u64);
            bar.set_message(format!(
                "success {:.0}%, last {} (label {:.2})",
                100.0 * p.success_rate(),
                p.last.grasp_id,
                p.last.label
            ));
        },
        interrupt.stop_flag(),
    );
    bar.finish_and_clear();
    let summary = summary.map_err(|e| write_failure(e, &args.out))?;
    if let Some(signal) = interrupt.received().filter(|_| summary.interrupted) {
        return Err(Interrupted {
            line: format!(
                "interrupted by {}: {out_name} holds {} of the run's {total} grasps, complete \
                 (summary written); resume with: {}",
                signal.name,
                summary.resumed + summary.collected,
                resume_command()
            ),
            exit_code: signal.exit_code,
        }
        .into());
    }
    print_summary(&summary, &args.out, started.elapsed().as_secs_f64());
    Ok(())
}

fn print_summary(summary: &CollectSummary, out: &Path, elapsed_s: f64) {
    if let Some(note) = &summary.resume_note {
        println!("resume: dropped the unfinished tail of the old file ({note})");
    }
    println!(
        "{}: {} grasps ({} resumed, {} collected in {:.1} s)",
        out.display(),
        summary.resumed + summary.collected,
        summary.resumed,
        summary.collected,
        elapsed_s
    );
    let width = summary
        .objects
        .iter()
        .map(|o| o.object.len())
        .max()
        .unwrap_or(6)
        .max(6);
    println!(
        "{:<width$}  {:>6}  {:>8}  {:>10}",
        "object", "grasps", "success", "mean label"
    );
    let (mut n, mut s, mut l) = (0usize, 0usize, 0.0f64);
    for o in &summary.objects {
        println!(
            "{:<width$}  {:>6}  {:>7.1}%  {:>10.3}",
            o.object,
            o.grasps,
            100.0 * o.success_rate(),
            o.mean_label
        );
        n += o.grasps;
        s += o.successes;
        l += o.mean_label * o.grasps as f64;
    }
    if summary.objects.len() > 1 && n > 0 {
        println!(
            "{:<width$}  {:>6}  {:>7.1}%  {:>10.3}",
            "all",
            n,
            100.0 * s as f64 / n as f64,
            l / n as f64
        );
    }
}
