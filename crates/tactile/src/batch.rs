//! The candidate batch kernel: one pair of pad images and `N` hand-frame candidate motions →
//! one contiguous `N×2×C×h×w` float32 tensor (candidate, pad (left, right), channel, row,
//! column), the model's input layout and normalisation, in a single pass.
//!
//! Each output value is `((img[src] − bg[src]) / 255 − mean[c]) / std[c]`, where
//! `src = (shift_v(resize_v(i)), shift_u(resize_u(j)))`: the nearest-neighbour resize map
//! (see [`preprocess`](mod@crate::preprocess)) composed with the per-pad shift + mirror map of
//! [`shift`](crate::shift), the pixel shift coming from
//! [`SensorGeometry::pixel_shift_for_hand_motion`]. The background is indexed at the same `src`:
//! the *difference* image is shifted, as a rigid motion of the contact over a fixed sensor
//! background would do. So candidate `n`, pad `p` equals
//! `preprocess(shift_mirror(img_p, du, dv), shift_mirror(bg_p, du, dv))` exactly.
//!
//! How it is fast: the normalised, background-subtracted image is computed once per pad as a
//! planar `C×H×W` f32 image (two passes over the sensor pixels in all); each candidate then only
//! computes its two 1-D index maps and gathers whole output rows from that plane. Runs of
//! consecutive source columns (the kept content when no resize is involved) are plain slice
//! copies, and an output row whose source row equals the previous one is copied from it. No
//! intermediate image is built. Candidates run in parallel (rayon).
//!
//! ```
//! use regrasp_tactile::{candidate_batch, Image, PadImages, Preprocess, SensorGeometry};
//! let geometry = SensorGeometry::default(); // 96 × 128 px, 4 px per mm
//! let left = Image::zeros(96, 128, 3);
//! let right = Image::zeros(96, 128, 3);
//! let prep = Preprocess::identity([96, 128], 3).unwrap();
//! let pads = PadImages { left: left.view(), right: right.view() };
//! let motions_in_hand_m = [[0.0, 0.0], [0.002, 0.0], [0.0, -0.003]];
//! let x = candidate_batch(&geometry, &prep, pads, None, &motions_in_hand_m).unwrap();
//! assert_eq!(x.len(), 3 * 2 * 3 * 96 * 128);
//! ```

use rayon::prelude::*;

use crate::gather::{write_pad, PadPlane, PadShift, ResizeMaps};
use crate::preprocess::Preprocess;
use crate::{ImageView, PadSide, SensorGeometry, TactileError};

/// The two pad images of one grasp (both `H×W×C` with `[H, W]` the sensor resolution).
#[derive(Clone, Copy, Debug)]
pub struct PadImages<'a> {
    /// The left pad's image (finger at −x_hand).
    pub left: ImageView<'a>,
    /// The right pad's image (finger at +x_hand).
    pub right: ImageView<'a>,
}

impl<'a> PadImages<'a> {
    fn get(&self, pad: PadSide) -> ImageView<'a> {
        match pad {
            PadSide::Left => self.left,
            PadSide::Right => self.right,
        }
    }
}

/// A pair of pads prepared for batching: normalised planes and resize maps, computed once and
/// reused for any number of candidate sets.
///
/// ```
/// use regrasp_tactile::{CandidateBatch, Image, PadImages, Preprocess, SensorGeometry};
/// let geometry = SensorGeometry::default();
/// let img = Image::zeros(96, 128, 3);
/// let prep = Preprocess::identity([48, 64], 3).unwrap();
/// let pads = PadImages { left: img.view(), right: img.view() };
/// let batch = CandidateBatch::new(&geometry, &prep, pads, None).unwrap();
/// let mut out = vec![0.0f32; batch.output_len(2)];
/// batch.write_into(&[[0.0, 0.0], [0.001, 0.001]], &mut out).unwrap();
/// assert_eq!(batch.output_shape(2), [2, 2, 3, 48, 64]);
/// ```
#[derive(Clone, Debug)]
pub struct CandidateBatch {
    geometry: SensorGeometry,
    mirror_width_px: usize,
    channels: usize,
    input_hw: [usize; 2],
    resize: ResizeMaps,
    planes: [PadPlane; 2],
}

impl CandidateBatch {
    /// Prepares both pads. The images must be `H×W×C` with `[H, W] = geometry.resolution_px` and
    /// `C = preprocess.channels()`; `backgrounds` must be given iff `preprocess.background` is
    /// [`BackgroundMode::Subtract`](crate::preprocess::BackgroundMode::Subtract), with the same
    /// shape.
    pub fn new(
        geometry: &SensorGeometry,
        preprocess: &Preprocess,
        pads: PadImages<'_>,
        backgrounds: Option<PadImages<'_>>,
    ) -> Result<Self, TactileError> {
        geometry.validate()?;
        let sensor_hw = geometry.resolution_px;
        let plane = |pad: PadSide| -> Result<PadPlane, TactileError> {
            let image = pads.get(pad);
            let [h, w, c] = image.shape();
            if [h, w] != sensor_hw {
                return Err(TactileError::ShapeMismatch(
                    image.shape(),
                    [sensor_hw[0], sensor_hw[1], c],
                ));
            }
            let what = match pad {
                PadSide::Left => "left pad",
                PadSide::Right => "right pad",
            };
            PadPlane::new(preprocess, what, image, backgrounds.map(|b| b.get(pad)))
        };
        Ok(Self {
            geometry: *geometry,
            mirror_width_px: preprocess.mirror_width_px,
            channels: preprocess.channels(),
            input_hw: preprocess.input_hw,
            resize: ResizeMaps::new(sensor_hw, preprocess.input_hw),
            planes: [plane(PadSide::Left)?, plane(PadSide::Right)?],
        })
    }

    /// Floats per candidate: `2·C·h·w`.
    pub fn candidate_len(&self) -> usize {
        2 * self.channels * self.input_hw[0] * self.input_hw[1]
    }

    /// Floats for `n` candidates: `n·2·C·h·w`.
    pub fn output_len(&self, n: usize) -> usize {
        n * self.candidate_len()
    }

    /// `[n, 2, C, h, w]`.
    pub fn output_shape(&self, n: usize) -> [usize; 5] {
        [n, 2, self.channels, self.input_hw[0], self.input_hw[1]]
    }

    /// Validated per-pad shifts of every candidate; errors name the candidate.
    fn shifts(&self, motions_in_hand_m: &[[f64; 2]]) -> Result<Vec<[PadShift; 2]>, TactileError> {
        motions_in_hand_m
            .iter()
            .enumerate()
            .map(|(n, &motion)| {
                let fail = |reason: String| TactileError::InvalidParameter {
                    name: "motions_in_hand_m",
                    reason: format!("candidate {n} {motion:?} m: {reason}"),
                };
                if !motion.iter().all(|d| d.is_finite()) {
                    return Err(fail("not finite".into()));
                }
                let shift = |pad| {
                    let px = self.geometry.pixel_shift_for_hand_motion(pad, motion);
                    PadShift::new(self.geometry.resolution_px, px, self.mirror_width_px)
                        .map_err(|e| fail(e.to_string()))
                };
                Ok([shift(PadSide::Left)?, shift(PadSide::Right)?])
            })
            .collect()
    }

    /// Writes the `N×2×C×h×w` tensor for `motions_in_hand_m` (each `(dy, dz)` in metres) into
    /// `out` (length [`CandidateBatch::output_len`]`(N)`), candidates in parallel. Every motion
    /// is checked before anything is written: a non-finite motion or one that shifts an imprint
    /// out of the image is an error naming the candidate.
    pub fn write_into(
        &self,
        motions_in_hand_m: &[[f64; 2]],
        out: &mut [f32],
    ) -> Result<(), TactileError> {
        let expected = self.output_len(motions_in_hand_m.len());
        if out.len() != expected {
            return Err(TactileError::OutputSize {
                expected,
                actual: out.len(),
            });
        }
        let shifts = self.shifts(motions_in_hand_m)?;
        let candidate_len = self.candidate_len();
        if candidate_len == 0 {
            return Ok(());
        }
        let pad_len = candidate_len / 2;
        out.par_chunks_mut(candidate_len)
            .zip(shifts.par_iter())
            .for_each(|(candidate, pad_shifts)| {
                let (left, right) = candidate.split_at_mut(pad_len);
                write_pad(&self.planes[0], &self.resize, pad_shifts[0], left);
                write_pad(&self.planes[1], &self.resize, pad_shifts[1], right);
            });
        Ok(())
    }

    /// [`CandidateBatch::write_into`] into a new vector. For repeated calls prefer
    /// `write_into` with a reused buffer: the first-touch page faults of a fresh buffer of
    /// 100 MB (121 candidates at 224×224) cost several times the kernel itself.
    pub fn write(&self, motions_in_hand_m: &[[f64; 2]]) -> Result<Vec<f32>, TactileError> {
        let mut out = vec![0.0; self.output_len(motions_in_hand_m.len())];
        self.write_into(motions_in_hand_m, &mut out)?;
        Ok(out)
    }
}

/// The candidate batch in one call: prepares the pads and writes the `N×2×C×h×w` tensor into
/// `out` (see [`CandidateBatch`] for the requirements and the [module docs](self) for the
/// formula). Write into a caller-owned buffer so that it can be handed to numpy/torch as is.
pub fn candidate_batch_into(
    geometry: &SensorGeometry,
    preprocess: &Preprocess,
    pads: PadImages<'_>,
    backgrounds: Option<PadImages<'_>>,
    motions_in_hand_m: &[[f64; 2]],
    out: &mut [f32],
) -> Result<(), TactileError> {
    CandidateBatch::new(geometry, preprocess, pads, backgrounds)?.write_into(motions_in_hand_m, out)
}

/// [`candidate_batch_into`] into a new vector of length `N·2·C·h·w`.
pub fn candidate_batch(
    geometry: &SensorGeometry,
    preprocess: &Preprocess,
    pads: PadImages<'_>,
    backgrounds: Option<PadImages<'_>>,
    motions_in_hand_m: &[[f64; 2]],
) -> Result<Vec<f32>, TactileError> {
    CandidateBatch::new(geometry, preprocess, pads, backgrounds)?.write(motions_in_hand_m)
}
