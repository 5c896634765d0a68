//! The model's input preprocessing, shared by training and planning.
//!
//! Model input value for channel `c` at model pixel `(i, j)` (`ARCHITECTURE.md`, "Preprocessing"):
//! `((img[src] − bg[src]) / 255 − mean[c]) / std[c]`, where `src` is the sensor pixel that the
//! nearest-neighbour resize (sensor `H×W` → model `h×w`) and, in the planner, the shift + mirror
//! map send `(i, j)` to. `bg = 0` when background subtraction is off.
//!
//! The nearest-neighbour resize samples pixel centres: model index `i` reads sensor index
//! `floor((i + ½)·H / h)` (PyTorch's `nearest-exact`, PIL's `NEAREST`), the same along columns.
//!
//! The parameters travel in the TorchScript file's `metadata.json` as
//! `{"input_hw": [h, w], "mean": [..], "std": [..], "background": "subtract" | "none",
//! "mirror_width_px": 15}`; deserialising validates them.
//!
//! ```
//! use regrasp_tactile::{Preprocess, ImageView};
//! let prep: Preprocess = serde_json::from_str(
//!     r#"{"input_hw": [2, 2], "mean": [0.5], "std": [0.25], "background": "none", "mirror_width_px": 15}"#,
//! ).unwrap();
//! let img = [0u8, 255, 255, 0];
//! let x = prep.apply(ImageView::new(2, 2, 1, &img).unwrap(), None).unwrap();
//! assert_eq!(x, vec![-2.0, 2.0, 2.0, -2.0]);
//! ```

pub use crate::gather::resize_index_map;
use crate::gather::{write_pad, PadPlane, PadShift, ResizeMaps};
use crate::{ImageView, TactileError, DEFAULT_MIRROR_WIDTH_PX};

/// Whether the model input has the no-contact background reference subtracted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BackgroundMode {
    /// `(img − bg) / 255`: a background image is required.
    Subtract,
    /// `img / 255`: no background image may be given (so that a model trained without
    /// subtraction is never fed subtracted images, or the reverse).
    None,
}

/// The model's preprocessing parameters (see the [module docs](self) for the formula).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "PreprocessFields")]
pub struct Preprocess {
    /// Model input size `[h, w]` (rows, columns) in pixels, after the nearest-neighbour resize.
    pub input_hw: [usize; 2],
    /// Per-channel mean subtracted after scaling to `[0, 1]` (or `[-1, 1]` with a background).
    pub mean: Vec<f32>,
    /// Per-channel standard deviation divided by; finite and positive. Same length as `mean`.
    pub std: Vec<f32>,
    /// Background subtraction on or off.
    pub background: BackgroundMode,
    /// Mirror band width for the shift + mirror fill, in pixels (the paper: 15).
    pub mirror_width_px: usize,
}

/// The unvalidated serde mirror of [`Preprocess`].
#[derive(serde::Deserialize)]
struct PreprocessFields {
    input_hw: [usize; 2],
    mean: Vec<f32>,
    std: Vec<f32>,
    background: BackgroundMode,
    #[serde(default = "default_mirror_width")]
    mirror_width_px: usize,
}

fn default_mirror_width() -> usize {
    DEFAULT_MIRROR_WIDTH_PX
}

impl TryFrom<PreprocessFields> for Preprocess {
    type Error = TactileError;
    fn try_from(f: PreprocessFields) -> Result<Self, TactileError> {
        Preprocess::new(f.input_hw, f.mean, f.std, f.background, f.mirror_width_px)
    }
}

impl Preprocess {
    /// Validated parameters: `input_hw` at least 1×1, `mean` and `std` non-empty, of equal length
    /// (the channel count), finite, `std > 0`, `mirror_width_px ≥ 1`.
    pub fn new(
        input_hw: [usize; 2],
        mean: Vec<f32>,
        std: Vec<f32>,
        background: BackgroundMode,
        mirror_width_px: usize,
    ) -> Result<Self, TactileError> {
        let bad = |name, reason: String| Err(TactileError::InvalidParameter { name, reason });
        if input_hw.contains(&0) {
            return bad(
                "input_hw",
                format!("must be at least 1x1, got {input_hw:?}"),
            );
        }
        if mean.is_empty() || mean.len() != std.len() {
            return bad(
                "mean/std",
                format!(
                    "need one value per channel in each, got {} and {}",
                    mean.len(),
                    std.len()
                ),
            );
        }
        if !mean.iter().all(|m| m.is_finite()) {
            return bad("mean", format!("must be finite, got {mean:?}"));
        }
        if !std.iter().all(|s| s.is_finite() && *s > 0.0) {
            return bad("std", format!("must be finite and positive, got {std:?}"));
        }
        if mirror_width_px == 0 {
            return bad("mirror_width_px", "must be at least 1 pixel".into());
        }
        Ok(Self {
            input_hw,
            mean,
            std,
            background,
            mirror_width_px,
        })
    }

    /// Scaling only (`mean = 0`, `std = 1`), no resize from a sensor of `resolution_px`, no
    /// background: the model input is `img / 255`.
    pub fn identity(resolution_px: [usize; 2], channels: usize) -> Result<Self, TactileError> {
        Self::new(
            resolution_px,
            vec![0.0; channels],
            vec![1.0; channels],
            BackgroundMode::None,
            DEFAULT_MIRROR_WIDTH_PX,
        )
    }

    /// Channels the model expects (`mean.len()`).
    pub fn channels(&self) -> usize {
        self.mean.len()
    }

    /// Floats of one preprocessed image: `C·h·w`.
    pub fn image_len(&self) -> usize {
        self.channels() * self.input_hw[0] * self.input_hw[1]
    }

    /// Shape of one preprocessed image: `[C, h, w]`.
    pub fn image_shape(&self) -> [usize; 3] {
        [self.channels(), self.input_hw[0], self.input_hw[1]]
    }

    /// Preprocesses one sensor image (HWC, `C = channels()`) into `out` (`C×h×w`, row-major):
    /// exactly the [candidate batch](crate::candidate_batch) kernel with the zero motion.
    /// `background` must be given iff `self.background` is [`BackgroundMode::Subtract`].
    pub fn apply_into(
        &self,
        image: ImageView<'_>,
        background: Option<ImageView<'_>>,
        out: &mut [f32],
    ) -> Result<(), TactileError> {
        if out.len() != self.image_len() {
            return Err(TactileError::OutputSize {
                expected: self.image_len(),
                actual: out.len(),
            });
        }
        let [height, width, _] = image.shape();
        let plane = PadPlane::new(self, "input", image, background)?;
        let resize = ResizeMaps::new([height, width], self.input_hw);
        let zero = PadShift::new([height, width], [0, 0], self.mirror_width_px)?;
        write_pad(&plane, &resize, zero, out);
        Ok(())
    }

    /// [`Preprocess::apply_into`] into a new `C×h×w` vector.
    pub fn apply(
        &self,
        image: ImageView<'_>,
        background: Option<ImageView<'_>>,
    ) -> Result<Vec<f32>, TactileError> {
        let mut out = vec![0.0; self.image_len()];
        self.apply_into(image, background, &mut out)?;
        Ok(out)
    }
}

/// The normalised plane is preprocessing: built here, gathered by [`crate::gather`].
impl PadPlane {
    /// Checks shapes against `prep` and computes the normalised plane.
    pub(crate) fn new(
        prep: &Preprocess,
        what: &str,
        image: ImageView<'_>,
        background: Option<ImageView<'_>>,
    ) -> Result<Self, TactileError> {
        let [height, width, channels] = image.shape();
        if channels != prep.channels() {
            return Err(TactileError::InvalidParameter {
                name: "image",
                reason: format!(
                    "{what} image has {channels} channels, the preprocessing expects {}",
                    prep.channels()
                ),
            });
        }
        match (prep.background, background) {
            (BackgroundMode::Subtract, None) => {
                return Err(TactileError::InvalidParameter {
                    name: "background",
                    reason: format!(
                        "preprocessing subtracts a background, but none was given for the \
                         {what}"
                    ),
                })
            }
            (BackgroundMode::None, Some(_)) => {
                return Err(TactileError::InvalidParameter {
                    name: "background",
                    reason: format!(
                        "a background was given for the {what}, but the preprocessing does \
                         not subtract one (background = \"none\")"
                    ),
                })
            }
            (_, Some(bg)) if bg.shape() != image.shape() => {
                return Err(TactileError::ShapeMismatch(image.shape(), bg.shape()));
            }
            _ => {}
        }
        let pixels = height * width;
        let mut plane = vec![0.0f32; channels * pixels];
        // Per channel, a lookup table over every possible difference `x − b` in −255..=255:
        // 511 evaluations of the formula instead of H·W, with bitwise the same result (the
        // difference of two u8 is exact in f32).
        if pixels > 0 {
            for (c, out) in plane.chunks_exact_mut(pixels).enumerate() {
                let mut lut = [0.0f32; 511];
                for (entry, d) in lut.iter_mut().zip(-255i16..=255) {
                    *entry = (f32::from(d) / 255.0 - prep.mean[c]) / prep.std[c];
                }
                let src = image.as_bytes().chunks_exact(channels);
                match background {
                    Some(bg) => {
                        let bgs = bg.as_bytes().chunks_exact(channels);
                        for ((o, px), bpx) in out.iter_mut().zip(src).zip(bgs) {
                            *o = lut[255 + usize::from(px[c]) - usize::from(bpx[c])];
                        }
                    }
                    None => {
                        for (o, px) in out.iter_mut().zip(src) {
                            *o = lut[255 + usize::from(px[c])];
                        }
                    }
                }
            }
        }
        Ok(Self {
            plane,
            sensor_hw: [height, width],
        })
    }
}

/// Free-function form of [`Preprocess::apply`].
pub fn preprocess(
    params: &Preprocess,
    image: ImageView<'_>,
    background: Option<ImageView<'_>>,
) -> Result<Vec<f32>, TactileError> {
    params.apply(image, background)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deserialising_validates() {
        let ok = r#"{"input_hw":[4,6],"mean":[0.1,0.2,0.3],"std":[1,2,3],"background":"subtract","mirror_width_px":7}"#;
        let p: Preprocess = serde_json::from_str(ok).unwrap();
        assert_eq!(p.input_hw, [4, 6]);
        assert_eq!(p.background, BackgroundMode::Subtract);
        assert_eq!(p.mirror_width_px, 7);
        assert_eq!(p.image_shape(), [3, 4, 6]);
        // Round trip.
        let again: Preprocess = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        assert_eq!(again, p);
        // mirror_width_px defaults to the paper's 15.
        let p: Preprocess =
            serde_json::from_str(r#"{"input_hw":[4,6],"mean":[0],"std":[1],"background":"none"}"#)
                .unwrap();
        assert_eq!(p.mirror_width_px, 15);
        for bad in [
            r#"{"input_hw":[0,6],"mean":[0],"std":[1],"background":"none"}"#,
            r#"{"input_hw":[4,6],"mean":[0,0],"std":[1],"background":"none"}"#,
            r#"{"input_hw":[4,6],"mean":[],"std":[],"background":"none"}"#,
            r#"{"input_hw":[4,6],"mean":[0],"std":[0],"background":"none"}"#,
            r#"{"input_hw":[4,6],"mean":[0],"std":[-1],"background":"none"}"#,
            r#"{"input_hw":[4,6],"mean":[0],"std":[1],"background":"maybe"}"#,
            r#"{"input_hw":[4,6],"mean":[0],"std":[1],"background":"none","mirror_width_px":0}"#,
        ] {
            let err = serde_json::from_str::<Preprocess>(bad).unwrap_err();
            assert!(!err.to_string().is_empty(), "{bad}");
        }
    }

    #[test]
    fn formula_resize_and_background() {
        // 2×4 sensor, 2 channels, model 1×2: samples sensor (row 1, cols 1 and 3).
        let img: Vec<u8> = (0..16).map(|i| i * 10).collect();
        let bg: Vec<u8> = vec![5; 16];
        let view = ImageView::new(2, 4, 2, &img).unwrap();
        let bgv = ImageView::new(2, 4, 2, &bg).unwrap();
        let p = Preprocess::new(
            [1, 2],
            vec![0.1, 0.2],
            vec![0.5, 2.0],
            BackgroundMode::Subtract,
            15,
        )
        .unwrap();
        let out = p.apply(view, Some(bgv)).unwrap();
        let expect = |v: usize, u: usize, c: usize| {
            ((img[(v * 4 + u) * 2 + c] as f32 - 5.0) / 255.0 - p.mean[c]) / p.std[c]
        };
        let want = [
            expect(1, 1, 0),
            expect(1, 3, 0),
            expect(1, 1, 1),
            expect(1, 3, 1),
        ];
        for (a, b) in out.iter().zip(want) {
            assert!((a - b).abs() < 1e-6, "{out:?} vs {want:?}");
        }
        // Background presence must match the mode.
        assert!(p.apply(view, None).is_err());
        let mut p_none = p.clone();
        p_none.background = BackgroundMode::None;
        assert!(p_none.apply(view, Some(bgv)).is_err());
        // Channel count must match.
        let gray = ImageView::new(2, 4, 1, &img[..8]).unwrap();
        assert!(p_none.apply(gray, None).is_err());
        // Output size is checked.
        assert!(p_none.apply_into(view, None, &mut [0.0; 3]).is_err());
    }
}
