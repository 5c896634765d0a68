//! `--noise`, `--noise-scale`, `--object-noise-scale`, `--border-noise-mm`: the lateral noise
//! options shared by `collect` and `eval regrasp`.

use anyhow::{bail, Context, Result};
use regrasp_sim::cell::CellConfig;
use regrasp_sim::objects::ObjectSpec;
use regrasp_sim::options::CellOptions;

use super::flag;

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
#[command(next_help_heading = "Lateral noise")]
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
    /// How far inside the end the border noise may put the pad's outer edge, mm (default: W):
    /// the grasp is then uniform from this far inside the end to W past it.
    #[arg(long, value_name = "I", allow_negative_numbers = true)]
    pub border_inside_mm: Option<f64>,
}

impl From<NoiseKind> for regrasp_sim::options::NoiseKind {
    fn from(k: NoiseKind) -> Self {
        match k {
            NoiseKind::Border => Self::Border,
            NoiseKind::Uniform => Self::Uniform,
        }
    }
}

impl NoiseArgs {
    /// The options as the cell's knobs (`sim::options`, where they are resolved and checked).
    ///
    /// # Errors
    /// A malformed `--object-noise-scale` entry (not `NAME=F` with a number).
    pub fn options(&self) -> Result<CellOptions> {
        let object_noise_scale = self
            .object_noise_scale
            .iter()
            .map(|entry| {
                let Some((name, value)) = entry.split_once('=') else {
                    bail!("--object-noise-scale {entry:?}: expected NAME=F, e.g. metal_bar=0.5");
                };
                let scale: f64 = value.trim().parse().with_context(|| {
                    format!(
                        "--object-noise-scale {entry:?}: the scale must be a finite number >= 0"
                    )
                })?;
                Ok((name.trim().to_string(), scale))
            })
            .collect::<Result<_>>()?;
        Ok(CellOptions {
            noise: self.noise.map(Into::into),
            noise_scale: self.noise_scale,
            object_noise_scale,
            border_noise_mm: self.border_noise_mm,
            border_inside_mm: self.border_inside_mm,
            ..Default::default()
        })
    }

    /// Applies the options: the per-object scales to `objects`, the noise to `cfg`.
    ///
    /// # Errors
    /// One line naming the option: a malformed or out-of-range value, an object that is not
    /// among `objects`, options of the other noise.
    pub fn apply(&self, objects: &mut [ObjectSpec], cfg: &mut CellConfig) -> Result<()> {
        let options = self.options()?;
        options.apply_noise(cfg, &flag)?;
        options.apply_to_objects(objects, &flag)?;
        Ok(())
    }
}
