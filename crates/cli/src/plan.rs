//! `regrasp plan`: rank the candidate regrasp motions of one grasp.
//!
//! The grasp comes from an MCAP log (`--data FILE.mcap --grasp K`, K the grasp's position in the
//! file or its id `object/index`) or from two PNGs (`--left L.png --right R.png`, optionally with
//! no-contact backgrounds). PNGs may be real sensor images of any resolution: the planner uses
//! their resolution with the model's sensor active area, and the model's preprocessing resizes.
//!
//! The model is `--model`, else the default model (see [`regrasp_planner::default_model_path`]:
//! `$REGRASP_MODEL`, else `assets/models/default.pt` of the repository that holds the venv or the
//! current directory). It is resolved at run time rather than embedded in the binary, so that
//! retraining the default model needs no rebuild.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use regrasp_planner::{CandidateLayout, GraspImprints, Plan, Planner, Policy, QualityModel};
use regrasp_tactile::Image;

/// Arguments of `regrasp plan`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// TorchScript grasp-quality model (default: the shipped `assets/models/default.pt`).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// MCAP grasp log to read the grasp from.
    #[arg(long, conflicts_with_all = ["left", "right"], requires = "grasp")]
    pub data: Option<PathBuf>,
    /// Which grasp of `--data`: its position in the file (0-based) or its id `object/index`.
    #[arg(long, requires = "data")]
    pub grasp: Option<String>,
    /// Left pad imprint (PNG).
    #[arg(long, requires = "right")]
    pub left: Option<PathBuf>,
    /// Right pad imprint (PNG).
    #[arg(long, requires = "left")]
    pub right: Option<PathBuf>,
    /// Left pad no-contact background (PNG).
    #[arg(long, requires = "background_right")]
    pub background_left: Option<PathBuf>,
    /// Right pad no-contact background (PNG).
    #[arg(long, requires = "background_left")]
    pub background_right: Option<PathBuf>,
    /// Policy: none, centroid or tactile (oracle, oracle_visible and hindsight need the simulator:
    /// `regrasp eval regrasp`).
    #[arg(long, default_value = "tactile")]
    pub policy: Policy,
    /// Tactile policy: move only when the best candidate beats keeping the grasp by this much
    /// (default: the model's choice rule, else 0; `--min-gain 0 --smooth-mm 0` is the paper's
    /// plain argmax).
    #[arg(long, allow_negative_numbers = true)]
    pub min_gain: Option<f32>,
    /// Tactile policy: rank the candidates by their predicted qualities smoothed over the motions
    /// with a Gaussian of this standard deviation (mm; default: the model's choice rule, else 0).
    #[arg(long, allow_negative_numbers = true)]
    pub smooth_mm: Option<f64>,
    /// Tactile policy: never pick a motion whose simulated imprints lose contact on a pad (needs
    /// backgrounds to tell contact; default: the paper's plain argmax over every candidate).
    #[arg(long)]
    pub require_contact: bool,
    /// Candidate set: lateral (the paper's 11 motions), grid5 (5 × 5) or grid11 (11 × 11).
    #[arg(long, default_value = "lateral")]
    pub candidates: CandidateLayout,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write the initial and simulated imprints side by side to this PNG (one row per candidate,
    /// best first; the top row is the grasp as recorded).
    #[arg(long)]
    pub strip: Option<PathBuf>,
}

/// One grasp's images, owned.
pub struct LoadedGrasp {
    /// Left, right.
    pub imprints: [Image; 2],
    /// Left, right backgrounds, if known.
    pub backgrounds: Option<[Image; 2]>,
    /// Where the grasp came from, for the report.
    pub source: String,
}

impl LoadedGrasp {
    /// The borrowed view the planner takes.
    pub fn view(&self) -> GraspImprints<'_> {
        let imprints = GraspImprints::new(&self.imprints[0], &self.imprints[1]);
        match &self.backgrounds {
            Some([l, r]) => imprints.with_backgrounds(l, r),
            None => imprints,
        }
    }
}

/// Reads a PNG (any bit depth / colour type the decoder knows) as 8-bit RGB, within the
/// decoding bounds of [`regrasp_tactile::png`]; the error names the file.
pub fn read_png(path: &Path) -> anyhow::Result<Image> {
    Ok(regrasp_tactile::png::read_png(path)?)
}

/// Writes an RGB [`Image`] as PNG.
pub fn write_png(path: &Path, img: &Image) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let buffer = image::RgbImage::from_raw(
        img.width_px() as u32,
        img.height_px() as u32,
        img.as_bytes().to_vec(),
    )
    .context("image buffer does not match its size")?;
    buffer
        .save(path)
        .with_context(|| format!("{}: cannot write PNG", path.display()))
}

fn load_grasp(args: &Args) -> anyhow::Result<LoadedGrasp> {
    if let (Some(data), Some(which)) = (&args.data, &args.grasp) {
        // Stream the file and stop at the grasp: logs hold thousands of grasps.
        let position: Option<usize> = which.parse().ok();
        // The reader's errors name the file already.
        let file = regrasp_sim::log::GraspFile::open(data)?;
        let mut seen = 0usize;
        let mut found = None;
        for item in file {
            let record = item?;
            let hit = match position {
                Some(k) => seen == k,
                None => record.info.grasp_id == *which,
            };
            if hit {
                found = Some(record);
                break;
            }
            seen += 1;
        }
        let record = match (found, position) {
            (Some(r), _) => r,
            (None, Some(k)) => bail!(
                "{}: --grasp {k} out of range ({seen} complete grasps)",
                data.display()
            ),
            (None, None) => bail!("{}: no grasp with id {which:?}", data.display()),
        };
        return Ok(LoadedGrasp {
            imprints: [record.imprints.left, record.imprints.right],
            backgrounds: Some([record.background.left, record.background.right]),
            source: format!("{} grasp {}", data.display(), record.info.grasp_id),
        });
    }
    let (Some(left), Some(right)) = (&args.left, &args.right) else {
        bail!("give either --data FILE.mcap --grasp K or --left L.png --right R.png");
    };
    let imprints = [read_png(left)?, read_png(right)?];
    let backgrounds = match (&args.background_left, &args.background_right) {
        (Some(l), Some(r)) => Some([read_png(l)?, read_png(r)?]),
        _ => None,
    };
    let shape = imprints[0].shape();
    for (path, img) in [(right, &imprints[1])]
        .into_iter()
        .chain(
            args.background_left
                .iter()
                .zip(backgrounds.iter().map(|b| &b[0])),
        )
        .chain(
            args.background_right
                .iter()
                .zip(backgrounds.iter().map(|b| &b[1])),
        )
    {
        if img.shape() != shape {
            bail!(
                "{}: {}×{} px, but {} is {}×{} px",
                path.display(),
                img.height_px(),
                img.width_px(),
                left.display(),
                shape[0],
                shape[1]
            );
        }
    }
    Ok(LoadedGrasp {
        imprints,
        backgrounds,
        source: format!("{} + {}", left.display(), right.display()),
    })
}

/// The candidate rows of a strip: the recorded imprints, then each candidate's simulated ones.
fn write_strip(
    path: &Path,
    planner: &Planner<'_>,
    grasp: &GraspImprints<'_>,
    plan: &Plan,
) -> anyhow::Result<()> {
    let motions: Vec<_> = if plan.ranked.is_empty() {
        vec![plan.chosen]
    } else {
        plan.ranked.iter().map(|r| r.motion).collect()
    };
    let mut rows: Vec<[Image; 2]> = vec![[grasp.left.clone(), grasp.right.clone()]];
    for m in motions {
        rows.push(planner.simulated_imprints(grasp, m)?);
    }
    write_png(path, &tile(&rows, 4))
}

/// Tiles image pairs into one image: one row per pair, `gap_px` white pixels between tiles.
pub fn tile(rows: &[[Image; 2]], gap_px: usize) -> Image {
    let (h, w) = (rows[0][0].height_px(), rows[0][0].width_px());
    let total_w = 2 * w + 3 * gap_px;
    let total_h = rows.len() * (h + gap_px) + gap_px;
    let mut out = vec![255u8; total_w * total_h * 3];
    for (r, pair) in rows.iter().enumerate() {
        for (c, img) in pair.iter().enumerate() {
            let (y0, x0) = (gap_px + r * (h + gap_px), gap_px + c * (w + gap_px));
            for v in 0..h.min(img.height_px()) {
                let src = &img.as_bytes()[v * img.width_px() * 3..][..w.min(img.width_px()) * 3];
                let start = ((y0 + v) * total_w + x0) * 3;
                out[start..start + src.len()].copy_from_slice(src);
            }
        }
    }
    // The buffer matches its shape by construction.
    Image::from_vec(total_h, total_w, 3, out).unwrap_or_else(|_| Image::zeros(1, 1, 3))
}

fn mm(m: f64) -> f64 {
    // Avoid printing "-0.0".
    let v = m * 1000.0;
    if v.abs() < 5e-10 {
        0.0
    } else {
        v
    }
}

/// The tactile policy's choice rule in words, with where it came from.
fn describe_rule(min_gain: f32, smoothing_m: f64, source: crate::args::RuleSource) -> String {
    let values = if min_gain == 0.0 && smoothing_m == 0.0 {
        "plain argmax (the paper's)".to_string()
    } else {
        format!(
            "min gain {min_gain}, smoothing σ = {:.1} mm",
            smoothing_m * 1000.0
        )
    };
    match source {
        crate::args::RuleSource::Model => format!("{values}, the model's (metadata choice_rule)"),
        crate::args::RuleSource::Options => format!("{values} (--min-gain / --smooth-mm)"),
        crate::args::RuleSource::Argmax => values,
    }
}

/// Runs `regrasp plan`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if let Some(mm) = args.smooth_mm {
        crate::args::smoothing_m_from_mm(mm)?;
    }
    let grasp = load_grasp(&args)?;
    let model = crate::args::load_model(args.model.as_deref())?;
    let (rule, rule_source) =
        crate::args::choice_rule(args.min_gain, args.smooth_mm, model.spec())?;
    if grasp.backgrounds.is_none()
        && (args.policy == Policy::Centroid
            || (args.policy == Policy::Tactile
                && model.spec().preprocess.background == regrasp_tactile::BackgroundMode::Subtract))
    {
        bail!(
            "{}: the {} policy{} needs the no-contact images: give --background-left and \
             --background-right",
            grasp.source,
            args.policy,
            if args.policy == Policy::Tactile {
                format!(
                    " with {} (it subtracts a background)",
                    model.path().display()
                )
            } else {
                String::new()
            }
        );
    }
    let planner = Planner::new(&model, args.candidates.motions())?
        .with_choice_rule(&rule)?
        .with_contact_required(args.require_contact);
    let imprints = grasp.view();
    let plan = planner.plan(args.policy, &imprints)?;
    if let Some(strip) = &args.strip {
        write_strip(strip, &planner, &imprints, &plan)?;
    }
    if args.json {
        let value = serde_json::json!({
            "source": grasp.source,
            "model": model.path().display().to_string(),
            "candidates": args.candidates.name(),
            "policy": plan.policy,
            "smoothing_m": planner.smoothing_m(),
            "min_gain": planner.min_gain(),
            "choice_rule_from_model": rule_source == crate::args::RuleSource::Model,
            "chosen_motion_in_hand_m": [plan.chosen.dy_m, plan.chosen.dz_m],
            "chosen_quality": plan.chosen_quality(),
            "initial_quality": plan.initial_quality(),
            "ranked": plan.ranked.iter().map(|r| serde_json::json!({
                "motion_in_hand_m": [r.motion.dy_m, r.motion.dz_m],
                "quality": r.quality,
                "score": r.score,
                "in_contact": r.in_contact,
            })).collect::<Vec<_>>(),
            "timing_s": {
                "kernel": plan.timing.kernel_s,
                "bridge": (plan.timing.score_s - plan.timing.model_s).max(0.0),
                "model": plan.timing.model_s,
                "total": plan.timing.total_s(),
            },
            "strip": args.strip.as_ref().map(|p| p.display().to_string()),
        });
        println!("{}", serde_json::to_string_pretty(&value)?);
        return Ok(());
    }
    let spec = model.spec();
    println!("grasp: {}", grasp.source);
    println!(
        "model: {} (input {}×{}×{}, sensor {:.0}×{:.0} mm)",
        model.path().display(),
        spec.input_chw[0],
        spec.input_chw[1],
        spec.input_chw[2],
        spec.sensor.active_area_m[0] * 1000.0,
        spec.sensor.active_area_m[1] * 1000.0
    );
    println!(
        "policy: {}, {} candidates ({})",
        plan.policy,
        planner.candidates().len(),
        args.candidates
    );
    if args.policy == Policy::Tactile {
        println!(
            "choice rule: {}",
            describe_rule(planner.min_gain(), planner.smoothing_m(), rule_source)
        );
    }
    let smoothed = planner.smoothing_m() > 0.0;
    if smoothed && !plan.ranked.is_empty() {
        println!(
            "ranked by the quality smoothed over the motions (σ = {:.1} mm)",
            planner.smoothing_m() * 1000.0
        );
    }
    if !plan.ranked.is_empty() {
        println!(
            "{:>4}  {:>8}  {:>8}  {:>8}{}",
            "rank",
            "dy [mm]",
            "dz [mm]",
            "quality",
            if smoothed { "  smoothed" } else { "" }
        );
        for (i, r) in plan.ranked.iter().enumerate() {
            let marker = if r.motion.is_zero() {
                "  (keep)"
            } else if !r.in_contact {
                "  (loses contact)"
            } else {
                ""
            };
            let score = if smoothed {
                format!("  {:>8.3}", r.score)
            } else {
                String::new()
            };
            println!(
                "{:>4}  {:>+8.1}  {:>+8.1}  {:>8.3}{score}{marker}",
                i + 1,
                mm(r.motion.dy_m),
                mm(r.motion.dz_m),
                r.quality
            );
        }
    }
    print!(
        "chosen: dy = {:+.1} mm, dz = {:+.1} mm",
        mm(plan.chosen.dy_m),
        mm(plan.chosen.dz_m)
    );
    match (plan.chosen_quality(), plan.initial_quality()) {
        (Some(q), Some(q0)) => println!(" (predicted quality {q:.3}; keeping the grasp: {q0:.3})"),
        _ => println!(),
    }
    if plan.policy == Policy::Tactile {
        let t = plan.timing;
        println!(
            "time: kernel {:.2} ms + bridge {:.2} ms + model {:.2} ms = {:.2} ms",
            t.kernel_s * 1e3,
            (t.score_s - t.model_s).max(0.0) * 1e3,
            t.model_s * 1e3,
            t.total_s() * 1e3
        );
    }
    if let Some(strip) = &args.strip {
        println!(
            "strip: {} (top row: recorded; then one row per candidate, best first)",
            strip.display()
        );
    }
    Ok(())
}
