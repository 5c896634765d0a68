//! The gather both the candidate batch and the preprocessing run: a pad's normalised,
//! background-subtracted image as a planar `C×H×W` f32 plane ([`PadPlane`], built by
//! [`Preprocess`](crate::Preprocess)), the resize and shift + mirror index maps, and the row
//! gather that composes them ([`write_pad`]).

use crate::shift::{Axis, MirrorAxis};
use crate::TactileError;

/// The nearest-neighbour resize map from `src_len` to `dst_len` samples (pixel-centre sampling):
/// entry `i` is `floor((i + ½)·src_len / dst_len)`.
///
/// ```
/// assert_eq!(regrasp_tactile::preprocess::resize_index_map(4, 8), [0, 0, 1, 1, 2, 2, 3, 3]);
/// assert_eq!(regrasp_tactile::preprocess::resize_index_map(6, 3), [1, 3, 5]);
/// ```
pub fn resize_index_map(src_len: usize, dst_len: usize) -> Vec<usize> {
    (0..dst_len)
        .map(|i| ((2 * i + 1) * src_len) / (2 * dst_len))
        .collect()
}

/// Runs of at least this many consecutive source columns are copied as slices.
const MIN_COPY_RUN: usize = 8;

/// One pad's normalised, background-subtracted image, planar `C×H×W`.
#[derive(Clone, Debug)]
pub(crate) struct PadPlane {
    pub(crate) plane: Vec<f32>,
    pub(crate) sensor_hw: [usize; 2],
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
