//! `--noise`, `--noise-scale`, `--object-noise-scale`, `--border-noise-mm`: the lateral noise
//! options shared by `collect` and `eval regrasp`.

use anyhow::{bail, Context, Result};
use regrasp_sim::cell::CellConfig;
use regrasp_sim::objects::ObjectSpec;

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
}

/// The uniform noise's default amplitude, half lengths.
const DEFAULT_NOISE_SCALE: f64 = 1.5;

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
