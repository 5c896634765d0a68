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

use crate::preprocess::{resize_index_map, BackgroundMode, Preprocess};
use crate::shift::{Axis, MirrorAxis};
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

/// Runs of at least this many consecutive source columns are copied as slices.
const MIN_COPY_RUN: usize = 8;

/// One pad's normalised, background-subtracted image, planar `C×H×W`.
#[derive(Clone, Debug)]
pub(crate) struct PadPlane {
    plane: Vec<f32>,
    sensor_hw: [usize; 2],
}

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

/// Source columns of one output row, split into slice copies and element gathers.
enum Segment {
    /// `dst[start..start + len] = src[src_start..src_start + len]`.
    Copy {
        start: usize,
        src_start: usize,
        len: usize,
    },
    /// `dst[k] = src[map[k]]` for `k` in `start..end`.
    Gather { start: usize, end: usize },
}

fn segments(map: &[usize]) -> Vec<Segment> {
    let mut out = Vec::new();
    let mut gather_start = 0;
    let mut j = 0;
    while j < map.len() {
        let mut end = j + 1;
        while end < map.len() && map[end] == map[end - 1] + 1 {
            end += 1;
        }
        if end - j >= MIN_COPY_RUN {
            if gather_start < j {
                out.push(Segment::Gather {
                    start: gather_start,
                    end: j,
                });
            }
            out.push(Segment::Copy {
                start: j,
                src_start: map[j],
                len: end - j,
            });
            gather_start = end;
        }
        j = end;
    }
    if gather_start < map.len() {
        out.push(Segment::Gather {
            start: gather_start,
            end: map.len(),
        });
    }
    out
}

/// Writes one pad of one candidate (`C×h×w`) from `plane` through the index maps.
///
/// `rows`/`cols` are the composed (resize ∘ shift) maps, `rows.len() = h`, `cols.len() = w`,
/// every entry in range (checked here once, outside the hot loop).
fn gather_pad(plane: &PadPlane, rows: &[usize], cols: &[usize], out: &mut [f32]) {
    let [height, width] = plane.sensor_hw;
    let (h, w) = (rows.len(), cols.len());
    assert!(rows.iter().all(|&v| v < height) && cols.iter().all(|&u| u < width));
    assert_eq!(out.len() * height * width, plane.plane.len() * h * w);
    let segs = segments(cols);
    let pixels = height * width;
    for (channel_plane, channel_out) in plane
        .plane
        .chunks_exact(pixels)
        .zip(out.chunks_exact_mut(h * w))
    {
        for (i, &v) in rows.iter().enumerate() {
            if i > 0 && rows[i - 1] == v {
                channel_out.copy_within((i - 1) * w..i * w, i * w);
                continue;
            }
            let src = &channel_plane[v * width..(v + 1) * width];
            let dst = &mut channel_out[i * w..(i + 1) * w];
            for seg in &segs {
                match *seg {
                    Segment::Copy {
                        start,
                        src_start,
                        len,
                    } => dst[start..start + len].copy_from_slice(&src[src_start..src_start + len]),
                    Segment::Gather { start, end } => {
                        for (d, &u) in dst[start..end].iter_mut().zip(&cols[start..end]) {
                            // SAFETY: every `cols` entry is `< width = src.len()` (asserted above).
                            *d = unsafe { *src.get_unchecked(u) };
                        }
                    }
                }
            }
        }
    }
}

/// Per-axis maps shared by all candidates: the resize from sensor to model resolution.
#[derive(Clone, Debug)]
pub(crate) struct ResizeMaps {
    rows: Vec<usize>,
    cols: Vec<usize>,
}

impl ResizeMaps {
    pub(crate) fn new(sensor_hw: [usize; 2], input_hw: [usize; 2]) -> Self {
        Self {
            rows: resize_index_map(sensor_hw[0], input_hw[0]),
            cols: resize_index_map(sensor_hw[1], input_hw[1]),
        }
    }
}

/// The validated per-axis shift maps of one pad of one candidate.
#[derive(Clone, Copy, Debug)]
pub(crate) struct PadShift {
    cols: MirrorAxis,
    rows: MirrorAxis,
}

impl PadShift {
    pub(crate) fn new(
        sensor_hw: [usize; 2],
        shift_px: [i64; 2],
        mirror_width_px: usize,
    ) -> Result<Self, TactileError> {
        Ok(Self {
            cols: MirrorAxis::new(Axis::Column, sensor_hw[1], shift_px[0], mirror_width_px)?,
            rows: MirrorAxis::new(Axis::Row, sensor_hw[0], shift_px[1], mirror_width_px)?,
        })
    }
}

/// Writes one pad: composes the maps and gathers. The one code path of both the batch kernel
/// and [`Preprocess::apply`].
pub(crate) fn write_pad(plane: &PadPlane, resize: &ResizeMaps, shift: PadShift, out: &mut [f32]) {
    let rows: Vec<usize> = resize.rows.iter().map(|&v| shift.rows.source(v)).collect();
    let cols: Vec<usize> = resize.cols.iter().map(|&u| shift.cols.source(u)).collect();
    gather_pad(plane, &rows, &cols, out);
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
    /// [`BackgroundMode::Subtract`], with the same shape.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_split_runs_and_gathers() {
        let map: Vec<usize> = [2, 1, 0].into_iter().chain(0..10).chain([9, 8]).collect();
        let segs = segments(&map);
        assert_eq!(segs.len(), 3);
        assert!(matches!(segs[0], Segment::Gather { start: 0, end: 3 }));
        assert!(matches!(
            segs[1],
            Segment::Copy {
                start: 3,
                src_start: 0,
                len: 10
            }
        ));
        assert!(matches!(segs[2], Segment::Gather { start: 13, end: 15 }));
    }
}
